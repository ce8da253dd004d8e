"""Stuck actuators get a meaningful axis: the search runs over the torque the actuator is stuck
at, outward from the torque that tracks the reference at the fault's onset, on both sides; the
report gives the interval of stuck torques tolerated per law and joint."""

from __future__ import annotations

import json
import subprocess

import numpy as np

from pumaftc import campaign, paths
from pumaftc.masters import cosim, rust
from tests.reference import puma_pin

FILE = """
[campaign]
name = "stuck"
check_fraction = 0.0
[fixed]
"controller.preset" = "tuned"
"controller.mode" = "pid"
"plant.fault.kind" = "constant"
"plant.fault.mode" = "replace"
[axes]
"plant.fault.joint" = [2]
"plant.fault.sign" = [1, -1]
[axes.window]
long = { "plant.fault.duration" = 1.0 }
short = { "plant.fault.duration" = 0.1 }
[search]
probe = 4
resolution = 1.0
[report]
rows = "window"
"""


def _paper_reference(t: float):
    """The paper's trajectory by hand: 1 -> (1.5, 3, 4, 1.5, 1.5, 1.5) rad, 7th degree, 5 s."""
    q0, q1, T = np.ones(6), np.array([1.5, 3.0, 4.0, 1.5, 1.5, 1.5]), 5.0
    x = t / T
    s = 35 * x**4 - 84 * x**5 + 70 * x**6 - 20 * x**7
    ds = (140 * x**3 - 420 * x**4 + 420 * x**5 - 140 * x**6) / T
    dds = (420 * x**2 - 1680 * x**3 + 2100 * x**4 - 840 * x**5) / T**2
    return q0 + s * (q1 - q0), ds * (q1 - q0), dds * (q1 - q0)


def test_the_centre_is_the_torque_that_tracks_the_reference_at_the_onset(built):
    out = subprocess.run(
        [str(paths.COSIM), "hold", "--time", "1.5", "--payload", "2.5"], capture_output=True, text=True, check=True
    )
    mine = np.array(json.loads(out.stdout)["tau"])
    robot = puma_pin.rtb_model(2.5)  # rtb's Puma560, the payload, no friction (as our model)
    q, qd, qdd = _paper_reference(1.5)
    ref = robot.rne(q, qd, qdd)
    assert np.allclose(mine, ref, rtol=1e-9, atol=1e-9), (mine, ref)


def test_the_stuck_search_finds_the_interval_of_stuck_torques_tolerated(built, tmp_path):
    f = tmp_path / "stuck.toml"
    f.write_text(FILE)
    result = campaign.run(f, out=tmp_path / "out", workers=2, recordings=False)
    cells = {(c["axis.window"], c["plant.fault.sign"]): c for c in result.cells.to_pylist()}
    # Stuck for 1 s during the motion, joint 2 drifts beyond 0.05 rad at any stuck torque, even
    # the one that tracked the reference at the onset: the search says so on both sides.
    assert cells[("long", "1")]["status"] == cells[("long", "-1")]["status"] == "fails_at_start"
    # Stuck for 0.1 s, an interval around h is tolerated, bounded on both sides.
    up, down = cells[("short", "1")], cells[("short", "-1")]
    assert up["status"] == down["status"] == "boundary"
    h = up["hold_torque"]
    assert down["hold_torque"] == h
    report = result.report.read_text()
    lo, hi = h - down["last_tolerated"], h + up["last_tolerated"]
    assert "Stuck actuators" in report and "none, not even h" in report
    # The figures: the map (rows: the windows) and +A against -A; no payload figure (no payload
    # axis).
    import matplotlib.image

    assert "(plots/map.png)" in report and "(plots/sign.png)" in report and "payload.png" not in report
    for name in ("map.png", "sign.png"):
        height, width = matplotlib.image.imread(result.folder / "plots" / name).shape[:2]
        assert width <= 1000 and height <= 600, (name, width, height)
    # Checked by fmpy on its own: stuck just inside the interval is tolerated, just past each end
    # it is not.
    for amplitude, tolerated in ((hi, True), (h + up["critical"], False), (lo, True), (h - down["critical"], False)):
        plant = {
            "fault.kind": "constant",
            "fault.mode": "replace",
            "fault.joint": 2,
            "fault.amplitude": amplitude,
            "fault.t_off": 1.6,
        }
        r = cosim.simulate(plant, {"mode": "pid", "preset": "tuned"})
        m = rust.bench_metrics_of(paths.COSIM, r, {}, {"joint": 2, "t_off": 1.6}, {})
        assert m["tolerated"] is tolerated, (amplitude, m["verdict"])
