"""The campaign: the envelope against the brute-force grid, resuming after SIGKILL, Monte Carlo
reproducible for a seed, the fmpy check, Dask, the recordings of the headline cells, the API's
tables."""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time

import numpy as np
import pyarrow.parquet as pq
import pytest

from pumaftc import campaign
from pumaftc.campaign import data as campaign_data
from pumaftc.campaign import search as campaign_search
from tests.support.build import ROOT

# Three cells, a coarse resolution (the grid has 104, 29 and 15 points per cell).
THREE = """
[campaign]
name = "three"
mode = "{mode}"
check_fraction = {check}

[fixed]
"controller.preset" = "tuned"

[axes.cell]
pid_j2 = {{ "controller.mode" = "pid", "plant.fault.joint" = 2, "plant.fault.kind" = "constant" }}
hybrid_j5 = {{ "controller.mode" = "hybrid", "plant.fault.joint" = 5, "plant.fault.kind" = "sine" }}
pp_j6 = {{ "controller.mode" = "pole_placement", "plant.fault.joint" = 6, "plant.fault.kind" = "exponential" }}

[search]
resolution = 2.0
probe = 4
"""

# Runs of 3 s with the fault window early (0.3-0.6 s): the recovery criterion (2 s after
# the window) still fits, at half the cost of the paper's 6 s.
SMALL = """
[campaign]
name = "small"
check_fraction = 0.2
batch = 4
t_end = 3.0

[fixed]
"controller.preset" = "tuned"
"plant.fault.kind" = "constant"
"plant.fault.t_on" = 0.3
"plant.fault.t_off" = 0.6

[axes]
"controller.mode" = ["pid", "hybrid"]
"plant.fault.joint" = [2, 5, 6]
"plant.fault.sign" = [1, -1]

[search]
resolution = 1.0

[report]
headline = { "plant.fault.sign" = 1 }
"""

MC = """
[campaign]
name = "mc"
mode = "monte_carlo"
seed = {seed}
check_fraction = 0.05

[fixed]
"controller.preset" = "tuned"

[axes]
"controller.mode" = ["pid", "hybrid"]

[monte_carlo]
runs = 24

[monte_carlo.sample]
"plant.fault.joint" = [1, 2, 3, 4, 5, 6]
"plant.fault.kind" = ["constant", "sine"]
"plant.fault.sign" = [1, -1]
"plant.fault.amplitude" = {{ min = 0.0, max = 0.6, scale = "tau_max" }}
"plant.fault.t_on" = {{ min = 0.5, max = 3.0 }}
"plant.fault.duration" = {{ min = 0.1, max = 1.0 }}
"""


def _main(tmp_path, text: str, *extra) -> int:
    f = tmp_path / "c.toml"
    f.write_text(text)
    return campaign.main([str(f), "--out", str(tmp_path / "out"), "--quiet", "--no-recordings", *extra])


def _table(folder) -> list[dict]:
    """A dataset, sorted by key, without the timing columns."""
    t = campaign_data.read(folder)
    rows = sorted(t.to_pylist(), key=lambda r: r["key"])
    return [{k: v for k, v in r.items() if k not in campaign_data.TIMING} for r in rows]


# ------------------------------------------------------------------------------------------


def test_the_search_finds_the_grids_boundary_with_a_fifth_of_its_runs(built, tmp_path):
    found = {}
    for mode in ("grid", "envelope"):
        out = tmp_path / mode
        f = tmp_path / f"{mode}.toml"
        f.write_text(THREE.format(mode=mode, check=0.0))
        assert campaign.main([str(f), "--out", str(out), "--quiet", "--no-recordings"]) == 0
        rows = campaign_data.read(out / "three" / "dataset").to_pylist()
        found[mode] = [r for r in rows if r["purpose"] != "baseline"]  # each cell's fault-free run aside
    # The grid's boundary: per cell, the smallest amplitude that fails.
    for cell in ("pid_j2", "hybrid_j5", "pp_j6"):
        grid = sorted(
            (r["plant.fault.amplitude"], r["tolerated"]) for r in found["grid"] if r["cell"].startswith(f"cell={cell}")
        )
        env = [r for r in found["envelope"] if r["cell"].startswith(f"cell={cell}")]
        assert grid and env
        first_fail = next((a for a, ok in grid if not ok), None)
        oks = [ok for _, ok in grid]
        assert oks == sorted(oks, reverse=True), f"{cell}: the grid itself is not monotone: {grid}"
        env_fail = min((r["plant.fault.amplitude"] for r in env if not r["tolerated"]), default=None)
        assert env_fail == first_fail, (cell, env_fail, first_fail)
    assert len(found["envelope"]) <= len(found["grid"]) / 5, (len(found["envelope"]), len(found["grid"]))


