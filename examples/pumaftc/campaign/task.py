"""The campaign's runs and its tasks (shipped to Dask workers with the rest of `pumaftc`).

A run is a pure function of its inputs ([`Run`]): the FMU parameters that differ from the start
values, the time grid, the criterion and the backend. Its key is the SHA-256 of those inputs
and of the two FMU builds, so a result is stored once and a resumed campaign runs only what
its dataset lacks. A task runs a batch of runs and returns their results; it writes nothing.

- `run_batch(BatchTask)`: the batch in one `puma-cosim batch` process (the Rust master on
  the FMU archives, or the native loop), measured by `puma::metrics`;
- `run_check(BatchTask)`: the same runs through fmpy (`pumaftc.masters.cosim`), measured by the
  same Rust metrics (`puma-cosim metrics`): the campaign compares both.
"""

from __future__ import annotations

import hashlib
import json
import math
import pathlib
import tempfile
import time
from dataclasses import dataclass, field

import numpy as np

from .. import pool, wiring
from ..masters import cosim, rust

fmu_value = rust.text  # a parameter value as `NAME=VALUE` text


@dataclass(frozen=True)
class Run:
    """One measured closed-loop run."""

    plant: dict  # FMU variable name -> value (no prefix)
    controller: dict
    t_end: float
    step: float
    criterion: dict  # thresholds of puma::metrics::Criterion
    backend: str = "fmu"  # "fmu" (Rust master on the archives) or "native"
    fault: dict | None = None  # {"joint": 1…6, "t_off": s}: the window the metrics use
    meta: dict = field(default_factory=dict, compare=False)  # purpose, cell, … (not an input)
    reference: dict = field(default_factory=dict)  # the bench's traj.* settings (default: the paper's)
    controller_fmu: str | None = None  # a foreign controller: the SHA-256 of its archive (None: ours)
    wiring: str | None = None  # its resolved wiring (pumaftc.wiring.Wiring.to_json)
    baseline: bool = False  # a cell's fault-free baseline: judged by `fault`, the cell's window
    stop_at_verdict: bool = False  # stop at the point that decides a failure (metrics partial)
    # The shared prefix ({"key", "t_on", "tune"}, see `prefix`): how the run is made, not what
    # it is (the results are the same bit for bit), so not an input.
    prefix: dict | None = field(default=None, compare=False)

    def inputs(self) -> dict:
        """What the run is a function of (the key's text): parameters, time grid, criterion,
        backend (and, when given, the bench's reference, the foreign controller and its
        wiring, the stop at the verdict; PumaController's full runs keep the keys they always
        had)."""
        d = {
            "plant": dict(sorted(self.plant.items())),
            "controller": dict(sorted(self.controller.items())),
            "t_end": self.t_end,
            "step": self.step,
            "criterion": dict(sorted(self.criterion.items())),
            "backend": self.backend,
        }
        if self.reference:
            d["reference"] = dict(sorted(self.reference.items()))
        if self.controller_fmu is not None:
            d["controller_fmu"] = self.controller_fmu
            d["wiring"] = self.wiring
        if self.baseline:
            d["baseline"] = self.fault
        if self.stop_at_verdict:  # absent for a full run: its key is the one it always had
            d["stop_at_verdict"] = True
        return d

    def key(self, builds: str) -> str:
        """SHA-256 of the inputs and of the FMU builds (`builds`: their hashes)."""
        text = json.dumps(self.inputs(), sort_keys=True, separators=(",", ":")) + "|" + builds
        return hashlib.sha256(text.encode()).hexdigest()

    def spec(self, run_id: str, prefix_state: str | None = None, export: bool = False) -> dict:
        """The line `puma-cosim batch` reads (with the shared prefix: its serialized state
        if the campaign has it, else whether to return it)."""
        extra = {"window": self.fault} if self.baseline else {}
        out = {
            **extra,
            "id": run_id,
            "plant": [f"{k}={fmu_value(v)}" for k, v in sorted(self.plant.items())],
            "controller": [f"{k}={fmu_value(v)}" for k, v in sorted(self.controller.items())],
            "reference": [f"{k}={fmu_value(v)}" for k, v in sorted(self.reference.items())],
            "t_end": self.t_end,
            "step": self.step,
            "criterion": self.criterion,
            "stop_at_verdict": self.stop_at_verdict,
        }
        if self.prefix is not None:
            out["prefix"] = {**self.prefix, "state": prefix_state, "export": export and prefix_state is None}
        return out

    def bench_reference(self) -> dict:
        """The bench's reference settings the metrics use: PumaController carries its own
        trajectory, so its traj.* settings are the bench's too (as in the Rust master)."""
        if self.controller_fmu is not None:
            return dict(self.reference)
        return {**self.reference, **{k: v for k, v in self.controller.items() if k.startswith("traj.")}}


@dataclass(frozen=True)
class BatchTask:
    """Runs for one worker, with the client's files (one controller per batch: `foreign`,
    with the runs' wiring, or PumaController)."""

    runs: tuple  # ((key, Run), …)
    cosim: pool.Shipped
    plant: pool.Shipped
    controller: pool.Shipped
    foreign: pool.Shipped | None = None
    prefix_states: dict = field(default_factory=dict)  # prefix key -> serialized state (FMU backend)

    def controller_path(self):
        """The controller archive on this machine."""
        return pool.local_path(self.foreign if self.foreign is not None else self.controller)


