"""The paper study: runs every scenario of examples/scenarios/*.toml through the two FMUs and
writes recordings, results, tables, plots and report.md.

    puma-study [--out out/study] [--workers N] [--scheduler ADDRESS] [--csv]
               [--recordings | --no-recordings] [--no-screenshots] [FILE.toml ...]

(or `python -m pumaftc.study`; from Python, `pumaftc.study.run`). Each scenario runs in a
worker process (all cores by default, with a progress bar), or on a Dask distributed cluster
with `--scheduler tcp://host:8786`, whose workers need only the software environment
(`pumaftc.pool` ships the package, the FMUs and the sidecar). A scenario that fails or
diverges is recorded as such and the others go on. Every run comes back to this process, which
writes its Parquet file of every output and, when the sidecar is built (`cargo build --release
-p puma-logger`), its Rerun recording (.rrd) streamed live from the FMUs' telemetry on the
worker; `--csv` adds a CSV of the same columns. Without the sidecar the study runs the same
(the telemetry changes no value) and report.md says, in place of the viewer screenshots, how
to add them; `--recordings` makes a missing sidecar an error.

The scenario files are described in `pumaftc.study.scenarios`.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import shutil
import sys
import time
from dataclasses import dataclass

import numpy as np

from .. import paths
from ..pool import Pool, Shipped, WorkerFileError
from .scenarios import Scenario, Study, load_study
from .task import Task, read_table, run_task

SCENARIOS = paths.SCENARIOS
LOGGER = paths.LOGGER
COSIM = paths.COSIM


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
        np.savetxt(
            path,
            np.column_stack([cols[n] for n in names]),
            delimiter=",",
            header=",".join(names),
            comments="",
            fmt="%.17g",
        )
        rec["csv"] = str(path.relative_to(out))
    return rec


def _files(logger: str | None, scenarios: list) -> list[pathlib.Path]:
    """What the tasks need: both FMU archives, the metrics' binary, to record the sidecar,
    and every foreign controller the scenarios run."""
    foreign = sorted({sc.controller_fmu for sc in scenarios if sc.foreign})
    return [
        paths.PLANT_FMU,
        paths.CONTROLLER_FMU,
        COSIM,
        *([pathlib.Path(logger)] if logger else []),
        *map(pathlib.Path, foreign),
    ]


def _tasks(scenarios: list, logger: str | None) -> list[Task]:
    plant, controller, cosim = (Shipped.of(f) for f in (paths.PLANT_FMU, paths.CONTROLLER_FMU, COSIM))
    log = Shipped.of(logger) if logger else None
    foreign = {f: Shipped.of(f) for f in {sc.controller_fmu for sc in scenarios if sc.foreign}}
    return [Task(sc, plant, controller, cosim, log, foreign.get(sc.controller_fmu)) for sc in scenarios]


def run_scenario(sc: Scenario, out, logger: str | None = None, csv: bool = False) -> dict:
    """One scenario in this process, its files written under `out` (for scripts and tests)."""
    with Pool(workers=1, files=_files(logger, [sc])):
        return write_run(pathlib.Path(out), run_task(_tasks([sc], logger)[0]), csv)


def _lost(sc: Scenario, error: Exception) -> dict:
    """The record of a run whose worker failed (or a task Dask gave up on)."""
    return {
        "key": sc.key,
        "study": sc.study,
        "name": sc.name,
        "scenario": sc.record(),
        "status": "failed",
        "message": f"the worker failed: {type(error).__name__}: {error}",
        "files": {},
    }


def run_all(
    scenarios: list,
    out: pathlib.Path,
    workers: int,
    scheduler: str | None,
    logger: str | None,
    progress: bool = True,
    csv: bool = False,
) -> list:
    """Runs scenarios in parallel (processes or Dask) and returns their records in input order;
    every run's files are written here, as its result arrives."""
    files = _files(logger, scenarios)
    tasks = _tasks(scenarios, logger)
    results = {}
    with Pool(workers=workers, scheduler=scheduler, files=files) as pool:
        for task, rec in pool.map(
            run_task,
            tasks,
            progress="runs" if progress else None,
            keys=[f"study-{i}-{t.scenario.key}" for i, t in enumerate(tasks)],
        ):
            if isinstance(rec, Exception):
                rec = _lost(task.scenario, rec)
            results[task.scenario.key] = write_run(out, rec, csv)
    return [results[sc.key] for sc in scenarios]


@dataclass
class StudyResult:
    """A finished study: its output folder, its scenario files, one record per run (as in
    results.json), the problems it noted and its wall time."""

    out: pathlib.Path
    studies: list[Study]
    records: list[dict]
    problems: list[str]
    wall_s: float

    @property
    def report(self) -> pathlib.Path:
        """report.md."""
        return self.out / "report.md"

    def table(self):
        """The runs as a pyarrow Table, one row per run: study, scenario, status, message,
        wall_s, its files (data, rrd, csv; relative to `out`) and its scalar metrics, the
        per-joint ones as `<metric>_1` … `<metric>_6` (`.to_pandas()` where pandas is
        installed)."""
        import pyarrow as pa

        rows = []
        for r in self.records:
            row = {
                "study": r["study"],
                "scenario": r["name"],
                "status": r["status"],
                "message": r["message"],
                "wall_s": r.get("wall_s"),
                "data": r.get("data"),
                "rrd": r.get("rrd"),
                "csv": r.get("csv"),
            }
            for k, v in (r.get("metrics") or {}).items():
                if isinstance(v, list) and all(x is None or isinstance(x, (bool, int, float)) for x in v):
                    row.update({f"{k}_{j}": x for j, x in enumerate(v, 1)})
                elif not isinstance(v, (list, dict)):
                    row[k] = v
            rows.append(row)
        names = list(dict.fromkeys(k for row in rows for k in row))
        return pa.Table.from_pylist([{k: row.get(k) for k in names} for row in rows])

    @property
    def counts(self) -> dict[str, int]:
        """Runs by status (ok, diverged, failed)."""
        return {s: sum(r["status"] == s for r in self.records) for s in ("ok", "diverged", "failed")}


