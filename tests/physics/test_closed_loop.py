"""Closed loops of both FMUs through fmpy: the tuned laws converge through every fault case,
the printed (paper) gains run to the end and show their divergence."""

from __future__ import annotations

import numpy as np
import pytest

from pumaftc.masters import cosim, model_exchange
from tests.support.table1 import AMAX, VMAX

Q = [f"q[{i}]" for i in range(1, 7)]
QD = [f"qd[{i}]" for i in range(1, 7)]
TAU = [f"tau[{i}]" for i in range(1, 7)]
DER_Q = [f"der(q[{i}])" for i in range(1, 7)]
DER_QD = [f"der(qd[{i}])" for i in range(1, 7)]


FAULTS = {1: "constant", 2: "sine", 3: "exponential"}


@pytest.mark.parametrize("mode", ["pid", "pole_placement", "hybrid"])
@pytest.mark.parametrize("case", [1, 2, 3])
def test_tuned_closed_loop_converges_through_fmpy(fmus, mode, case):
    r = cosim.simulate(
        {"fault.kind": FAULTS[case]},
        {"mode": mode, "preset": "tuned"},
        t_end=6.0,
        step=1e-3,
        plant_fmu=fmus[0],
        controller_fmu=fmus[1],
    )
    assert r.status == "ok"
    e = r.joints("controller.e")
    assert np.abs(e[-1]).max() < 0.01, np.abs(e[-1]).max()
    # The fault is felt: joint 2 deviates more during the window than before it.
    window = (r.time >= 1.5) & (r.time <= 2.6)
    assert np.abs(e[window, 1]).max() > 2 * np.abs(e[r.time < 1.4, 1]).max()
    assert r["plant.fault_active"][window].any() and not r["plant.fault_active"][r.time < 1.49].any()


@pytest.mark.parametrize("mode", ["pid", "pole_placement", "hybrid"])
def test_paper_preset_runs_to_the_end_and_shows_its_divergence(fmus, mode):
    r = cosim.simulate(
        {"fault.kind": "constant"},
        {"mode": mode, "preset": "paper"},
        t_end=6.0,
        step=1e-3,
        plant_fmu=fmus[0],
        controller_fmu=fmus[1],
    )
    assert r.status == "ok" and r.time[-1] == pytest.approx(6.0)
    for name, col in r.columns.items():
        assert np.all(np.isfinite(col)), name
    q = r.joints("plant.q")
    assert np.abs(r.joints("controller.e")).max() > 1.0  # divergence is visible
    sat = np.column_stack([r[f"plant.saturated[{i}]"] for i in range(1, 7)])
    stop = np.column_stack([r[f"plant.at_position_limit[{i}]"] for i in range(1, 7)])
    assert sat.any() and stop.any()
    # The velocity and acceleration flags trip, and they are Table 1 applied to the outputs.
    over_v = np.column_stack([r[f"plant.over_velocity_limit[{i}]"] for i in range(1, 7)]) == 1.0
    over_a = np.column_stack([r[f"plant.over_acceleration_limit[{i}]"] for i in range(1, 7)]) == 1.0
    assert over_v.any() and over_a.any()
    assert np.array_equal(over_v, np.abs(r.joints("plant.qd")) > np.array(VMAX))
    assert np.array_equal(over_a, np.abs(r.joints("plant.qdd")) > np.array(AMAX))
    qmax = np.array([5.585, 4.363, 4.712, 5.236, 3.491, 9.285])
    # No joint passes its stop by more than the stop law's contact margin (1e-10 rad, fmu/puma/README.md).
    assert np.all(np.abs(q) <= qmax + 1e-10)
    assert (np.abs(q) > qmax + 1e-9).sum() == 0
    rightmost = max(r[f"controller.pole_closed_re[{k}]"][0] for k in range(1, 13))
    if mode == "pole_placement":
        # On its own Appendix 2 model the printed Kg is fine (rightmost pole -0.5 ± 0.1j):
        # the divergence comes from K_gei and from the model the gains never saw.
        assert rightmost == pytest.approx(-0.5, abs=1e-3)
    else:
        # With the printed negative Kd the design-point closed loop is unstable.
        assert rightmost > 0


# ------------------------------------------------------------------------------------------
# The closed loop in model exchange: examples/model_exchange.py, a small ME master.


def test_the_closed_loop_in_model_exchange_equals_co_simulation_and_the_native_loop(fmus):
    plant, ctrl = {"fault.kind": "constant"}, {"mode": "pid", "preset": "tuned"}
    t, q, stops = model_exchange.closed_loop(
        plant, ctrl, t_end=6.0, plant_fmu=fmus[0], controller_fmu=fmus[1], rtol=1e-11
    )
    assert stops == []
    # The CS plant's RK4 at 0.1 ms inside each 1 ms step (at 1 ms its own error is 2.7e-5 rad).
    cs = cosim.simulate({**plant, "step_size": 1e-4}, ctrl, t_end=6.0, step=1e-3)
    assert len(t) == len(cs.time) and np.allclose(t, cs.time, atol=1e-9)
    worst = np.abs(q - cs.joints("plant.q")).max()
    assert worst <= 1e-7, worst
    assert np.abs(cs.joints("controller.e")[-1]).max() < 0.01