def run_batch(task: BatchTask) -> list[dict]:
    """The runs of the batch through `puma-cosim batch`: [{key, status, message, wall_s,
    metrics}, …] in order. Raises only if the runner itself fails (then the batch is lost and
    run again)."""
    by_backend: dict[str, list] = {}
    for key, run in task.runs:
        by_backend.setdefault(run.backend, []).append((key, run))
    cosim_bin = pool.local_path(task.cosim)
    out = {}
    for backend, items in by_backend.items():
        native = backend == "native"
        kwargs = {} if native else {"plant": pool.local_path(task.plant), "controller": task.controller_path()}
        specs, given = [], set()
        for key, run in items:  # a known prefix state goes once, with the first run of its key
            pk = run.prefix["key"] if run.prefix else None
            state = task.prefix_states.get(pk) if pk not in given and not native else None
            given.add(pk)
            specs.append(run.spec(key, state, export=not native))
        with tempfile.TemporaryDirectory() as tmp:
            if items[0][1].wiring is not None:
                kwargs["wiring"] = pathlib.Path(tmp) / "wiring.json"
                kwargs["wiring"].write_text(items[0][1].wiring)
            results = rust.run_batch(cosim_bin, specs, native=native, **kwargs)
        for (key, _), r in zip(items, results, strict=True):
            if r["id"] != key:
                raise rust.RunnerError(f"puma-cosim batch answered run {r['id']} for {key}")
            out[key] = {
                "key": key,
                "status": r["status"],
                "message": r["message"],
                "wall_s": r["wall_s"],
                "metrics": r["metrics"],
                "stopped_at": r.get("stopped_at"),
                "stop_reason": r.get("stop_reason"),
                "prefix": r.get("prefix"),
                "prefix_state": r.get("prefix_state"),
            }
    return [out[key] for key, _ in task.runs]


# What the run metrics read from an fmpy run (`rust.bench_metrics_of`): the check records
# only these.
CHECKED_OUTPUTS = frozenset({"plant.q", "plant.saturated", "plant.at_position_limit", "controller.tau"})


def _fmpy_metrics(cosim_bin, run: Run, result, grid: int) -> dict:
    """The metrics of an fmpy run of `run`, from the plant and the bench (as the batch's)."""
    return rust.bench_metrics_of(
        cosim_bin, result, run.bench_reference(), run.fault, run.criterion, run.stop_at_verdict, grid
    )


def run_check(task: BatchTask) -> list[dict]:
    """The runs of the batch through fmpy, measured by the same Rust metrics (with the same
    stop at the verdict). A run with a shared prefix whose serialized state the task carries
    is also run through fmpy from that state (the rows before it from the whole run): its
    largest metric difference to the whole fmpy run is the result's `prefix_difference`."""
    from . import data as campaign_data
    from . import prefix as campaign_prefix
    from .engine import metric_difference

    cosim_bin = pool.local_path(task.cosim)
    plant, controller = pool.local_path(task.plant), task.controller_path()
    out = []
    for key, run in task.runs:
        t0 = time.perf_counter()
        rec = {"key": key, "status": "ok", "message": "", "metrics": None}
        try:
            # A run the master stopped at its verdict: fmpy's rows end there too (the setup's
            # stop time changes nothing else), and the metrics must stop at their last row.
            t_end = run.t_end
            hint = run.meta.get("stop_hint")
            if run.stop_at_verdict and hint is not None and 0 < hint < run.t_end:
                t_end = round(hint / run.step) * run.step
            kw = {"t_end": t_end, "step": run.step, "plant_fmu": plant, "controller_fmu": controller}
            kw["outputs"] = CHECKED_OUTPUTS
            grid = round(run.t_end / run.step) + 1
            settings = {**run.reference, **run.controller}
            if run.controller_fmu is None:
                r = cosim.simulate(run.plant, settings, **kw)
            else:
                r = cosim.simulate_wired(
                    run.plant,
                    run.controller,
                    wiring.Wiring.from_json(run.wiring),
                    **kw,
                    reference=run.reference,
                    cosim=cosim_bin,
                )
            rec["status"], rec["message"] = ("ok", "") if r.status == "ok" else ("diverged", r.message)
            m = _fmpy_metrics(cosim_bin, run, r, grid)
            rec["stopped_at"], rec["stop_reason"] = m.pop("stopped_at", None), m.pop("stop_reason", None)
            rec["metrics"] = m
        except cosim.CosimError as e:
            rec["status"], rec["message"], rec["metrics"] = "failed", str(e), None
        # (A foreign controller's prefix is checked by its whole runs only: simulate_wired
        # starts from the first point.)
        state = task.prefix_states.get(run.prefix["key"]) if run.prefix else None
        if state is not None and rec["metrics"] is not None and run.controller_fmu is None:
            try:
                parts = campaign_prefix.decode_state(state)
                k = parts["k"]
                tune = cosim.parse_assignments(run.prefix["tune"])
                r2 = cosim.simulate(run.plant, settings, **kw, start={**parts, "tune": tune})
                spliced = cosim.Result(
                    np.concatenate([r.time[:k], r2.time]),
                    {n: np.concatenate([r.columns[n][:k], r2.columns[n]]) for n in r.columns},
                )
                m2 = _fmpy_metrics(cosim_bin, run, spliced, grid)
                same_stop = (m2.pop("stopped_at", None), m2.pop("stop_reason", None)) == (
                    rec["stopped_at"],
                    rec["stop_reason"],
                )
                diff = metric_difference(campaign_data.flatten({"metrics": m}), campaign_data.flatten({"metrics": m2}))
                rec["prefix_difference"] = diff if same_stop and m["verdict"] == m2["verdict"] else math.inf
            except cosim.CosimError as e:  # the state does not run in fmpy: a disagreement, said
                rec["prefix_difference"] = math.inf
                rec["message"] = f"from the prefix state: {e}"
        rec["wall_s"] = time.perf_counter() - t0
        out.append(rec)
    return out
