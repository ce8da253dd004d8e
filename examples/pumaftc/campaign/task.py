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
import pathlib
import tempfile
import time
from dataclasses import dataclass, field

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

    def inputs(self) -> dict:
        """What the run is a function of (the key's text): parameters, time grid, criterion,
        backend (and, when given, the bench's reference, the foreign controller and its
        wiring; PumaController's runs keep the keys they always had)."""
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
        return d

    def key(self, builds: str) -> str:
        """SHA-256 of the inputs and of the FMU builds (`builds`: their hashes)."""
        text = json.dumps(self.inputs(), sort_keys=True, separators=(",", ":")) + "|" + builds
        return hashlib.sha256(text.encode()).hexdigest()

    def spec(self, run_id: str) -> dict:
        """The line `puma-cosim batch` reads."""
        extra = {"window": self.fault} if self.baseline else {}
        return {
            **extra,
            "id": run_id,
            "plant": [f"{k}={fmu_value(v)}" for k, v in sorted(self.plant.items())],
            "controller": [f"{k}={fmu_value(v)}" for k, v in sorted(self.controller.items())],
            "reference": [f"{k}={fmu_value(v)}" for k, v in sorted(self.reference.items())],
            "t_end": self.t_end,
            "step": self.step,
            "criterion": self.criterion,
        }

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
        with tempfile.TemporaryDirectory() as tmp:
            if items[0][1].wiring is not None:
                kwargs["wiring"] = pathlib.Path(tmp) / "wiring.json"
                kwargs["wiring"].write_text(items[0][1].wiring)
            results = rust.run_batch(cosim_bin, [run.spec(key) for key, run in items], native=native, **kwargs)
        for (key, _), r in zip(items, results, strict=True):
            if r["id"] != key:
                raise rust.RunnerError(f"puma-cosim batch answered run {r['id']} for {key}")
            out[key] = {
                "key": key,
                "status": r["status"],
                "message": r["message"],
                "wall_s": r["wall_s"],
                "metrics": r["metrics"],
            }
    return [out[key] for key, _ in task.runs]


def run_check(task: BatchTask) -> list[dict]:
    """The runs of the batch through fmpy, measured by the same Rust metrics."""
    cosim_bin = pool.local_path(task.cosim)
    plant, controller = pool.local_path(task.plant), task.controller_path()
    out = []
    for key, run in task.runs:
        t0 = time.perf_counter()
        rec = {"key": key, "status": "ok", "message": "", "metrics": None}
        try:
            if run.controller_fmu is None:
                settings = {**{k: v for k, v in run.reference.items()}, **run.controller}
                r = cosim.simulate(
                    run.plant, settings, t_end=run.t_end, step=run.step, plant_fmu=plant, controller_fmu=controller
                )
            else:
                r = cosim.simulate_wired(
                    run.plant,
                    run.controller,
                    wiring.Wiring.from_json(run.wiring),
                    t_end=run.t_end,
                    step=run.step,
                    plant_fmu=plant,
                    controller_fmu=controller,
                    reference=run.reference,
                    cosim=cosim_bin,
                )
            rec["status"], rec["message"] = ("ok", "") if r.status == "ok" else ("diverged", r.message)
            rec["metrics"] = rust.bench_metrics_of(cosim_bin, r, run.bench_reference(), run.fault, run.criterion)
        except cosim.CosimError as e:
            rec["status"], rec["message"] = "failed", str(e)
        rec["wall_s"] = time.perf_counter() - t0
        out.append(rec)
    return out
