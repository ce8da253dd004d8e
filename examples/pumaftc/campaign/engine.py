"""The fault-tolerance campaign: for every cell of a campaign file (law × joint × fault shape ×
sign × payload …), the largest fault the arm tolerates, found by search, or the pass
probability of random faults; at scale, through the Rust master on the FMU archives.

    puma-campaign examples/campaigns/envelope.toml [--out out/campaign]
        [--workers N | --scheduler tcp://HOST:8786] [--record-all] [--no-recordings] [--quiet]
        [--full-runs] [--no-prefix]

(or `python -m pumaftc.campaign`; from Python, `pumaftc.campaign.run`). Modes
(campaign.mode): `envelope` (per cell the critical value of the searched axis: probe, then
bisection on the lattice of the resolution), `grid` (every lattice point: the brute force the
envelope is checked against) and `monte_carlo` (N faults per cell from a seeded Sobol'
design; the pass probability with its Wilson interval).

Runs go in batches to worker processes (all cores by default) or to a Dask cluster; a share
(campaign.check_fraction, default 1 %) is run again through fmpy and must agree to 1e-9. A run
stops at the point that decides its failure (`verdict`; `--full-runs` runs every run to
t_end), and runs that agree up to the fault's onset share that stretch (`prefix`;
`--no-prefix` runs each from t = 0): the answers are those of full runs.
Results stream into out/campaign/<name>/dataset/ (Parquet, one row per run, keyed by the
hash of its inputs): a campaign stopped at any point and started again runs only what is
missing. report.md, plots/ and recordings/ (the run just past the boundary of the headline
cells, through the sidecar) come at the end. The file format: `pumaftc.campaign.file`.
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import json
import math
import os
import pathlib
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass

from .. import paths, pool
from ..masters import rust
from ..sidecar import start_sidecar, wait_sidecar
from . import data as campaign_data
from . import file as campaign_file
from . import prefix as campaign_prefix
from . import search as campaign_search
from . import task as tasks
from .file import CampaignError

PLANT = paths.PLANT_FMU
CONTROLLER = paths.CONTROLLER_FMU
LOGGER = paths.LOGGER
AGREEMENT = 1e-9  # the fmpy check: every metric within this of the Rust master's


@dataclass
class Cell:
    """One combination of axis values."""

    labels: dict  # axis -> value label
    params: dict  # "plant.x" / "controller.x" / pseudo -> value

    @property
    def id(self) -> str:
        """The cell's name: `axis=label` for every axis, comma-separated."""
        return ",".join(f"{k.split('.')[-1]}={v}" for k, v in self.labels.items())


def cells(c: campaign_file.Campaign) -> list[Cell]:
    """Every cell of the campaign: the product of its axes, over its fixed parameters."""
    out = []
    for combo in itertools.product(*(values for _, values in c.axes)):
        labels, params = {}, dict(c.fixed)
        for (axis, _), (label, p) in zip(c.axes, combo, strict=True):
            labels[axis] = label
            params.update(p)
        out.append(Cell(labels, params))
    return out


def _start(c: campaign_file.Campaign, fmu: str, name: str):
    return c.parameters[fmu][name].start


def kind_of(c: campaign_file.Campaign, params: dict) -> str:
    """The fault kind's item name."""
    v = params.get("plant.fault.kind", _start(c, "plant", "fault.kind"))
    if isinstance(v, int):
        items = {code: item for item, code in c.parameters["plant"]["fault.kind"].items.items()}
        return items[v]
    return v


def _number(c, params, name):
    return float(params.get(f"plant.{name}", _start(c, "plant", name)))


def tau_max(c: campaign_file.Campaign, params: dict) -> float:
    """The faulty joint's actuator range."""
    j = int(params.get("plant.fault.joint", _start(c, "plant", "fault.joint")))
    whole = params.get("plant.tau_max")
    if isinstance(whole, list):
        return float(whole[j - 1])
    if whole is not None:
        return float(whole)
    return float(params.get(f"plant.tau_max[{j}]", _start(c, "plant", f"tau_max[{j}]")))


