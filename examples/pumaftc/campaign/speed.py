"""The campaign's speed, every figure measured in this one run on the paper scenario (tuned
PID, fault case 1 on joint 2, 6 s at 1 ms):

    python -m pumaftc.campaign.speed [--runs 96] [--dask]

1. the native closed loop (`puma-cosim batch --native`: the in-process `puma` loop) and the
   Rust master on the two FMU archives (`puma-cosim batch`), runs per second on one core;
2. the whole campaign path on one worker (tasks, batches, metrics, the Parquet dataset) and
   its overhead over the runs themselves: per run (the marginal cost, from N and 2N runs)
   and once per campaign (reading the file and the FMUs, starting the workers);
3. 1 against 2 local workers (parallel efficiency), and with --dask a LocalCluster of 2
   workers against the local pool of 2;
4. a foreign controller FMU (examples/foreign/PidDeg.fmu, compiled here with gcc) through the
   same batched Rust master on the same runs, against PumaController; `--foreign-only` measures
   only this, for the FMI 2.0 PidDeg and its FMI 3.0 build PidDeg3 (the `fmi` crate's FMI 3.0
   import), interleaved with PumaController's batches (`--rounds`, the median of the ratios).
"""

from __future__ import annotations

import argparse
import pathlib
import shutil
import sys
import tempfile
import time

from pumaftc import campaign, paths
from pumaftc.campaign import file as campaign_file
from pumaftc.campaign import task as tasks
from pumaftc.masters import rust

GRID = """
[campaign]
name = "speed"
mode = "grid"
check_fraction = 0.0
batch = {batch}
# Every run whole from t = 0, as the master's runs it is compared with: the task overhead of
# the campaign path, not what a shared prefix saves (pumaftc.campaign.limit measures that).
shared_prefix = false

[fixed]
"controller.preset" = "tuned"
"controller.mode" = "pid"
"plant.fault.kind" = "constant"

[axes]
"plant.fault.joint" = [2]

# Lock-in amplitudes 0-40 N·m on joint 2, all tolerated by the tuned PID (its boundary is
# 68.8 N·m): every run lasts the whole 6 s, as the paper run does.
[search]
range = [0.0, 40.0]
resolution = {resolution}
"""


def _paper_runs(n: int) -> list[dict]:
    run = tasks.Run(
        {"fault.kind": "constant", "fault.amplitude": 40.0},
        {"mode": "pid", "preset": "tuned"},
        6.0,
        1e-3,
        dict(campaign_file.CRITERION_DEFAULTS),
    )
    return [run.spec(f"r{i}") for i in range(n)]


def _campaign(tmp: pathlib.Path, runs: int, workers: int, scheduler: str | None = None, batch: int = 48) -> float:
    f = tmp / "speed.toml"
    f.write_text(GRID.format(resolution=40.0 / (runs - 1), batch=batch))
    out = tmp / f"out-{workers}-{bool(scheduler)}"
    shutil.rmtree(out, ignore_errors=True)
    args = [str(f), "--out", str(out), "--quiet", "--no-recordings", "--no-report", "--workers", str(workers)]
    if scheduler:
        args += ["--scheduler", scheduler]
    t0 = time.perf_counter()
    assert campaign.main(args) == 0
    return time.perf_counter() - t0


# PidDeg's wiring, as in examples/campaigns/foreign.toml.
PID_DEG_WIRING = {
    "controller.theta[i]": {"from": "plant.q[i]", "convert": True},
    "controller.omega[i]": {"from": "plant.qd[i]", "convert": True},
    "controller.theta_ref[i]": {"from": "reference.q[i]", "convert": True},
    "controller.omega_ref[i]": {"from": "reference.qd[i]", "convert": True},
    "plant.tau[i]": "controller.u[i]",
}


def _foreign_build():
    import importlib.util

    spec = importlib.util.spec_from_file_location("foreign_build", paths.EXAMPLES / "foreign" / "build.py")
    build = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(build)
    return build


def foreign_rounds(runs: int, rounds: int) -> str:
    """PumaController, PidDeg (FMI 2.0) and PidDeg3 (FMI 3.0) on the same paper runs (fault case
    1) through the same batched master, one batch of `runs` each per round, interleaved: the
    median ms/run of each and the median of the rounds' runs/s ratios to PumaController."""
    import statistics

    from pumaftc import wiring

    build = _foreign_build()
    times: dict = {"PumaController": [], "PidDeg": [], "PidDeg3": []}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        wired = {}
        for model in ("PidDeg", "PidDeg3"):
            fmu = build.build(model, tmp)
            wired[model] = (
                fmu,
                wiring.load(PID_DEG_WIRING, paths.PLANT_FMU, fmu, "speed").write(tmp / f"{model}.json"),
            )
        foreign = tasks.Run(
            {"fault.kind": "constant", "fault.amplitude": 40.0}, {}, 6.0, 1e-3, dict(campaign_file.CRITERION_DEFAULTS)
        )
        foreign_specs = [foreign.spec(f"r{i}") for i in range(runs)]
        ours_specs = _paper_runs(runs)
        for _ in range(rounds):
            t0 = time.perf_counter()
            rust.run_batch(paths.COSIM, ours_specs, plant=paths.PLANT_FMU, controller=paths.CONTROLLER_FMU)
            times["PumaController"].append(time.perf_counter() - t0)
            for model, (fmu, w) in wired.items():
                t0 = time.perf_counter()
                res = rust.run_batch(paths.COSIM, foreign_specs, plant=paths.PLANT_FMU, controller=fmu, wiring=w)
                times[model].append(time.perf_counter() - t0)
                assert all(r["status"] == "ok" for r in res), [r["message"] for r in res if r["status"] != "ok"]
    ours = times["PumaController"]
    lines = [f"{rounds} rounds of {runs} paper runs (fault case 1, 6 s at 1 ms) per controller, one core:"]
    for model, ts in times.items():
        ratio = statistics.median(o / t for o, t in zip(ours, ts, strict=True))
        lines.append(
            f"  {model}: {1e3 * statistics.median(ts) / runs:.1f} ms/run (median), "
            f"{ratio:.2f} x PumaController's runs/s"
        )
    return "\n".join(lines)


