"""The Rerun sidecar (`puma-logger serve`, logger/) for one run: the FMUs' telemetry goes to
the address it listens on, and it writes the run's recording (.rrd) when its producers have
gone."""

from __future__ import annotations

import pathlib
import subprocess
import threading


def start_sidecar(logger: pathlib.Path, rrd: pathlib.Path, run: str, timeout: float = 30.0):
    """Starts `puma-logger serve` on a free port (port 0) and returns (process, address).

    The address is read from the sidecar's own "listening on" line: probing the port with a
    connection would count as a producer, and the sidecar ends when its producers have gone."""
    proc = subprocess.Popen(
        [str(logger), "serve", "--listen", "127.0.0.1:0", "--save", str(rrd), "--run", run],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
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


def wait_sidecar(proc: subprocess.Popen, timeout: float = 60.0) -> None:
    """Waits for a started sidecar to end (it ends, its recording closed, when its producers
    have gone); terminates it if it has not after `timeout` seconds."""
    try:
        proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.terminate()
        proc.wait(timeout=30)