def make_run(c: campaign_file.Campaign, params: dict, meta: dict) -> tasks.Run:
    """The run of a cell's parameters: the campaign's own pseudo-parameters resolved (the
    sign multiplies |amplitude|, the duration sets t_off), the fault window for the metrics."""
    plant, controller, reference = {}, {}, {}
    p = dict(params)
    fmu = p.pop("controller", None)
    fmu = str(c.controller) if fmu is None and c.controller is not None else fmu
    fmu = None if fmu == campaign_file.OURS else fmu
    sign = p.pop("plant.fault.sign", None)
    duration = p.pop("plant.fault.duration", None)
    offset = p.pop("plant.fault.stuck_offset", None)
    if offset is not None:  # stuck at the onset's tracking torque + sign × offset
        p["plant.fault.amplitude"] = hold_torque(c, p) + (sign or 1) * float(offset)
    elif sign is not None and "plant.fault.amplitude" in p:
        p["plant.fault.amplitude"] = sign * abs(float(p["plant.fault.amplitude"]))
    if duration is not None:
        p["plant.fault.t_off"] = _number(c, p, "fault.t_on") + float(duration)
    for k, v in p.items():
        prefix, _, name = k.partition(".")
        {"plant": plant, "controller": controller, "bench": reference}[prefix][name] = v
    fault = None
    if kind_of(c, p) != "none":
        fault = {
            "joint": int(p.get("plant.fault.joint", _start(c, "plant", "fault.joint"))),
            "t_off": _number(c, p, "fault.t_off"),
        }
    foreign = {}
    if fmu is not None:
        if c.backend == "native":
            raise CampaignError(f"{c.path}: campaign.backend: the native loop runs PumaController only, not {fmu}")
        foreign = {"controller_fmu": _sha256(fmu), "wiring": c.foreign[fmu].to_json()}
        meta = {**meta, "controller_path": fmu}
    return tasks.Run(
        plant,
        controller,
        c.t_end,
        c.step,
        dict(c.criterion),
        c.backend,
        fault,
        meta,
        reference,
        stop_at_verdict=not c.full_runs,
        **foreign,
    )


_SHA: dict = {}


def _sha256(path: str) -> str:
    """The SHA-256 of a foreign controller's archive (read once per process)."""
    if path not in _SHA:
        _SHA[path] = pool.Shipped.of(path).sha256
    return _SHA[path]


def is_stuck(c: campaign_file.Campaign, params: dict) -> bool:
    """A stuck actuator: a constant fault that replaces the command."""
    mode = params.get("plant.fault.mode", _start(c, "plant", "fault.mode"))
    if isinstance(mode, int):
        mode = {code: item for item, code in c.parameters["plant"]["fault.mode"].items.items()}[mode]
    return kind_of(c, params) == "constant" and mode == "replace"


_HOLD: dict = {}


def hold_torque(c: campaign_file.Campaign, params: dict) -> float:
    """The torque that tracks the bench's reference on the faulty joint at the fault's onset
    (`puma-cosim hold`: inverse dynamics of the plant's model with its payload): the centre of
    a stuck actuator's search. (Its mean over the paper's 1 s window was measured to be a worse
    centre: there the arm drifts further, |e2| 0.13 rad against 0.06.)"""
    j = int(params.get("plant.fault.joint", _start(c, "plant", "fault.joint")))
    t_on = _number(c, params, "fault.t_on")
    payload = _number(c, params, "payload")
    traj = {k.split(".", 1)[1]: v for k, v in params.items() if k.startswith(("bench.traj.", "controller.traj."))}
    key = (t_on, payload, tuple(sorted((k, str(v)) for k, v in traj.items())))
    if key not in _HOLD:
        cmd = [str(paths.COSIM), "hold", "--time", repr(t_on), "--payload", repr(payload)]
        cmd += [f"{k}={tasks.fmu_value(v)}" for k, v in sorted(traj.items())]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            raise CampaignError(f"{c.path}: the hold torque of a stuck actuator: {proc.stderr.strip()}")
        _HOLD[key] = json.loads(proc.stdout)["tau"]
    return float(_HOLD[key][j - 1])


def search_axis(c: campaign_file.Campaign, cell: Cell):
    """(axis, lattice) of a cell's search, or (None, reason) if it has none."""
    kind = kind_of(c, cell.params)
    sign = cell.params.get("plant.fault.sign", 1)
    if kind == "none":
        return None, "no fault"
    stuck = is_stuck(c, cell.params)
    default = "plant.fault.stuck_offset" if stuck else "plant.fault.amplitude"
    axis = c.search.axis or ("plant.fault.duration" if kind == "free" else default)
    if sign == -1 and (kind in ("loss", "free") or axis not in ("plant.fault.amplitude", "plant.fault.stuck_offset")):
        return None, f"the sign has no meaning for {kind} faults (see the +1 cell)"
    if axis == "plant.fault.stuck_offset" and c.search.range is None:
        # From the onset's tracking torque h to the end of the actuator's range on the sign's side.
        h = hold_torque(c, cell.params)
        lo, hi = 0.0, tau_max(c, cell.params) - sign * h
        if hi <= 0:
            return None, f"the tracking torque {h:.4g} N·m is outside the actuator's range"
    elif c.search.range is not None:
        lo, hi = c.search.range
    elif axis == "plant.fault.amplitude":
        lo, hi = (0.0, 1.0) if kind == "loss" else (0.0, tau_max(c, cell.params))
    else:  # the duration: from t_on to the last end that still leaves the recovery time
        t_on = _number(c, cell.params, "fault.t_on")
        lo, hi = 0.0, c.t_end - c.criterion["recovery_time"] - t_on
        if hi <= 0:
            raise CampaignError(
                f"{c.path}: campaign.t_end: {c.t_end} s leaves no time for a fault after t_on = "
                f"{t_on} s and the recovery time {c.criterion['recovery_time']} s"
            )
    res = c.search.resolution or (0.005 if kind == "loss" else 0.005 if axis == "plant.fault.duration" else 0.25)
    return axis, campaign_search.Lattice(lo, hi, res)