def run(
    files=None,
    *,
    out=None,
    workers: int | None = None,
    scheduler: str | None = None,
    csv: bool = False,
    recordings: bool | None = None,
    screenshots: bool = True,
    progress: bool = False,
) -> StudyResult:
    """Runs the study and writes its output folder (default out/study): every scenario of
    `files` (scenario files; default every examples/scenarios/*.toml) on `workers` local
    processes (default: all cores) or on the Dask cluster at `scheduler`, then results.json
    and report.md (with viewer screenshots of the recordings unless `screenshots` is false).

    `recordings`: None (default) records every run through the sidecar when it is built
    (target/release/puma-logger) and runs without it otherwise; True needs it (paths.NotBuilt
    if it is missing); False never records. The runs' values are the same either way.

    A scenario file that does not parse is a problem of the result, not an error; missing
    builds raise paths.NotBuilt (a FileNotFoundError), a worker holding other files WorkerFileError.
    """
    files = [pathlib.Path(f) for f in files] if files else sorted(SCENARIOS.glob("*.toml"))
    workers = workers or os.cpu_count() or 1
    studies, problems = [], []
    for f in files:
        try:
            studies.append(load_study(f))
        except (ValueError, KeyError) as e:
            problems.append(f"{f.name}: invalid scenario file: {e}")
    out = pathlib.Path(out) if out is not None else paths.OUT / "study"
    if out.exists():
        shutil.rmtree(out / "runs", ignore_errors=True)
    out.mkdir(parents=True, exist_ok=True)
    if not paths.PLANT_FMU.exists():
        raise paths.NotBuilt("the FMUs are not built; run `bash fmu/build.sh`")
    if not COSIM.exists():
        raise paths.NotBuilt("the run metrics need target/release/puma-cosim: `cargo build --release -p puma-cosim`")
    if recordings and not LOGGER.exists():
        raise paths.NotBuilt(
            f"the recordings need the sidecar {LOGGER}: `bash examples/run_study.sh --recordings` "
            "(or `cargo build --release -p puma-logger`) builds it"
        )
    logger = str(LOGGER) if recordings is not False and LOGGER.exists() else None
    scenarios = [sc for st in studies for sc in st.scenarios]
    t0 = time.perf_counter()
    records = run_all(scenarios, out, workers, scheduler, logger, progress=progress, csv=csv)
    wall = time.perf_counter() - t0
    (out / "results.json").write_text(json.dumps(records, indent=1, sort_keys=True))
    from . import report

    report.write(
        out,
        studies,
        records,
        problems,
        wall,
        workers if not scheduler else None,
        recorded=logger is not None,
        screenshots=screenshots,
    )
    return StudyResult(out, studies, records, problems, wall)


def main(argv=None) -> int:
    """The command line (`puma-study`): runs the study; 1 if it cannot run."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("files", nargs="*", help="scenario files (default: examples/scenarios/*.toml)")
    ap.add_argument("--out", default=str(paths.OUT / "study"))
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--scheduler", help="address of a Dask distributed scheduler (tcp://host:8786)")
    ap.add_argument("--csv", action="store_true", help="also write each run's columns as CSV")
    rec = ap.add_mutually_exclusive_group()
    rec.add_argument(
        "--recordings",
        action="store_const",
        const=True,
        dest="recordings",
        help="record every run through the Rerun sidecar; an error if it is not built "
        "(default: record when target/release/puma-logger is built)",
    )
    rec.add_argument(
        "--no-recordings", action="store_const", const=False, dest="recordings", help="do not stream to the sidecar"
    )
    ap.add_argument("--no-screenshots", action="store_true", help="skip the headless viewer screenshots")
    ap.add_argument("--quiet", action="store_true")
    args = ap.parse_args(argv)
    try:
        result = run(
            args.files,
            out=args.out,
            workers=args.workers,
            scheduler=args.scheduler,
            csv=args.csv,
            recordings=args.recordings,
            screenshots=not args.no_screenshots,
            progress=not args.quiet,
        )
    except (OSError, WorkerFileError) as e:  # NotBuilt included
        print(f"error: {e}", file=sys.stderr)
        return 1
    n = result.counts
    print(
        f"{len(result.records)} runs in {result.wall_s:.1f} s: {n['ok']} ok, {n['diverged']} diverged, "
        f"{n['failed']} failed; report: {result.report}"
    )
    for p in result.problems:
        print(f"note: {p}", file=sys.stderr)
    return 0
