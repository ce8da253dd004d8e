"""The Rust master and the run metrics, Python's way to the Rust side: batches of measured
runs through the Rust master on the FMU archives (or the native loop), and the metrics of a
run recorded elsewhere (fmpy), both through the `puma-cosim` binary (`batch`, `metrics`; the
formats are in fmu/cosim/src/batch.rs). One implementation of the run metrics, `puma::metrics`, serves the
study, the campaign and the campaign's fmpy check.
"""

from __future__ import annotations

import json
import os
import subprocess

import numpy as np

# Values per row of `puma-cosim metrics`: t, e[1..6], tau[1..6], saturated[1..6],
# at_position_limit[1..6].
ROW = 25


class RunnerError(RuntimeError):
    """`puma-cosim` failed as a whole (not one run: a run's failure is its result)."""


def _check(proc: subprocess.CompletedProcess, what: str) -> str:
    if proc.returncode != 0:
        raise RunnerError(f"{what} failed (exit {proc.returncode}): {proc.stderr.strip()[-2000:]}")
    return proc.stdout


def has_master(cosim: os.PathLike) -> bool:
    """Whether the `puma-cosim` binary `cosim` runs batches: built with its default feature
    `fmi` (the co-simulation master). The main job's build (examples/run_study.sh) leaves it
    out and keeps `metrics`, `reference` and `hold`, all the study needs. An empty batch of
    the native loop answers at once."""
    return subprocess.run([str(cosim), "batch", "--native"], input=b"", capture_output=True).returncode == 0


def text(v) -> str:
    """A parameter value as `NAME=VALUE` text (lists comma-separated, Booleans true/false,
    Reals in round-trip form)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (list, tuple)):
        return ",".join(text(x) for x in v)
    if isinstance(v, float):  # numpy's float64 too (its repr is "np.float64(…)")
        return repr(float(v))
    return str(v)


def metrics(
    cosim: os.PathLike,
    time,
    e,
    tau,
    saturated,
    at_stop,
    fault: dict | None = None,
    criterion: dict | None = None,
    reference: dict | None = None,
    stop_at_verdict: bool = False,
    grid_points: int | None = None,
) -> dict:
    """The metrics of one run from its arrays (time: n; the others: n × 6), judged by
    `criterion` against the fault window `fault` = {"joint": 1…6, "t_off": s} (None: no
    fault). With `reference` (the bench's `traj.*` settings, {} for the paper's), `e` is the
    plant's q and the residual is the bench's, as in a batch. With `stop_at_verdict`, of the
    rows up to the first that decides a failure (and `stopped_at`, `stop_reason`;
    `grid_points`: the points of the whole run when the arrays end earlier, so that a
    failure decided at their last row is a stop)."""
    time = np.asarray(time, dtype=float)
    n = len(time)
    rows = np.empty((n, ROW))
    rows[:, 0] = time
    for k, block in enumerate((e, tau, saturated, at_stop)):
        rows[:, 1 + 6 * k : 7 + 6 * k] = np.asarray(block, dtype=float).reshape(n, 6)
    head = {"points": n, "fault": fault, "criterion": criterion or {}, "stop_at_verdict": stop_at_verdict}
    if reference is not None:
        head["reference"] = [f"{k}={text(v)}" for k, v in sorted(reference.items())]
    if grid_points is not None:
        head["grid_points"] = grid_points
    header = json.dumps(head).encode() + b"\n"
    proc = subprocess.run([str(cosim), "metrics"], input=header + rows.astype("<f8").tobytes(), capture_output=True)
    if proc.returncode != 0:
        raise RunnerError(f"puma-cosim metrics failed: {proc.stderr.decode(errors='replace').strip()[-2000:]}")
    return json.loads(proc.stdout)


def metrics_of(
    cosim: os.PathLike,
    r,
    fault: dict | None = None,
    criterion: dict | None = None,
    stop_at_verdict: bool = False,
    grid_points: int | None = None,
) -> dict:
    """The metrics of a `pumaftc.masters.cosim.Result` (an fmpy run of both FMUs)."""
    return metrics(
        cosim,
        r.time,
        r.joints("controller.e"),
        r.joints("controller.tau"),
        r.joints("plant.saturated"),
        r.joints("plant.at_position_limit"),
        fault,
        criterion,
        stop_at_verdict=stop_at_verdict,
        grid_points=grid_points,
    )


def bench_metrics_of(
    cosim: os.PathLike,
    r,
    reference: dict | None = None,
    fault: dict | None = None,
    criterion: dict | None = None,
    stop_at_verdict: bool = False,
    grid_points: int | None = None,
) -> dict:
    """The metrics of an fmpy run from the plant and the bench only: the plant's q against the
    bench's reference (`reference`: `traj.*` settings), the command the plant received
    (`plant.tau`, recorded by `simulate_wired`; PumaController's `tau` otherwise); the stop at
    the verdict as in [`metrics`]."""
    tau = r.joints("plant.tau") if "plant.tau[1]" in r.columns else r.joints("controller.tau")
    return metrics(
        cosim,
        r.time,
        r.joints("plant.q"),
        tau,
        r.joints("plant.saturated"),
        r.joints("plant.at_position_limit"),
        fault,
        criterion,
        reference or {},
        stop_at_verdict=stop_at_verdict,
        grid_points=grid_points,
    )


def run_batch(
    cosim: os.PathLike,
    runs: list[dict],
    plant: os.PathLike | None = None,
    controller: os.PathLike | None = None,
    native: bool = False,
    wiring: os.PathLike | None = None,
) -> list[dict]:
    """Runs every spec ({"id", "plant": ["NAME=VALUE", …], "controller": […], "t_end",
    "step", "criterion"}) in one `puma-cosim batch` process, on the FMU archives or natively;
    returns one result per run, in order."""
    cmd = [str(cosim), "batch"]
    if native:
        cmd.append("--native")
    else:
        cmd += ["--plant", str(plant), "--controller", str(controller)]
        if wiring is not None:
            cmd += ["--wiring", str(wiring)]
    lines = "".join(json.dumps(r) + "\n" for r in runs)
    out = _check(subprocess.run(cmd, input=lines, capture_output=True, text=True), "puma-cosim batch")
    results = [json.loads(line) for line in out.splitlines() if line.strip()]
    if len(results) != len(runs):
        raise RunnerError(f"puma-cosim batch answered {len(results)} of {len(runs)} runs")
    return results
