"""Telemetry from the FMUs into the puma-logger sidecar, and the recordings it writes: every step
of both FMUs, flag events, rollbacks, viewers over gRPC, outputs bit-identical with telemetry on
and off, signals and producers that leave mid-run.

Every test runs the real binaries: the FMUs built by `bash fmu/build.sh` (fixture `fmus`)
and `target/release/puma-logger` (fixture `sidecar_bin`); recordings are read back with
rerun-sdk 0.36.3 (`rerun.experimental.RrdReader`) and checked with `rerun rrd verify`.
"""

from __future__ import annotations

import re
import signal
import socket
import time

import numpy as np
import pytest

from pumaftc.masters import cosim
from pumaftc.masters.cosim import simulate
from tests.support.telemetry import (
    PLANT,
    T_END,
    Sidecar,
    Viewer,
    check_matches,
    entity,
    expected_flag_events,
    read_entities,
    read_events,
    read_params,
    read_scalars,
    read_texts,
    run,
    series,
    stream,
    verify,
    warnings,
)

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
    for e in [
        "arm/actual/link0",
        "arm/actual/link3",
        "arm/actual/link6",
        "arm/actual/link2/joint",
        "arm/actual/ee_path",
        "arm/desired/link3",
        "poles/plane/open",
        "poles/plane/closed",
        "poles/plane/frozen",
        "poles/plane/full/stable_half_plane",
        "poles/plane/full/axes",
        "poles/plane/zoom/legend",
        "poles/plane/zoom/tick_labels",
        "meta/plant",
        "meta/controller",
        "events",
    ]:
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
    for what in (
        "fault starts: constant on joint 2, amplitude 40 (window 1.5 s to 2.5 s)",
        "fault ends",
        "saturates: |tau| > tau_max = ",
        "leaves saturation",
        "hits its position stop",
        "leaves its position stop",
        "exceeds its velocity limit",
        "is back within its velocity limit",
        "exceeds its acceleration limit",
        "is back within its acceleration limit",
        "further changes of this flag are not logged",
    ):
        assert what in texts, f"the paper run has no {what!r} event to check"
    events = read_events(rrd)
    lifecycle = [e for e in events if re.search(r" connected: run 'paper-preset'| closed after 6001 frames$", e[2])]
    assert len(lifecycle) == 4 and all(e[1] == "INFO" for e in lifecycle), lifecycle
    assert sorted(e[0] for e in lifecycle) == [0, 0, 6_000_000_000, 6_000_000_000], lifecycle
    flags = [e for e in events if e not in lifecycle]
    assert len(flags) == len(expected)
    assert sorted(flags) == sorted(expected)


def test_a_rollback_with_fmi2SetFMUstate_is_an_event_and_the_earlier_times_are_recorded_again(
    fmus, sidecar_bin, tmp_path
):
    rrd = tmp_path / "rollback.rrd"
    sc = Sidecar(sidecar_bin, rrd)
    h = cosim.FmuHandle(fmus[0], "plant")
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
    assert rollbacks == [
        (
            int(round(back * 1e9)),
            "WARN",
            f"plant: time went back from {last!r} s to {back!r} s (the master restored an earlier "
            "FMU state); the frames that follow are recorded at the earlier times",
        )
    ], rollbacks
    # Every frame is recorded at its own time: 0.101 s … 0.2 s twice, with the same values.
    t, v = series(read_scalars(rrd), "plant.q[2]")
    assert len(t) == 1 + 200 + 100
    by_time: dict[int, list[float]] = {}
    for ti, vi in zip(t, v, strict=True):
        by_time.setdefault(int(ti), []).append(vi)
    for k in range(1, 201):
        got = by_time[int(round(k * 1e6))]
        want = [first[k]] + ([again[k]] if k > 100 else [])
        assert got == want, (k, got, want)
    assert all(again[k] == first[k] for k in again)


def test_fmi2FreeInstance_without_fmi2Terminate_delivers_every_frame(fmus, sidecar_bin, tmp_path):
    rrd = tmp_path / "freed.rrd"
    sc = Sidecar(sidecar_bin, rrd)
    h = cosim.FmuHandle(fmus[0], "plant")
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
