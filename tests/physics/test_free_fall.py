"""The plant falling under zero torque: in co-simulation with its stops off against an
independent Pinocchio + RK4 simulation, and onto its stops through fmpy's model-exchange Euler
against an independent Pinocchio + solve_ivp run of the stop law (through CVode and with the
stops in co-simulation: tests/physics/test_stops.py)."""

from __future__ import annotations

import numpy as np
import pytest
from fmpy import simulate_fmu

from tests.reference import pin_plant, stops_reference
from tests.support.fmi_raw import OK

Q = [f"q[{i}]" for i in range(1, 7)]
QD = [f"qd[{i}]" for i in range(1, 7)]
TAU = [f"tau[{i}]" for i in range(1, 7)]
DER_Q = [f"der(q[{i}])" for i in range(1, 7)]
DER_QD = [f"der(qd[{i}])" for i in range(1, 7)]


@pytest.mark.parametrize("payload", [0.0, 2.5, 4.0])
def test_plant_falls_like_pinocchio(plant_fmu, payload):
    """Zero torque for 1 s from the paper's start (Fig. 4), stops off: joint angles at every ms
    equal an independent Pinocchio + RK4 simulation to 1e-6 rad (with the stops:
    tests/physics/test_stops.py)."""
    ref = pin_plant.fall(payload, t_end=1.0, h=1e-3)
    inst = plant_fmu.instance()
    assert inst.init({"payload": payload, "stops": False}) == OK, inst.messages()
    worst = 0.0
    for k in range(len(ref)):
        s, q = inst.get_real(Q)
        assert s == OK
        worst = max(worst, np.abs(np.array(q) - ref[k, 1:]).max())
        if k < len(ref) - 1:
            assert inst.step(k * 1e-3, 1e-3) == OK
    inst.free()
    assert worst <= 1e-6, worst
    # The arm really falls: joint 2 and 3 move by more than a tenth of a radian.
    assert np.abs(ref[-1, 2:4] - 1.0).max() > 0.1


# ------------------------------------------------------------------------------------------
# The free fall onto the stops (4 kg), against Pinocchio + solve_ivp with the same events.

FALL_T = 3.0


@pytest.fixture(scope="module")
def fall_reference():
    times = np.round(np.arange(0.0, FALL_T + 1e-9, 1e-3), 9)
    q, events, _, _ = stops_reference.simulate(4.0, FALL_T, times)
    assert events, "the arm reaches a stop in the reference"
    return times, q, events


def _fmu_fall(plant_fmu, solver, output_interval=1e-3, **kw):
    out = Q + [f"at_position_limit[{i}]" for i in range(1, 7)]
    return simulate_fmu(
        str(plant_fmu),
        fmi_type="ModelExchange",
        solver=solver,
        stop_time=FALL_T,
        output_interval=output_interval,
        start_values={"payload": 4.0},
        output=out,
        **kw,
    )


def _on_grid(res, times):
    """The rows on the output grid (events add rows between), one per grid time."""
    t = np.asarray(res["time"])
    idx = [int(np.where(np.abs(t - x) < 1e-9)[0][-1]) for x in times]
    return np.column_stack([res[n][idx] for n in Q])


def test_free_fall_through_euler_converges_to_the_reference_at_first_order(fmus, fall_reference):
    times, q_ref, events = fall_reference
    # Joint 3 touches its upper stop, falls back, reaches it again, rests there, and leaves.
    ((j, t_stop),) = [(j, t) for t, j, what in events if what == "stop"]
    t_touch = next(t for t, jj, what in events if what == "touch" and jj == j)
    t_leave = next(t for t, jj, what in events if what == "leave" and jj == j)
    errors, timing = [], []
    for h in (2e-4, 1e-4):
        # fmpy's Euler takes one step per output interval.
        res = _fmu_fall(fmus[0], "Euler", output_interval=h, step_size=h)
        errors.append(np.abs(_on_grid(res, times) - q_ref).max())
        t = np.asarray(res["time"])
        at = np.asarray(res[f"at_position_limit[{j}]"]) > 0.5
        switches = t[1:][np.diff(at.astype(int)) != 0]
        assert len(switches) == 4 and at[np.searchsorted(t, switches[0])], switches
        got = np.array([switches[0], switches[2], switches[3]])
        timing.append(np.abs(got - [t_touch, t_stop, t_leave]))
        assert (timing[-1] <= 10 * h).all(), (h, got, (t_touch, t_stop, t_leave))
    assert errors[1] < 0.7 * errors[0] and errors[1] < 2e-2, errors
    assert (timing[1][1:] < 0.7 * timing[0][1:]).all(), timing
