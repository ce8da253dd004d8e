#!/usr/bin/env python3
"""The paper study: runs every scenario of examples/scenarios/*.toml through the two FMUs and
writes recordings, results, tables, plots and report.md.

    python examples/study.py [--out out/study] [--workers N] [--scheduler ADDRESS] [FILE.toml ...]

Each scenario runs in a worker process (all cores by default, with a progress bar), or on a
Dask distributed cluster with `--scheduler tcp://host:8786`. A scenario that fails or
diverges is recorded as such and the others go on. Every run leaves its result CSV and, when
the sidecar is built (`cargo build --release -p puma-logger`), its Rerun recording (.rrd)
streamed live from the FMUs' telemetry.

Scenario files (TOML): a [study] table (name, title, kind = "closed_loop" | "plant_only",
figures), [defaults] (t_end, step, plant = {...}, controller = {...}), then either
[[scenario]] entries (name, plant, controller overrides) or a [matrix] of parameter lists
("controller.mode" = ["pid", ...], "plant.fault.kind" = [...]) expanded to their product,
with optional [matrix_values."<key>"] extra parameters per value.
"""
from __future__ import annotations

import argparse
import concurrent.futures as cf
import itertools
import json
import os
import pathlib
import shutil
import subprocess
import sys
import time
import tomllib
from dataclasses import asdict, dataclass, field

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

import puma_cosim  # noqa: E402

SCENARIOS = HERE / "scenarios"
LOGGER = ROOT / "target" / "release" / "puma-logger"
Q_MAX = np.array([5.585, 4.363, 4.712, 5.236, 3.491, 9.285])
DIVERGED_RAD = 0.5  # |e| beyond this on any joint counts as divergence
RECOVERED_RAD = 0.005  # |e| of the faulty joint below this for good counts as recovered


@dataclass
class Scenario:
    """One run: which FMUs run, with which parameters, for how long."""

    study: str
    name: str
    kind: str = "closed_loop"
    t_end: float = 6.0
    step: float = 1e-3
    plant: dict = field(default_factory=dict)
    controller: dict = field(default_factory=dict)

    @property
    def key(self) -> str:
        return f"{self.study}/{self.name}"


@dataclass
class Study:
    name: str
    title: str
    kind: str
    figures: list
    scenarios: list
    source: str


def _merge(*dicts):
    out = {}
    for d in dicts:
        out.update(d or {})
    return out


def load_study(path: pathlib.Path) -> Study:
    """Reads one scenario file; raises ValueError with the file name on a malformed one."""
    try:
        spec = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as e:
        raise ValueError(f"{path}: {e}") from e
    st = spec.get("study", {})
    name = st.get("name") or path.stem
    kind = st.get("kind", "closed_loop")
    d = spec.get("defaults", {})
    base = dict(study=name, kind=kind, t_end=float(d.get("t_end", 6.0)), step=float(d.get("step", 1e-3)))
    scenarios = []
    for s in spec.get("scenario", []):
        scenarios.append(Scenario(name=s["name"], plant=_merge(d.get("plant"), s.get("plant")),
                                  controller=_merge(d.get("controller"), s.get("controller")),
                                  **{**base, **{k: s[k] for k in ("t_end", "step") if k in s}}))
    matrix = spec.get("matrix", {})
    extra = spec.get("matrix_values", {})
    if matrix:
        keys = list(matrix)
        for values in itertools.product(*(matrix[k] for k in keys)):
            plant, ctrl = dict(d.get("plant", {})), dict(d.get("controller", {}))
            parts = []
            for k, v in zip(keys, values):
                target, var = k.split(".", 1)
                if target not in ("plant", "controller"):
                    raise ValueError(f"{path}: matrix key {k!r} must start with plant. or controller.")
                (plant if target == "plant" else ctrl)[var] = v
                parts.append(f"{var.split('.')[-1]}={v}")
                more = extra.get(k, {}).get(str(v), {})
                plant.update(more.get("plant", {}))
                ctrl.update(more.get("controller", {}))
            scenarios.append(Scenario(name=",".join(parts), plant=plant, controller=ctrl, **base))
    if not scenarios:
        raise ValueError(f"{path}: no [[scenario]] and no [matrix]")
    return Study(name, st.get("title", name), kind, st.get("figures", []), scenarios, path.name)


# --------------------------------------------------------------------------------------
# One run (in a worker process)

