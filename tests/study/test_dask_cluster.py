"""The study on a real Dask cluster whose workers share nothing with the client but the
software environment: a `dask scheduler` and a `dask worker` started as processes from an
empty directory, the worker in its own mount namespace where the checkout's target/, out/ and
examples/ (the package's sources) are hidden behind empty tmpfs mounts: it sees the Python
environment and nothing of the run's data, and it imports the package from the zip the client
uploads. Also: the local pool and Dask survive a worker that dies mid-task, and a worker
holding another FMU build is refused."""

from __future__ import annotations

import json
import os
import pathlib
import re
import signal
import tempfile
import threading
import time

import pytest

from pumaftc import pool as puma_pool
from pumaftc import study
from pumaftc.study import report as study_report
from tests.support.build import ROOT

VENV = ROOT / ".venv" / "bin"
# Scenario files of the comparison with the local pool: the plant alone, a closed loop with
# a fault, and sampled controllers (13 runs).
FILES = [ROOT / "examples" / "scenarios" / f for f in ("01_fall.toml", "03_pid_fault1.toml", "08_sampling.toml")]

MANY = """
[study]
name = "many"
title = "twelve short runs"

[defaults]
t_end = 2.0
step = 0.001
plant = { "fault.kind" = "constant", "fault.t_on" = 0.5, "fault.t_off" = 1.0 }
controller = { preset = "tuned" }

[matrix]
"controller.mode" = ["pid", "pole_placement", "hybrid"]
"plant.fault.amplitude" = [10.0, 20.0, 30.0, 40.0]
"""


def _wait_for(predicate, timeout: float, what: str):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        value = predicate()
        if value:
            return value
        time.sleep(0.2)
    raise TimeoutError(what)


@pytest.fixture(scope="module")
def cluster(fmus, logger_bin, tmp_path_factory):
    """A scheduler and one `dask worker` process with 2 worker processes (nannies), both
    started in empty directories; the worker cannot see target/, out/ or examples/ of the
    checkout (the editable install of the package points into examples/). Their TMPDIR is
    their own, so that what the tasks leave there is theirs, not another run's on this
    machine."""
    from dask.distributed import Client

    hide = [ROOT / "target", ROOT / "out", ROOT / "examples"]
    tmp = tmp_path_factory.mktemp("cluster-tmp")
    with puma_pool.CommandLineCluster(2, hide=hide, venv_bin=VENV, env={"TMPDIR": str(tmp)}) as address:
        with Client(address, timeout=30) as client:
            yield {"address": address, "client": client, "tmp": tmp}


def test_a_hidden_worker_sees_no_target_no_out_and_not_the_package(cluster):
    def look(dask_worker=None, root=str(ROOT)):
        import pathlib
        import subprocess
        import sys

        root = pathlib.Path(root)
        # A fresh interpreter of the worker's environment, without the client's upload.
        own = subprocess.run(
            [sys.executable, "-c", "import importlib.util as u; print(u.find_spec('pumaftc'))"],
            capture_output=True,
            text=True,
            cwd=dask_worker.local_directory,
        )
        return {
            "target": sorted(p.name for p in (root / "target").iterdir()),
            "out": sorted(p.name for p in (root / "out").iterdir()),
            "examples": sorted(p.name for p in (root / "examples").iterdir()),
            "package_in_the_environment": own.stdout.strip(),
        }

    seen = cluster["client"].run(look)
    assert len(seen) >= 2
    for addr, s in seen.items():
        assert s == {
            "target": [],
            "out": [],
            "examples": [],
            "package_in_the_environment": "None",
        }, (addr, s)


def test_the_study_on_the_cluster_gives_the_local_pool_tables_and_writes_only_the_clients_out(
    cluster, tmp_path, monkeypatch
):
    worker_dir = pathlib.Path(cluster["client"].run(lambda dask_worker=None: dask_worker.local_directory).popitem()[1])
    worker_dir = worker_dir.parent
    before = {p for p in worker_dir.rglob("*")}
    local_tmp = tmp_path / "local-tmp"
    local_tmp.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(local_tmp))  # the local pool's workers inherit it
    dask_out, local_out = tmp_path / "dask", tmp_path / "local"
    t0 = time.perf_counter()
    assert (
        study.main(
            [*map(str, FILES), "--out", str(dask_out), "--scheduler", cluster["address"], "--no-screenshots", "--quiet"]
        )
        == 0
    )
    dask_wall = time.perf_counter() - t0
    t0 = time.perf_counter()
    assert study.main([*map(str, FILES), "--out", str(local_out), "--workers", "2", "--no-screenshots", "--quiet"]) == 0
    local_wall = time.perf_counter() - t0
    n = sum(len(study.load_study(f).scenarios) for f in FILES)
    print(f"{n} runs with recordings: Dask, 2 workers {dask_wall:.1f} s; process pool, 2 workers {local_wall:.1f} s")
    tables = [study_report.tables_section((d / "report.md").read_text()) for d in (dask_out, local_out)]
    assert tables[0] == tables[1]
    recs = json.loads((dask_out / "results.json").read_text())
    assert len(recs) == n and all(r["status"] in ("ok", "diverged") for r in recs), [r["message"] for r in recs]
    for r in recs:  # every run's table and recording came back to the client
        assert (dask_out / r["data"]).stat().st_size > 0 and (dask_out / r["rrd"]).stat().st_size > 0

    # The workers ran the package the client uploaded: its task module came from the zip.
    def task_module(dask_worker=None):
        import sys

        return sys.modules["pumaftc.study.task"].__file__

    origins = cluster["client"].run(task_module)
    assert origins and all(
        re.search(r"/pumaftc_[0-9a-f]{12}\.zip/pumaftc/study/task\.py$", f) for f in origins.values()
    ), origins
    new = {p for p in worker_dir.rglob("*")} - before
    ours = [p for p in new if p.suffix in (".parquet", ".rrd", ".csv", ".npz", ".json", ".md", ".png")]
    assert ours == [], ours
    # The tasks' own temporary folders are gone, on the cluster and in the local pool.
    assert list(cluster["tmp"].glob("puma-run-*")) == [] and list(local_tmp.glob("puma-run-*")) == []


