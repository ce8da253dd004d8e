"""Campaign files (TOML, examples/campaigns/): reading and checking them against the FMUs'
variable tables before any run. Every problem is one `CampaignError` naming the file and the
key.

    [campaign]      name, title, mode ("envelope" | "monte_carlo" | "grid"), backend ("fmu" |
                    "native"), t_end, step, check_fraction (share re-run through fmpy),
                    batch (runs per task), seed, full_runs (default false: a run stops at
                    the point that decides its failure), shared_prefix (default true: runs
                    that agree up to the fault's onset run that stretch once)
    [fixed]         parameters of every run: "plant.payload" = 2.5, "controller.preset" = "tuned"
    [axes]          the cells, the product of the axes: "controller.mode" = ["pid", …], or a
                    named axis whose values set several parameters:
                    [axes.shape] lock_in = { "plant.fault.kind" = "constant" } …
    [search]        envelope and grid: axis (default: plant.fault.amplitude, or
                    plant.fault.duration for kind free), range = [lo, hi] (default: the faulty
                    joint's actuator range, [0, 1] for loss, the time left for durations),
                    resolution (default 0.25 N·m, 0.005 for loss, 0.005 s for durations),
                    probe (coarse intervals per cell, default 8)
    [criterion]     max_error, recovery_error, recovery_time, divergence_error, forbid_stops
    [monte_carlo]   runs (faults per cell), and [monte_carlo.sample]: per parameter a list (one
                    value drawn uniformly) or { min, max } (a number drawn uniformly;
                    `scale = "tau_max"` multiplies by the faulty joint's actuator range)
    [report]        headline = { axis = value, … }: the cells of the headline table (with
                    recordings); rows (default controller.mode), columns (default
                    plant.fault.joint)
    [wiring]        how a foreign controller is connected (pumaftc.wiring): input = source lines;
                    or `wiring = "system.ssp"` (top level) for an SSP file's connections

Any FMI 2.0 co-simulation controller FMU runs in place of PumaController: `controller =
"path/X.fmu"` in [campaign] (for every cell) or in the values of a named axis (a law beside
the built-in ones: `[axes.law] pid = { "controller.mode" = "pid" }, mine = { controller =
"X.fmu" }`), relative to the campaign file (or to the working directory); its parameters
are `controller.<its name>`, checked against its modelDescription.xml, and can be axes.
`bench.traj.*` (PumaController's traj.* names) set the bench's reference trajectory, which
the metrics judge the plant against and the wiring feeds to a controller's reference
inputs; PumaController's own `controller.traj.*` are the bench's too.

Parameter names are FMU variables with the FMU as prefix (`plant.`, `controller.`): scalars,
elements (`controller.Kp[2]`) or whole arrays (`plant.q0` = [ … ]), choices by item name. Two
more are the campaign's own: `plant.fault.sign` (±1, multiplies the amplitude) and
`plant.fault.duration` (s, sets fault.t_off = fault.t_on + duration) and
`plant.fault.stuck_offset` (N·m, a stuck actuator: the torque it is stuck at is the torque that
tracks the reference at the fault's onset (`puma-cosim hold`), plus sign × offset; the default
search axis of stuck cells, so that their envelope is the interval of stuck values tolerated
around that torque).
"""

from __future__ import annotations

import math
import pathlib
import re
import tomllib
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass, field

PSEUDO = {"plant.fault.sign", "plant.fault.duration", "plant.fault.stuck_offset"}
OURS = "PumaController"  # `controller = "PumaController"`: the built-in controller
MODES = ("envelope", "monte_carlo", "grid")
BACKENDS = ("fmu", "native")
SECTIONS = {"campaign", "fixed", "axes", "search", "criterion", "monte_carlo", "report", "wiring"}
CAMPAIGN_KEYS = {
    "name",
    "title",
    "mode",
    "backend",
    "t_end",
    "step",
    "check_fraction",
    "batch",
    "seed",
    "controller",
    "full_runs",
    "shared_prefix",
}
SEARCH_KEYS = {"axis", "range", "resolution", "probe"}
CRITERION_DEFAULTS = {
    "max_error": 0.05,
    "recovery_error": 0.005,
    "recovery_time": 2.0,
    "divergence_error": 0.5,
    "forbid_stops": True,
}
REPORT_KEYS = {"headline", "rows", "columns"}


