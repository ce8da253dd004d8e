"""The sidecar's side of the tests: the telemetry protocol written independently of the Rust
code (logger/README.md, "Telemetry protocol"), the sidecar and Rerun's own receiver as processes, and
readers of recordings (rerun-sdk 0.36.3's `rerun.experimental.RrdReader`, `rerun rrd verify`)
with the checks that a recording holds a run."""

from __future__ import annotations

import pathlib
import re
import signal
import socket
import struct
import subprocess
import sys
import threading
import time

import numpy as np

from pumaftc.masters import cosim
from pumaftc.masters.cosim import simulate

RERUN = pathlib.Path(sys.executable).parent / "rerun"
T_END = 3.0  # covers the default fault window 1.5 s … 2.5 s


# ---------------------------------------------------------------------------------------
# The protocol, written independently of the Rust code (logger/README.md, "Telemetry protocol").

MAGIC = b"PUMATL"


def _str(s: str) -> bytes:
    b = s.encode()
    return struct.pack("<H", len(b)) + b


def hello(model: str, instance: str, run: str, channels, params=()) -> bytes:
    body = _str(model) + _str(instance) + _str(run) + struct.pack("<H", len(channels))
    for name, unit, ty in channels:
        body += _str(name) + _str(unit) + bytes([ty])
    body += struct.pack("<H", len(params))
    for k, v in params:
        body += _str(k) + _str(v)
    return struct.pack("<IB", len(body), 1) + body


def frame(t: float, seq: int, values) -> bytes:
    body = struct.pack("<dQ", t, seq) + struct.pack(f"<{len(values)}d", *values)
    return struct.pack("<IB", len(body), 2) + body


def bye(frames: int) -> bytes:
    return struct.pack("<IBQ", 8, 3, frames)


def stream(n_frames: int, instance: str = "py", version: int = 1, channels=None) -> bytes:
    channels = channels or [("x[1]", "m", 0), ("x[2]", "m", 0), ("flag", "", 1)]
    out = MAGIC + struct.pack("<H", version) + hello("PyProducer", instance, "py", channels, [("a", "1")])
    for k in range(n_frames):
        out += frame(k * 1e-3, k, [float(k), -float(k), float(k % 2)][: len(channels)])
    return out + bye(n_frames)


# ---------------------------------------------------------------------------------------
# Helpers.


class Sidecar:
    """`puma-logger serve` on a free loopback port, writing `path`."""

    def __init__(self, binary, path, *extra):
        self.path = pathlib.Path(path) if path is not None else None
        save = ["--save", str(path)] if path is not None else []
        self.proc = subprocess.Popen(
            [str(binary), "serve", "--listen", "127.0.0.1:0", *save, *extra], stderr=subprocess.PIPE, text=True
        )
        self.lines: list[str] = []
        self._ready = threading.Event()
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        assert self._ready.wait(30), f"the sidecar did not start: {self.stderr}"
        m = re.search(r"listening on (\S+),", self.stderr)
        assert m, self.stderr
        self.addr = m.group(1)

    def _read(self):
        for line in self.proc.stderr:
            self.lines.append(line)
            if "listening on" in line:
                self._ready.set()
        self._ready.set()

    @property
    def stderr(self) -> str:
        return "".join(self.lines)

    def wait(self, timeout=60) -> int:
        rc = self.proc.wait(timeout)
        self._reader.join(5)
        return rc

    def stop(self, timeout=60, sig=signal.SIGTERM) -> int:
        self.proc.send_signal(sig)
        return self.wait(timeout)

    def kill(self):
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()


def free_port() -> int:
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


