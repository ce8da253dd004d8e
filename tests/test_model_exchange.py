"""Model exchange: both archives also carry FMI 2.0 ME. The plant's free fall onto its stops
through fmpy's Euler against an independent Pinocchio + solve_ivp run (through CVode:
tests/test_stops.py), the
closed loop in ME (a small ME master here) against the CS loop and the native loop, exact
directional derivatives against central differences and Pinocchio's ABA derivatives, the ME
state table, and bad calls."""
from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from fmpy import read_model_description, simulate_fmu
from scipy.integrate import solve_ivp

import fmi_raw
import puma_cosim
import puma_me
import puma_pin
import stops_reference
from fmi_raw import ERROR, MODEL_EXCHANGE, OK
from test_fmus import REACHABLE as CS_REACHABLE
from test_fmus import _call, _first, _in_state, _prepared, _release, _still_in

Q = [f"q[{i}]" for i in range(1, 7)]
QD = [f"qd[{i}]" for i in range(1, 7)]
TAU = [f"tau[{i}]" for i in range(1, 7)]
DER_Q = [f"der(q[{i}])" for i in range(1, 7)]
DER_QD = [f"der(qd[{i}])" for i in range(1, 7)]


def _me(fmu, params=None, start=0.0, stop=None):
    """A model-exchange instance after initialization and the first event iteration, in
    continuous-time mode."""
    inst = fmu.instance(fmu_type=MODEL_EXCHANGE)
    assert inst.c, inst.messages()
    assert inst.init(params, stop=stop) == OK, inst.messages()
    s, info, _ = inst.event_iteration()
    assert s == OK and inst.enter_continuous_time_mode() == OK, inst.messages()
    return inst


def test_both_archives_declare_model_exchange_next_to_co_simulation(fmus):
    plant, controller = (read_model_description(str(f)) for f in fmus)
    for md, states, indicators in ((plant, 12, 12), (controller, 0, 0)):
        assert md.modelExchange is not None and md.coSimulation is not None
        assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier
        assert md.numberOfEventIndicators == indicators
        assert len(md.derivatives) == states
    assert plant.modelExchange.providesDirectionalDerivative and plant.coSimulation.providesDirectionalDerivative
    # der(q[i]) is qd[i]'s … the states are q and qd, their derivatives der(q), der(qd).
    names = [(d.variable.name, d.variable.derivative.name) for d in plant.derivatives]
    assert names == [(f"der(q[{i}])", f"q[{i}]") for i in range(1, 7)] + [(f"der(qd[{i}])", f"qd[{i}]") for i in range(1, 7)]
    deps = {d.variable.name: sorted(v.name for v in d.dependencies) for d in plant.derivatives}
    assert deps["der(q[3])"] == ["qd[3]"]
    # q̈ does not depend on q1 (the base turns about the vertical) nor on q6 (link 6 and the
    # payload are symmetric about its axis).
    assert deps["der(qd[2])"] == sorted(Q[1:5] + QD + TAU)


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
    return simulate_fmu(str(plant_fmu), fmi_type="ModelExchange", solver=solver, stop_time=FALL_T,
                        output_interval=output_interval, start_values={"payload": 4.0}, output=out, **kw)


def _on_grid(res, times):
    """The rows on the output grid (events add rows between), one per grid time."""
    t = np.asarray(res["time"])
    idx = [int(np.where(np.abs(t - x) < 1e-9)[0][-1]) for x in times]
    return np.column_stack([res[n][idx] for n in Q])


def test_free_fall_through_euler_converges_to_the_reference_at_first_order(fmus, fall_reference):
    times, q_ref, events = fall_reference
    # Joint 3 touches its upper stop, falls back, reaches it again, rests there, and leaves.
    (j, t_stop), = [(j, t) for t, j, what in events if what == "stop"]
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


# ------------------------------------------------------------------------------------------
# The closed loop in model exchange: examples/puma_me.py, a small ME master.