# ------------------------------------------------------------------------------------------
# Running runs: the cache (dataset) first, the workers for the rest.


class Engine:
    """Resolves runs from the dataset or by running them (in batches, on the pool), and
    stores every new result as it arrives."""

    def __init__(self, c, pool_, dataset, files, builds, params, bar):
        self.c, self.pool, self.dataset, self.files, self.builds = c, pool_, dataset, files, builds
        self.params = params  # param column names
        self.bar = bar
        self.ran = self.cached = 0
        self.wall = 0.0
        self.prefix_states: dict[str, str] = {}  # prefix key -> serialized state (FMU backend)

    def key(self, run: tasks.Run) -> str:
        """The dataset key of a run (its inputs and the builds of its backend)."""
        return run.key(self.builds["fmpy" if run.backend == "fmpy" else run.backend])

    def row(self, key: str, run: tasks.Run, result: dict) -> dict:
        """The dataset row of a run's result: identity, parameters, inputs, metrics, builds."""
        cols = {
            "key": key,
            "campaign": self.c.name,
            "purpose": run.meta.get("purpose"),
            "cell": run.meta.get("cell"),
            "backend": run.backend,
            "checks": run.meta.get("checks"),
            "inputs": campaign_data.inputs_json(run),
            **self.builds["info"],
        }
        if run.controller_fmu is not None:  # a foreign controller: its own build
            cols["controller_guid"] = pool.fmu_guid(run.meta["controller_path"])
            cols["controller_sha256"] = run.controller_fmu
        for name in self.params:
            if name.startswith("axis."):  # a named axis: the cell's label
                v = run.meta.get("labels", {}).get(name[len("axis.") :])
            else:
                v = run.meta.get("params", {}).get(name)
            cols[name] = None if v is None else (float(v) if self.params[name] == "float" else campaign_file._label(v))
        cols.update(campaign_data.flatten(result))
        return cols

    def resolve(self, runs: list[tasks.Run], check: bool = False) -> list[dict]:
        """The results of `runs` (cached or run now), in order."""
        keys = [self.key(r) for r in runs]
        todo, seen = [], set()
        for k, r in zip(keys, runs, strict=True):
            if k in self.dataset:
                self.cached += 1
                self.bar.update()
            elif k not in seen:
                seen.add(k)
                todo.append((k, self._with_prefix(r)))
        # A prefix no other run shares (and no earlier batch computed) is not worth keeping:
        # such a run (a Monte Carlo fault with its own onset) runs whole.
        count: dict[str, int] = {}
        for _, r in todo:
            if r.prefix:
                count[r.prefix["key"]] = count.get(r.prefix["key"], 0) + 1
        todo = [
            (k, r)
            if not r.prefix or count[r.prefix["key"]] > 1 or r.prefix["key"] in self.prefix_states
            else (k, dataclasses.replace(r, prefix=None))
            for k, r in todo
        ]
        if todo:
            self._dispatch(todo, check)
        return [self.dataset.get(k) for k in keys]

    def _with_prefix(self, run: tasks.Run) -> tasks.Run:
        """The run with its shared prefix (`campaign.prefix`), if the campaign shares them."""
        if not self.c.shared_prefix or run.backend not in ("fmu", "native"):
            return run
        fmu = run.meta.get("controller_path")
        if fmu is not None and not campaign_prefix.can_share(fmu):
            return run
        return dataclasses.replace(run, prefix=campaign_prefix.plan(run, self.builds[run.backend], self.c.parameters))

    def _batches(self, todo: list) -> list:
        # The runs of one prefix key next to each other, so that they share it in one batch.
        todo = sorted(todo, key=lambda item: item[1].prefix["key"] if item[1].prefix else "")
        # Small waves (the bisection's last steps) in smaller batches, so every worker has some;
        # one controller per batch.
        size = max(1, min(self.c.batch, math.ceil(len(todo) / (2 * self.pool.workers_hint()))))
        groups: dict = {}
        for item in todo:
            groups.setdefault(item[1].meta.get("controller_path"), []).append(item)
        return [(fmu, tuple(items[i : i + size])) for fmu, items in groups.items() for i in range(0, len(items), size)]

    def _task(self, runs: tuple, shipped: list, fmu: str | None) -> tasks.BatchTask:
        keys = {r.prefix["key"] for _, r in runs if r.prefix}
        states = {k: self.prefix_states[k] for k in keys if k in self.prefix_states}
        foreign = None if fmu is None else pool.Shipped.of(fmu)
        return tasks.BatchTask(runs, *shipped, foreign=foreign, prefix_states=states)

    def _keep_prefix(self, run: tasks.Run, result: dict) -> None:
        state = result.pop("prefix_state", None)
        if state is not None and run.prefix:
            self.prefix_states[run.prefix["key"]] = state

    def _dispatch(self, todo: list, check: bool) -> None:
        shipped = [pool.Shipped.of(f) for f in self.files[:3]]
        batches = [self._task(b, shipped, fmu) for fmu, b in self._batches(todo)]
        fn = tasks.run_check if check else tasks.run_batch
        retry = []
        t0 = time.perf_counter()
        for batch, results in self.pool.map(fn, batches):
            if isinstance(results, Exception):  # the batch was lost (a worker died …): run it again
                retry.append(batch)
                continue
            for (key, run), res in zip(batch.runs, results, strict=True):
                self._keep_prefix(run, res)
                self.dataset.add(self.row(key, run, res))
                self.ran += 1
            self.dataset.flush()
            self.bar.update(len(batch.runs))
        self.wall += time.perf_counter() - t0
        if retry:
            for b in retry:
                ((_, res),) = list(self.pool.map(fn, [b]))
                if isinstance(res, Exception):
                    raise RuntimeError(f"{len(b.runs)} runs failed twice: {res}")
                for (key, run), r in zip(b.runs, res, strict=True):
                    self._keep_prefix(run, r)
                    self.dataset.add(self.row(key, run, r))
                self.dataset.flush()
                self.bar.update(len(b.runs))


