"""The sidecar against bad input: malformed, truncated and wrong-version streams never crash it;
its help and its errors say what to do."""

from __future__ import annotations

import random
import socket
import struct
import subprocess

import numpy as np

from tests.support.telemetry import (
    MAGIC,
    Sidecar,
    bye,
    frame,
    read_scalars,
    stream,
    verify,
)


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


def test_help_and_errors_say_what_to_do(sidecar_bin, tmp_path):
    h = subprocess.run([str(sidecar_bin), "serve", "--help"], capture_output=True, text=True)
    assert h.returncode == 0 and "--save" in h.stdout and "--connect" in h.stdout and "127.0.0.1:9870" in h.stdout
    e = subprocess.run([str(sidecar_bin), "serve"], capture_output=True, text=True)
    assert e.returncode != 0 and "give --save FILE.rrd, --connect [URL], or both" in e.stderr
    bad = tmp_path / "bad.csv"
    bad.write_text("a,b\n1,2\n")
    e = subprocess.run(
        [str(sidecar_bin), "import", str(bad), "--save", str(tmp_path / "x.rrd")], capture_output=True, text=True
    )
    assert e.returncode != 0 and "the first column must be `time`" in e.stderr, e.stderr
    busy = socket.socket()
    busy.bind(("127.0.0.1", 0))
    busy.listen()
    e = subprocess.run(
        [
            str(sidecar_bin),
            "serve",
            "--listen",
            f"127.0.0.1:{busy.getsockname()[1]}",
            "--save",
            str(tmp_path / "y.rrd"),
        ],
        capture_output=True,
        text=True,
    )
    busy.close()
    assert e.returncode != 0 and "cannot listen on" in e.stderr and "--listen" in e.stderr, e.stderr
