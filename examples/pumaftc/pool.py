"""Where runs execute: worker processes on this machine, or a Dask cluster whose workers share
nothing with the client but the software environment (examples/README.md, "On a Dask cluster").

One design serves the study and the campaign:

- a task is a plain function of its arguments, importable by name from this package. A Dask
  worker gets the package from the client (one zip through `Client.upload_file`, which also
  reaches workers that join later), never from a shared filesystem or a copy of the
  repository;
- the files a task needs (the FMU archives, the sidecar and master binaries) travel to each
  worker once, in Dask's UploadFile worker plugin, named by their content hash, so two builds
  can share a cluster; at use each file is checked against the client's hash, an FMU also by its GUID
  (`local_path`), and a worker holding another build is refused with both GUIDs named;
- every result comes back to the client, which alone writes the output directory;
- a worker that dies mid-task: Dask runs the task again on another worker; the local pool is
  rebuilt and the tasks it lost are submitted again. The client takes each task's result
  once, so nothing is counted twice.

    with Pool(workers=2, files=[plant, controller]) as pool:       # or scheduler="tcp://…:8786"
        for item, result in pool.map(task, items, progress="runs"):
            ...
"""

from __future__ import annotations

import concurrent.futures as cf
import hashlib
import os
import pathlib
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import zipfile
from dataclasses import dataclass

PACKAGE = pathlib.Path(__file__).resolve().parent  # pumaftc/, shipped to Dask workers as one zip


class WorkerFileError(RuntimeError):
    """A worker lacks a file a task needs, or holds another build of it."""


@dataclass(frozen=True)
class Shipped:
    """A file the tasks need, as the client has it."""

    name: str
    sha256: str
    guid: str | None = None  # FMUs: the GUID of modelDescription.xml

    @staticmethod
    def of(path: str | os.PathLike) -> Shipped:
        """The file at `path` as the tasks will ask for it: name, SHA-256 and, for an FMU, its GUID."""
        path = pathlib.Path(path)
        return Shipped(path.name, _sha256(path.read_bytes()), fmu_guid(path) if path.suffix == ".fmu" else None)


def _sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def fmu_guid(path: str | os.PathLike) -> str:
    """The GUID in an FMU archive's modelDescription.xml (FMI 3.0: its instantiationToken)."""
    import xml.etree.ElementTree as ET

    with zipfile.ZipFile(path) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    return root.attrib["guid"] if "guid" in root.attrib else root.attrib["instantiationToken"]


# ------------------------------------------------------------------------------------------
# Worker side: where this process finds the shipped files.

_LOCAL: dict[str, pathlib.Path] = {}  # sha256 -> path on this machine
_CHECKED: dict[pathlib.Path, tuple] = {}  # path -> (size, mtime) when it was last verified


def _register(path: pathlib.Path, sha: str) -> None:
    _LOCAL[sha] = path


def _shipped_name(f: Shipped) -> str:
    """The file's name on a Dask worker: its content hash first, so builds never collide."""
    return f"{f.sha256[:16]}-{f.name}"


def _dask_worker_dir() -> pathlib.Path | None:
    try:
        from distributed import get_worker

        return pathlib.Path(get_worker().local_directory)
    except (ImportError, ValueError):  # not in a Dask worker
        return None


def local_path(f: Shipped) -> pathlib.Path:
    """The path of the client's file `f` where this task runs. Raises WorkerFileError if the
    worker does not have it or if what it has is another build (a different hash or GUID)."""
    folder = _dask_worker_dir()
    path = folder / _shipped_name(f) if folder is not None else _LOCAL.get(f.sha256)
    if path is None or not path.exists():
        raise WorkerFileError(
            f"worker {socket.gethostname()} (pid {os.getpid()}) has no {f.name} of the client's "
            f"build (sha256 {f.sha256[:12]}…): the files plugin did not reach it"
        )
    stat = path.stat()
    if _CHECKED.get(path) != (stat.st_size, stat.st_mtime_ns):
        have = _sha256(path.read_bytes())
        if f.guid is not None:
            guid = fmu_guid(path)
            if guid != f.guid:
                raise WorkerFileError(
                    f"worker {socket.gethostname()} (pid {os.getpid()}) has {f.name} with GUID {guid}, "
                    f"the client's has GUID {f.guid}: another FMU build; refused"
                )
        if have != f.sha256:
            raise WorkerFileError(
                f"worker {socket.gethostname()} (pid {os.getpid()}) has another build of {f.name} "
                f"(sha256 {have[:12]}…, the client's {f.sha256[:12]}…); refused"
            )
        if not os.access(path, os.X_OK):
            path.chmod(0o755)  # the sidecar and master binaries arrive without the bit
        _CHECKED[path] = (stat.st_size, stat.st_mtime_ns)
    return path


