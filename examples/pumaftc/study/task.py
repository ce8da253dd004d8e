"""The study's task: one scenario run through the two FMUs (fmpy), with its recording
streamed live through the sidecar, returned to the client as bytes.

Shipped to Dask workers with the rest of `pumaftc`: everything here is a plain function of
its arguments, and a task writes only to a temporary directory of its own, never to the
client's output directory.
"""

from __future__ import annotations

import io
import pathlib
import shutil
import tempfile
import time
from dataclasses import dataclass

import numpy as np

from .. import pool, wiring
from ..masters import cosim, rust
from ..sidecar import start_sidecar, wait_sidecar
from .scenarios import Scenario

DIVERGED_RAD = 0.5  # |e| beyond this on any joint counts as divergence
RECOVERED_RAD = 0.005  # |e| of the faulty joint below this for good counts as recovered


@dataclass(frozen=True)
class Task:
    """What a worker needs for one scenario: the scenario and the client's files."""

    scenario: Scenario
    plant: pool.Shipped
    controller: pool.Shipped
    cosim: pool.Shipped  # the puma-cosim binary: the run metrics
    logger: pool.Shipped | None = None  # the sidecar binary: record the run
    foreign: pool.Shipped | None = None  # the scenario's foreign controller FMU (None: PumaController)


def _run_plant_only(sc: Scenario, plant_fmu: pathlib.Path, params: dict) -> cosim.Result:
    """The plant alone with tau = 0, through fmpy, recording every plant output."""
    from fmpy import simulate_fmu

    out = simulate_fmu(
        str(plant_fmu),
        start_time=0.0,
        stop_time=sc.t_end,
        step_size=sc.step,
        output_interval=sc.step,
        start_values=params,
    )
    cols = {f"plant.{n}": np.asarray(out[n], dtype=float) for n in out.dtype.names if n != "time"}
    return cosim.Result(np.asarray(out["time"], float), cols)


def metrics(sc: Scenario, r: cosim.Result, cosim_bin) -> dict:
    """The table values of a run: the run metrics of `puma::metrics` (through `cosim_bin`,
    the `puma-cosim` binary) and, for PumaController, the design's poles. PumaController's
    metrics come from its outputs e and tau as they always have (equal bit for bit to the
    bench's, tests/campaign/test_foreign_controller.py), a foreign controller's from the
    plant's q against the bench's reference."""
    t = r.time
    m = {"t_end": float(t[-1])}
    if sc.kind == "plant_only":
        q = r.joints("plant.q")
        m["q_end"] = q[-1].tolist()
        m["at_stop"] = [bool(r[f"plant.at_position_limit[{i}]"][-1]) for i in range(1, 7)]
        return m
    joint = int(sc.plant.get("fault.joint", 2))
    kind = sc.plant.get("fault.kind", "none")
    fault = None if kind in ("none", 1) else {"joint": joint, "t_off": float(sc.plant.get("fault.t_off", 2.5))}
    criterion = {"divergence_error": DIVERGED_RAD, "recovery_error": RECOVERED_RAD}
    if sc.foreign:  # the plant's q against the bench's reference, the command the plant received
        m.update(rust.bench_metrics_of(cosim_bin, r, sc.bench, fault, criterion))
        m["fault_joint"] = joint
        return m
    m.update(rust.metrics_of(cosim_bin, r, fault, criterion))
    m["fault_joint"] = joint
    m["poles_open"] = [
        [r[f"controller.pole_open_re[{k}]"][0], r[f"controller.pole_open_im[{k}]"][0]] for k in range(1, 13)
    ]
    m["poles_closed"] = [
        [r[f"controller.pole_closed_re[{k}]"][0], r[f"controller.pole_closed_im[{k}]"][0]] for k in range(1, 13)
    ]
    return m


def table_bytes(r: cosim.Result) -> bytes:
    """A run's columns (time, then every output) as one Parquet file (zstd)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.table({"time": r.time, **{k: np.asarray(v, dtype=float) for k, v in r.columns.items()}})
    buf = io.BytesIO()
    pq.write_table(table, buf, compression="zstd", use_dictionary=False)
    return buf.getvalue()


def read_table(path) -> dict[str, np.ndarray]:
    """The columns of a run's Parquet file, by name (time, plant.q[1], …)."""
    import pyarrow.parquet as pq

    t = pq.read_table(path)
    return {name: t.column(name).to_numpy() for name in t.column_names}


def run_task(task: Task) -> dict:
    """Runs one scenario; returns its record (status, message, metrics, wall time) with the
    run's files as bytes under "files" ({".parquet": …, ".rrd": …}). Never raises: a failing
    scenario is a result. Writes nothing outside its own temporary directory."""
    sc = task.scenario
    record = {
        "key": sc.key,
        "study": sc.study,
        "name": sc.name,
        "scenario": sc.record(),
        "status": "ok",
        "message": "",
        "files": {},
    }
    t0 = time.perf_counter()
    sidecar = None
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="puma-run-"))
    rrd = tmp / "run.rrd"
    try:
        plant_fmu = pool.local_path(task.plant)
        controller_fmu = pool.local_path(task.foreign if sc.foreign else task.controller)
        plant, ctrl = dict(sc.plant), dict(sc.controller)
        if task.logger is not None:
            sidecar, addr = start_sidecar(pool.local_path(task.logger), rrd, sc.key)
            plant["telemetry"] = addr
            if not sc.foreign:  # a foreign controller has no telemetry: its recording shows the plant
                ctrl["telemetry"] = addr
        if sc.kind == "plant_only":
            r = _run_plant_only(sc, plant_fmu, plant)
        elif sc.foreign:
            r = cosim.simulate_wired(
                plant,
                ctrl,
                wiring.Wiring.from_json(sc.wiring),
                t_end=sc.t_end,
                step=sc.step,
                plant_fmu=plant_fmu,
                controller_fmu=controller_fmu,
                reference=sc.bench,
                cosim=pool.local_path(task.cosim),
            )
        else:
            r = cosim.simulate(
                plant, ctrl, t_end=sc.t_end, step=sc.step, plant_fmu=plant_fmu, controller_fmu=controller_fmu
            )
        record["status"], record["message"] = r.status, r.message
        record["files"][".parquet"] = table_bytes(r)
        record["metrics"] = metrics(sc, r, pool.local_path(task.cosim))
        if record["status"] == "ok" and record["metrics"].get("divergence_time") is not None:
            record["status"] = "diverged"
            record["message"] = f"|e| > {DIVERGED_RAD} rad from t = {record['metrics']['divergence_time']:.3f} s"
    except Exception as e:  # a failing scenario is a result, not the end of the study
        record["status"], record["message"] = "failed", f"{type(e).__name__}: {e}"
    finally:
        if sidecar is not None:
            wait_sidecar(sidecar)
            if rrd.exists():
                record["files"][".rrd"] = rrd.read_bytes()
        shutil.rmtree(tmp, ignore_errors=True)
    record["wall_s"] = time.perf_counter() - t0
    return record
