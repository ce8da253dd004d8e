"""Telemetry from the FMUs into the puma-logger sidecar, and the recordings it writes.

Every test runs the real binaries: the FMUs built by `bash fmu/build.sh` (fixture `fmus`)
and `target/release/puma-logger` (fixture `sidecar_bin`); recordings are read back with
rerun-sdk 0.36.3 (`rerun.experimental.RrdReader`) and checked with `rerun rrd verify`.
"""
from __future__ import annotations

import os
import pathlib
import random
import re
import signal
import socket
import struct
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import puma_cosim
import puma_tasks.cosim
from puma_cosim import simulate

ROOT = pathlib.Path(__file__).resolve().parents[1]
RERUN = pathlib.Path(sys.executable).parent / "rerun"
T_END = 3.0  # covers the default fault window 1.5 s … 2.5 s


# ---------------------------------------------------------------------------------------
# The protocol, written independently of the Rust code (README "Telemetry protocol").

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


@pytest.fixture(scope="session")
def sidecar_bin(logger_bin):
    """The release sidecar (built by conftest's `logger_bin`)."""
    return logger_bin


class Sidecar:
    """`puma-logger serve` on a free loopback port, writing `path`."""

    def __init__(self, binary, path, *extra):
        self.path = pathlib.Path(path) if path is not None else None
        save = ["--save", str(path)] if path is not None else []
        self.proc = subprocess.Popen([str(binary), "serve", "--listen", "127.0.0.1:0", *save, *extra],
                                     stderr=subprocess.PIPE, text=True)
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
        self.proc = subprocess.Popen([str(exe), "--bind", "127.0.0.1", "--port", str(port), "--save", str(path)],
                                     stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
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
        out += list(zip(times, levels, texts))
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
        "fault_active": ("fault starts: {} on joint {}, amplitude {} (window {} s to {} s)".format(
            params["fault.kind"], params["fault.joint"], params["fault.amplitude"], params["fault.t_on"],
            params["fault.t_off"]), "fault ends"),
        "saturated": ("joint {j} saturates: |tau| > tau_max = {tau_max} N.m", "joint {j} leaves saturation"),
        "at_position_limit": ("joint {j} hits its position stop", "joint {j} leaves its position stop"),
        "over_velocity_limit": ("joint {j} exceeds its velocity limit", "joint {j} is back within its velocity limit"),
        "over_acceleration_limit": ("joint {j} exceeds its acceleration limit",
                                    "joint {j} is back within its acceleration limit"),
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
    (README "Recordings", logger/src/layout.rs)."""
    prefix, name = column.split(".", 1)
    m = re.fullmatch(r"(\w+)\[(\d+)\]", name)
    base, k = (m.group(1), int(m.group(2))) if m else (name, 1)
    if prefix == "plant":
        simple = {"q": "joints/actual", "qd": "velocities/actual", "qdd": "accelerations",
                  "tau_applied": "torques/applied", "tau_fault": "torques/fault", "tau_stop": "torques/stop",
                  "ee": "end_effector",
                  "fault_active": "flags/fault_active"}
        return simple.get(base, f"flags/{base}"), k - 1
    simple = {"tau": "torques/commanded", "q_des": "joints/desired", "qd_des": "velocities/desired",
              "e": "residuals"}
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
    return [m for (s, _, m) in puma_tasks.cosim._LOGS.get(instance, []) if s == 1]


# ---------------------------------------------------------------------------------------
# Tests.


def test_closed_loop_recording_has_every_step_of_both_fmus(fmus, sidecar_bin, tmp_path):
    rrd = tmp_path / "run.rrd"
    sc = Sidecar(sidecar_bin, rrd)
    try:
        r = run(sc.addr + "/paper-case-1")
        assert sc.wait() == 0, sc.stderr
    finally:
        sc.kill()
    assert r.status == "ok"
    assert warnings("plant") == [] and warnings("controller") == [], (warnings("plant"), warnings("controller"))
    verify(rrd)
    scalars = read_scalars(rrd)
    check_matches(scalars, r)
    # Plant and controller are aligned on sim_time in one recording.
    # (q stays at q0 for the first step, so that row is not kept twice.)
    assert np.isin(scalars["joints/actual"][0], scalars["joints/desired"][0]).all()
    assert len(scalars["joints/desired"][0]) == len(r.time)
    assert f"2 producers, {2 * len(r.time)} frames, 0 connections with errors" in sc.stderr, sc.stderr
    rows = read_entities(rrd)
    for e in ["arm/actual/link0", "arm/actual/link3", "arm/actual/link6", "arm/actual/link2/joint",
              "arm/actual/ee_path", "arm/desired/link3", "poles/plane/open", "poles/plane/closed",
              "poles/plane/frozen", "poles/plane/full/stable_half_plane", "poles/plane/full/axes",
              "poles/plane/zoom/legend", "poles/plane/zoom/tick_labels", "meta/plant", "meta/controller", "events"]:
        assert rows.get(e, 0) > 0, f"no {e}"
    # The arm is logged every 20 ms of simulation time.
    assert rows["arm/actual/link3"] == pytest.approx(T_END / 0.02 + 1, abs=2)
    events = read_texts(rrd, "events", "TextLog:text")
    assert any(e.startswith("fault starts: constant on joint 2") for e in events), events
    assert "fault ends" in events
    params = read_texts(rrd, "meta/plant", "TextDocument:text")[0]
    assert "| `fault.kind` | `constant` |" in params and "paper-case-1" in params
    # The parameters view's document: both producers', the plant first.
    both = read_texts(rrd, "meta", "TextDocument:text")[-1]
    assert both == params + "\n" + read_texts(rrd, "meta/controller", "TextDocument:text")[0]


def test_flag_events_are_the_changes_of_the_fmpy_flags_at_their_times(fmus, sidecar_bin, tmp_path):
    """The paper preset does not stabilise the arm: the joints saturate, hit their stops and
    exceed their velocity and acceleration limits. Every change of a plant flag in fmpy's
    outputs is one event of the recording, with its text, level and simulation time (at most
    MAX_FLAG_EVENTS per flag, the last one saying so), and there are no other events but the
    producers connecting and closing."""
    rrd = tmp_path / "paper-preset.rrd"
    sc = Sidecar(sidecar_bin, rrd)
    try:
        p, c = dict(PLANT), {"mode": "hybrid", "preset": "paper"}
        p["telemetry"] = c["telemetry"] = sc.addr + "/paper-preset"
        r = simulate(p, c, t_end=6.0)
        assert sc.wait() == 0, sc.stderr
    finally:
        sc.kill()
    verify(rrd)
    expected = expected_flag_events(r, read_params(rrd, "plant"))
    texts = " | ".join(t for _, _, t in expected)
    for what in ("fault starts: constant on joint 2, amplitude 40 (window 1.5 s to 2.5 s)", "fault ends",
                 "saturates: |tau| > tau_max = ", "leaves saturation", "hits its position stop",
                 "leaves its position stop", "exceeds its velocity limit", "is back within its velocity limit",
                 "exceeds its acceleration limit", "is back within its acceleration limit",
                 "further changes of this flag are not logged"):
        assert what in texts, f"the paper run has no {what!r} event to check"
    events = read_events(rrd)
    lifecycle = [e for e in events if re.search(r" connected: run 'paper-preset'| closed after 6001 frames$", e[2])]
    assert len(lifecycle) == 4 and all(e[1] == "INFO" for e in lifecycle), lifecycle
    assert sorted(e[0] for e in lifecycle) == [0, 0, 6_000_000_000, 6_000_000_000], lifecycle
    flags = [e for e in events if e not in lifecycle]
    assert len(flags) == len(expected)
    assert sorted(flags) == sorted(expected)


def test_a_rollback_with_fmi2SetFMUstate_is_an_event_and_the_earlier_times_are_recorded_again(
        fmus, sidecar_bin, tmp_path):
    rrd = tmp_path / "rollback.rrd"
    sc = Sidecar(sidecar_bin, rrd)
    h = puma_cosim.FmuHandle(fmus[0], "plant")
    step = 1e-3
    try:
        h.load("plant")
        h.slave.setupExperiment(startTime=0.0)
        h.slave.enterInitializationMode()
        h.set("telemetry", sc.addr + "/rollback")
        h.slave.exitInitializationMode()
        vr = h.vrs(["q[2]"])
        first, again = {}, {}
        for k in range(200):
            if k == 100:
                state = h.slave.getFMUstate()
            h.slave.doStep(currentCommunicationPoint=k * step, communicationStepSize=step)
            first[k + 1] = h.slave.getReal(vr)[0]
        h.slave.setFMUstate(state)
        for k in range(100, 200):
            h.slave.doStep(currentCommunicationPoint=k * step, communicationStepSize=step)
            again[k + 1] = h.slave.getReal(vr)[0]
        h.slave.freeFMUstate(state)
        h.slave.terminate()
    finally:
        h.free()
        rc = sc.wait()
        sc.kill()
    assert rc == 0, sc.stderr
    assert "1 producers, 301 frames, 0 connections with errors" in sc.stderr, sc.stderr
    assert warnings("plant") == []
    verify(rrd)
    # The event, at the first frame after the rollback (times as the FMU computes them: t + h).
    last, back = 199 * step + step, 100 * step + step
    rollbacks = [e for e in read_events(rrd) if "time went back" in e[2]]
    assert rollbacks == [(int(round(back * 1e9)), "WARN",
                          f"plant: time went back from {last!r} s to {back!r} s (the master restored an earlier "
                          "FMU state); the frames that follow are recorded at the earlier times")], rollbacks
    # Every frame is recorded at its own time: 0.101 s … 0.2 s twice, with the same values.
    t, v = series(read_scalars(rrd), "plant.q[2]")
    assert len(t) == 1 + 200 + 100
    by_time: dict[int, list[float]] = {}
    for ti, vi in zip(t, v):
        by_time.setdefault(int(ti), []).append(vi)
    for k in range(1, 201):
        got = by_time[int(round(k * 1e6))]
        want = [first[k]] + ([again[k]] if k > 100 else [])
        assert got == want, (k, got, want)
    assert all(again[k] == first[k] for k in again)


def test_fmi2FreeInstance_without_fmi2Terminate_delivers_every_frame(fmus, sidecar_bin, tmp_path):
    rrd = tmp_path / "freed.rrd"
    sc = Sidecar(sidecar_bin, rrd)
    h = puma_cosim.FmuHandle(fmus[0], "plant")
    step, n = 1e-3, 800
    try:
        h.load("plant")
        h.slave.setupExperiment(startTime=0.0)
        h.slave.enterInitializationMode()
        h.set("telemetry", sc.addr + "/freed")
        h.slave.exitInitializationMode()
        vr = h.vrs(["q[3]"])
        q3 = [h.slave.getReal(vr)[0]]
        for k in range(n):
            h.slave.doStep(currentCommunicationPoint=k * step, communicationStepSize=step)
            q3.append(h.slave.getReal(vr)[0])
    finally:
        h.free()  # fmi2FreeInstance straight after the last step: no fmi2Terminate
        rc = sc.wait()
        sc.kill()
    assert rc == 0, sc.stderr
    assert f"1 producers, {n + 1} frames, 0 connections with errors" in sc.stderr, sc.stderr
    assert f"closed after {n + 1} frames" in sc.stderr
    assert warnings("plant") == [], warnings("plant")  # nothing "not delivered"
    verify(rrd)
    t, v = series(read_scalars(rrd), "plant.q[3]")
    np.testing.assert_array_equal(t, np.round(np.arange(n + 1) * step * 1e9).astype(np.int64))
    np.testing.assert_array_equal(v, q3)


def test_connect_streams_the_same_recording_to_a_viewer(fmus, sidecar_bin, tmp_path):
    viewer = Viewer(tmp_path / "received.rrd")
    try:
        sc = Sidecar(sidecar_bin, None, "--connect", viewer.url)
        try:
            r = run(sc.addr + "/live")
            assert sc.wait() == 0, sc.stderr
        finally:
            sc.kill()
        assert f"recorded to viewer {viewer.url}" in sc.stderr, sc.stderr
        received = viewer.received()
    finally:
        viewer.close()
    check_matches(read_scalars(received), r)
    rows = read_entities(received)
    for e in ["arm/actual/link3", "poles/plane/frozen", "meta/plant", "meta/controller", "events"]:
        assert rows.get(e, 0) > 0, f"no {e}"
    assert "fault ends" in read_texts(received, "events", "TextLog:text")


def test_save_and_connect_together_give_the_file_and_the_viewer_everything(fmus, sidecar_bin, tmp_path):
    viewer = Viewer(tmp_path / "received.rrd")
    rrd = tmp_path / "saved.rrd"
    try:
        sc = Sidecar(sidecar_bin, rrd, "--connect", viewer.url)
        try:
            r = run(sc.addr + "/both")
            assert sc.wait() == 0, sc.stderr
        finally:
            sc.kill()
        assert f"recorded to {rrd} and viewer {viewer.url}" in sc.stderr, sc.stderr
        received = viewer.received()
    finally:
        viewer.close()
    verify(rrd)
    saved = read_scalars(rrd)
    check_matches(saved, r)
    check_matches(read_scalars(received), r)
    assert read_events(received) == read_events(rrd)


def test_outputs_are_bit_identical_with_telemetry_on_off_and_sidecar_absent(fmus, sidecar_bin, tmp_path):
    off = run(None)
    sc = Sidecar(sidecar_bin, tmp_path / "on.rrd")
    try:
        on = run(sc.addr)
        assert sc.wait() == 0
    finally:
        sc.kill()
    # A port nobody listens on.
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    absent = run(f"127.0.0.1:{port}")
    for other in (on, absent):
        np.testing.assert_array_equal(other.time, off.time)
        assert other.columns.keys() == off.columns.keys()
        for k in off.columns:
            assert np.array_equal(other.columns[k], off.columns[k]), k
    # The sidecar is absent: each FMU warned once that it cannot connect, kept simulating,
    # and said at fmi2Terminate how many frames were not delivered (all of them).
    n = len(off.time)
    for inst in ("plant", "controller"):
        w = warnings(inst)
        assert len(w) == 2, w
        assert "cannot connect" in w[0] and f"127.0.0.1:{port}" in w[0], w[0]
        assert f"{n} of {n} frames were not delivered" in w[1], w[1]


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT], ids=["SIGTERM", "SIGINT"])
def test_a_signal_mid_run_leaves_a_complete_recording_with_everything_received(fmus, sidecar_bin, tmp_path, sig):
    rrd = tmp_path / "stopped.rrd"
    sc = Sidecar(sidecar_bin, rrd)
    stopped = {}

    def on_step(t):
        if t >= 1.0 and not stopped:
            time.sleep(0.3)  # the frames up to t are in the sidecar's socket by now
            stopped["t"] = t
            stopped["rc"] = sc.stop(sig=sig)

    try:
        r = run(sc.addr, on_step=on_step)
    finally:
        sc.kill()
    assert stopped["rc"] == 0, sc.stderr
    assert "signal received" in sc.stderr
    assert r.status == "ok"
    verify(rrd)
    scalars = read_scalars(rrd)
    k = int(round(stopped["t"] / 1e-3)) + 1  # frames 0 … t
    # Frames recorded: up to the last time every entity has (a run of equal rows ends there).
    last = min(scalars[entity(c)[0]][0][-1] for c in r.columns)
    rows = int(np.searchsorted(np.round(r.time * 1e9).astype(np.int64), last)) + 1
    assert rows >= k, f"{rows} rows recorded, {k} frames were sent before the signal"
    check_matches(scalars, r, rows=rows)
    # The FMUs noticed the broken connection, went on, and counted what was lost.
    for inst in ("plant", "controller"):
        w = warnings(inst)
        assert any("frames were not delivered" in m for m in w), w


def test_a_producer_that_disconnects_mid_run_does_not_disturb_the_others(fmus, sidecar_bin, tmp_path):
    rrd = tmp_path / "mixed.rrd"
    sc = Sidecar(sidecar_bin, rrd)
    host, port = sc.addr.rsplit(":", 1)
    rogue = socket.create_connection((host, int(port)))
    full = stream(50, instance="rogue")
    rogue.sendall(full[: len(full) // 2])

    def on_step(t):
        if t >= 0.5 and rogue.fileno() != -1:
            rogue.close()  # in the middle of a frame, without bye

    try:
        r = run(sc.addr, on_step=on_step)
        assert sc.wait() == 0, sc.stderr
    finally:
        sc.kill()
    assert re.search(r"error: PyProducer 'rogue' .*truncated", sc.stderr), sc.stderr
    verify(rrd)
    check_matches(read_scalars(rrd), r)
    assert "1 connections with errors" in sc.stderr


def test_malformed_truncated_and_wrong_version_streams_never_crash_the_sidecar(sidecar_bin, tmp_path):
    rrd = tmp_path / "fuzz.rrd"
    sc = Sidecar(sidecar_bin, rrd, "--stay")
    rng = random.Random(20261214)
    good = stream(40)
    bad = []
    for i in range(120):
        kind = i % 6
        if kind == 0:
            b = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 400)))
        elif kind == 1:
            b = bytearray(good)
            for _ in range(rng.randrange(1, 6)):
                b[rng.randrange(len(b))] = rng.randrange(256)
            b = bytes(b)
        elif kind == 2:
            b = good[: rng.randrange(len(good) - 1)]
        elif kind == 3:
            b = stream(5, version=rng.choice([0, 2, 7, 65535]))
        elif kind == 4:
            b = MAGIC + struct.pack("<H", 1) + struct.pack("<IB", 0xFFFFFFF0, 1) + b"x" * 50
        else:
            b = MAGIC + struct.pack("<H", 1) + frame(0.0, 0, [1.0]) + bye(1)
        bad.append(b)
    host, port = sc.addr.rsplit(":", 1)
    try:
        for b in bad:
            with socket.create_connection((host, int(port))) as s:
                try:
                    s.sendall(b)
                    s.shutdown(socket.SHUT_WR)
                    s.settimeout(10)
                    while s.recv(4096):
                        pass
                except (ConnectionResetError, BrokenPipeError):
                    pass
            assert sc.proc.poll() is None, sc.stderr
        # A valid producer after all that is recorded completely, and acknowledged.
        with socket.create_connection((host, int(port))) as s:
            s.sendall(stream(40, instance="after"))
            s.settimeout(10)
            ack = b""
            while len(ack) < 13:
                chunk = s.recv(13 - len(ack))
                assert chunk, "no ack"
                ack += chunk
        assert struct.unpack("<IBQ", ack) == (8, 0x81, 40)
        assert sc.stop() == 0, sc.stderr
    finally:
        sc.kill()
    errors = [line for line in sc.lines if "error:" in line]
    assert len(errors) >= 100, len(errors)
    assert any("protocol version 2 is not supported" in e for e in errors)
    assert any("not a puma telemetry stream" in e for e in errors)
    assert any("truncated" in e for e in errors)
    assert any("exceeds the limit" in e for e in errors)
    assert any("a message before the hello" in e for e in errors)
    verify(rrd)
    scalars = read_scalars(rrd)
    # "after" is the second PyProducer: its paths are under instances/after/.
    # x[1] and x[2] are the two scalars of one entity.
    t, v = scalars["instances/after/other/after/x"]
    assert len(t) == 40 and np.array_equal(v, np.column_stack([np.arange(40.0), -np.arange(40.0)]))


def test_import_of_a_result_csv_gives_the_same_recording(fmus, sidecar_bin, tmp_path):
    r = run(None, t_end=1.0)
    csv = tmp_path / "run.csv"
    r.to_csv(csv)
    rrd = tmp_path / "imported.rrd"
    p = subprocess.run([str(sidecar_bin), "import", str(csv), "--save", str(rrd)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "imported 1001 rows of 2 producers" in p.stderr
    verify(rrd)
    check_matches(read_scalars(rrd), r)
    assert read_entities(rrd).get("arm/actual/link3", 0) > 0


def read_fmpy_csv(path) -> tuple[list[str], np.ndarray]:
    """fmpy's result file: quoted names, Booleans as True/False."""
    lines = pathlib.Path(path).read_text().splitlines()
    names = [n.strip('"') for n in lines[0].split(",")]
    conv = {"True": 1.0, "False": 0.0}
    data = np.array([[conv[x] if x in conv else float(x) for x in ln.split(",")] for ln in lines[1:] if ln])
    return names, data


def test_import_of_an_fmpy_result_file_of_one_fmu(fmus, sidecar_bin, tmp_path):
    """`fmpy simulate X.fmu --output-file x.csv` writes plain variable names: the importer maps
    them by the FMU's outputs (or by --model), units and types from its variable table."""
    fmpy = pathlib.Path(sys.executable).parent / "fmpy"
    files = {}
    for name, fmu, extra in (("plant", fmus[0], ["--start-values", "fault.kind", "2", "fault.t_on", "0.1"]),
                             ("controller", fmus[1], [])):
        csv = tmp_path / f"{name}.csv"
        run = subprocess.run([str(fmpy), "simulate", str(fmu), "--stop-time", "0.5", "--output-interval", "0.001",
                              "--output-file", str(csv), *extra], capture_output=True, text=True)
        assert run.returncode == 0, (run.stdout, run.stderr)
        files[name] = csv
        names, data = read_fmpy_csv(csv)
        assert names[0] == "time" and not any("." in n for n in names[1:]), names[:5]
        rrd = tmp_path / f"{name}.rrd"
        p = subprocess.run([str(sidecar_bin), "import", str(csv), "--save", str(rrd)], capture_output=True, text=True)
        assert p.returncode == 0, p.stderr
        assert f"imported {len(data)} rows of 1 producers" in p.stderr, p.stderr
        verify(rrd)
        scalars = read_scalars(rrd)
        t_ns = np.round(data[:, 0] * 1e9).astype(np.int64)
        for i, col in enumerate(names[1:], start=1):
            e, k = entity(f"{name}.{col}")
            assert e in scalars, f"{col}: no entity {e}"
            t, v = scalars[e]
            # Read as the viewer does: the latest kept row at every output time.
            latest = np.searchsorted(t, t_ns, side="right") - 1
            np.testing.assert_array_equal(v[latest, k], data[:, i], err_msg=e)
        events = [t for _, _, t in read_events(rrd)]
        if name == "plant":
            assert read_entities(rrd).get("arm/actual/link3", 0) > 0
            # The Booleans were read as flags: the fault window is an event.
            assert any(t.startswith("fault starts") for t in events), events
            assert any(t.startswith("PumaPlant 'plant' from file ") and " connected: " in t for t in events), events
        else:
            assert read_entities(rrd).get("poles/plane/closed", 0) > 0
            assert any(t.startswith("PumaController 'controller' from file ") for t in events), events
    # A file of the controller's inputs (q[1] is also a plant output): --model says whose.
    inputs = tmp_path / "inputs.csv"
    subprocess.run([str(fmpy), "simulate", str(fmus[1]), "--stop-time", "0.01", "--output-interval", "0.001",
                    "--output-variables", "q[1]", "Kp[1]", "--output-file", str(inputs)], check=True,
                   capture_output=True)
    rrd = tmp_path / "inputs.rrd"
    p = subprocess.run([str(sidecar_bin), "import", str(inputs), "--model", "controller", "--save", str(rrd)],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert set(read_scalars(rrd)) == {"other/controller/q", "other/controller/Kp"}
    # Names of neither FMU are refused with what to do.
    bad = tmp_path / "other.csv"
    bad.write_text('"time","x"\n0,1\n')
    p = subprocess.run([str(sidecar_bin), "import", str(bad), "--save", str(tmp_path / "x.rrd")],
                       capture_output=True, text=True)
    assert p.returncode != 0 and "neither a variable of PumaPlant or PumaController" in p.stderr, p.stderr
    assert "--model plant" in p.stderr


def test_help_and_errors_say_what_to_do(sidecar_bin, tmp_path):
    h = subprocess.run([str(sidecar_bin), "serve", "--help"], capture_output=True, text=True)
    assert h.returncode == 0 and "--save" in h.stdout and "--connect" in h.stdout and "127.0.0.1:9870" in h.stdout
    e = subprocess.run([str(sidecar_bin), "serve"], capture_output=True, text=True)
    assert e.returncode != 0 and "give --save FILE.rrd, --connect [URL], or both" in e.stderr
    bad = tmp_path / "bad.csv"
    bad.write_text("a,b\n1,2\n")
    e = subprocess.run([str(sidecar_bin), "import", str(bad), "--save", str(tmp_path / "x.rrd")],
                       capture_output=True, text=True)
    assert e.returncode != 0 and "the first column must be `time`" in e.stderr, e.stderr
    busy = socket.socket()
    busy.bind(("127.0.0.1", 0))
    busy.listen()
    e = subprocess.run([str(sidecar_bin), "serve", "--listen", "127.0.0.1:%d" % busy.getsockname()[1],
                        "--save", str(tmp_path / "y.rrd")], capture_output=True, text=True)
    busy.close()
    assert e.returncode != 0 and "cannot listen on" in e.stderr and "--listen" in e.stderr, e.stderr


def test_the_headless_viewer_renders_a_paper_run(fmus, sidecar_bin, tmp_path):
    """What a user sees when opening a recording: the default layout, not a blank window."""
    from PIL import Image
    rrd = tmp_path / "paper.rrd"
    sc = Sidecar(sidecar_bin, rrd)
    try:
        run(sc.addr + "/paper-case-1", t_end=6.0)
        assert sc.wait() == 0
    finally:
        sc.kill()
    # A 6 s run at 1 ms stays small (README, "Recording size").
    assert rrd.stat().st_size <= 5_000_000, rrd.stat().st_size
    png = tmp_path / "shot.png"
    # RUST_LOG=error: the viewer shows its info and warning log lines (software rasterizer,
    # gRPC port, loading) as notifications over the top right corner; errors still show.
    # --new: with anything Rerun on port 9876 already (a viewer, another screenshot), the
    # viewer would stream the file there and exit 0 without a screenshot.
    p = subprocess.run([str(RERUN), "--headless", "--bind", "127.0.0.1", "--new", "--window-size", "1400x900",
                        "--screenshot-to", str(png), str(rrd)],
                       capture_output=True, text=True, timeout=300, env={**os.environ, "RUST_LOG": "error"})
    assert p.returncode == 0 and png.exists(), p.stderr[-2000:]
    img = Image.open(png).convert("RGB")
    assert img.width >= 1400 and img.height >= 900
    small = np.asarray(img.resize((700, 450)))
    colours = len(np.unique(small.reshape(-1, 3), axis=0))
    assert colours > 2000, f"only {colours} distinct colours: the picture looks blank"
    # The plot colours of the layout are there: actual (blue), desired (orange), fault (red).
    px = np.asarray(img).reshape(-1, 3).astype(int)
    for rgb in ([31, 119, 180], [255, 127, 14], [214, 39, 40]):
        near = np.abs(px - rgb).sum(axis=1) < 40
        assert near.sum() > 200, f"colour {rgb} hardly visible"
    # The arm is the PUMA 560's meshes (light grey under the viewer's light) in the 3D view,
    # the top left of the layout: measured, the meshes cover about 3 % of it, the stick
    # figure of a sidecar without meshes 0.07 %.
    h, w = img.height, img.width
    arm = np.asarray(img)[int(h * 0.05):int(h * 0.48), :int(w * 0.27)].astype(int)
    r_, g_, b_ = arm[..., 0], arm[..., 1], arm[..., 2]
    mesh = (r_ > 120) & (abs(r_ - g_) < 40) & (abs(g_ - b_) < 45)
    assert mesh.mean() > 0.01, f"the arm covers {mesh.mean():.2%} of its view: no meshes?"
    if os.environ.get("PUMA_SCREENSHOT"):  # logger/doc/screenshot.png, at the logical size
        img.resize((1400, 900), Image.LANCZOS).save(os.environ["PUMA_SCREENSHOT"], optimize=True)


def read_transforms(path, entity: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The temporal Transform3D rows of an entity: (sim_time ns, translations, quaternions xyzw)."""
    import rerun as rr
    ts, ps, qs = [], [], []
    for c in rr.experimental.RrdReader(str(path)).stream().to_chunks():
        if c.entity_path.lstrip("/") != entity or c.is_static:
            continue
        rb = c.to_record_batch()
        if "Transform3D:translation" not in rb.schema.names:
            continue
        ts.append(rb.column("sim_time").cast("int64").to_numpy())
        ps += [x[0] for x in rb.column("Transform3D:translation").to_pylist()]
        qs += [x[0] for x in rb.column("Transform3D:quaternion").to_pylist()]
    return np.concatenate(ts), np.array(ps), np.array(qs)


def rotation(q) -> np.ndarray:
    """The rotation matrix of a unit quaternion (x, y, z, w), by hand."""
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def test_the_link_meshes_sit_in_roboticstoolbox_frames_at_random_poses(sidecar_bin, tmp_path):
    """Each link mesh (rtb-data's, the ones rtb's DH Puma560 draws in its link frames) is
    placed at the DH frame rtb's fkine_all gives for that link, at random joint angles."""
    import roboticstoolbox as rtb
    rng = np.random.default_rng(7)
    poses = rng.uniform(-np.pi, np.pi, size=(25, 6))
    csv = tmp_path / "poses.csv"
    csv.write_text("time," + ",".join(f"q[{k}]" for k in range(1, 7)) + "\n"
                   + "".join(f"{0.02 * i!r}," + ",".join(map(repr, q.tolist())) + "\n" for i, q in enumerate(poses)))
    rrd = tmp_path / "poses.rrd"
    # (--arm-period below the rows' spacing: every row is a pose)
    p = subprocess.run([str(sidecar_bin), "import", str(csv), "--model", "plant", "--arm-period", "0.01",
                        "--save", str(rrd)],
                       capture_output=True, text=True, cwd=ROOT)
    assert p.returncode == 0, p.stderr
    assert "stick figure" not in p.stderr, p.stderr  # the meshes of the project's .venv were found
    verify(rrd)
    rows = read_entities(rrd)
    robot = rtb.models.DH.Puma560()
    frames = [robot.fkine_all(q) for q in poses]
    for j in range(1, 7):
        assert rows.get(f"arm/actual/link{j}", 0) == len(poses) + 1  # the static mesh + a frame per pose
        t, pos, quat = read_transforms(rrd, f"arm/actual/link{j}")
        np.testing.assert_array_equal(t, np.round(0.02 * np.arange(len(poses)) * 1e9).astype(np.int64))
        for i in range(len(poses)):
            want = frames[i][j]
            np.testing.assert_allclose(pos[i], want.t, atol=2e-7, err_msg=f"link {j}, pose {i}")
            np.testing.assert_allclose(rotation(quat[i]), want.R, atol=1e-6, err_msg=f"link {j}, pose {i}")


def test_without_meshes_the_arm_is_a_stick_figure_and_one_line_says_why(sidecar_bin, tmp_path):
    import shutil
    alone = tmp_path / "bin"
    alone.mkdir()
    exe = shutil.copy(sidecar_bin, alone / "puma-logger")  # far from any .venv
    csv = tmp_path / "q.csv"
    csv.write_text("time,q[1],q[2],q[3],q[4],q[5],q[6]\n0,0,0,0,0,0,0\n0.02,0.1,0.2,0.3,0.4,0.5,0.6\n")
    env = {k: v for k, v in os.environ.items() if k != "VIRTUAL_ENV"}
    p = subprocess.run([exe, "import", str(csv), "--model", "plant", "--save", str(tmp_path / "s.rrd")],
                       capture_output=True, text=True, cwd=tmp_path, env=env)
    assert p.returncode == 0, p.stderr
    info = [ln for ln in p.stderr.splitlines() if "stick figure" in ln]
    assert len(info) == 1 and "rtbdata/meshes/UNIMATE/puma560" in info[0] and "--meshes DIR" in info[0], p.stderr
    rows = read_entities(tmp_path / "s.rrd")
    assert rows.get("arm/actual/link3", 0) == 3  # the stick and two frames, no mesh
    bad = subprocess.run([exe, "import", str(csv), "--model", "plant", "--meshes", str(tmp_path),
                          "--save", str(tmp_path / "b.rrd")], capture_output=True, text=True, env=env)
    assert bad.returncode != 0 and "--meshes" in bad.stderr and "link0.stl" in bad.stderr, bad.stderr