def test_the_closed_loop_in_model_exchange_equals_co_simulation_and_the_native_loop(fmus):
    plant, ctrl = {"fault.kind": "constant"}, {"mode": "pid", "preset": "tuned"}
    t, q, stops = puma_me.closed_loop(plant, ctrl, t_end=6.0, plant_fmu=fmus[0], controller_fmu=fmus[1],
                                      rtol=1e-11)
    assert stops == []
    # The CS plant's RK4 at 0.1 ms inside each 1 ms step (at 1 ms its own error is 2.7e-5 rad).
    cs = puma_cosim.simulate({**plant, "step_size": 1e-4}, ctrl, t_end=6.0, step=1e-3)
    assert len(t) == len(cs.time) and np.allclose(t, cs.time, atol=1e-9)
    worst = np.abs(q - cs.joints("plant.q")).max()
    assert worst <= 1e-7, worst
    assert np.abs(cs.joints("controller.e")[-1]).max() < 0.01


def test_sample_period_zero_is_refused_in_model_exchange(controller_fmu):
    inst = controller_fmu.instance(fmu_type=MODEL_EXCHANGE)
    assert inst.init({"sample_period": 0.0}) == ERROR
    assert "sample_period" in inst.messages() and "model exchange" in inst.messages()
    inst.free()


# ------------------------------------------------------------------------------------------
# Exact directional derivatives.

def _jacobian(inst, unknowns, knowns):
    J = np.zeros((len(unknowns), len(knowns)))
    for k in range(len(knowns)):
        seed = np.zeros(len(knowns))
        seed[k] = 1.0
        s, col = inst.directional_derivative(unknowns, knowns, seed)
        assert s == OK, inst.messages()
        J[:, k] = col
    return J


def _central(inst, x0, tau0, k, h):
    """∂ẋ/∂(x, τ)_k by central differences through fmi2GetDerivatives."""
    out = []
    for sgn in (1, -1):
        x, tau = x0.copy(), tau0.copy()
        if k < 12:
            x[k] += sgn * h
        else:
            tau[k - 12] += sgn * h
        assert inst.set_states(list(x)) == OK and inst.set_reals(TAU, list(tau)) == OK
        s, dx = inst.derivatives()
        assert s == OK
        out.append(np.array(dx))
    assert inst.set_states(list(x0)) == OK and inst.set_reals(TAU, list(tau0)) == OK
    return (out[0] - out[1]) / (2 * h)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_directional_derivatives_are_exact(plant_fmu, seed):
    rng = np.random.default_rng(seed)
    q = rng.uniform(-2.0, 2.0, 6)
    v = rng.uniform(-1.0, 1.0, 6)
    tau = rng.uniform(-0.5, 0.5, 6) * puma_pin.TAU_MAX
    inst = _me(plant_fmu, {"payload": 2.5, "stops": False})
    assert inst.set_time(0.1) == OK and inst.set_states(list(q) + list(v)) == OK
    assert inst.set_reals(TAU, list(tau)) == OK
    knowns = Q + QD + TAU
    J = _jacobian(inst, DER_Q + DER_QD, knowns)
    # Against central differences of fmi2GetDerivatives.
    x0 = np.concatenate([q, v])
    for k in range(18):
        h = 1e-6 * max(1.0, abs(np.concatenate([x0, tau])[k]))
        fd = _central(inst, x0, tau, k, h)
        assert np.allclose(J[:, k], fd, rtol=1e-6, atol=1e-6 * max(1.0, np.abs(fd).max())), (k, J[:, k], fd)
    # Against Pinocchio's analytic ABA derivatives.
    model = puma_pin.pin_model(2.5)
    data = model.createData()
    pin.computeABADerivatives(model, data, q, v, tau)
    minv = np.triu(data.Minv) + np.triu(data.Minv, 1).T
    ref = np.hstack([data.ddq_dq, data.ddq_dv, minv])
    scale = np.abs(ref).max()
    assert np.abs(J[6:] - ref).max() <= 1e-10 * scale, np.abs(J[6:] - ref).max() / scale
    assert np.array_equal(J[:6], np.hstack([np.zeros((6, 6)), np.eye(6), np.zeros((6, 6))]))
    # The structural zeros of ModelStructure/Derivatives: q1 and q6 to round-off.
    assert np.abs(J[6:, [0, 5]]).max() <= 1e-12 * scale
    inst.free()


