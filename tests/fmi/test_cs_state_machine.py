"""The FMI 2.0 co-simulation state machine of both FMUs: every state-restricted function in
every reachable state, against the standard's table (FMI 2.0.4, section 4.2.4); a wrong
GUID and a NULL instance."""

from __future__ import annotations

import pytest

from tests.support import fmi_raw, fmi_states
from tests.support.fmi_raw import ERROR, OK

Q = [f"q[{i}]" for i in range(1, 7)]
QD = [f"qd[{i}]" for i in range(1, 7)]
TAU = [f"tau[{i}]" for i in range(1, 7)]
DER_Q = [f"der(q[{i}])" for i in range(1, 7)]
DER_QD = [f"der(qd[{i}])" for i in range(1, 7)]


def test_wrong_guid_returns_null(plant_fmu):
    inst = plant_fmu.instance(guid="{00000000-0000-0000-0000-000000000000}")
    assert not inst.c
    assert "GUID" in inst.messages() and plant_fmu.md.guid in inst.messages()


# --- The FMI 2.0 co-simulation state machine -------------------------------------------------
# The states in which the standard allows each state-restricted function (FMI 2.0.4, section
# 4.2.4, the table "Function calls allowed in a state" of co-simulation), written here from
# the standard and not from the FMUs' code. fmi2FreeInstance (void), fmi2GetTypesPlatform and
# fmi2GetVersion (no instance) are left out.
SPEC_STATES = (
    "instantiated",
    "initializationMode",
    "stepComplete",
    "stepInProgress",
    "stepFailed",
    "stepCanceled",
    "terminated",
    "error",
    "fatal",
)


def _all_but(*out):
    return frozenset(SPEC_STATES) - set(out)


_GET = _all_but("instantiated", "stepInProgress", "fatal")
_SET = frozenset({"instantiated", "initializationMode", "stepComplete"})
_FMU_STATE = _all_but("stepInProgress", "fatal")
_STATUS = frozenset({"stepComplete", "stepInProgress", "stepFailed", "terminated"})
SPEC_ALLOWED = {
    "fmi2SetDebugLogging": _all_but("fatal"),
    "fmi2SetupExperiment": frozenset({"instantiated"}),
    "fmi2EnterInitializationMode": frozenset({"instantiated"}),
    "fmi2ExitInitializationMode": frozenset({"initializationMode"}),
    "fmi2Terminate": frozenset({"stepComplete", "stepFailed"}),
    "fmi2Reset": _all_but("stepInProgress", "fatal"),
    "fmi2GetReal": _GET,
    "fmi2GetInteger": _GET,
    "fmi2GetBoolean": _GET,
    "fmi2GetString": _GET,
    "fmi2SetReal": _SET,
    "fmi2SetInteger": _SET,
    "fmi2SetBoolean": _SET,
    "fmi2SetString": _SET,
    "fmi2GetFMUstate": _FMU_STATE,
    "fmi2SetFMUstate": _FMU_STATE,
    "fmi2FreeFMUstate": _FMU_STATE,
    "fmi2SerializedFMUstateSize": _FMU_STATE,
    "fmi2SerializeFMUstate": _FMU_STATE,
    "fmi2DeSerializeFMUstate": _FMU_STATE,
    "fmi2GetDirectionalDerivative": _GET,
    "fmi2SetRealInputDerivatives": _SET,
    "fmi2GetRealOutputDerivatives": frozenset({"stepComplete", "stepFailed", "stepCanceled", "terminated", "error"}),
    "fmi2DoStep": frozenset({"stepComplete"}),
    "fmi2CancelStep": frozenset({"stepInProgress"}),
    "fmi2GetStatus": _STATUS,
    "fmi2GetRealStatus": _STATUS,
    "fmi2GetIntegerStatus": _STATUS,
    "fmi2GetBooleanStatus": _STATUS,
    "fmi2GetStringStatus": _STATUS,
}


