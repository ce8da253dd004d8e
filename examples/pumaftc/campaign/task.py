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
import time
from dataclasses import dataclass, field

from .. import pool
from ..masters import cosim, rust


def fmu_value(v) -> str:
    """A parameter value as `NAME=VALUE` text (lists comma-separated, Booleans true/false,
    Reals in round-trip form)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (list, tuple)):
        return ",".join(fmu_value(x) for x in v)
    if isinstance(v, float):  # numpy's float64 too (its repr is "np.float64(…)")
        return repr(float(v))
    return str(v)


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

    def inputs(self) -> dict:
        """What the run is a function of (the key's text): parameters, time grid, criterion,
        backend."""
        return {
            "plant": dict(sorted(self.plant.items())),
            "controller": dict(sorted(self.controller.items())),
            "t_end": self.t_end,
            "step": self.step,
            "criterion": dict(sorted(self.criterion.items())),
            "backend": self.backend,
        }

    def key(self, builds: str) -> str:
        """SHA-256 of the inputs and of the FMU builds (`builds`: their hashes)."""
        text = json.dumps(self.inputs(), sort_keys=True, separators=(",", ":")) + "|" + builds
        return hashlib.sha256(text.encode()).hexdigest()

    def spec(self, run_id: str) -> dict:
        """The line `puma-cosim batch` reads."""
        return {
            "id": run_id,
            "plant": [f"{k}={fmu_value(v)}" for k, v in sorted(self.plant.items())],
            "controller": [f"{k}={fmu_value(v)}" for k, v in sorted(self.controller.items())],
            "t_end": self.t_end,
            "step": self.step,
            "criterion": self.criterion,
        }


@dataclass(frozen=True)
class BatchTask:
    """Runs for one worker, with the client's files."""

    runs: tuple  # ((key, Run), …)
    cosim: pool.Shipped
    plant: pool.Shipped
    controller: pool.Shipped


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
        kwargs = (
            {} if native else {"plant": pool.local_path(task.plant), "controller": pool.local_path(task.controller)}
        )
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
    plant, controller = pool.local_path(task.plant), pool.local_path(task.controller)
    out = []
    for key, run in task.runs:
        t0 = time.perf_counter()
        rec = {"key": key, "status": "ok", "message": "", "metrics": None}
        try:
            r = cosim.simulate(
                run.plant, run.controller, t_end=run.t_end, step=run.step, plant_fmu=plant, controller_fmu=controller
            )
            rec["status"], rec["message"] = ("ok", "") if r.status == "ok" else ("diverged", r.message)
            rec["metrics"] = rust.metrics_of(cosim_bin, r, run.fault, run.criterion)
        except cosim.CosimError as e:
            rec["status"], rec["message"] = "failed", str(e)
        rec["wall_s"] = time.perf_counter() - t0
        out.append(rec)
    return out