def test_co_simulation_gives_the_same_jacobian(plant_fmu):
    cs = plant_fmu.instance()
    assert cs.init({"payload": 2.5}) == OK and cs.step(0.0, 1e-3) == OK
    s, x = cs.get_real(Q + QD)
    J_cs = _jacobian(cs, DER_QD, Q + QD + TAU)
    me = _me(plant_fmu, {"payload": 2.5})
    assert me.set_time(1e-3) == OK and me.set_states(x) == OK
    J_me = _jacobian(me, DER_QD, Q + QD + TAU)
    assert np.array_equal(J_cs, J_me)
    cs.free()
    me.free()


def test_a_locked_joint_has_zero_rows_and_takes_no_torque(plant_fmu):
    # Joint 3 beyond its upper stop, gravity pushing it in (q̈3 = +0.67 rad/s² if free).
    q0 = [1.0, 2.0, 4.712 + 0.01, 1.0, 1.0, 1.0]
    inst = _me(plant_fmu, {"payload": 4.0, **{f"q0[{i}]": x for i, x in enumerate(q0, 1)}})
    s, x = inst.states()
    assert x[2] == 4.712 and x[8] == 0.0
    J = _jacobian(inst, DER_Q + DER_QD, Q + QD + TAU)
    assert not J[[2, 8]].any() and not J[:, 12 + 2].any()
    inst.free()


# ------------------------------------------------------------------------------------------
# The model-exchange state table (FMI 2.0.4, section 3.2.3), written from the standard.

ME_STATES = ("instantiated", "initializationMode", "eventMode", "continuousTimeMode", "terminated", "error", "fatal")


def _all_but(*out):
    return frozenset(ME_STATES) - set(out)


_GET = frozenset({"initializationMode", "eventMode", "continuousTimeMode", "terminated", "error"})
_FMU_STATE = _all_but("fatal")
NEVER = frozenset()
ME_ALLOWED = {
    "fmi2SetDebugLogging": _all_but("fatal"),
    "fmi2SetupExperiment": frozenset({"instantiated"}),
    "fmi2EnterInitializationMode": frozenset({"instantiated"}),
    "fmi2ExitInitializationMode": frozenset({"initializationMode"}),
    "fmi2Terminate": frozenset({"eventMode", "continuousTimeMode"}),
    "fmi2Reset": _all_but("fatal"),
    "fmi2GetReal": _GET, "fmi2GetInteger": _GET, "fmi2GetBoolean": _GET, "fmi2GetString": _GET,
    "fmi2SetReal": frozenset({"instantiated", "initializationMode", "eventMode", "continuousTimeMode"}),
    "fmi2SetInteger": frozenset({"instantiated", "initializationMode", "eventMode"}),
    "fmi2SetBoolean": frozenset({"instantiated", "initializationMode", "eventMode"}),
    "fmi2SetString": frozenset({"instantiated", "initializationMode", "eventMode"}),
    "fmi2GetFMUstate": _FMU_STATE, "fmi2SetFMUstate": _FMU_STATE, "fmi2FreeFMUstate": _FMU_STATE,
    "fmi2SerializedFMUstateSize": _FMU_STATE, "fmi2SerializeFMUstate": _FMU_STATE,
    "fmi2DeSerializeFMUstate": _FMU_STATE,
    "fmi2GetDirectionalDerivative": _GET,
    "fmi2EnterEventMode": frozenset({"eventMode", "continuousTimeMode"}),
    "fmi2NewDiscreteStates": frozenset({"eventMode"}),
    "fmi2EnterContinuousTimeMode": frozenset({"eventMode"}),
    "fmi2CompletedIntegratorStep": frozenset({"continuousTimeMode"}),
    "fmi2SetTime": frozenset({"eventMode", "continuousTimeMode"}),
    "fmi2SetContinuousStates": frozenset({"continuousTimeMode"}),
    "fmi2GetEventIndicators": _GET, "fmi2GetContinuousStates": _GET, "fmi2GetDerivatives": _GET,
    "fmi2GetNominalsOfContinuousStates": _GET | {"instantiated"},
    # Co-simulation functions: no model-exchange state allows them.
    "fmi2DoStep": NEVER, "fmi2CancelStep": NEVER, "fmi2GetStatus": NEVER, "fmi2GetRealStatus": NEVER,
    "fmi2GetIntegerStatus": NEVER, "fmi2GetBooleanStatus": NEVER, "fmi2GetStringStatus": NEVER,
    "fmi2SetRealInputDerivatives": NEVER, "fmi2GetRealOutputDerivatives": NEVER,
}
REACHABLE = ("instantiated", "initializationMode", "eventMode", "continuousTimeMode", "terminated", "error")