class CampaignError(ValueError):
    """A campaign file that cannot run: the message names the file and the key."""


@dataclass(frozen=True)
class Variable:
    """One scalar FMU parameter, from modelDescription.xml."""

    name: str
    type: str  # Real, Integer, Boolean, String
    start: object
    min: float | None = None
    max: float | None = None
    items: dict | None = None  # coded choices: item name -> code
    tunable: bool = False  # variability="tunable": settable between steps


def _choices(description: str) -> dict | None:
    m = re.search(r"\(((?:\d+ = \w+(?:, )?)+)\)$", description or "")
    return {name: int(code) for code, name in re.findall(r"(\d+) = (\w+)", m.group(1))} if m else None


def read_parameters(fmu: pathlib.Path) -> dict[str, Variable]:
    """The parameters (and their start values) of an FMU archive (FMI 2.0, or FMI 3.0:
    `read_parameters3`)."""
    with zipfile.ZipFile(fmu) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    if root.get("fmiVersion", "").startswith("3."):
        return read_parameters3(root)
    out = {}
    for v in root.iter("ScalarVariable"):
        if v.get("causality") != "parameter":
            continue
        e = next(iter(v))
        start = e.get("start")
        conv = {"Real": float, "Integer": int, "Boolean": lambda s: s in ("true", "1"), "String": str}[e.tag]
        out[v.get("name")] = Variable(
            v.get("name"),
            e.tag,
            conv(start) if start is not None else None,
            float(e.get("min")) if e.get("min") else None,
            float(e.get("max")) if e.get("max") else None,
            _choices(v.get("description", "")) if e.tag == "Integer" else None,
            v.get("variability") == "tunable",
        )
    return out


# FMI 3.0 scalar parameter types as the campaign names them (the masters exchange Float64 as
# Reals, Int32 and Enumerations as Integers).
FMI3_PARAMETER_TYPES = {
    "Float64": "Real",
    "Int32": "Integer",
    "Enumeration": "Integer",
    "Boolean": "Boolean",
    "String": "String",
}


def read_parameters3(root) -> dict[str, Variable]:
    """The scalar parameters of an FMI 3.0 model description (`<Float64>`, `<Int32>`,
    `<Enumeration>` with the items of its EnumerationType, `<Boolean>`, `<String>`); arrays
    (with `<Dimension>`s) and the types the masters do not exchange are left out."""
    enums = {}
    for t in root.iter("EnumerationType"):
        enums[t.get("name")] = {i.get("name"): int(i.get("value")) for i in t.iter("Item")}
    out = {}
    mv = root.find("ModelVariables")
    for e in mv if mv is not None else []:
        if e.get("causality") != "parameter" or e.find("Dimension") is not None:
            continue
        ty = FMI3_PARAMETER_TYPES.get(e.tag)
        if ty is None:
            continue
        start = e.get("start")
        if e.tag == "String":
            s = e.find("Start")
            start = s.get("value") if s is not None else start
        conv = {"Real": float, "Integer": int, "Boolean": lambda s: s in ("true", "1"), "String": str}[ty]
        items = enums.get(e.get("declaredType")) if e.tag == "Enumeration" else None
        if e.tag == "Int32":
            items = _choices(e.get("description", ""))
        out[e.get("name")] = Variable(
            e.get("name"),
            ty,
            conv(start) if start is not None else None,
            float(e.get("min")) if e.get("min") else None,
            float(e.get("max")) if e.get("max") else None,
            items,
            e.get("variability") == "tunable",
        )
    return out


@dataclass
class Search:
    """The [search] table: the searched axis, its range and resolution, the probe's intervals."""

    axis: str | None  # None: by fault kind (amplitude, or duration for free)
    range: tuple | None
    resolution: float | None
    probe: int = 8


@dataclass
class MonteCarlo:
    """The [monte_carlo] table: faults per cell and how each parameter is drawn."""

    runs: int
    sample: dict  # name -> list of values | {"min", "max", "scale"}


