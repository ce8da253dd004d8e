"""Measures the study's wall time with 1 and with all worker processes, in one run, and
prints the parallel efficiency (speed-up / workers):

    python -m pumaftc.study.speed [--scenarios examples/scenarios/05_fault_cases.toml] [--recordings]

`--scenarios all` times every scenario file; `--recordings` runs each scenario with the
sidecar attached, as the study does (needs `target/release/puma-logger`); `--dask` also times
a Dask cluster of as many workers, started from the command line (`dask scheduler`, `dask
worker --nworkers N`) in empty directories, as a cluster's machines would run them.
"""

from __future__ import annotations

import argparse
import os
import pathlib
import resource
import sys
import tempfile
import time

from pumaftc import paths, study
from pumaftc.pool import CommandLineCluster


def _cpu_seconds() -> float:
    """CPU time of this process and of its finished children (workers, sidecars)."""
    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def main() -> int:
    """The command line: times the study and prints the figures."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenarios", default=str(paths.SCENARIOS / "05_fault_cases.toml"))
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--recordings", action="store_true", help="attach the sidecar to every run, as the study does")
    ap.add_argument("--dask", action="store_true", help="also on a command-line Dask cluster of --workers workers")
    args = ap.parse_args()
    files = sorted(paths.SCENARIOS.glob("*.toml")) if args.scenarios == "all" else [pathlib.Path(args.scenarios)]
    scenarios = [sc for f in files for sc in study.load_study(f).scenarios]
    logger = None
    if args.recordings:
        if not paths.LOGGER.exists():
            ap.error(f"--recordings needs {paths.LOGGER} (cargo build --release -p puma-logger)")
        logger = str(paths.LOGGER)
    times, cpu = {}, {}
    for workers in (1, args.workers):
        with tempfile.TemporaryDirectory() as tmp:
            c0, t0 = _cpu_seconds(), time.perf_counter()
            study.run_all(scenarios, pathlib.Path(tmp), workers, None, logger, progress=False)
            times[workers], cpu[workers] = time.perf_counter() - t0, _cpu_seconds() - c0
    n = args.workers
    if args.dask:
        with CommandLineCluster(n) as address, tempfile.TemporaryDirectory() as tmp:
            study.run_all(scenarios[:2], pathlib.Path(tmp), n, address, logger, progress=False)  # the workers' imports
            t0 = time.perf_counter()
            study.run_all(scenarios, pathlib.Path(tmp), n, address, logger, progress=False)
            dask_wall = time.perf_counter() - t0
        print(
            f"Dask, {n} workers started from the command line: {dask_wall:.1f} s against the process pool's "
            f"{times[n]:.1f} s ({100 * (dask_wall / times[n] - 1):+.0f} %)"
        )
    speedup = times[1] / times[n]
    print(
        f"{len(scenarios)} scenarios{' with recordings' if logger else ''}: 1 worker {times[1]:.1f} s, "
        f"{n} workers {times[n]:.1f} s; speed-up {speedup:.2f}, parallel efficiency {100 * speedup / n:.0f}% "
        f"(aim >= 90%)"
    )
    # With recordings a single worker already keeps more than one core busy (the sidecar and
    # the FMUs' sender threads run beside it), so the speed-up is bounded below n.
    print(
        f"cores busy on average: {cpu[1] / times[1]:.2f} with 1 worker, {cpu[n] / times[n]:.2f} of {os.cpu_count()} "
        f"with {n} workers (CPU time {cpu[1]:.1f} s / {cpu[n]:.1f} s)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