def _in_me_state(fmu, state):
    inst = fmu.instance(fmu_type=MODEL_EXCHANGE)
    if state != "instantiated":
        assert inst.setup(stop=10.0) == OK and inst.enter() == OK
    if state in ("eventMode", "continuousTimeMode", "terminated", "error"):
        assert inst.exit() == OK, inst.messages()
    if state == "continuousTimeMode":
        assert inst.event_iteration()[0] == OK and inst.enter_continuous_time_mode() == OK
    if state == "terminated":
        assert inst.L.fmi2Terminate(inst.c) == OK
    if state == "error":
        assert inst.set_time(float("nan")) == ERROR
    inst.log.clear()
    return inst


def _me_call(inst, name):
    C = fmi_raw.C
    n = 12 if inst.fmu.md.modelName == "PumaPlant" else 0
    buf = (C.c_double * max(1, n))()
    if name == "fmi2EnterEventMode":
        return inst.enter_event_mode()
    if name == "fmi2NewDiscreteStates":
        return inst.new_discrete_states()[0]
    if name == "fmi2EnterContinuousTimeMode":
        return inst.enter_continuous_time_mode()
    if name == "fmi2CompletedIntegratorStep":
        return inst.completed_step()[0]
    if name == "fmi2SetTime":
        return inst.set_time(0.0)
    if name == "fmi2SetContinuousStates":
        s, x = inst.states(n) if n else (OK, [])
        return inst.L.fmi2SetContinuousStates(inst.c, (C.c_double * max(1, n))(*x), n)
    if name in ("fmi2GetEventIndicators", "fmi2GetContinuousStates", "fmi2GetDerivatives",
                "fmi2GetNominalsOfContinuousStates"):
        return getattr(inst.L, name)(inst.c, buf, n)
    if name == "fmi2GetDirectionalDerivative" and n:
        return inst.directional_derivative(["der(qd[1])"], ["tau[1]"], [1.0])[0]
    return _call(inst, name)


def _prepared_me(fmu, state):
    return _prepared(fmu, state, in_state=_in_me_state, donor_in="eventMode")


ME_WRONG = [(s, f) for f, allowed in ME_ALLOWED.items() for s in REACHABLE if s not in allowed]
ME_RIGHT = [(s, f) for f, allowed in ME_ALLOWED.items() for s in REACHABLE if s in allowed]


def test_the_me_state_table_covers_every_function(fmus):
    """The table plus the four unrestricted functions are the 44 functions of FMI 2.0 (ME,
    CS and common), all exported by both binaries."""
    unrestricted = {"fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2Instantiate", "fmi2FreeInstance"}
    assert len(ME_ALLOWED) == 40
    for path in fmus:
        lib = fmi_raw.Fmu(path).lib
        for name in set(ME_ALLOWED) | unrestricted:
            assert getattr(lib, name) is not None, name


@pytest.mark.parametrize("which", ["plant_fmu", "controller_fmu"])
@pytest.mark.parametrize("state,call", ME_WRONG, ids=[f"{s}-{c}" for s, c in ME_WRONG])
def test_me_calls_in_a_wrong_state_fail_and_say_so(request, which, state, call):
    fmu = request.getfixturevalue(which)
    inst = _prepared_me(fmu, state)
    assert _me_call(inst, call) == ERROR, inst.messages()
    text = inst.messages()
    if ME_ALLOWED[call] is NEVER:
        assert f"{call} is a co-simulation function; this instance was instantiated for model exchange" in text, text
    else:
        assert call in text and "not allowed in state" in text, text
    assert inst.L.fmi2Reset(inst.c) == OK
    assert inst.init() == OK and inst.event_iteration()[0] == OK, inst.messages()
    _release(inst)