def _run_plant_only(sc: Scenario, params: dict) -> puma_cosim.Result:
    """The plant alone with tau = 0, through fmpy, recording every plant output."""
    from fmpy import simulate_fmu
    out = simulate_fmu(str(puma_cosim.DEFAULT_PLANT), start_time=0.0, stop_time=sc.t_end, step_size=sc.step,
                       output_interval=sc.step, start_values=params)
    cols = {f"plant.{n}": np.asarray(out[n], dtype=float) for n in out.dtype.names if n != "time"}
    return puma_cosim.Result(np.asarray(out["time"], float), cols)


def metrics(sc: Scenario, r: puma_cosim.Result) -> dict:
    """The table values of a run (deterministic functions of the result)."""
    t = r.time
    m = {"t_end": float(t[-1])}
    if sc.kind == "plant_only":
        q = r.joints("plant.q")
        m["q_end"] = q[-1].tolist()
        m["at_stop"] = [bool(r[f"plant.at_position_limit[{i}]"][-1]) for i in range(1, 7)]
        return m
    e = r.joints("controller.e")
    tau = r.joints("controller.tau")
    dt = np.diff(t, prepend=t[0])
    m["max_e"] = np.abs(e).max(axis=0).tolist()
    m["rms_e"] = np.sqrt((e ** 2).mean(axis=0)).tolist()
    m["e_end"] = np.abs(e[-1]).tolist()
    m["peak_tau"] = np.abs(tau).max(axis=0).tolist()
    sat = np.column_stack([r[f"plant.saturated[{i}]"] for i in range(1, 7)]) > 0.5
    m["t_saturated"] = (sat * dt[:, None]).sum(axis=0).tolist()  # per joint
    m["t_any_saturated"] = float((sat.any(axis=1) * dt).sum())
    bad = np.where(~np.isfinite(e).all(axis=1) | (np.abs(e) > DIVERGED_RAD).any(axis=1))[0]
    m["divergence_time"] = float(t[bad[0]]) if len(bad) else None
    j = int(sc.plant.get("fault.joint", 2)) - 1
    t_off = float(sc.plant.get("fault.t_off", 2.5))
    kind = sc.plant.get("fault.kind", "none")
    if kind in ("none", 1):
        m["recovery_time"] = None
    else:
        m["recovered"] = True
        after = t >= t_off
        above = after & (np.abs(e[:, j]) >= RECOVERED_RAD)
        if not above.any():
            m["recovery_time"] = 0.0
        elif above[-1]:
            m["recovery_time"], m["recovered"] = None, False
        else:
            m["recovery_time"] = float(t[np.where(above)[0][-1]] - t_off)
    m["fault_joint"] = j + 1
    m["poles_open"] = [[r[f"controller.pole_open_re[{k}]"][0], r[f"controller.pole_open_im[{k}]"][0]] for k in range(1, 13)]
    m["poles_closed"] = [[r[f"controller.pole_closed_re[{k}]"][0], r[f"controller.pole_closed_im[{k}]"][0]]
                         for k in range(1, 13)]
    return m


def run_scenario(sc: Scenario, out: str, logger: str | None) -> dict:
    """Runs one scenario, writes its CSV (and .rrd), returns status + metrics. Never raises."""
    out = pathlib.Path(out)
    folder = out / "runs" / sc.study
    folder.mkdir(parents=True, exist_ok=True)
    stem = sc.name.replace("/", "_")

    def file(ext: str) -> pathlib.Path:
        # Not Path.with_suffix: scenario names hold dots ("sample_period=0.005").
        return folder / f"{stem}{ext}"

    record = {"key": sc.key, "study": sc.study, "name": sc.name, "scenario": asdict(sc), "status": "ok",
              "message": "", "csv": None, "rrd": None}
    sidecar = None
    t0 = time.perf_counter()
    try:
        plant, ctrl = dict(sc.plant), dict(sc.controller)
        if logger:
            sidecar, addr = _start_sidecar(logger, file(".rrd"), sc.key)
            plant["telemetry"] = ctrl["telemetry"] = addr
        if sc.kind == "plant_only":
            r = _run_plant_only(sc, plant)
        else:
            r = puma_cosim.simulate(plant, ctrl, t_end=sc.t_end, step=sc.step)
        record["status"], record["message"] = r.status, r.message
        r.to_csv(file(".csv"))
        record["csv"] = str(file(".csv").relative_to(out))
        # The same columns for fast loading by the report.
        np.savez(file(".npz"), time=r.time, **r.columns)
        record["npz"] = str(file(".npz").relative_to(out))
        record["metrics"] = metrics(sc, r)
        if record["status"] == "ok" and record["metrics"].get("divergence_time") is not None:
            record["status"] = "diverged"
            record["message"] = f"|e| > {DIVERGED_RAD} rad from t = {record['metrics']['divergence_time']:.3f} s"
    except Exception as e:  # a failing scenario is a result, not the end of the study
        record["status"], record["message"] = "failed", f"{type(e).__name__}: {e}"
    finally:
        if sidecar is not None:
            try:
                sidecar.wait(timeout=60)
            except subprocess.TimeoutExpired:
                sidecar.terminate()
                sidecar.wait(timeout=30)
            if file(".rrd").exists():
                record["rrd"] = str(file(".rrd").relative_to(out))
    record["wall_s"] = time.perf_counter() - t0
    return record