# ------------------------------------------------------------------------------------------
# The modes


def run_envelope(c, engine, grid: bool = False) -> list[dict]:
    """Every cell's search (or, with `grid`, every lattice point) in waves: each wave runs
    what every unfinished cell asks for next."""
    outcomes, searches = [], {}
    for cell in cells(c):
        axis, lattice = search_axis(c, cell)
        if axis is None:
            outcomes.append({"cell": cell, "status": "not_applicable", "reason": lattice})
            continue
        s = campaign_search.Search(lattice, c.search.probe)
        searches[cell.id] = (cell, axis, s)
        outcomes.append({"cell": cell, "axis": axis, "search": s})
    # Each cell's fault-free baseline first: a cell whose loop already breaks the criterion
    # without a fault is "baseline_fails" (with its metrics), not searched.
    baselines = {cid: baseline_run(c, cell) for cid, (cell, _, _) in searches.items()}
    unique = {engine.key(r): r for r in baselines.values()}  # shared by shapes and signs: once each
    engine.bar.total = len(unique) or 1
    rows = dict(zip(unique, engine.resolve(list(unique.values())), strict=True))
    by_id = {o["cell"].id: o for o in outcomes}
    for cid, run in baselines.items():
        row, o = rows[engine.key(run)], by_id[cid]
        o["baseline"] = {k: row.get(k) for k in ("verdict", "worst_error", "recovery_time", "status")}
        if not row.get("tolerated"):
            o.update(status="baseline_fails", tolerated=[], runs=0, grid_runs=searches[cid][2].lattice.n + 1)
            del searches[cid]
    engine.bar.total += (
        sum(s.lattice.n + 1 if grid else len(s.lattice.probe(c.search.probe)) for _, _, s in searches.values()) or 1
    )
    wave = 0
    while True:
        asked = []
        for cell, axis, s in searches.values():
            idx = range(s.lattice.n + 1) if grid and wave == 0 else ([] if grid else s.wanted())
            for i in idx:
                params = {**cell.params, axis: s.lattice.value(i)}
                meta = {
                    "purpose": "grid" if grid else ("probe" if wave == 0 else "bisect"),
                    "cell": cell.id,
                    "params": params,
                    "labels": cell.labels,
                }
                asked.append((s, i, make_run(c, params, meta)))
        if not asked:
            break
        if wave > 0 and not grid:
            engine.bar.total += len(asked)
        results = engine.resolve([r for _, _, r in asked])
        for (s, i, _), res in zip(asked, results, strict=True):
            s.add(i, bool(res.get("tolerated")))
        wave += 1
        if grid:
            break
    for o in outcomes:
        if "search" in o and o.get("status") != "baseline_fails":
            o.update(o["search"].outcome())
            crit = o.get("critical_index")
            if crit is not None:
                cell = o["cell"]
                params = {**cell.params, o["axis"]: o["search"].lattice.value(crit)}
                o["boundary_run"] = make_run(c, params, {"purpose": "record", "cell": cell.id, "params": params})
    return outcomes


def baseline_run(c, cell: Cell) -> tasks.Run:
    """A cell's fault-free baseline: its parameters without the fault (its joint and window
    kept, so that every shape and sign of a law, joint and payload shares one run), judged by
    the cell's fault window. It always runs whole (its metrics are reported with the cell)."""
    keep = ("plant.fault.joint", "plant.fault.t_on", "plant.fault.t_off", "plant.fault.duration")
    params = {k: v for k, v in cell.params.items() if not k.startswith("plant.fault.") or k in keep}
    params["plant.fault.kind"] = "none"
    window = make_run(c, cell.params, {}).fault
    meta = {"purpose": "baseline", "cell": cell.id, "params": params, "labels": cell.labels}
    return dataclasses.replace(make_run(c, params, meta), fault=window, baseline=True, stop_at_verdict=False)