def _use_local_files(paths: dict[str, str]) -> None:
    """Pool initializer of the local processes: the files are the client's own."""
    for sha, p in paths.items():
        _register(pathlib.Path(p), sha)


def _code_zip(folder: pathlib.Path) -> pathlib.Path:
    """The package's modules (all of its subpackages) in one zip, named by their content (a
    changed module is a new upload, which Dask imports again)."""
    sources = {
        f"{PACKAGE.name}/{m.relative_to(PACKAGE).as_posix()}": m.read_bytes() for m in sorted(PACKAGE.rglob("*.py"))
    }
    digest = _sha256(b"".join(name.encode() + sources[name] for name in sorted(sources)))[:12]
    path = folder / f"{PACKAGE.name}_{digest}.zip"
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        for name in sorted(sources):
            z.writestr(name, sources[name])
    return path


def _worker_fmus(wanted: list, dask_worker=None) -> dict[str, str]:
    """(On a Dask worker) the GUID of each wanted FMU it holds, by file name."""
    folder = pathlib.Path(dask_worker.local_directory)
    out = {}
    for f in wanted:
        path = folder / _shipped_name(f)
        if path.exists():
            out[_shipped_name(f)] = fmu_guid(path)
    return out


# ------------------------------------------------------------------------------------------
# Client side.


class TaskLost(RuntimeError):
    """A task whose worker died more often than allowed."""