def test_killing_a_worker_mid_study_still_completes_every_run_exactly_once(cluster, tmp_path):
    (tmp_path / "many.toml").write_text(MANY)
    out = tmp_path / "out"
    client = cluster["client"]
    done = {}
    runner = threading.Thread(
        target=lambda: done.setdefault(
            "rc",
            study.main(
                [
                    str(tmp_path / "many.toml"),
                    "--out",
                    str(out),
                    "--scheduler",
                    cluster["address"],
                    "--no-recordings",
                    "--no-screenshots",
                    "--quiet",
                ]
            ),
        )
    )
    runner.start()

    def busy_worker():
        processing = client.processing()
        return next((w for w, keys in processing.items() if any("study-" in str(k) for k in keys)), None)

    victim = _wait_for(busy_worker, 60, "a worker running a study task")
    pid = client.run(os.getpid, workers=[victim])[victim]
    os.kill(pid, signal.SIGKILL)
    runner.join(timeout=300)
    assert not runner.is_alive() and done["rc"] == 0
    recs = json.loads((out / "results.json").read_text())
    assert sorted(r["key"] for r in recs) == sorted({r["key"] for r in recs}) and len(recs) == 12
    assert all(r["status"] == "ok" for r in recs), [r["message"] for r in recs if r["status"] != "ok"]
    _wait_for(lambda: len(client.scheduler_info(n_workers=-1)["workers"]) >= 2, 60, "the nanny restarts the worker")


def test_a_worker_holding_another_fmu_build_is_refused(cluster, tmp_path, fmus):
    """A worker whose copy of PumaPlant.fmu (under the client's content hash) carries another
    GUID is refused by the client's check and, at use, by the task (the copy stands for a
    damaged or foreign one: the client's own plugin never writes it)."""
    import zipfile

    plant, _ = fmus
    other = tmp_path / plant.name
    with zipfile.ZipFile(plant) as src, zipfile.ZipFile(other, "w") as dst:
        for item in src.infolist():
            data = src.read(item.filename)
            if item.filename == "modelDescription.xml":
                data = data.replace(puma_pool.fmu_guid(plant).encode(), b"{00000000-0000-0000-0000-000000000000}")
            dst.writestr(item, data)
    want = puma_pool.Shipped.of(plant)

    data, name = other.read_bytes(), puma_pool._shipped_name(want)

    def install_other(dask_worker=None, data=data, name=name):
        import pathlib

        (pathlib.Path(dask_worker.local_directory) / name).write_bytes(data)

    client = cluster["client"]
    client.upload_file(str(puma_pool._code_zip(tmp_path)))
    client.run(install_other)
    task_error = client.submit(puma_pool.local_path, want, pure=False).exception(timeout=60)
    assert "another FMU build" in str(task_error) and want.guid in str(task_error)
    pool = puma_pool.Pool(scheduler=cluster["address"], files=[plant])
    with pytest.raises(puma_pool.WorkerFileError, match="another FMU build"):
        pool.__enter__()
    pool.close()
    client.restart()  # the other tests get clean workers


def _die_once(marker: str):
    """A task whose first attempt kills its worker process."""
    import pathlib

    m = pathlib.Path(marker)
    if not m.exists():
        m.write_text("died")
        os.kill(os.getpid(), signal.SIGKILL)
    return os.getpid()


def test_the_local_pool_runs_a_task_again_when_its_worker_dies(tmp_path):
    items = [str(tmp_path / f"marker{i}") for i in range(4)]
    with puma_pool.Pool(workers=2) as pool:
        results = list(pool.map(_die_once, items))
    assert sorted(i for i, _ in results) == sorted(items)  # each once
    assert all(isinstance(r, int) for _, r in results), results