def run_monte_carlo(c, engine) -> list[dict]:
    """N faults per cell from a seeded Sobol' design (the same faults in every cell)."""
    mc = c.monte_carlo
    names = sorted(mc.sample)
    points = campaign_search.quasi_random(len(names), mc.runs, c.seed)
    all_cells = cells(c)
    engine.bar.total = len(all_cells) * mc.runs
    runs, where = [], []
    for cell in all_cells:
        for n, u in enumerate(points):
            params = dict(cell.params)
            for name, x in zip(names, u, strict=False):
                spec = mc.sample[name]
                if isinstance(spec, list):
                    params[name] = spec[min(len(spec) - 1, int(x * len(spec)))]
                else:
                    params[name] = float(spec["min"] + x * (spec["max"] - spec["min"]))
            for name in names:  # scales need the drawn joint: apply after every draw
                spec = mc.sample[name]
                if isinstance(spec, dict) and spec.get("scale") == "tau_max":
                    params[name] = params[name] * tau_max(c, params)
            meta = {"purpose": "monte_carlo", "cell": cell.id, "params": params, "labels": cell.labels, "sample": n}
            runs.append(make_run(c, params, meta))
            where.append((cell, n, params))
    results = engine.resolve(runs)
    by_cell = {}
    for (cell, _, params), res, run in zip(where, results, runs, strict=True):
        d = by_cell.setdefault(cell.id, {"cell": cell, "n": 0, "passed": 0, "samples": []})
        d["n"] += 1
        d["passed"] += bool(res.get("tolerated"))
        d["samples"].append((params, bool(res.get("tolerated")), res.get("worst_error"), run))
    for d in by_cell.values():
        d["ci"] = campaign_search.wilson(d["passed"], d["n"])
    return list(by_cell.values())


def check_sample(c, engine, outcomes_runs: list[tasks.Run]) -> dict:
    """Re-runs a fixed share of the runs through fmpy and compares every metric."""
    chosen = [r for r in outcomes_runs if int(engine.key(r)[:8], 16) / 2**32 < c.check_fraction]
    if not chosen and outcomes_runs and c.check_fraction > 0:
        chosen = [min(outcomes_runs, key=engine.key)]
    checks = []
    for r in chosen:
        # fmpy runs to where the Rust master stopped (no further: the stop is what is checked;
        # a stop too early or too late shows as another stopped_at of fmpy's rows).
        stop_hint = (engine.dataset.get(engine.key(r)) or {}).get("stopped_at")
        meta = {**r.meta, "purpose": "check", "checks": engine.key(r), "stop_hint": stop_hint}
        checks.append(dataclasses.replace(r, backend="fmpy", meta=meta, prefix=engine._with_prefix(r).prefix))
    engine.bar.total += len(checks)
    results = engine.resolve(checks, check=True)
    worst, mismatched, from_prefix = 0.0, [], 0
    for r, chk in zip(chosen, results, strict=True):
        ref = engine.dataset.get(engine.key(r))
        diff = metric_difference(ref, chk)
        if (ref.get("stopped_at"), ref.get("stop_reason")) != (chk.get("stopped_at"), chk.get("stop_reason")):
            diff = math.inf  # stopped at another point: not the same measurement
        if chk.get("prefix_difference") is not None:  # fmpy from the prefix state, too
            from_prefix += 1
            diff = max(diff, chk["prefix_difference"])
        worst = max(worst, diff)
        if diff > AGREEMENT or ref["verdict"] != chk["verdict"]:
            mismatched.append((engine.key(r), diff, ref["verdict"], chk["verdict"]))
    return {
        "checked": len(chosen),
        "of": len(outcomes_runs),
        "worst": worst,
        "mismatched": mismatched,
        "from_prefix": from_prefix,
    }


def metric_difference(a: dict, b: dict) -> float:
    """The largest absolute difference of two rows' numeric metrics (inf where one lacks a
    value the other has)."""
    worst = 0.0
    cols = list(campaign_data.METRIC_SCALARS) + [f"{m}_{j}" for m in campaign_data.METRIC_ARRAYS for j in range(1, 7)]
    for k in cols:
        x, y = a.get(k), b.get(k)
        if x is None and y is None:
            continue
        if x is None or y is None:
            return math.inf
        if math.isnan(x) or math.isnan(y):
            if not (math.isnan(x) and math.isnan(y)):
                return math.inf
            continue
        worst = max(worst, abs(x - y))
    return worst