def _start_sidecar(logger: str, rrd: pathlib.Path, run: str, timeout: float = 30.0):
    """Starts `puma-logger serve` on a free port (port 0) and returns (process, address).

    The address is read from the sidecar's own "listening on" line: probing the port with a
    connection would count as a producer, and the sidecar ends when its producers have gone."""
    import threading

    proc = subprocess.Popen([logger, "serve", "--listen", "127.0.0.1:0", "--save", str(rrd), "--run", run],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    found: list[str] = []
    lines: list[str] = []
    ready = threading.Event()

    def drain():
        for line in proc.stderr:
            lines.append(line)
            if not found and "listening on " in line:
                found.append(line.split("listening on ", 1)[1].split(",")[0].strip())
                ready.set()
        ready.set()

    threading.Thread(target=drain, daemon=True).start()
    if not ready.wait(timeout) or not found:
        proc.kill()
        raise RuntimeError(f"puma-logger did not start: {''.join(lines)[-500:]}")
    return proc, found[0]


# --------------------------------------------------------------------------------------
# Orchestration

def _result(future, sc: Scenario) -> dict:
    """A finished run's record; a worker that died (or a lost Dask task) is a failed run."""
    try:
        return future.result()
    except Exception as e:  # noqa: BLE001 - the study goes on
        return {"key": sc.key, "study": sc.study, "name": sc.name, "scenario": asdict(sc), "status": "failed",
                "csv": None, "rrd": None, "message": f"the worker failed: {type(e).__name__}: {e}"}


def run_all(scenarios: list, out: pathlib.Path, workers: int, scheduler: str | None, logger: str | None,
            progress: bool = True) -> list:
    """Runs scenarios in parallel (processes or Dask) and returns their records in input order."""
    from tqdm import tqdm
    results = {}
    bar = tqdm(total=len(scenarios), desc="scenarios", unit="run", disable=not progress)
    if scheduler:
        from dask.distributed import Client, as_completed
        with Client(scheduler) as client:
            futures = {client.submit(run_scenario, sc, str(out), logger, pure=False): sc for sc in scenarios}
            for f in as_completed(futures):
                results[futures[f].key] = _result(f, futures[f])
                bar.update()
    elif workers <= 1:
        for sc in scenarios:
            results[sc.key] = run_scenario(sc, str(out), logger)
            bar.update()
    else:
        with cf.ProcessPoolExecutor(max_workers=workers) as pool:
            futures = {pool.submit(run_scenario, sc, str(out), logger): sc for sc in scenarios}
            for f in cf.as_completed(futures):
                results[futures[f].key] = _result(f, futures[f])
                bar.update()
    bar.close()
    return [results[sc.key] for sc in scenarios]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("files", nargs="*", help="scenario files (default: examples/scenarios/*.toml)")
    ap.add_argument("--out", default=str(ROOT / "out" / "study"))
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--scheduler", help="address of a Dask distributed scheduler")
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
    logger = None if args.no_recordings else (str(LOGGER) if LOGGER.exists() else None)
    if not args.no_recordings and logger is None:
        problems.append("no recordings: target/release/puma-logger is not built (cargo build --release -p puma-logger)")
    scenarios = [sc for st in studies for sc in st.scenarios]
    t0 = time.perf_counter()
    records = run_all(scenarios, out, args.workers, args.scheduler, logger, progress=not args.quiet)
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