@dataclass
class Campaign:
    """A checked campaign file."""

    path: pathlib.Path
    name: str
    title: str
    mode: str
    backend: str
    t_end: float
    step: float
    check_fraction: float
    batch: int
    seed: int
    fixed: dict  # "plant.x" -> value
    axes: list  # [(axis name, [(label, {"plant.x": value, …}), …]), …]
    search: Search
    criterion: dict
    monte_carlo: MonteCarlo | None
    headline: dict = field(default_factory=dict)
    rows: str = "controller.mode"
    columns: str = "plant.fault.joint"
    parameters: dict = field(default_factory=dict)  # "plant"/"controller" -> {name: Variable}
    controller: pathlib.Path | None = None  # [campaign] controller: a foreign one for every cell (None: ours)
    foreign: dict = field(default_factory=dict)  # str(path) -> pumaftc.wiring.Wiring, every foreign controller
    full_runs: bool = False  # every run to t_end (else a run stops at the point deciding its failure)
    shared_prefix: bool = True  # runs agreeing up to the fault's onset share that stretch


def _err(path, key, what) -> CampaignError:
    return CampaignError(f"{path}: {key}: {what}")


def _finite_positive(path, key, v, allow_zero=False) -> float:
    if (
        isinstance(v, bool)
        or not isinstance(v, (int, float))
        or not math.isfinite(v)
        or v < 0
        or (v == 0 and not allow_zero)
    ):
        raise _err(path, key, f"must be a finite number {'≥' if allow_zero else '>'} 0, got {v!r}")
    return float(v)


class Checker:
    """Checks parameter names and values against both FMUs' tables."""

    def __init__(self, path: pathlib.Path, tables: dict):
        self.path = path
        self.tables = tables

    def scalars(self, key: str, name: str) -> list[Variable]:
        """The scalar variables `name` (prefixed) denotes; raises for unknown names."""
        if name in PSEUDO:
            return []
        fmu, _, var = name.partition(".")
        if fmu not in self.tables or not var:
            raise _err(
                self.path,
                key,
                f"{name!r} must start with plant., controller. or bench. (or be one of {sorted(PSEUDO)})",
            )
        table = self.tables[fmu]
        if var in table:
            return [table[var]]
        elems = sorted(
            (v for n, v in table.items() if n.startswith(var + "[")), key=lambda v: int(v.name[len(var) + 1 : -1])
        )
        if elems:
            return elems
        close = sorted(table, key=lambda n: _distance(n, var))[:5]
        raise _err(self.path, key, f"{fmu} has no parameter {var!r}; did you mean {', '.join(close)}?")

    def value(self, key: str, name: str, value) -> None:
        """Checks one value of `name`."""
        if name == "plant.fault.sign":
            if value not in (1, -1) or isinstance(value, bool):
                raise _err(self.path, key, f"plant.fault.sign must be 1 or -1, got {value!r}")
            return
        if name in ("plant.fault.duration", "plant.fault.stuck_offset"):
            _finite_positive(self.path, key, value, allow_zero=True)
            return
        scalars = self.scalars(key, name)
        values = value if isinstance(value, list) else [value] * len(scalars)
        if len(scalars) > 1 and isinstance(value, list) and len(value) != len(scalars):
            raise _err(self.path, key, f"{name} has {len(scalars)} elements, got {len(value)} values")
        for var, v in zip(scalars, values, strict=False):
            self._scalar(key, var, v)

    def _scalar(self, key: str, var: Variable, v) -> None:
        bad = lambda what: _err(self.path, key, f"{var.name} = {v!r}: {what}")  # noqa: E731
        if var.type == "Real":
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise bad("must be a finite number")
        elif var.type == "Integer":
            if var.items and isinstance(v, str):
                if v not in var.items:
                    raise bad(f"is not one of {', '.join(var.items)}")
                v = var.items[v]
            if isinstance(v, bool) or not isinstance(v, int):
                raise bad("must be a whole number" + (f" or one of {', '.join(var.items)}" if var.items else ""))
        elif var.type == "Boolean":
            if not isinstance(v, bool):
                raise bad("must be true or false")
        elif not isinstance(v, str):
            raise bad("must be a string")
        if var.type in ("Real", "Integer"):
            if var.min is not None and v < var.min:
                raise bad(f"is below its minimum {var.min:g}")
            if var.max is not None and v > var.max:
                raise bad(f"is above its maximum {var.max:g}")