def record(c, run: tasks.Run, rrd: pathlib.Path, cosim_bin: pathlib.Path) -> str | None:
    """One run again through the Rust master with the FMUs' telemetry into the sidecar; None,
    or why there is no recording."""
    if not LOGGER.exists():
        return "the sidecar is not built (cargo build --release -p puma-logger)"
    rrd.parent.mkdir(parents=True, exist_ok=True)
    sidecar, addr = start_sidecar(LOGGER, rrd, rrd.stem)
    spec = run.spec("record")
    foreign = run.meta.get("controller_path")
    cmd = [
        str(cosim_bin),
        "fmu",
        "--plant",
        str(PLANT),
        "--controller",
        str(foreign or CONTROLLER),
        "--t-end",
        str(run.t_end),
        "--step",
        str(run.step),
        "--set-plant",
        *spec["plant"],
        f"telemetry={addr}",
    ]
    # A foreign controller has no telemetry: the recording has the plant's side.
    settings = spec["controller"] + ([] if foreign else [f"telemetry={addr}"])
    if settings:
        cmd += ["--set-controller", *settings]
    if spec["reference"]:
        cmd += ["--set-reference", *spec["reference"]]
    with tempfile.TemporaryDirectory() as tmp:
        if foreign:
            w = pathlib.Path(tmp) / "wiring.json"
            w.write_text(run.wiring)
            cmd += ["--wiring", str(w)]
        proc = subprocess.run(cmd, capture_output=True, text=True)
    wait_sidecar(sidecar)
    if proc.returncode != 0:
        return proc.stderr.strip()[-300:]
    return None


# ------------------------------------------------------------------------------------------


def _builds(files: dict) -> dict:
    plant, controller, cosim_bin = (pool.Shipped.of(files[k]) for k in ("plant", "controller", "cosim"))
    import xml.etree.ElementTree as ET
    import zipfile

    with zipfile.ZipFile(files["plant"]) as z:
        version = ET.fromstring(z.read("modelDescription.xml")).attrib.get("version", "")
    fmus = f"{plant.sha256}:{controller.sha256}"
    return {
        "fmu": fmus,
        "fmpy": fmus,
        "native": cosim_bin.sha256,
        "info": {
            "plant_guid": plant.guid,
            "controller_guid": controller.guid,
            "plant_sha256": plant.sha256,
            "controller_sha256": controller.sha256,
            "fmu_version": version,
        },
    }


def param_columns(c) -> dict[str, str]:
    """Every parameter the campaign names (FMU parameters as `plant.…`, `controller.…`, the
    labels of named axes as `axis.<name>`), with its column type."""
    values: dict[str, list] = {}
    for k, v in c.fixed.items():
        values.setdefault(k, []).append(v)
    for axis, vals in c.axes:
        if any(p.keys() != {axis} for _, p in vals):  # a named axis: its labels, as axis.<name>
            values.setdefault(f"axis.{axis}", []).extend(label for label, _ in vals)
        for _, p in vals:
            for k, v in p.items():
                values.setdefault(k, []).append(v)
    for k in (c.search.axis, "plant.fault.amplitude", "plant.fault.duration", "plant.fault.stuck_offset"):
        if k:
            values.setdefault(k, []).append(0.0)
    if c.monte_carlo:
        for k, spec in c.monte_carlo.sample.items():
            values.setdefault(k, []).extend(spec if isinstance(spec, list) else [0.0])
    numeric = lambda v: isinstance(v, (int, float)) and not isinstance(v, bool)  # noqa: E731
    return {k: "float" if all(numeric(x) for x in vs) else "string" for k, vs in values.items()}


@dataclass
class CampaignResult:
    """A finished campaign: the checked campaign file, its output folder, one row per cell
    (`cells`), one row per run of its dataset (`runs`), the summary (runs made now and taken
    from the dataset, wall time, where, the fmpy check) and the recordings by cell."""

    campaign: campaign_file.Campaign
    folder: pathlib.Path
    cells: object  # pyarrow.Table
    runs: object  # pyarrow.Table
    summary: dict
    recordings: dict

    @property
    def report(self) -> pathlib.Path:
        """report.md (absent when the campaign ran with `report=False`)."""
        return self.folder / "report.md"

    @property
    def mismatched(self) -> list:
        """The checked runs where fmpy and the Rust master disagree: (key, difference, verdicts)."""
        return self.summary["check"]["mismatched"]