def test_a_campaign_killed_at_a_random_point_resumes_to_the_same_dataset(built, tmp_path):
    whole = tmp_path / "whole"
    f = tmp_path / "small.toml"
    f.write_text(SMALL)
    env = {**os.environ, "PYTHONPATH": ""}
    args = [
        sys.executable,
        "-m",
        "pumaftc.campaign",
        str(f),
        "--quiet",
        "--no-recordings",
        "--no-report",
        "--workers",
        "2",
    ]
    subprocess.run(args + ["--out", str(whole)], check=True, env=env, timeout=600)
    killed = tmp_path / "killed"
    rng = random.Random(int(time.time()))
    parts = 0
    for _attempt in range(3):  # kill at a random moment after the first results are stored
        proc = subprocess.Popen(args + ["--out", str(killed)], env=env, start_new_session=True)
        deadline = time.monotonic() + 120
        wait_parts = rng.randint(1, 6)
        while time.monotonic() < deadline and proc.poll() is None:
            parts = len(list((killed / "small" / "dataset").glob("part-*.parquet")))
            if parts >= wait_parts:
                break
            time.sleep(0.02)
        time.sleep(rng.uniform(0.0, 0.3))
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    assert parts > 0
    stored_before = len(_table(killed / "small" / "dataset"))
    done = subprocess.run(args + ["--out", str(killed)], env=env, timeout=600, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert f"{stored_before} from the dataset" in done.stdout or stored_before == 0, done.stdout
    a, b = _table(whole / "small" / "dataset"), _table(killed / "small" / "dataset")
    assert len(a) == len(b) and a == b
    assert len({r["key"] for r in b}) == len(b)  # nothing twice
    for part in (killed / "small" / "dataset").iterdir():  # nothing half-written
        assert part.name.startswith("part-") and part.suffix == ".parquet", part
        pq.read_table(part)


def test_monte_carlo_is_the_same_for_a_seed_and_reports_wilson_intervals(built, tmp_path):
    tables = []
    for k, seed in enumerate((7, 7, 8)):
        out = tmp_path / f"mc{k}"
        f = tmp_path / f"mc{k}.toml"
        f.write_text(MC.format(seed=seed))
        assert campaign.main([str(f), "--out", str(out), "--quiet"]) == 0
        tables.append(_table(out / "mc" / "dataset"))
    assert tables[0] == tables[1]
    assert tables[0] != tables[2]
    report = (tmp_path / "mc0" / "mc" / "report.md").read_text()
    rows = [r for r in tables[0] if r["purpose"] == "monte_carlo"]
    for law in ("pid", "hybrid"):
        mine = [r for r in rows if r["controller.mode"] == law]
        n, passed = len(mine), sum(bool(r["tolerated"]) for r in mine)
        lo, hi = campaign_search.wilson(passed, n)
        assert n == 24 and f"| {passed} | {passed / n:.3f} | [{lo:.3f}, {hi:.3f}] |" in report


def test_wilson_interval_against_a_hand_computation():
    # 8 of 10, z = 1.96: centre (0.8 + 0.19208) / 1.38416, half-width 1.96·sqrt(0.016 + 0.0096040)/1.38416.
    lo, hi = campaign_search.wilson(8, 10)
    z = 1.959963984540054
    centre = (0.8 + z * z / 20) / (1 + z * z / 10)
    half = z * np.sqrt(0.8 * 0.2 / 10 + z * z / 400) / (1 + z * z / 10)
    assert (lo, hi) == pytest.approx((centre - half, centre + half), abs=1e-15)
    assert campaign_search.wilson(0, 5)[0] == 0.0 and campaign_search.wilson(5, 5)[1] == 1.0


def test_the_fmpy_sample_agrees_to_1e9_and_dask_gives_the_same_dataset(built, tmp_path):
    from dask.distributed import LocalCluster

    f = tmp_path / "small.toml"
    f.write_text(SMALL.replace("check_fraction = 0.2", "check_fraction = 0.25"))
    local = tmp_path / "local"
    assert campaign.main([str(f), "--out", str(local), "--quiet", "--no-recordings"]) == 0
    rows = _table(local / "small" / "dataset")
    checks = [r for r in rows if r["purpose"] == "check"]
    assert checks, "the sample is never empty"
    by_key = {r["key"]: r for r in rows}
    for chk in checks:
        ref = by_key[chk["checks"]]
        assert ref["backend"] == "fmu" and chk["backend"] == "fmpy"
        assert campaign.metric_difference(ref, chk) <= 1e-9 and ref["verdict"] == chk["verdict"]
    report = (local / "small" / "report.md").read_text()
    assert f"fmpy check: {len(checks)} of" in report
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        dask = tmp_path / "dask"
        assert (
            campaign.main(
                [str(f), "--out", str(dask), "--quiet", "--no-recordings", "--scheduler", cluster.scheduler_address]
            )
            == 0
        )
    assert _table(dask / "small" / "dataset") == rows


def test_the_headline_cells_get_a_recording_of_the_run_past_the_boundary(built, tmp_path):
    f = tmp_path / "small.toml"
    f.write_text(SMALL.replace('[axes]\n"controller.mode" = ["pid", "hybrid"]', '[axes]\n"controller.mode" = ["pid"]'))
    out = tmp_path / "out"
    assert campaign.main([str(f), "--out", str(out), "--quiet"]) == 0
    recs = sorted((out / "small" / "recordings").glob("*.rrd"))
    assert len(recs) == 3  # sign +1: joints 2, 5, 6
    report = (out / "small" / "report.md").read_text()
    for r in recs:
        assert f"(recordings/{r.name})" in report
    verify = subprocess.run(
        [str(ROOT / ".venv" / "bin" / "rerun"), "rrd", "verify", *map(str, recs)], capture_output=True, text=True
    )
    assert verify.returncode == 0, verify.stderr


def test_the_api_returns_every_cell_as_its_dataset_and_report_have_it(built, tmp_path):
    """`campaign.run` from Python: the cells table says, per cell, what the dataset's runs
    say (the critical value is the smallest failing amplitude the search ran, the last
    tolerated one the largest passing one below it), and the command line on the same folder
    finds every run in the dataset."""
    f = tmp_path / "three.toml"
    f.write_text(THREE.format(mode="envelope", check=0.0))
    result = campaign.run(f, out=tmp_path / "out", workers=2, recordings=False)
    assert result.folder == tmp_path / "out" / "three" and result.report.exists()
    assert result.cells.column_names[:2] == ["cell", "axis.cell"]
    runs = result.runs.to_pylist()
    assert len(runs) == result.summary["runs"] == result.summary["ran"] > 0
    cells = result.cells.to_pylist()
    assert sorted(c["axis.cell"] for c in cells) == ["hybrid_j5", "pid_j2", "pp_j6"]
    for c in cells:
        mine = [
            (r["plant.fault.amplitude"], r["tolerated"])
            for r in runs
            if r["cell"] == c["cell"] and r["purpose"] != "baseline"
        ]
        assert c["baseline_verdict"] == "tolerated"
        failing = [a for a, ok in mine if not ok]
        assert c["status"] == "boundary" and c["axis"] == "plant.fault.amplitude" and c["runs"] == len(mine)
        assert c["critical"] == min(failing)
        assert c["last_tolerated"] == max(a for a, ok in mine if ok and a < c["critical"])
    assert campaign.main([str(f), "--out", str(tmp_path / "out"), "--quiet", "--no-recordings"]) == 0
    again = campaign.run(f, out=tmp_path / "out", workers=1, recordings=False, report=False)
    assert again.summary["ran"] == 0 and again.summary["cached"] == len(runs)
    assert again.cells.to_pylist() == cells


def test_a_master_built_without_its_fmi_feature_is_refused_before_any_run(fmus, tmp_path, monkeypatch):
    """The main job builds `puma-cosim` without its co-simulation master (only the metrics the
    study needs): the campaign says so and how to build it, before any run. The real binary
    (built with the feature) is accepted; the stand-in refuses `batch` as that build does."""
    from pumaftc import paths
    from pumaftc.masters import rust

    assert rust.has_master(paths.COSIM)
    lite = tmp_path / "puma-cosim"
    lite.write_text("#!/bin/sh\necho 'error: `puma-cosim batch` is not in this build' >&2\nexit 1\n")
    lite.chmod(0o755)
    monkeypatch.setattr(paths, "COSIM", lite)
    assert not rust.has_master(lite)
    f = tmp_path / "c.toml"
    f.write_text(SMALL)
    with pytest.raises(paths.NotBuilt, match=r"cargo build --release -p puma-cosim"):
        campaign.run(f, out=tmp_path / "out", workers=1, recordings=False)
    assert not (tmp_path / "out").exists()
