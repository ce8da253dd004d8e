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
def sidecar_bin():
    """Builds the release sidecar (a no-op when up to date)."""
    subprocess.run(["cargo", "build", "--release", "-p", "puma-logger"], check=True, cwd=ROOT)
    return ROOT / "target" / "release" / "puma-logger"


class Sidecar:
    """`puma-logger serve` on a free loopback port, writing `path`."""

    def __init__(self, binary, path, *extra):
        self.path = pathlib.Path(path)
        self.proc = subprocess.Popen([str(binary), "serve", "--listen", "127.0.0.1:0", "--save", str(path), *extra],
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

    def stop(self, timeout=60) -> int:
        self.proc.send_signal(signal.SIGTERM)
        return self.wait(timeout)

    def kill(self):
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()


def verify(path) -> None:
    r = subprocess.run([str(RERUN), "rrd", "verify", str(path)], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


def read_scalars(path) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Every scalar entity of a recording: (sim_time in ns, value), in time order."""
    import rerun as rr
    parts: dict[str, list] = {}
    for c in rr.experimental.RrdReader(str(path)).stream().to_chunks():
        if c.is_static:
            continue
        rb = c.to_record_batch()
        if "Scalars:scalars" not in rb.schema.names or "sim_time" not in rb.schema.names:
            continue
        t = rb.column("sim_time").cast("int64").to_numpy()
        v = np.array([x[0] if x is not None and len(x) else np.nan for x in rb.column("Scalars:scalars").to_pylist()])
        parts.setdefault(c.entity_path.lstrip("/"), []).append((t, v))
    out = {}
    for e, ps in parts.items():
        t = np.concatenate([p[0] for p in ps])
        v = np.concatenate([p[1] for p in ps])
        order = np.argsort(t, kind="stable")
        out[e] = (t[order], v[order])
    return out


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


def entity(column: str) -> str:
    """The entity path of a result column (README "Telemetry protocol", logger/src/layout.rs)."""
    prefix, name = column.split(".", 1)
    m = re.fullmatch(r"(\w+)\[(\d+)\]", name)
    base, k = (m.group(1), int(m.group(2))) if m else (name, None)
    if prefix == "plant":
        simple = {"q": f"joints/q{k}/actual", "qd": f"velocities/qd{k}/actual", "qdd": f"accelerations/qdd{k}",
                  "tau_applied": f"torques/j{k}/applied", "tau_fault": f"torques/j{k}/fault",
                  "fault_active": "flags/fault_active"}
        if base == "ee":
            return f"end_effector/{'xyz'[k - 1]}"
        if base in simple:
            return simple[base]
        return f"flags/j{k}/{base}"
    simple = {"tau": f"torques/j{k}/commanded", "q_des": f"joints/q{k}/desired", "qd_des": f"velocities/qd{k}/desired",
              "e": f"residuals/e{k}"}
    if base in simple:
        return simple[base]
    _, which, part = base.split("_")
    return f"poles/{which}/{part}/p{k}"


def check_matches(scalars, result, rows: int | None = None) -> None:
    """Every channel has one row per communication point (or the first `rows`), at the
    right time, equal to the fmpy outputs to 1e-12."""
    t_ns = np.round(result.time * 1e9).astype(np.int64)
    n = len(result.time) if rows is None else rows
    assert len(result.columns) == 58 + 96
    for col, values in result.columns.items():
        e = entity(col)
        assert e in scalars, f"{col}: no entity {e}"
        t, v = scalars[e]
        if rows is None:
            assert len(t) == n, f"{e}: {len(t)} rows for {n} communication points"
        else:
            t, v = t[:n], v[:n]
        np.testing.assert_array_equal(t, t_ns[:n], err_msg=e)
        np.testing.assert_allclose(v, values[:n], rtol=0, atol=1e-12, err_msg=e)


PLANT = {"fault.kind": "constant"}
CONTROLLER = {"mode": "hybrid"}


def run(addr: str | None, t_end=T_END, on_step=None):
    p, c = dict(PLANT), dict(CONTROLLER)
    if addr is not None:
        p["telemetry"] = c["telemetry"] = addr
    return simulate(p, c, t_end=t_end, on_step=on_step)


def warnings(instance: str) -> list[str]:
    return [m for (s, _, m) in puma_cosim._LOGS.get(instance, []) if s == 1]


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
    np.testing.assert_array_equal(scalars["joints/q2/actual"][0], scalars["joints/q2/desired"][0])
    assert f"2 producers, {2 * len(r.time)} frames, 0 connections with errors" in sc.stderr, sc.stderr
    rows = read_entities(rrd)
    for e in ["arm/actual/links", "arm/actual/joints", "arm/actual/ee_path", "arm/desired/links",
              "poles/plane/open", "poles/plane/closed", "poles/plane/frozen", "poles/plane/stable_half_plane",
              "poles/plane/axes", "poles/zoom/frozen", "meta/plant", "meta/controller", "events"]:
        assert rows.get(e, 0) > 0, f"no {e}"
    # The arm is logged every 20 ms of simulation time.
    assert rows["arm/actual/links"] == pytest.approx(T_END / 0.02 + 1, abs=2)
    events = read_texts(rrd, "events", "TextLog:text")
    assert any(e.startswith("fault starts: constant on joint 2") for e in events), events
    assert "fault ends" in events
    params = read_texts(rrd, "meta/plant", "TextDocument:text")[0]
    assert "| `fault.kind` | `constant` |" in params and "paper-case-1" in params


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


def test_sigterm_mid_run_leaves_a_complete_recording_with_everything_received(fmus, sidecar_bin, tmp_path):
    rrd = tmp_path / "stopped.rrd"
    sc = Sidecar(sidecar_bin, rrd)
    stopped = {}

    def on_step(t):
        if t >= 1.0 and not stopped:
            time.sleep(0.3)  # the frames up to t are in the sidecar's socket by now
            stopped["t"] = t
            stopped["rc"] = sc.stop()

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
    rows = min(len(scalars[entity(c)][0]) for c in r.columns)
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
    t, v = scalars["instances/after/other/after/x_2_"]
    assert len(t) == 40 and np.array_equal(v, -np.arange(40.0))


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
    assert read_entities(rrd).get("arm/actual/links", 0) > 0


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
    png = tmp_path / "shot.png"
    p = subprocess.run([str(RERUN), "--headless", "--window-size", "1400x900", "--screenshot-to", str(png), str(rrd)],
                       capture_output=True, text=True, timeout=300)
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
    if os.environ.get("PUMA_SCREENSHOT"):
        img.save(os.environ["PUMA_SCREENSHOT"])