def cell_table(c: campaign_file.Campaign, outcomes: list[dict], recordings: dict):
    """The outcome of every cell as a pyarrow Table: the cell's id and its axes' labels (columns
    named as in the dataset), then,
    for an envelope or a grid, the status (boundary, whole_range, fails_at_start,
    non_monotone, baseline_fails (the fault-free run breaks the criterion), not_applicable),
    the searched axis, the critical value (the smallest that breaks the criterion), the last
    tolerated one below it, the tolerated intervals, the runs made and the runs of the grid at
    the same resolution, the recording, a stuck actuator's centre (hold_torque: the searched
    offsets are from it), the baseline's verdict, worst |e| and recovery time;
    for Monte Carlo the
    runs, how many passed, the pass probability and its 95 % Wilson interval."""
    import pyarrow as pa

    # An axis's column is named as in the dataset: the parameter, or `axis.<name>` for a named
    # axis (one that sets several parameters).
    columns = {axis: axis if all(p.keys() == {axis} for _, p in vals) else f"axis.{axis}" for axis, vals in c.axes}
    fields = [("cell", pa.string())] + [(columns[axis], pa.string()) for axis, _ in c.axes]
    if c.mode == "monte_carlo":
        fields += [
            ("runs", pa.int64()),
            ("passed", pa.int64()),
            ("pass_probability", pa.float64()),
            ("ci_low", pa.float64()),
            ("ci_high", pa.float64()),
        ]
    else:
        fields += [
            ("status", pa.string()),
            ("reason", pa.string()),
            ("axis", pa.string()),
            ("critical", pa.float64()),
            ("last_tolerated", pa.float64()),
            ("tolerated", pa.list_(pa.list_(pa.float64(), 2))),
            ("runs", pa.int64()),
            ("grid_runs", pa.int64()),
            ("recording", pa.string()),
            ("hold_torque", pa.float64()),
            ("baseline_verdict", pa.string()),
            ("baseline_worst_error", pa.float64()),
            ("baseline_recovery_time", pa.float64()),
        ]
    rows = []
    for o in outcomes:
        cell = o["cell"]
        row = {"cell": cell.id, **{columns[axis]: cell.labels.get(axis) for axis, _ in c.axes}}
        if c.mode == "monte_carlo":
            row.update(
                runs=o["n"],
                passed=o["passed"],
                pass_probability=o["passed"] / o["n"],
                ci_low=o["ci"][0],
                ci_high=o["ci"][1],
            )
        else:
            row.update(
                status=o["status"],
                reason=o.get("reason"),
                axis=o.get("axis"),
                critical=o.get("critical"),
                last_tolerated=o.get("last_tolerated"),
                tolerated=[list(i) for i in o["tolerated"]] if "tolerated" in o else None,
                runs=o.get("runs"),
                grid_runs=o.get("grid_runs"),
                recording=recordings.get(cell.id),
                hold_torque=hold_torque(c, cell.params) if o.get("axis") == "plant.fault.stuck_offset" else None,
                baseline_verdict=o.get("baseline", {}).get("verdict"),
                baseline_worst_error=o.get("baseline", {}).get("worst_error"),
                baseline_recovery_time=o.get("baseline", {}).get("recovery_time"),
            )
        rows.append(row)
    return pa.Table.from_pylist(rows, schema=pa.schema(fields))


def run(
    file,
    *,
    out=None,
    workers: int | None = None,
    scheduler: str | None = None,
    recordings: bool = True,
    record_all: bool = False,
    report: bool = True,
    progress: bool = False,
    full_runs: bool | None = None,
    shared_prefix: bool | None = None,
) -> CampaignResult:
    """Runs the campaign file `file` into <out>/<name>/ (default out/campaign/<name>/): its
    runs on `workers` local processes (default: all cores) or on the Dask cluster at
    `scheduler`, taking what the dataset there holds already; the fmpy check; recordings of
    the boundary runs of the headline cells (every cell's with `record_all`; none without
    `recordings`); report.md unless `report` is false. `full_runs` and `shared_prefix`
    override the file's `[campaign]` keys (None: as the file says).

    Raises CampaignError (naming the file and the key) for a campaign file that cannot run,
    NotBuilt (a FileNotFoundError) when the FMUs or the Rust master are not built. fmpy
    disagreeing with the Rust master is not an error: see `CampaignResult.mismatched`."""
    cosim_bin = paths.COSIM
    for f, hint in (
        (PLANT, "bash fmu/build.sh"),
        (CONTROLLER, "bash fmu/build.sh"),
        (cosim_bin, "cargo build --release -p puma-cosim"),
    ):
        if not f.exists():
            raise paths.NotBuilt(f"{f} is missing; build it with `{hint}`")
    if not rust.has_master(cosim_bin):
        raise paths.NotBuilt(
            f"{cosim_bin} has no co-simulation master (built without its feature `fmi`, as the main job "
            "builds it); build it with `cargo build --release -p puma-cosim`"
        )
    c = campaign_file.load(pathlib.Path(file), PLANT, CONTROLLER)
    overrides = {"full_runs": full_runs, "shared_prefix": shared_prefix}
    c = dataclasses.replace(c, **{k: v for k, v in overrides.items() if v is not None})
    for cell in cells(c):  # every cell's search axis, before any run
        search_axis(c, cell) if c.mode != "monte_carlo" else None
    folder = (pathlib.Path(out) if out is not None else paths.OUT / "campaign") / c.name
    files = {"cosim": cosim_bin, "plant": PLANT, "controller": CONTROLLER}
    builds = _builds(files)
    params = param_columns(c)
    dataset = campaign_data.Dataset(folder / "dataset", campaign_data.schema(params))
    from tqdm import tqdm

    bar = tqdm(total=1, desc=c.name, unit="run", disable=not progress, smoothing=0.05, dynamic_ncols=True)
    t0 = time.perf_counter()
    with pool.Pool(
        workers=workers or os.cpu_count() or 1,
        scheduler=scheduler,
        files=[files["cosim"], files["plant"], files["controller"], *map(pathlib.Path, c.foreign)],
    ) as p:
        engine = Engine(
            c, p, dataset, [files["cosim"], files["plant"], files["controller"], *c.foreign], builds, params, bar
        )
        if c.mode == "monte_carlo":
            outcomes = run_monte_carlo(c, engine)
            checked_runs = [s[3] for d in outcomes for s in d["samples"]]
        else:
            outcomes = run_envelope(c, engine, grid=c.mode == "grid")
            checked_runs = _envelope_runs(c, outcomes)
        t_check = time.perf_counter()
        check = check_sample(c, engine, checked_runs)
        t_check = time.perf_counter() - t_check
        where = p.description
    bar.close()
    wall = time.perf_counter() - t0
    made = {}
    if recordings and c.mode != "monte_carlo":
        for o in outcomes:
            boundary = o.get("boundary_run")
            headline = all(o["cell"].labels.get(k) == v for k, v in c.headline.items())
            if boundary is not None and (record_all or (c.headline and headline)):
                rrd = folder / "recordings" / f"{o['cell'].id.replace('/', '_')}.rrd"
                problem = record(c, boundary, rrd, cosim_bin)
                made[o["cell"].id] = str(rrd.relative_to(folder)) if problem is None else None
    summary = {
        "campaign": c.name,
        "mode": c.mode,
        "runs": len(dataset.rows),
        "ran": engine.ran,
        "cached": engine.cached,
        "wall_s": wall,
        "check_wall_s": t_check,
        "where": where,
        "check": check,
    }
    table = cell_table(c, outcomes, made)
    write_cells(folder, table)
    if report:
        from . import report as campaign_report

        campaign_report.write(folder, c, outcomes, dataset, summary, made)
    return CampaignResult(c, folder, table, dataset.table(), summary, made)