class Pool:
    """Runs tasks on local worker processes (`workers`) or on a Dask cluster (`scheduler`),
    with `files` available to every task through `local_path(Shipped.of(file))`."""

    def __init__(self, workers: int | None = None, scheduler: str | None = None, files=(), retries: int = 2):
        self.workers = max(1, workers or os.cpu_count() or 1)
        self.scheduler = scheduler
        self.paths = [pathlib.Path(f) for f in files]
        self.shipped = {p: Shipped.of(p) for p in self.paths}
        self.retries = retries
        self.client = None
        self._executor = None
        self._tmp = None

    # -- lifecycle
    def __enter__(self) -> Pool:
        if self.scheduler:
            self._start_dask()
        else:
            self._start_local()
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        """Stops the workers (or leaves the Dask cluster) and removes the pool's temporary files."""
        if self._executor is not None:
            self._executor.shutdown(wait=True, cancel_futures=True)
            self._executor = None
        if self.client is not None:
            self.client.close()
            self.client = None
        if self._tmp is not None:
            shutil.rmtree(self._tmp, ignore_errors=True)
            self._tmp = None

    def _start_local(self) -> None:
        local = {s.sha256: str(p) for p, s in self.shipped.items()}
        _use_local_files(local)  # also for tasks run in this process
        if self.workers > 1:
            self._executor = cf.ProcessPoolExecutor(self.workers, initializer=_use_local_files, initargs=(local,))

    def _start_dask(self) -> None:
        from dask.distributed import Client

        self.client = Client(self.scheduler)
        self._tmp = pathlib.Path(tempfile.mkdtemp(prefix="puma-pool-"))
        # The scheduler unpickles task graphs too, so it imports the package like the workers.
        # Dask then reloads the package (its __init__, which holds nothing) from the zip in the
        # scheduler's process, which for a LocalCluster is this one: the package's own import
        # state is put back, so that no module of this process is ever loaded from the zip
        # (which goes when the pool closes).
        package = sys.modules[__package__]
        state = {k: getattr(package, k) for k in ("__path__", "__file__", "__spec__", "__loader__")}
        path = list(package.__path__)
        self.client.upload_file(str(_code_zip(self._tmp)))
        for k, v in state.items():
            setattr(package, k, v)
        package.__path__[:] = path
        self.check_workers()
        # Each file once per worker (Dask's own plugin: a worker that joins or restarts later
        # gets it too), under its content hash.
        from distributed.diagnostics.plugin import UploadFile

        for path, shipped in self.shipped.items():
            copy = self._tmp / _shipped_name(shipped)
            shutil.copyfile(path, copy)
            self.client.register_plugin(UploadFile(str(copy), load=False), name=f"puma-file-{copy.name}")

    def check_workers(self) -> None:
        """Refuses a Dask cluster where a worker's copy of one of this client's FMUs carries
        another GUID (the copies are named by content hash, so only a damaged or foreign copy
        can)."""
        if self.client is None:
            return
        fmus = [s for s in self.shipped.values() if s.guid is not None]
        for addr, have in self.client.run(_worker_fmus, fmus).items():
            for f in fmus:
                guid = have.get(_shipped_name(f))
                if guid is not None and guid != f.guid:
                    raise WorkerFileError(
                        f"worker {addr} has {f.name} with GUID {guid}, the client's has GUID "
                        f"{f.guid}: another FMU build; refused"
                    )

    def workers_hint(self) -> int:
        """How many tasks run at once (Dask: the cluster's threads now)."""
        if self.client is not None:
            info = self.client.scheduler_info(n_workers=-1).get("workers", {})
            return max(1, sum(w.get("nthreads", 1) for w in info.values()))
        return self.workers

    @property
    def description(self) -> str:
        """Where the tasks run, in words (for reports)."""
        if self.client is not None:
            n = len(self.client.scheduler_info(n_workers=-1).get("workers", {}))
            return f"Dask cluster {self.scheduler} ({n} workers)"
        return f"{self.workers} local worker process{'es' if self.workers > 1 else ''}"

    # -- running
    def map(self, fn, items: list, progress: str | None = None, keys=None):
        """Runs fn(item) for every item; yields (item, result) as they complete, each item
        once. A task whose worker died is run again (up to `retries` times for the local
        pool; Dask's own allowed-failures on a cluster); if it still fails, its result is
        the exception (TaskLost or what the task raised)."""
        from tqdm import tqdm

        bar = tqdm(
            total=len(items),
            desc=progress or "tasks",
            unit=progress or "task",
            disable=progress is None,
            smoothing=0.1,
            dynamic_ncols=True,
        )
        try:
            if self.client is not None:
                yield from self._map_dask(fn, items, bar, keys)
            elif self._executor is None:
                for it in items:
                    yield it, _call(fn, it)
                    bar.update()
            else:
                yield from self._map_local(fn, items, bar)
        finally:
            bar.close()

    def _map_local(self, fn, items, bar):
        # At most one task per worker is in the pool: when a worker dies, the pool fails the
        # tasks it holds, and so only those that were running (the culprit among them) are
        # charged an attempt, never a task that was still queued.
        waiting = list(enumerate(items))[::-1]
        attempts = dict.fromkeys(range(len(items)), 0)
        running: dict = {}
        while waiting or running:
            while waiting and len(running) < self.workers:
                i, it = waiting.pop()
                running[self._executor.submit(_call, fn, it)] = (i, it)
            done, _ = cf.wait(running, return_when=cf.FIRST_COMPLETED)
            broken = any(isinstance(f.exception(), cf.process.BrokenProcessPool) for f in done)
            if broken:  # the other running tasks fail (or finish) with it
                done, _ = cf.wait(running)
            for f in done:
                i, it = running.pop(f)
                e = f.exception()
                if isinstance(e, cf.process.BrokenProcessPool):
                    attempts[i] += 1
                    if attempts[i] > self.retries:
                        yield it, TaskLost(f"the worker process died {attempts[i]} times: {e}")
                        bar.update()
                    else:
                        waiting.append((i, it))
                    continue
                yield it, f.result()
                bar.update()
            if broken:  # a worker died: the pool is unusable; start a new one for the rest
                local = {s.sha256: str(p) for p, s in self.shipped.items()}
                self._executor.shutdown(wait=False, cancel_futures=True)
                self._executor = cf.ProcessPoolExecutor(self.workers, initializer=_use_local_files, initargs=(local,))

    def _map_dask(self, fn, items, bar, keys):
        from dask.distributed import as_completed

        futures = {}
        for i, it in enumerate(items):
            key = None if keys is None else keys[i]
            futures[self.client.submit(_call, fn, it, pure=False, key=key)] = i
        for f in as_completed(futures):
            i = futures[f]
            try:
                result = f.result()
            except Exception as e:  # noqa: BLE001 - KilledWorker and the like: a lost task
                result = TaskLost(f"{type(e).__name__}: {e}")
            yield items[i], result
            bar.update()
            f.release()


