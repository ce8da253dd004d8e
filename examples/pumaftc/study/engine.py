#!/usr/bin/env python3
"""The paper study: runs every scenario of examples/scenarios/*.toml through the two FMUs and
writes recordings, results, tables, plots and report.md.

    python examples/study.py [--out out/study] [--workers N] [--scheduler ADDRESS] [--csv] [FILE.toml ...]

Each scenario runs in a worker process (all cores by default, with a progress bar), or on a
Dask distributed cluster with `--scheduler tcp://host:8786`, whose workers need only the
software environment (examples/puma_tasks/pool.py ships the task code, the FMUs and the sidecar).
A scenario that fails or diverges is recorded as such and the others go on. Every run comes
back to this process, which writes its Parquet file of every output and, when the sidecar is
built (`cargo build --release -p puma-logger`), its Rerun recording (.rrd) streamed live from
the FMUs' telemetry on the worker; `--csv` adds a CSV of the same columns.

The scenario files are described in examples/puma_tasks/study.py.
"""
from __future__ import annotations

import argparse
import json
import os
import pathlib
import shutil
import sys
import time

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

import puma_cosim  # noqa: E402
from puma_tasks.pool import Pool, Shipped, WorkerFileError  # noqa: E402
from puma_tasks.study import (DIVERGED_RAD, RECOVERED_RAD, Scenario, Study, Task, load_study,  # noqa: E402,F401
                              metrics, read_table, run_task)

SCENARIOS = HERE / "scenarios"
LOGGER = ROOT / "target" / "release" / "puma-logger"
COSIM = ROOT / "target" / "release" / "puma-cosim"


def write_run(out: pathlib.Path, rec: dict, csv: bool = False) -> dict:
    """Writes a finished run's files (its Parquet table, its recording, with `csv` a CSV)
    under out/runs/<study>/<scenario>.* and puts their paths into the record."""
    folder = out / "runs" / rec["study"]
    folder.mkdir(parents=True, exist_ok=True)
    stem = Scenario(**rec["scenario"]).stem
    for key in ("data", "rrd", "csv"):
        rec[key] = None
    for ext, data in rec.pop("files", {}).items():
        path = folder / f"{stem}{ext}"
        tmp = path.with_name(path.name + ".part")
        tmp.write_bytes(data)
        tmp.replace(path)  # a file is there whole or not at all
        rec["data" if ext == ".parquet" else ext[1:]] = str(path.relative_to(out))
    if csv and rec["data"]:
        cols = read_table(out / rec["data"])
        path = folder / f"{stem}.csv"
        names = list(cols)
        np.savetxt(path, np.column_stack([cols[n] for n in names]), delimiter=",", header=",".join(names),
                   comments="", fmt="%.17g")
        rec["csv"] = str(path.relative_to(out))
    return rec


def _files(logger: str | None) -> list[pathlib.Path]:
    """What every task needs: both FMU archives, the metrics' binary and, to record, the
    sidecar."""
    return [puma_cosim.DEFAULT_PLANT, puma_cosim.DEFAULT_CONTROLLER, COSIM] + ([pathlib.Path(logger)] if logger else [])


def _tasks(scenarios: list, files: list) -> list[Task]:
    shipped = [Shipped.of(f) for f in files]
    return [Task(sc, *shipped[:3], shipped[3] if len(shipped) > 3 else None) for sc in scenarios]


def run_scenario(sc: Scenario, out, logger: str | None = None, csv: bool = False) -> dict:
    """One scenario in this process, its files written under `out` (for scripts and tests)."""
    files = _files(logger)
    with Pool(workers=1, files=files):
        return write_run(pathlib.Path(out), run_task(_tasks([sc], files)[0]), csv)


def _lost(sc: Scenario, error: Exception) -> dict:
    """The record of a run whose worker failed (or a task Dask gave up on)."""
    from dataclasses import asdict
    return {"key": sc.key, "study": sc.study, "name": sc.name, "scenario": asdict(sc), "status": "failed",
            "message": f"the worker failed: {type(error).__name__}: {error}", "files": {}}


def run_all(scenarios: list, out: pathlib.Path, workers: int, scheduler: str | None, logger: str | None,
            progress: bool = True, csv: bool = False) -> list:
    """Runs scenarios in parallel (processes or Dask) and returns their records in input order;
    every run's files are written here, as its result arrives."""
    files = _files(logger)
    tasks = _tasks(scenarios, files)
    results = {}
    with Pool(workers=workers, scheduler=scheduler, files=files) as pool:
        for task, rec in pool.map(run_task, tasks, progress="runs" if progress else None,
                                  keys=[f"study-{i}-{t.scenario.key}" for i, t in enumerate(tasks)]):
            if isinstance(rec, Exception):
                rec = _lost(task.scenario, rec)
            results[task.scenario.key] = write_run(out, rec, csv)
    return [results[sc.key] for sc in scenarios]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("files", nargs="*", help="scenario files (default: examples/scenarios/*.toml)")
    ap.add_argument("--out", default=str(ROOT / "out" / "study"))
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--scheduler", help="address of a Dask distributed scheduler (tcp://host:8786)")
    ap.add_argument("--csv", action="store_true", help="also write each run's columns as CSV")
    ap.add_argument("--no-recordings", action="store_true", help="do not stream to the Rerun sidecar")
    ap.add_argument("--no-screenshots", action="store_true", help="skip the headless viewer screenshots")
    ap.add_argument("--quiet", action="store_true")
    args = ap.parse_args(argv)
    files = [pathlib.Path(f) for f in args.files] or sorted(SCENARIOS.glob("*.toml"))
    studies, problems = [], []
    for f in files:
        try:
            studies.append(load_study(f))
        except (ValueError, KeyError) as e:
            problems.append(f"{f.name}: invalid scenario file: {e}")
    out = pathlib.Path(args.out)
    if out.exists():
        shutil.rmtree(out / "runs", ignore_errors=True)
    out.mkdir(parents=True, exist_ok=True)
    if not puma_cosim.DEFAULT_PLANT.exists():
        print("error: the FMUs are not built; run `bash fmu/build.sh`", file=sys.stderr)
        return 1
    if not COSIM.exists():
        print("error: the run metrics need target/release/puma-cosim: `cargo build --release -p puma-cosim`",
              file=sys.stderr)
        return 1
    logger = None if args.no_recordings else (str(LOGGER) if LOGGER.exists() else None)
    if not args.no_recordings and logger is None:
        problems.append("no recordings: target/release/puma-logger is not built (cargo build --release -p puma-logger)")
    scenarios = [sc for st in studies for sc in st.scenarios]
    t0 = time.perf_counter()
    try:
        records = run_all(scenarios, out, args.workers, args.scheduler, logger, progress=not args.quiet,
                          csv=args.csv)
    except (OSError, WorkerFileError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    wall = time.perf_counter() - t0
    (out / "results.json").write_text(json.dumps(records, indent=1, sort_keys=True))
    import study_report
    study_report.write(out, studies, records, problems, wall, args.workers if not args.scheduler else None,
                       screenshots=not args.no_screenshots and logger is not None)
    failed = [r for r in records if r["status"] == "failed"]
    print(f"{len(records)} runs in {wall:.1f} s: {sum(r['status'] == 'ok' for r in records)} ok, "
          f"{sum(r['status'] == 'diverged' for r in records)} diverged, {len(failed)} failed; "
          f"report: {out / 'report.md'}")
    for p in problems:
        print(f"note: {p}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