def write_cells(folder: pathlib.Path, table) -> pathlib.Path:
    """<folder>/cells.parquet: the envelope (or the Monte Carlo cells) as data, one row per
    cell at full precision (`cell_table`), written whole to a temporary name first."""
    import pyarrow.parquet as pq

    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "cells.parquet"
    tmp = folder / "cells.parquet.tmp"
    pq.write_table(table, tmp)
    tmp.replace(path)
    return path


def main(argv=None) -> int:
    """The command line (`puma-campaign`): 0 done, 1 a build is missing, 2 the campaign file
    cannot run, 3 the fmpy check disagrees with the Rust master."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("file", help="campaign file (examples/campaigns/*.toml)")
    ap.add_argument("--out", default=str(paths.OUT / "campaign"), help="parent of the campaign's folder")
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--scheduler", help="address of a Dask distributed scheduler (tcp://host:8786)")
    ap.add_argument("--record-all", action="store_true", help="a recording of the boundary run of every cell")
    ap.add_argument("--no-recordings", action="store_true", help="no recordings of boundary runs")
    ap.add_argument("--no-report", action="store_true", help="the dataset only")
    ap.add_argument("--quiet", action="store_true")
    ap.add_argument(
        "--full-runs", action="store_true", default=None, help="every run to t_end ([campaign] full_runs = true)"
    )
    ap.add_argument(
        "--no-prefix",
        dest="shared_prefix",
        action="store_false",
        default=None,
        help="every run from t = 0 ([campaign] shared_prefix = false)",
    )
    args = ap.parse_args(argv)
    try:
        result = run(
            args.file,
            out=args.out,
            workers=args.workers,
            scheduler=args.scheduler,
            recordings=not args.no_recordings,
            record_all=args.record_all,
            report=not args.no_report,
            progress=not args.quiet,
            full_runs=args.full_runs,
            shared_prefix=args.shared_prefix,
        )
    except paths.NotBuilt as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    except CampaignError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    s, check = result.summary, result.summary["check"]
    print(
        f"{s['campaign']}: {s['ran']} runs now, {s['cached']} from the dataset, in {s['wall_s']:.1f} s on "
        f"{s['where']}; fmpy check: {check['checked']} runs ({check['from_prefix']} also from the prefix state), "
        f"worst difference {check['worst']:.2e}"
        + (f", {len(check['mismatched'])} MISMATCHED" if check["mismatched"] else "")
        + (f"; report: {result.report}" if not args.no_report else "")
    )
    return 3 if check["mismatched"] else 0


def _envelope_runs(c, outcomes) -> list[tasks.Run]:
    """Every run the searches made, rebuilt from their cells (for the check sample)."""
    runs = []
    for o in outcomes:
        s = o.get("search")
        if s is None:
            continue
        cell = o["cell"]
        for i in sorted(s.known):
            params = {**cell.params, o["axis"]: s.lattice.value(i)}
            runs.append(
                make_run(c, params, {"purpose": "probe", "cell": cell.id, "params": params, "labels": cell.labels})
            )
    return runs