WRONG_STATE = [(s, f) for f, allowed in SPEC_ALLOWED.items() for s in fmi_states.REACHABLE if s not in allowed]
RIGHT_STATE = [(s, f) for f, allowed in SPEC_ALLOWED.items() for s in fmi_states.REACHABLE if s in allowed]


def test_the_state_table_covers_every_state_restricted_function(fmus):
    """The table plus the four functions without a state restriction are the 34 functions
    of FMI 2.0 co-simulation, and both binaries export all of them."""
    unrestricted = {"fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2Instantiate", "fmi2FreeInstance"}
    assert len(SPEC_ALLOWED) == 30 and not unrestricted & set(SPEC_ALLOWED)
    for path in fmus:
        lib = fmi_raw.Fmu(path).lib
        for name in set(SPEC_ALLOWED) | unrestricted:
            assert getattr(lib, name) is not None, name
    assert len(WRONG_STATE) + len(RIGHT_STATE) == 30 * len(fmi_states.REACHABLE)


@pytest.mark.parametrize("which", ["plant_fmu", "controller_fmu"])
@pytest.mark.parametrize("state,call", WRONG_STATE, ids=[f"{s}-{c}" for s, c in WRONG_STATE])
def test_calls_in_a_wrong_state_fail_and_say_so(request, which, state, call):
    fmu = request.getfixturevalue(which)
    inst = fmi_states.prepared(fmu, state)
    assert fmi_states.call(inst, call) == ERROR, inst.messages()
    text = inst.messages()
    assert call in text and "not allowed in state" in text, text
    # The refused call changed nothing: the instance is still in its state, and runs again
    # after fmi2Reset.
    fmi_states.still_in(inst, state)
    assert inst.L.fmi2Reset(inst.c) == OK
    assert inst.init() == OK and inst.step(0.0, 1e-3) == OK, inst.messages()
    fmi_states.release(inst)


@pytest.mark.parametrize("which", ["plant_fmu", "controller_fmu"])
@pytest.mark.parametrize("state,call", RIGHT_STATE, ids=[f"{s}-{c}" for s, c in RIGHT_STATE])
def test_calls_in_an_allowed_state_pass_the_state_check(request, which, state, call):
    """The other half of the table: no state the standard allows is refused (a function the
    FMUs do not provide still returns fmi2Error, with its own reason)."""
    fmu = request.getfixturevalue(which)
    inst = fmi_states.prepared(fmu, state)
    status = fmi_states.call(inst, call)
    assert "not allowed in state" not in inst.messages(), inst.messages()
    unsupported = ("fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives")
    if call in unsupported:
        assert status == ERROR and ("not provided" in inst.messages() or "held constant" in inst.messages())
    elif call == "fmi2GetDirectionalDerivative" and which == "controller_fmu":
        assert status == ERROR and "does not provide directional derivatives" in inst.messages()
    elif call in ("fmi2SetInteger", "fmi2SetBoolean", "fmi2SetString") and state == "stepComplete":
        if fmi_states.sets_tunable(fmu, call):  # a tunable parameter: settable between steps
            assert status == OK, inst.messages()
        else:
            assert status == ERROR and "cannot be set" in inst.messages()  # fixed parameters
    elif call in ("fmi2GetIntegerStatus", "fmi2GetStringStatus"):
        assert status == fmi_raw.DISCARD  # no such status to report
    else:
        assert status == OK, inst.messages()
    fmi_states.release(inst)


def test_every_call_on_a_null_instance_is_an_error(plant_fmu):
    """Before fmi2Instantiate and after fmi2FreeInstance there is no instance: every function
    refuses a NULL component and never dereferences it."""
    inst = fmi_states.prepared(plant_fmu, "stepComplete")
    c = inst.c
    inst.c = None
    for call in SPEC_ALLOWED:
        assert fmi_states.call(inst, call) == ERROR, call
    inst.c = c
    fmi_states.release(inst)
