"""Bad input to the co-simulation FMUs: invalid parameters are refused naming the parameter,
a NaN input changes nothing, a wrong communication step or point is an error."""

from __future__ import annotations

import math

import pytest

from tests.support import fmi_raw, fmi_states
from tests.support.fmi_raw import ERROR, MODEL_EXCHANGE, OK

Q = [f"q[{i}]" for i in range(1, 7)]
QD = [f"qd[{i}]" for i in range(1, 7)]
TAU = [f"tau[{i}]" for i in range(1, 7)]
DER_Q = [f"der(q[{i}])" for i in range(1, 7)]
DER_QD = [f"der(qd[{i}])" for i in range(1, 7)]


INVALID = [
    ("plant_fmu", {"payload": -1.0}, "payload"),
    ("plant_fmu", {"fault.joint": 7}, "fault.joint"),
    ("plant_fmu", {"fault.kind": "sine", "fault.t_on": 2.0, "fault.t_off": 1.0}, "fault.t_off"),
    ("plant_fmu", {"payload": math.nan}, "payload"),
    ("plant_fmu", {"fault.amplitude": math.inf}, "fault.amplitude"),
    ("plant_fmu", {"step_size": 0.0}, "step_size"),
    ("plant_fmu", {"fault.kind": "loss", "fault.amplitude": 1.5}, "fault.amplitude"),
    ("controller_fmu", {"traj.duration": 0.0}, "traj.duration"),
    ("controller_fmu", {"traj.order": 6}, "traj.order"),
    ("controller_fmu", {"mode": "pole_placement", "preset": "custom", "design.pole_im[1]": 0.5}, "design.pole"),
    (
        "controller_fmu",
        {"mode": "pole_placement", "preset": "custom", "design.pole_re[1]": math.nan},
        "design.pole_re[1]",
    ),
    ("controller_fmu", {"Kp[3]": math.inf}, "Kp[3]"),
    ("controller_fmu", {"sample_period": -0.1}, "sample_period"),
    ("controller_fmu", {"payload": -2.0}, "payload"),
]


@pytest.mark.parametrize("which,params,name", INVALID, ids=[f"{w[:-4]}-{n}" for w, _, n in INVALID])
def test_invalid_parameters_are_refused_naming_the_parameter(request, which, params, name):
    fmu = request.getfixturevalue(which)
    inst = fmu.instance()
    status = inst.init(params)
    assert status == ERROR, inst.messages()
    assert name in inst.messages(), inst.messages()
    inst.free()


def test_nan_torque_is_refused_and_changes_nothing(plant_fmu):
    inst = plant_fmu.instance()
    assert inst.init() == OK
    inst.set_reals(TAU, [1.0, 40.0, 2.0, 0.5, 0.1, 0.0])
    assert inst.step(0.0, 1e-3) == OK
    _, q_before = inst.get_real(Q + QD)
    _, tau_before = inst.get_real(TAU)
    assert inst.set_reals(TAU, [0.0, math.nan, 0.0, 0.0, 0.0, 0.0]) == ERROR
    assert "tau[2]" in inst.messages() and "unchanged" in inst.messages()
    _, q_after = inst.get_real(Q + QD)
    _, tau_after = inst.get_real(TAU)
    assert q_after == q_before and tau_after == tau_before
    # The Error state keeps the values readable; a saved state brings the run back.
    inst.free()


def test_a_refused_tunable_fault_set_fails_the_step_and_brings_the_old_values_back(plant_fmu):
    """Co-simulation: a loss fraction above 1 set between steps fails the next step naming the
    parameter, the values before it come back and the state is unchanged. Model exchange: the
    fault parameters cannot be tuned after initialization; the next evaluation says so."""
    inst = plant_fmu.instance()
    assert inst.init({"fault.kind": "loss", "fault.amplitude": 0.5}) == OK
    assert inst.step(0.0, 1e-3) == OK
    _, x_before = inst.get_real(Q + QD)
    assert inst.set("fault.amplitude", 25.0) == OK  # within the variable's range: the model refuses it
    assert inst.step(1e-3, 1e-3) == ERROR
    assert "refused" in inst.messages() and "fault.amplitude" in inst.messages()
    _, amplitude = inst.get_real(["fault.amplitude"])
    _, x_after = inst.get_real(Q + QD)
    assert amplitude == [0.5] and x_after == x_before
    inst.free()
    me = plant_fmu.instance(fmu_type=MODEL_EXCHANGE)
    assert me.init() == OK
    assert me.set("fault.amplitude", 10.0) == OK
    assert me.derivatives()[0] == ERROR and "co-simulation only" in me.messages()
    me.free()


@pytest.mark.parametrize("h", [0.0, -1e-3, math.nan])
def test_non_positive_communication_step_is_an_error(plant_fmu, h):
    inst = plant_fmu.instance()
    assert inst.init() == OK
    assert inst.step(0.0, h) == ERROR
    assert "communicationStepSize" in inst.messages()
    inst.free()


def test_communication_point_must_follow_the_fmu_time(plant_fmu):
    inst = plant_fmu.instance()
    assert inst.init() == OK
    assert inst.step(0.0, 1e-3) == OK
    assert inst.step(0.5, 1e-3) == ERROR
    assert "differs from the FMU time" in inst.messages()
    inst.free()


def test_sample_period_zero_is_refused_in_model_exchange(controller_fmu):
    inst = controller_fmu.instance(fmu_type=MODEL_EXCHANGE)
    assert inst.init({"sample_period": 0.0}) == ERROR
    assert "sample_period" in inst.messages() and "model exchange" in inst.messages()
    inst.free()


def test_time_going_back_a_nan_state_and_a_wrong_length_are_errors(plant_fmu):
    inst = fmi_states.me_instance(plant_fmu)
    assert inst.set_time(0.5) == OK
    assert inst.completed_step()[0] == OK
    assert inst.set_time(0.4) == ERROR
    assert "goes back" in inst.messages()
    inst.free()
    inst = fmi_states.me_instance(plant_fmu)
    s, x = inst.states()
    x[3] = float("nan")
    assert inst.set_states(x) == ERROR and "finite" in inst.messages()
    inst.free()
    inst = fmi_states.me_instance(plant_fmu)
    assert inst.L.fmi2SetContinuousStates(inst.c, (fmi_raw.C.c_double * 11)(), 11) == ERROR
    assert "12 continuous states" in inst.messages()
    s, _ = inst.derivatives(n=13)
    assert s == ERROR
    inst.free()
