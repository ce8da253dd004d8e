"""The study's scenario files (TOML, examples/scenarios/): a [study] table (name, title,
kind = "closed_loop" | "plant_only", figures, controller), [defaults] (t_end, step, plant =
{...}, controller = {...}), then either [[scenario]] entries (name, plant, controller
overrides) or a [matrix] of parameter lists ("controller.mode" = ["pid", ...],
"plant.fault.kind" = [...]) expanded to their product, with optional
[matrix_values."<key>"] extra parameters per value.

A foreign controller FMU (any FMI 2.0 co-simulation controller, `pumaftc.wiring`) runs in
place of PumaController with `controller = "path/X.fmu"` (relative to the scenario file, or
to the working directory): in a [[scenario]] for that scenario, in [study] for every scenario
of the file. A [[scenario]] may also give parameters as `"controller.<name>" = value`
(`"plant.<name>"`, and `"bench.traj.<name>"` for the bench's reference trajectory, which a
foreign controller receives through its wiring). [defaults] controller parameters belong to
the file's controller ([study] controller, else PumaController): a [[scenario]] that names
another controller takes only its own. The file's [wiring] table (the campaign's format and
code, `pumaftc.wiring`) says how every foreign controller of the file is connected; it and
the controller's parameter names are checked against both modelDescription.xml files when
the file is read, and a problem is one error naming the file, the key and the variable.
"""

from __future__ import annotations

import itertools
import pathlib
import tomllib
from dataclasses import asdict, dataclass, field

from .. import paths


@dataclass
class Scenario:
    """One run: which FMUs run, with which parameters, for how long."""

    study: str
    name: str
    kind: str = "closed_loop"
    t_end: float = 6.0
    step: float = 1e-3
    plant: dict = field(default_factory=dict)
    controller: dict = field(default_factory=dict)
    controller_fmu: str | None = None  # a foreign controller's archive (None: PumaController)
    wiring: str | None = None  # its resolved wiring (pumaftc.wiring.Wiring.to_json)
    bench: dict = field(default_factory=dict)  # the bench's traj.* settings (a foreign controller's reference)

    @property
    def foreign(self) -> bool:
        """Whether the scenario runs a foreign controller FMU."""
        return self.controller_fmu is not None

    def record(self) -> dict:
        """The scenario as its run's record has it (a PumaController scenario without the
        foreign controller's fields, as it always was)."""
        d = asdict(self)
        if not self.foreign:
            for k in FOREIGN_FIELDS:
                del d[k]
        return d

    @property
    def key(self) -> str:
        """The scenario's name in the whole study: "<study>/<name>"."""
        return f"{self.study}/{self.name}"

    @property
    def stem(self) -> str:
        """The file name of its outputs (names hold dots, e.g. "sample_period=0.005")."""
        return self.name.replace("/", "_")


FOREIGN_FIELDS = ("controller_fmu", "wiring", "bench")


@dataclass
class Study:
    """One scenario file: its name, title, kind, the figures its report draws and its
    scenarios."""

    name: str
    title: str
    kind: str
    figures: list
    scenarios: list
    source: str


def _merge(*dicts):
    out = {}
    for d in dicts:
        out.update(d or {})
    return out


def _controller(path: pathlib.Path, key: str, value, plant_fmu, spec: dict, wirings: dict) -> str | None:
    """A `controller = …` value of the file: None for PumaController, else the archive's path,
    its wiring resolved once per archive (in `wirings`)."""
    from .. import wiring
    from ..campaign.file import controller_path

    fmu = controller_path(path, key, value)
    if fmu is None:
        return None
    if str(fmu) not in wirings:
        if "wiring" not in spec:
            raise wiring.WiringError(
                f"{path}: {key}: {fmu.name} is not PumaController: a [wiring] table must say how it is connected"
            )
        wirings[str(fmu)] = wiring.load(spec["wiring"], plant_fmu, fmu, path, key)
    return str(fmu)


def _check_parameters(path: pathlib.Path, key: str, fmu: str | None, params: dict) -> None:
    """A foreign controller's parameters exist in its modelDescription.xml and have values of
    their type and range (PumaController's are checked by the FMU, when the run sets them)."""
    if fmu is None:
        return
    from ..campaign.file import Checker, read_parameters

    check = Checker(path, {"controller": read_parameters(pathlib.Path(fmu))})
    for name, value in params.items():
        check.value(f"{key}.controller.{name}", f"controller.{name}", value)