@pytest.mark.parametrize("which", ["plant_fmu", "controller_fmu"])
@pytest.mark.parametrize("state,call", ME_RIGHT, ids=[f"{s}-{c}" for s, c in ME_RIGHT])
def test_me_calls_in_an_allowed_state_pass_the_state_check(request, which, state, call):
    fmu = request.getfixturevalue(which)
    inst = _prepared_me(fmu, state)
    status = _me_call(inst, call)
    text = inst.messages()
    assert "not allowed in state" not in text, text
    if call == "fmi2GetDirectionalDerivative" and which == "controller_fmu":
        assert status == ERROR and "does not provide directional derivatives" in text
    elif call in ("fmi2SetInteger", "fmi2SetBoolean", "fmi2SetString") and state == "eventMode":
        assert status == ERROR and "cannot be set" in text  # fixed parameters
    elif call == "fmi2SetReal" and state == "continuousTimeMode" and which == "controller_fmu":
        assert status == OK  # the controller's first Real input is q[1], a continuous input
    else:
        assert status == OK, text
    _release(inst)


# The functions of model exchange alone (FMI 2.0.4, section 3.2.2).
ME_ONLY = [
    "fmi2EnterEventMode", "fmi2NewDiscreteStates", "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep", "fmi2SetTime", "fmi2SetContinuousStates",
    "fmi2GetEventIndicators", "fmi2GetContinuousStates", "fmi2GetDerivatives",
    "fmi2GetNominalsOfContinuousStates"]


@pytest.mark.parametrize("which", ["plant_fmu", "controller_fmu"])
@pytest.mark.parametrize("state", CS_REACHABLE)
@pytest.mark.parametrize("call", ME_ONLY)
def test_model_exchange_calls_on_a_co_simulation_instance_fail_and_say_so(request, which, state, call):
    inst = _in_state(request.getfixturevalue(which), state)
    assert _me_call(inst, call) == ERROR, inst.messages()
    assert f"{call} is a model exchange function; this instance was instantiated for co-simulation" in inst.messages()
    _still_in(inst, state)
    inst.free()


# ------------------------------------------------------------------------------------------
# Bad calls: a clear error, never a crash.

def test_time_going_back_a_nan_state_and_a_wrong_length_are_errors(plant_fmu):
    inst = _me(plant_fmu)
    assert inst.set_time(0.5) == OK
    assert inst.completed_step()[0] == OK
    assert inst.set_time(0.4) == ERROR
    assert "goes back" in inst.messages()
    inst.free()
    inst = _me(plant_fmu)
    s, x = inst.states()
    x[3] = float("nan")
    assert inst.set_states(x) == ERROR and "finite" in inst.messages()
    inst.free()
    inst = _me(plant_fmu)
    assert inst.L.fmi2SetContinuousStates(inst.c, (fmi_raw.C.c_double * 11)(), 11) == ERROR
    assert "12 continuous states" in inst.messages()
    s, _ = inst.derivatives(n=13)
    assert s == ERROR
    inst.free()


def test_event_iterations_end_and_the_fault_window_is_a_time_event(plant_fmu):
    inst = plant_fmu.instance(fmu_type=MODEL_EXCHANGE)
    assert inst.init({"fault.kind": "constant"}) == OK
    s, info, n = inst.event_iteration()
    assert s == OK and n == 1 and info.nextEventTimeDefined and info.nextEventTime == 1.5
    assert inst.enter_continuous_time_mode() == OK and inst.set_time(1.5) == OK
    assert inst.enter_event_mode() == OK
    s, info, n = inst.event_iteration()
    assert s == OK and info.nextEventTime == 2.5
    s, active = inst.get("fault_active")
    assert active
    inst.free()