class Viewer:
    """Rerun's own gRPC receiver, as a viewer listens (`rerun --port P --save FILE`), on a free
    loopback port: what the sidecar's `--connect` sends ends up in FILE (without footer:
    `rerun --save` writes none however it ends, so `rerun rrd verify` does not apply)."""

    def __init__(self, path):
        self.path = pathlib.Path(path)
        port = free_port()
        self.url = f"rerun+http://127.0.0.1:{port}/proxy"
        # The executable itself: .venv/bin/rerun is a Python wrapper that runs it as a child,
        # which ending the wrapper would leave behind.
        import rerun_cli

        exe = pathlib.Path(rerun_cli.__file__).parent / "rerun"
        self.proc = subprocess.Popen(
            [str(exe), "--bind", "127.0.0.1", "--port", str(port), "--save", str(path)],
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        self.lines: list[str] = []
        ready = threading.Event()

        def read():
            for line in self.proc.stdout:
                self.lines.append(line)
                if "Listening for gRPC connections" in line:
                    ready.set()
            ready.set()

        threading.Thread(target=read, daemon=True).start()
        assert ready.wait(60) and self.proc.poll() is None, "".join(self.lines)

    def received(self, settle=1.5, timeout=60) -> pathlib.Path:
        """Waits until the file has stopped growing, then ends the receiver."""
        deadline = time.monotonic() + timeout
        size, since = -1, time.monotonic()
        while time.monotonic() < deadline:
            now = self.path.stat().st_size if self.path.exists() else -1
            if now != size:
                size, since = now, time.monotonic()
            elif size > 0 and time.monotonic() - since >= settle:
                break
            time.sleep(0.1)
        self.close()
        return self.path

    def close(self):
        if self.proc.poll() is None:
            self.proc.terminate()  # what it received is in the file already (no footer either way)
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()


def verify(path) -> None:
    r = subprocess.run([str(RERUN), "rrd", "verify", str(path)], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


def read_scalars(path) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Every scalar entity of a recording: (sim_time in ns, values with one column per
    scalar of the entity), in time order."""
    import rerun as rr

    parts: dict[str, list] = {}
    for c in rr.experimental.RrdReader(str(path)).stream().to_chunks():
        if c.is_static:
            continue
        rb = c.to_record_batch()
        if "Scalars:scalars" not in rb.schema.names or "sim_time" not in rb.schema.names:
            continue
        t = rb.column("sim_time").cast("int64").to_numpy()
        v = np.array([x for x in rb.column("Scalars:scalars").to_pylist()], dtype=float)
        parts.setdefault(c.entity_path.lstrip("/"), []).append((t, v.reshape(len(t), -1)))
    out = {}
    for e, ps in parts.items():
        t = np.concatenate([p[0] for p in ps])
        v = np.concatenate([p[1] for p in ps])
        order = np.argsort(t, kind="stable")
        out[e] = (t[order], v[order])
    return out


def series(scalars, column: str) -> tuple[np.ndarray, np.ndarray]:
    """The kept rows of one result column's channel: (sim_time in ns, value)."""
    path, k = entity(column)
    t, v = scalars[path]
    return t, v[:, k]


def read_entities(path) -> dict[str, int]:
    """Rows per entity (temporal and static)."""
    import rerun as rr

    rows: dict[str, int] = {}
    for c in rr.experimental.RrdReader(str(path)).stream().to_chunks():
        rows[c.entity_path.lstrip("/")] = rows.get(c.entity_path.lstrip("/"), 0) + c.to_record_batch().num_rows
    return rows


def read_texts(path, entity: str, column: str) -> list[str]:
    import rerun as rr

    out = []
    for c in rr.experimental.RrdReader(str(path)).stream().to_chunks():
        if c.entity_path.lstrip("/") == entity:
            rb = c.to_record_batch()
            if column in rb.schema.names:
                out += [x[0] if isinstance(x, list) else x for x in rb.column(column).to_pylist()]
    return out


def read_events(path) -> list[tuple[int | None, str, str]]:
    """The `events` text log: (sim_time in ns or None, level, text), in file order."""
    import rerun as rr

    out = []
    for c in rr.experimental.RrdReader(str(path)).stream().to_chunks():
        if c.entity_path.lstrip("/") != "events":
            continue
        rb = c.to_record_batch()
        n = rb.num_rows
        times = rb.column("sim_time").cast("int64").to_pylist() if "sim_time" in rb.schema.names else [None] * n
        first = lambda x: x[0] if isinstance(x, list) else x  # noqa: E731
        texts = [first(x) for x in rb.column("TextLog:text").to_pylist()]
        levels = [first(x) for x in rb.column("TextLog:level").to_pylist()]
        out += list(zip(times, levels, texts, strict=True))
    return out


def read_params(path, instance: str) -> dict[str, str]:
    """The parameters of `meta/{instance}` (the Markdown table of the hello)."""
    doc = read_texts(path, f"meta/{instance}", "TextDocument:text")[0]
    return dict(re.findall(r"^\| `([^`]+)` \| `([^`]*)` \|$", doc, re.M))


MAX_FLAG_EVENTS = 40  # logger/src/record.rs: changes logged per flag


def expected_flag_events(result, params: dict[str, str]) -> list[tuple[int, str, str]]:
    """The events the sidecar derives from the plant's flags (logger/src/record.rs), written
    again from the fmpy outputs: one at every frame whose flag differs from the frame before
    (the first frame against 0), at most MAX_FLAG_EVENTS per flag, in channel order."""
    t_ns = np.round(result.time * 1e9).astype(np.int64)
    texts = {
        "fault_active": (
            "fault starts: {} on joint {}, amplitude {} (window {} s to {} s)".format(
                params["fault.kind"],
                params["fault.joint"],
                params["fault.amplitude"],
                params["fault.t_on"],
                params["fault.t_off"],
            ),
            "fault ends",
        ),
        "saturated": ("joint {j} saturates: |tau| > tau_max = {tau_max} N.m", "joint {j} leaves saturation"),
        "at_position_limit": ("joint {j} hits its position stop", "joint {j} leaves its position stop"),
        "over_velocity_limit": ("joint {j} exceeds its velocity limit", "joint {j} is back within its velocity limit"),
        "over_acceleration_limit": (
            "joint {j} exceeds its acceleration limit",
            "joint {j} is back within its acceleration limit",
        ),
    }
    out = []
    for col, v in result.columns.items():
        m = re.fullmatch(r"plant\.(\w+?)(?:\[(\d)\])?", col)
        if not m or m.group(1) not in texts:
            continue
        base, j = m.group(1), m.group(2)
        changes = np.flatnonzero(np.diff(np.concatenate([[0.0], v])) != 0)
        for n, k in enumerate(changes[:MAX_FLAG_EVENTS], start=1):
            on = v[k] != 0
            text = texts[base][0 if on else 1].format(j=j, tau_max=params.get(f"tau_max[{j}]"))
            if n == MAX_FLAG_EVENTS:
                text += " (further changes of this flag are not logged; see the flags plot)"
            out.append((int(t_ns[k]), "WARN" if on else "INFO", text))
    return out


def entity(column: str) -> tuple[str, int]:
    """The entity path of a result column and the channel's place among its scalars
    (logger/README.md, "What a recording shows"; logger/src/layout.rs)."""
    prefix, name = column.split(".", 1)
    m = re.fullmatch(r"(\w+)\[(\d+)\]", name)
    base, k = (m.group(1), int(m.group(2))) if m else (name, 1)
    if prefix == "plant":
        simple = {
            "q": "joints/actual",
            "qd": "velocities/actual",
            "qdd": "accelerations",
            "tau_applied": "torques/applied",
            "tau_fault": "torques/fault",
            "tau_stop": "torques/stop",
            "ee": "end_effector",
            "fault_active": "flags/fault_active",
        }
        return simple.get(base, f"flags/{base}"), k - 1
    simple = {"tau": "torques/commanded", "q_des": "joints/desired", "qd_des": "velocities/desired", "e": "residuals"}
    if base in simple:
        return simple[base], k - 1
    _, which, part = base.split("_")
    return f"poles/{which}/{part}", k - 1


def _same(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return (a == b) | (np.isnan(a) & np.isnan(b))


def check_matches(scalars, result, rows: int | None = None) -> None:
    """The recording holds every channel at every communication point (or the first `rows`),
    equal to the fmpy outputs to 1e-12: read at each time as the viewer does (latest at), and
    with every row kept that differs from the row before or after it, so that the lines drawn
    between kept rows are the full record's (logger/src/series.rs)."""
    t_ns = np.round(result.time * 1e9).astype(np.int64)
    assert len(result.columns) == 64 + 96
    groups: dict[str, dict[int, str]] = {}
    for col in result.columns:
        path, k = entity(col)
        groups.setdefault(path, {})[k] = col
    n = len(t_ns) if rows is None else rows
    for path, members in groups.items():
        assert path in scalars, f"no entity {path}"
        t, v = scalars[path]
        assert v.shape[1] == len(members) == max(members) + 1, (path, v.shape, sorted(members))
        full = np.column_stack([np.asarray(result.columns[members[k]], dtype=float) for k in range(len(members))])
        full, times = full[:n], t_ns[:n]
        keep = t <= times[-1]
        t, v = t[keep], v[keep]
        assert np.isin(t, times).all(), f"{path}: rows at times that are no communication point"
        latest = np.searchsorted(t, times, side="right") - 1
        assert (latest >= 0).all(), f"{path}: nothing at t = 0"
        np.testing.assert_allclose(v[latest], full, rtol=0, atol=1e-12, err_msg=path)
        step = ~_same(full[1:], full[:-1]).all(axis=1)
        needed = times[np.r_[True, step] | np.r_[step, True]]
        missing = needed[~np.isin(needed, t)]
        assert missing.size == 0, f"{path}: rows at {missing[:5]} ns (a change or a run's end) are missing"


PLANT = {"fault.kind": "constant"}
CONTROLLER = {"mode": "hybrid"}


def run(addr: str | None, t_end=T_END, on_step=None):
    p, c = dict(PLANT), dict(CONTROLLER)
    if addr is not None:
        p["telemetry"] = c["telemetry"] = addr
    return simulate(p, c, t_end=t_end, on_step=on_step)


def warnings(instance: str) -> list[str]:
    return [m for (s, _, m) in cosim._LOGS.get(instance, []) if s == 1]