def _call(fn, item):
    """Runs one task where it executes; an exception becomes the result (the pool goes on)."""
    try:
        return fn(item)
    except Exception as e:  # noqa: BLE001
        return e


class CommandLineCluster:
    """A Dask scheduler and one `dask worker` process with `workers` worker processes,
    started from the command line as Dask's deployment docs do, each in an empty directory of
    its own; with `hide`, the worker runs in its own mount namespace (root: `unshare`) with
    those directories behind empty tmpfs mounts, so it sees the Python environment and nothing
    else of this machine's checkout; `env` adds environment variables to both (a TMPDIR of
    their own, say).

        with CommandLineCluster(2) as address:
            with Pool(scheduler=address, files=…) as pool: …
    """

    def __init__(self, workers: int = 2, hide=(), venv_bin: pathlib.Path | None = None, env: dict | None = None):
        self.workers = workers
        self.env = dict(env or {})
        self.hide = [pathlib.Path(h) for h in hide]
        self.bin = venv_bin or pathlib.Path(sys.executable).parent
        self.procs: list[subprocess.Popen] = []
        self.dirs: list[pathlib.Path] = []
        self.address = None
        self.worker_dir = None

    def __enter__(self) -> str:
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            port = s.getsockname()[1]
        self.address = f"tcp://127.0.0.1:{port}"
        env = {**{k: v for k, v in os.environ.items() if k != "PYTHONPATH"}, **self.env}
        sched_dir = pathlib.Path(tempfile.mkdtemp(prefix="dask-scheduler-"))
        self.worker_dir = pathlib.Path(tempfile.mkdtemp(prefix="dask-worker-"))
        self.dirs = [sched_dir, self.worker_dir]
        scheduler = [str(self.bin / "dask"), "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"]
        worker = (
            f"exec {self.bin / 'dask'} worker {self.address} --nworkers {self.workers} --nthreads 1 "
            f"--no-dashboard --local-directory {self.worker_dir}"
        )
        if self.hide:
            for h in self.hide:
                h.mkdir(parents=True, exist_ok=True)
            mounts = " && ".join(f"mount -t tmpfs none {h}" for h in self.hide)
            worker_cmd = ["unshare", "--mount", "--propagation", "private", "sh", "-c", f"{mounts} && {worker}"]
        else:
            worker_cmd = ["sh", "-c", worker]
        for cmd, cwd in ((scheduler, sched_dir), (worker_cmd, self.worker_dir)):
            self.procs.append(
                subprocess.Popen(
                    cmd, cwd=cwd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
                )
            )
        from dask.distributed import Client

        try:
            with Client(self.address, timeout=60) as client:
                client.wait_for_workers(self.workers, timeout=60)
        except Exception:
            self.__exit__()
            raise
        return self.address

    def __exit__(self, *exc) -> None:
        for p in reversed(self.procs):  # the worker (and its nannies), then the scheduler
            try:
                os.killpg(p.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()
        self.procs.clear()
        for d in self.dirs:
            shutil.rmtree(d, ignore_errors=True)