def _distance(a: str, b: str) -> int:
    prev = list(range(len(b) + 1))
    for i, ca in enumerate(a, 1):
        cur = [i]
        for j, cb in enumerate(b, 1):
            cur.append(min(prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (ca != cb)))
        prev = cur
    return prev[-1]


def _unknown(path, section: str, table: dict, allowed: set) -> None:
    for k in table:
        if k not in allowed:
            raise _err(path, f"{section}.{k}", f"unknown key; the keys of [{section}] are {', '.join(sorted(allowed))}")


def controller_path(path: pathlib.Path, key: str, value) -> pathlib.Path | None:
    """A `controller = …` value: None for PumaController, else the FMU archive (relative to the
    campaign file, or to the working directory)."""
    if value == OURS:
        return None
    if not isinstance(value, str) or not value.endswith(".fmu"):
        raise _err(path, key, f'must be the path of a .fmu archive or "{OURS}", got {value!r}')
    for p in (path.parent / value, pathlib.Path(value)):
        if p.is_file():
            return p.resolve()
    raise _err(path, key, f"{value} does not exist (looked beside {path} and in {pathlib.Path.cwd()})")


def _foreign(path, spec, plant_fmu, fmu: pathlib.Path, key: str, foreign: dict, tables: dict):
    """Checks a foreign controller (runnable here, its wiring) once; its parameters' table."""
    from .. import wiring

    if str(fmu) not in foreign:
        if "wiring" not in spec:
            raise _err(path, key, f"{fmu.name} is not PumaController: a [wiring] table must say how it is connected")
        try:
            foreign[str(fmu)] = wiring.load(spec["wiring"], plant_fmu, fmu, path, key)
        except wiring.WiringError as e:
            raise CampaignError(str(e)) from e
    return {**tables, "controller": read_parameters(fmu)}


