"""The same closed loop through every master: fmpy (pumaftc.masters.cosim), the Rust master
on the `fmi` crate (`puma-cosim fmu`) and the core's own closed loop without FMUs
(`puma-cosim native`, i.e. puma::closed_loop::run) agree to 1e-9."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

from pumaftc import paths
from pumaftc.masters import cosim as fmpy_master
from tests.support.build import ROOT, cargo_build

COSIM = paths.COSIM
COMPARED = [f"plant.{x}[{i}]" for x in ("q", "qd") for i in range(1, 7)] + [f"controller.tau[{i}]" for i in range(1, 7)]


@pytest.fixture(scope="session")
def cosim(fmus):
    cargo_build("puma-cosim")
    return COSIM


def _rust(cosim, mode: str, plant: dict, ctrl: dict, tmp_path, t_end=6.0) -> dict:
    out = tmp_path / f"{mode}.csv"
    cmd = [str(cosim), mode, "--t-end", str(t_end), "--step", "0.001", "--csv", str(out)]
    if plant:
        cmd += ["--set-plant", *[f"{k}={v}" for k, v in plant.items()]]
    if ctrl:
        cmd += ["--set-controller", *[f"{k}={v}" for k, v in ctrl.items()]]
    subprocess.run(cmd, check=True, cwd=ROOT, capture_output=True)
    data = np.genfromtxt(out, delimiter=",", names=True, deletechars="")
    return {n: data[n] for n in data.dtype.names}


CASES = [(m, f) for m in ("pid", "pole_placement", "hybrid") for f in ("constant", "sine", "exponential")]


@pytest.mark.parametrize("mode,fault", CASES, ids=[f"{m}-{f}" for m, f in CASES])
def test_fmpy_run_equals_the_core_closed_loop(cosim, tmp_path, mode, fault):
    plant, ctrl = {"fault.kind": fault}, {"mode": mode, "preset": "tuned"}
    r = fmpy_master.simulate(plant, ctrl, t_end=6.0, step=1e-3)
    native = _rust(cosim, "native", plant, ctrl, tmp_path)
    assert np.allclose(native["time"], r.time, atol=1e-12, rtol=0)
    worst = max(np.abs(native[c] - r[c]).max() for c in COMPARED)
    assert worst <= 1e-9, worst
    assert np.abs(r.joints("controller.e")[-1]).max() < 0.01


@pytest.mark.parametrize("mode", ["pid", "hybrid"])
def test_rust_master_run_equals_the_fmpy_run(cosim, tmp_path, mode):
    plant, ctrl = {"fault.kind": "constant"}, {"mode": mode, "preset": "tuned"}
    r = fmpy_master.simulate(plant, ctrl, t_end=6.0, step=1e-3)
    rust = _rust(cosim, "fmu", plant, ctrl, tmp_path)
    worst = max(np.abs(rust[c] - r[c]).max() for c in COMPARED)
    assert worst <= 1e-9, worst


def test_the_fmpy_master_unpacks_each_archive_once_and_leaves_nothing_behind(fmus, tmp_path, monkeypatch):
    """fmpy's extract() unpacks an archive into a new temporary folder: the master keeps one
    copy per archive and process for the next runs (a campaign's fmpy checks load both FMUs
    for every run; without reuse and removal they left 3.5 MB per FMU and run), takes a new
    one when the archive changes, and removes its copies on `release_archives()`, after a
    refused parameter too."""
    import tempfile

    scratch = tmp_path / "scratch"
    scratch.mkdir()
    fmpy_master.release_archives()
    monkeypatch.setattr(tempfile, "tempdir", str(scratch))
    for _ in range(3):
        r = fmpy_master.simulate({}, {"mode": "pid"}, t_end=0.01, step=1e-3)
        assert r.status == "ok" and len(r.time) == 11
    assert len(list(scratch.iterdir())) == 2  # one per FMU, reused
    with pytest.raises(fmpy_master.CosimError):
        fmpy_master.simulate({"payload": -1.0}, {}, t_end=0.01, step=1e-3)
    assert len(list(scratch.iterdir())) == 2
    # A rebuilt archive (here: a copy whose time stamp moves) is unpacked again, the old copy goes.
    plant = tmp_path / "PumaPlant.fmu"
    shutil.copy(fmus[0], plant)
    fmpy_master.simulate({}, {}, t_end=0.01, step=1e-3, plant_fmu=plant)
    before = set(scratch.iterdir())
    os.utime(plant, ns=(0, plant.stat().st_mtime_ns + 10**9))
    fmpy_master.simulate({}, {}, t_end=0.01, step=1e-3, plant_fmu=plant)
    after = set(scratch.iterdir())
    assert len(before) == len(after) == 3 and before != after
    fmpy_master.release_archives()
    assert list(scratch.iterdir()) == []


def _run_in_worker(scratch: str) -> str:
    import tempfile

    tempfile.tempdir = scratch
    return fmpy_master.simulate({}, {}, t_end=0.01, step=1e-3).status


def test_processes_remove_their_unpacked_archives_when_they_end(fmus, tmp_path):
    """A process that ran the fmpy master leaves no unpacked archive: a script (atexit) and a
    worker of a process pool such as the campaign's (multiprocessing's finalizers)."""
    import concurrent.futures as cf
    import multiprocessing

    scratch = tmp_path / "scratch"
    scratch.mkdir()
    script = "from pumaftc.masters import cosim; print(cosim.simulate({}, {}, t_end=0.01, step=1e-3).status)"
    env = {**os.environ, "TMPDIR": str(scratch)}
    out = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "ok"
    assert list(scratch.iterdir()) == []
    with cf.ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
        assert pool.submit(_run_in_worker, str(scratch)).result() == "ok"
        assert len(list(scratch.iterdir())) == 2  # kept while the worker lives
    assert list(scratch.iterdir()) == []


def test_recording_fewer_outputs_leaves_the_run_unchanged(fmus):
    """`outputs=` (the campaign's fmpy check records only what the metrics read): the same
    run, its kept columns identical bit for bit to the run recording everything."""
    plant, ctrl = {"fault.kind": "constant"}, {"mode": "hybrid", "preset": "tuned"}
    kept = {"plant.q", "plant.saturated", "controller.tau"}
    full = fmpy_master.simulate(plant, ctrl, t_end=2.0, step=1e-3)
    few = fmpy_master.simulate(plant, ctrl, t_end=2.0, step=1e-3, outputs=kept)
    assert {c.split("[")[0] for c in few.columns} == kept
    assert np.array_equal(few.time, full.time)
    for c in few.columns:
        assert np.array_equal(few[c], full[c]), c


def test_the_plain_fmpy_master_refuses_an_fmi3_archive_by_name(fmus):
    """`simulate` couples two FMI 2.0 archives by PumaController's names: an FMI 3.0
    controller is refused with a message that says what to use instead."""
    fmi3_controller = paths.FMU_DIR / "fmi3" / "PumaController.fmu"
    assert fmi3_controller.exists()
    with pytest.raises(fmpy_master.CosimError, match="simulate_wired"):
        fmpy_master.simulate({}, {}, t_end=0.01, step=1e-3, controller_fmu=fmi3_controller)
