"""The FMI 2.0 model-exchange state machine of both FMUs against the standard's table (FMI 2.0.4,
section 3.2.3), model-exchange calls on co-simulation instances, and the event iteration."""

from __future__ import annotations

import pytest

from tests.support import fmi_raw, fmi_states
from tests.support.fmi_raw import ERROR, MODEL_EXCHANGE, OK

Q = [f"q[{i}]" for i in range(1, 7)]
QD = [f"qd[{i}]" for i in range(1, 7)]
TAU = [f"tau[{i}]" for i in range(1, 7)]
DER_Q = [f"der(q[{i}])" for i in range(1, 7)]
DER_QD = [f"der(qd[{i}])" for i in range(1, 7)]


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
    "fmi2GetReal": _GET,
    "fmi2GetInteger": _GET,
    "fmi2GetBoolean": _GET,
    "fmi2GetString": _GET,
    "fmi2SetReal": frozenset({"instantiated", "initializationMode", "eventMode", "continuousTimeMode"}),
    "fmi2SetInteger": frozenset({"instantiated", "initializationMode", "eventMode"}),
    "fmi2SetBoolean": frozenset({"instantiated", "initializationMode", "eventMode"}),
    "fmi2SetString": frozenset({"instantiated", "initializationMode", "eventMode"}),
    "fmi2GetFMUstate": _FMU_STATE,
    "fmi2SetFMUstate": _FMU_STATE,
    "fmi2FreeFMUstate": _FMU_STATE,
    "fmi2SerializedFMUstateSize": _FMU_STATE,
    "fmi2SerializeFMUstate": _FMU_STATE,
    "fmi2DeSerializeFMUstate": _FMU_STATE,
    "fmi2GetDirectionalDerivative": _GET,
    "fmi2EnterEventMode": frozenset({"eventMode", "continuousTimeMode"}),
    "fmi2NewDiscreteStates": frozenset({"eventMode"}),
    "fmi2EnterContinuousTimeMode": frozenset({"eventMode"}),
    "fmi2CompletedIntegratorStep": frozenset({"continuousTimeMode"}),
    "fmi2SetTime": frozenset({"eventMode", "continuousTimeMode"}),
    "fmi2SetContinuousStates": frozenset({"continuousTimeMode"}),
    "fmi2GetEventIndicators": _GET,
    "fmi2GetContinuousStates": _GET,
    "fmi2GetDerivatives": _GET,
    "fmi2GetNominalsOfContinuousStates": _GET | {"instantiated"},
    # Co-simulation functions: no model-exchange state allows them.
    "fmi2DoStep": NEVER,
    "fmi2CancelStep": NEVER,
    "fmi2GetStatus": NEVER,
    "fmi2GetRealStatus": NEVER,
    "fmi2GetIntegerStatus": NEVER,
    "fmi2GetBooleanStatus": NEVER,
    "fmi2GetStringStatus": NEVER,
    "fmi2SetRealInputDerivatives": NEVER,
    "fmi2GetRealOutputDerivatives": NEVER,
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
    if name in (
        "fmi2GetEventIndicators",
        "fmi2GetContinuousStates",
        "fmi2GetDerivatives",
        "fmi2GetNominalsOfContinuousStates",
    ):
        return getattr(inst.L, name)(inst.c, buf, n)
    if name == "fmi2GetDirectionalDerivative" and n:
        return inst.directional_derivative(["der(qd[1])"], ["tau[1]"], [1.0])[0]
    return fmi_states.call(inst, name)


def _prepared_me(fmu, state):
    return fmi_states.prepared(fmu, state, bring=_in_me_state, donor_in="eventMode")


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
    fmi_states.release(inst)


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
        if fmi_states.sets_tunable(fmu, call):  # a tunable parameter: settable between steps
            assert status == OK, text
        else:
            assert status == ERROR and "cannot be set" in text  # fixed parameters
    elif call == "fmi2SetReal" and state == "continuousTimeMode" and which == "controller_fmu":
        assert status == OK  # the controller's first Real input is q[1], a continuous input
    else:
        assert status == OK, text
    fmi_states.release(inst)


# The functions of model exchange alone (FMI 2.0.4, section 3.2.2).
ME_ONLY = [
    "fmi2EnterEventMode",
    "fmi2NewDiscreteStates",
    "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep",
    "fmi2SetTime",
    "fmi2SetContinuousStates",
    "fmi2GetEventIndicators",
    "fmi2GetContinuousStates",
    "fmi2GetDerivatives",
    "fmi2GetNominalsOfContinuousStates",
]


@pytest.mark.parametrize("which", ["plant_fmu", "controller_fmu"])
@pytest.mark.parametrize("state", fmi_states.REACHABLE)
@pytest.mark.parametrize("call", ME_ONLY)
def test_model_exchange_calls_on_a_co_simulation_instance_fail_and_say_so(request, which, state, call):
    inst = fmi_states.in_state(request.getfixturevalue(which), state)
    assert _me_call(inst, call) == ERROR, inst.messages()
    assert f"{call} is a model exchange function; this instance was instantiated for co-simulation" in inst.messages()
    fmi_states.still_in(inst, state)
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