def load(path: pathlib.Path, plant_fmu: pathlib.Path, controller_fmu: pathlib.Path) -> Campaign:
    """Reads and checks a campaign file; raises CampaignError naming the file and the key."""
    path = pathlib.Path(path)
    try:
        spec = tomllib.loads(path.read_text())
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise CampaignError(f"{path}: {e}") from e
    ours = read_parameters(controller_fmu)
    bench = {k: v for k, v in ours.items() if k.startswith("traj.")}
    tables = {"plant": read_parameters(plant_fmu), "controller": ours, "bench": bench}
    _unknown(path, "campaign file", spec, SECTIONS)
    c = spec.get("campaign", {})
    _unknown(path, "campaign", c, CAMPAIGN_KEYS)
    foreign: dict = {}
    default_controller = controller_path(path, "campaign.controller", c.get("controller", OURS))
    if default_controller is not None:
        tables = _foreign(path, spec, plant_fmu, default_controller, "campaign.controller", foreign, tables)
    # Every controller a cell may run: [fixed] and list axes are checked against each of them.
    laws = [tables]
    for k, v in spec.get("axes", {}).items():
        if isinstance(v, dict):
            for label, params in v.items():
                if isinstance(params, dict) and "controller" in params:
                    fmu = controller_path(path, f"axes.{k}.{label}.controller", params["controller"])
                    laws.append(
                        {**tables, "controller": ours}
                        if fmu is None
                        else _foreign(path, spec, plant_fmu, fmu, f"axes.{k}.{label}.controller", foreign, tables)
                    )
    if "wiring" in spec and not foreign:
        raise _err(path, "wiring", "is for a foreign controller; PumaController is connected by its own names")
    checkers = [Checker(path, t) for t in laws]
    check = checkers[0]
    name = c.get("name", path.stem)
    if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9_.-]+", name):
        raise _err(path, "campaign.name", f"must be letters, digits, '_', '-' or '.', got {name!r}")
    mode = c.get("mode", "envelope")
    if mode not in MODES:
        raise _err(path, "campaign.mode", f"must be one of {', '.join(MODES)}, got {mode!r}")
    backend = c.get("backend", "fmu")
    if backend not in BACKENDS:
        raise _err(path, "campaign.backend", f"must be one of {', '.join(BACKENDS)}, got {backend!r}")
    t_end = _finite_positive(path, "campaign.t_end", c.get("t_end", 6.0))
    step = _finite_positive(path, "campaign.step", c.get("step", 1e-3))
    if abs(round(t_end / step) * step - t_end) > 1e-9 * max(1.0, t_end):
        raise _err(path, "campaign.t_end", f"{t_end} s is not a whole number of steps of {step} s")
    check_fraction = c.get("check_fraction", 0.01)
    if isinstance(check_fraction, bool) or not isinstance(check_fraction, (int, float)) or not 0 <= check_fraction <= 1:
        raise _err(path, "campaign.check_fraction", f"must be between 0 and 1, got {check_fraction!r}")
    batch = c.get("batch", 48)
    if isinstance(batch, bool) or not isinstance(batch, int) or batch < 1:
        raise _err(path, "campaign.batch", f"must be a whole number ≥ 1, got {batch!r}")
    seed = c.get("seed", 1)
    if isinstance(seed, bool) or not isinstance(seed, int):
        raise _err(path, "campaign.seed", f"must be a whole number, got {seed!r}")
    for flag in ("full_runs", "shared_prefix"):
        if not isinstance(c.get(flag, False), bool):
            raise _err(path, f"campaign.{flag}", f"must be true or false, got {c[flag]!r}")

    fixed = spec.get("fixed", {})
    if not isinstance(fixed, dict):
        raise _err(path, "fixed", "must be a table of parameters")
    for k, v in fixed.items():
        for ch in checkers:
            ch.value(f"fixed.{k}", k, v)

    axes = []
    for k, v in spec.get("axes", {}).items():
        key = f"axes.{k}"
        if isinstance(v, list):
            if not v:
                raise _err(path, key, "an axis needs at least one value")
            for x in v:
                for ch in checkers:
                    ch.value(key, k, x)
            axes.append((k, [(_label(x), {k: x}) for x in v]))
        elif isinstance(v, dict):
            if not v:
                raise _err(path, key, "a named axis needs at least one value")
            values = []
            for label, params in v.items():
                if not isinstance(params, dict) or not params:
                    raise _err(path, f"{key}.{label}", "must be a table of parameters")
                # In the axis that chooses the controller, a value without one runs the default.
                law_axis = any(isinstance(x, dict) and "controller" in x for x in v.values())
                own = [check] if law_axis else checkers
                if "controller" in params:
                    fmu = controller_path(path, f"{key}.{label}.controller", params["controller"])
                    own = [Checker(path, {**tables, "controller": ours if fmu is None else read_parameters(fmu)})]
                    params = {**params, "controller": OURS if fmu is None else str(fmu)}
                for pk, pv in params.items():
                    if pk != "controller":
                        for ch in own:
                            ch.value(f"{key}.{label}.{pk}", pk, pv)
                values.append((label, dict(params)))
            axes.append((k, values))
        else:
            raise _err(path, key, "must be a list of values or a table of named values")

    s = spec.get("search", {})
    _unknown(path, "search", s, SEARCH_KEYS)
    axis = s.get("axis")
    if axis is not None:
        check.scalars("search.axis", axis)
        if axis not in PSEUDO and len(check.scalars("search.axis", axis)) != 1:
            raise _err(path, "search.axis", f"{axis} is an array; search one element of it")
    rng = s.get("range")
    if rng is not None:
        if (
            not isinstance(rng, list)
            or len(rng) != 2
            or not all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in rng)
        ):
            raise _err(path, "search.range", f"must be [lo, hi] with finite numbers, got {rng!r}")
        if not rng[0] < rng[1]:
            raise _err(path, "search.range", f"[{rng[0]}, {rng[1]}] is empty or reversed: lo must be below hi")
        rng = (float(rng[0]), float(rng[1]))
    resolution = s.get("resolution")
    if resolution is not None:
        resolution = _finite_positive(path, "search.resolution", resolution)
    probe = s.get("probe", 8)
    if isinstance(probe, bool) or not isinstance(probe, int) or probe < 2:
        raise _err(path, "search.probe", f"must be a whole number ≥ 2, got {probe!r}")
    if (
        axis is not None
        and axis not in ("plant.fault.amplitude", "plant.fault.duration")
        and (rng is None or resolution is None)
    ):
        raise _err(path, "search.axis", f"searching {axis} needs search.range and search.resolution")

    crit = dict(CRITERION_DEFAULTS)
    for k, v in spec.get("criterion", {}).items():
        if k not in CRITERION_DEFAULTS:
            raise _err(path, f"criterion.{k}", f"unknown threshold; the thresholds are {', '.join(CRITERION_DEFAULTS)}")
        if k == "forbid_stops":
            if not isinstance(v, bool):
                raise _err(path, "criterion.forbid_stops", f"must be true or false, got {v!r}")
            crit[k] = v
        else:
            crit[k] = _finite_positive(path, f"criterion.{k}", v)

    mc = None
    if "monte_carlo" in spec or mode == "monte_carlo":
        m = spec.get("monte_carlo", {})
        _unknown(path, "monte_carlo", m, {"runs", "sample"})
        runs = m.get("runs", 256)
        if isinstance(runs, bool) or not isinstance(runs, int) or runs < 1:
            raise _err(path, "monte_carlo.runs", f"must be a whole number ≥ 1, got {runs!r}")
        sample = m.get("sample", {})
        if mode == "monte_carlo" and not sample:
            raise _err(path, "monte_carlo.sample", "a Monte Carlo campaign needs parameters to draw")
        for k, v in sample.items():
            key = f"monte_carlo.sample.{k}"
            if isinstance(v, list):
                if not v:
                    raise _err(path, key, "needs at least one value")
                for x in v:
                    check.value(key, k, x)
            elif isinstance(v, dict):
                _unknown(path, key, v, {"min", "max", "scale"})
                lo, hi = v.get("min"), v.get("max")
                if not all(
                    isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in (lo, hi)
                ):
                    raise _err(path, key, f"needs finite min and max, got {v!r}")
                if not lo < hi:
                    raise _err(path, key, f"[{lo}, {hi}] is empty or reversed: min must be below max")
                if v.get("scale", "tau_max") != "tau_max" and "scale" in v:
                    raise _err(path, f"{key}.scale", f'the only scale is "tau_max", got {v["scale"]!r}')
                check.scalars(key, k)
            else:
                raise _err(path, key, "must be a list of values or { min, max }")
        mc = MonteCarlo(runs, sample)

    rep = spec.get("report", {})
    _unknown(path, "report", rep, REPORT_KEYS)
    headline = rep.get("headline", {})
    names = {a for a, _ in axes}
    for k in headline:
        if k not in names:
            raise _err(path, f"report.headline.{k}", f"is not an axis; the axes are {', '.join(sorted(names))}")
    for key in ("rows", "columns"):
        if key in rep and rep[key] not in names:
            raise _err(path, f"report.{key}", f"{rep[key]!r} is not an axis; the axes are {', '.join(sorted(names))}")
    if mode in ("envelope", "grid") and not axes:
        raise _err(path, "axes", "an envelope needs at least one axis")
    return Campaign(
        path=path,
        name=name,
        title=c.get("title", name),
        mode=mode,
        backend=backend,
        t_end=t_end,
        step=step,
        check_fraction=float(check_fraction),
        batch=batch,
        seed=seed,
        fixed=dict(fixed),
        axes=axes,
        search=Search(axis, rng, resolution, probe),
        criterion=crit,
        monte_carlo=mc,
        headline={k: _label(v) for k, v in headline.items()},
        rows=rep.get("rows", "controller.mode"),
        columns=rep.get("columns", "plant.fault.joint"),
        parameters=tables,
        controller=default_controller,
        foreign=foreign,
        full_runs=c.get("full_runs", False),
        shared_prefix=c.get("shared_prefix", True),
    )


def _label(v) -> str:
    """A value as its cell label."""
    if isinstance(v, float) and v.is_integer():
        return f"{v:g}"
    if isinstance(v, list):
        return ",".join(_label(x) for x in v)
    return str(v)