def foreign_runs_per_second(runs: int, ours_seconds: float) -> str:
    """The same paper runs (fault case 1) with PidDeg through `puma-cosim batch --wiring`: its
    runs/s against PumaController's (`ours_seconds` for the same number of runs)."""
    import importlib.util

    from pumaftc import wiring

    spec = importlib.util.spec_from_file_location("foreign_build", paths.EXAMPLES / "foreign" / "build.py")
    build = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(build)
    with tempfile.TemporaryDirectory() as tmp:
        fmu = build.build("PidDeg", pathlib.Path(tmp))
        w = wiring.load(PID_DEG_WIRING, paths.PLANT_FMU, fmu, "speed").write(pathlib.Path(tmp) / "wiring.json")
        run = tasks.Run(
            {"fault.kind": "constant", "fault.amplitude": 40.0}, {}, 6.0, 1e-3, dict(campaign_file.CRITERION_DEFAULTS)
        )
        specs = [run.spec(f"r{i}") for i in range(runs)]
        t0 = time.perf_counter()
        rust.run_batch(paths.COSIM, specs, plant=paths.PLANT_FMU, controller=fmu, wiring=w)
        t = time.perf_counter() - t0
    return (
        f"foreign controller PidDeg (C, wired with unit conversions), the same {runs} runs through the same "
        f"batched master: {1e3 * t / runs:.1f} ms/run ({runs / t:.1f} runs/s, {ours_seconds / t:.2f} x "
        "PumaController's runs/s)"
    )


def main() -> int:
    """The command line: measures and prints the figures."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=96)
    ap.add_argument("--dask", action="store_true", help="also a Dask LocalCluster of 2 workers")
    ap.add_argument(
        "--foreign-only", action="store_true", help="only PidDeg (FMI 2.0) and PidDeg3 (FMI 3.0) against PumaController"
    )
    ap.add_argument("--rounds", type=int, default=5, help="with --foreign-only: interleaved rounds")
    args = ap.parse_args()
    if args.foreign_only:
        print(foreign_rounds(args.runs, args.rounds))
        return 0
    cosim_bin = paths.COSIM
    specs = _paper_runs(args.runs)
    t0 = time.perf_counter()
    rust.run_batch(cosim_bin, specs, native=True)
    t_native = time.perf_counter() - t0
    t0 = time.perf_counter()
    fmu = rust.run_batch(cosim_bin, specs, plant=paths.PLANT_FMU, controller=paths.CONTROLLER_FMU)
    t_fmu = time.perf_counter() - t0
    inner = sum(r["wall_s"] for r in fmu) / len(fmu)
    print(
        f"one core, {args.runs} paper runs: native loop {1e3 * t_native / args.runs:.1f} ms/run "
        f"({args.runs / t_native:.1f} runs/s); Rust master on the FMU archives {1e3 * t_fmu / args.runs:.1f} ms/run "
        f"({args.runs / t_fmu:.1f} runs/s, {t_native / t_fmu:.2f} x native; aim >= 0.7)"
    )
    print(foreign_runs_per_second(args.runs, t_fmu))
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        one = _campaign(tmp, args.runs, 1)
        one_double = _campaign(tmp, 2 * args.runs, 1)
        marginal = (one_double - one) / args.runs
        fixed = one - marginal * args.runs
        print(
            f"campaign path, 1 worker: {1e3 * one / args.runs:.1f} ms/run ({args.runs / one:.1f} runs/s, "
            f"{t_native / one:.2f} x native) of which {fixed:.2f} s once per campaign; per run "
            f"{1e3 * marginal:.1f} ms against {1e3 * inner:.1f} ms inside the master: task overhead "
            f"{100 * (marginal - inner) / inner:.1f} % (aim < 5 %)"
        )
        two = _campaign(tmp, 2 * args.runs, 2)
        print(
            f"2 workers, {2 * args.runs} runs: {two:.1f} s against {one_double:.1f} s on one worker: "
            f"parallel efficiency {100 * one_double / (2 * two):.0f} % (aim >= 90 %)"
        )
        if args.dask:
            from dask.distributed import LocalCluster

            # Two sizes on each side, so that the cost per campaign (a Dask client connects and
            # uploads the package and the files) shows apart from the cost per run.
            two_half = _campaign(tmp, args.runs, 2)
            with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cl:
                _campaign(tmp, 8, 2, cl.scheduler_address)  # warm the workers (imports, files)
                dask_half = _campaign(tmp, args.runs, 2, cl.scheduler_address)
                dask_two = _campaign(tmp, 2 * args.runs, 2, cl.scheduler_address)
            per_run, dask_per_run = (two - two_half) / args.runs, (dask_two - dask_half) / args.runs
            print(
                f"Dask LocalCluster, 2 workers: {dask_two:.1f} s against the local pool's {two:.1f} s "
                f"({100 * (dask_two / two - 1):+.1f} %; aim within 10 %); per run {1e3 * dask_per_run:.1f} against "
                f"{1e3 * per_run:.1f} ms ({100 * (dask_per_run / per_run - 1):+.1f} %), once per campaign "
                f"{dask_two - dask_per_run * 2 * args.runs:.1f} against {two - per_run * 2 * args.runs:.1f} s"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