def _dotted(path: pathlib.Path, key: str, entry: dict) -> dict:
    """The `"plant.x"`, `"controller.y"`, `"bench.traj.z"` parameters of a [[scenario]] entry,
    by target."""
    out: dict = {"plant": {}, "controller": {}, "bench": {}}
    for k, v in entry.items():
        if "." not in k:
            continue
        target, name = k.split(".", 1)
        if target not in out or (target == "bench" and not name.startswith("traj.")):
            raise ValueError(f"{path}: {key}.{k}: must be plant.<name>, controller.<name> or bench.traj.<name>")
        out[target][name] = v
    return out


def load_study(path: pathlib.Path, plant_fmu=None) -> Study:
    """Reads one scenario file; raises ValueError with the file name on a malformed one (for
    a foreign controller, `pumaftc.wiring.WiringError` or the campaign's CampaignError, both
    ValueErrors naming the file, the key and the variable). `plant_fmu`: the plant the wiring
    is checked against (default the built one)."""
    path = pathlib.Path(path)
    plant_fmu = paths.PLANT_FMU if plant_fmu is None else plant_fmu
    try:
        spec = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as e:
        raise ValueError(f"{path}: {e}") from e
    st = spec.get("study", {})
    name = st.get("name") or path.stem
    kind = st.get("kind", "closed_loop")
    d = spec.get("defaults", {})
    base = dict(study=name, kind=kind, t_end=float(d.get("t_end", 6.0)), step=float(d.get("step", 1e-3)))
    wirings: dict = {}
    default_fmu = _controller(
        path, "study.controller", st.get("controller", "PumaController"), plant_fmu, spec, wirings
    )

    def foreign(fmu: str | None) -> dict:
        if fmu is None:
            return {}
        return {"controller_fmu": fmu, "wiring": wirings[fmu].to_json()}

    scenarios = []
    for i, s in enumerate(spec.get("scenario", [])):
        key = f"scenario[{i + 1}]" + (f" ({s['name']})" if "name" in s else "")
        dotted = _dotted(path, key, s)
        own = s.get("controller")
        if isinstance(own, str):
            fmu = _controller(path, f"{key}.controller", own, plant_fmu, spec, wirings)
            ctrl = {}  # another controller than the file's: its own parameters only
        else:
            fmu = default_fmu
            ctrl = _merge(d.get("controller"), own)
        ctrl.update(dotted["controller"])
        _check_parameters(path, key, fmu, ctrl)
        scenarios.append(
            Scenario(
                name=s["name"],
                plant=_merge(d.get("plant"), s.get("plant"), dotted["plant"]),
                controller=ctrl,
                bench=dotted["bench"] if fmu is not None else {},
                **foreign(fmu),
                **{**base, **{k: s[k] for k in ("t_end", "step") if k in s}},
            )
        )
        if fmu is None and dotted["bench"]:
            raise ValueError(f"{path}: {key}: bench.traj.* is for a foreign controller; PumaController takes traj.*")
    matrix = spec.get("matrix", {})
    extra = spec.get("matrix_values", {})
    if matrix:
        keys = list(matrix)
        for values in itertools.product(*(matrix[k] for k in keys)):
            plant, ctrl = dict(d.get("plant", {})), dict(d.get("controller", {}))
            parts = []
            for k, v in zip(keys, values, strict=True):
                target, var = k.split(".", 1)
                if target not in ("plant", "controller"):
                    raise ValueError(f"{path}: matrix key {k!r} must start with plant. or controller.")
                (plant if target == "plant" else ctrl)[var] = v
                parts.append(f"{var.split('.')[-1]}={v}")
                more = extra.get(k, {}).get(str(v), {})
                plant.update(more.get("plant", {}))
                ctrl.update(more.get("controller", {}))
            _check_parameters(path, "matrix", default_fmu, ctrl)
            scenarios.append(
                Scenario(name=",".join(parts), plant=plant, controller=ctrl, **foreign(default_fmu), **base)
            )
    if not scenarios:
        raise ValueError(f"{path}: no [[scenario]] and no [matrix]")
    if "wiring" in spec and not wirings:
        raise ValueError(f"{path}: wiring: is for a foreign controller; PumaController is connected by its own names")
    return Study(name, st.get("title", name), kind, st.get("figures", []), scenarios, path.name)
