"""The FMI 3.0 state machines of both FMI 3.0 archives (target/fmu/fmi3/): every function of
fmi3Functions.h in every state these FMUs can be in, for co-simulation (with and without
event mode) and model exchange, against tables written here from the standard (FMI 3.0.2,
sections 2.3, 3.2 and 4.2; where 3.0.2 is silent, the clarifications of the standard's
development version: fmi3Get{Type} in Instantiated returns the start values, and the
states of fmi3GetVariableDependencies), not from the FMUs' code.

A call in a state the standard does not allow returns fmi3Error, names the call and the
state, and — as FMI 3.0 prescribes for every fmi3Error — leaves the instance in Terminated,
from which fmi3Reset recovers."""

from __future__ import annotations

import ctypes as C

import pytest

from tests.support import fmi3_raw
from tests.support.build import FMI3_CONTROLLER_FMU, FMI3_PLANT_FMU
from tests.support.fmi3_raw import ERROR, OK

# The states of the standard, per interface.
CS_STATES = (
    "Instantiated",
    "ConfigurationMode",
    "InitializationMode",
    "EventMode",
    "StepMode",
    "StepDiscarded",
    "IntermediateUpdateMode",
    "ReconfigurationMode",
    "Terminated",
)
ME_STATES = (
    "Instantiated",
    "ConfigurationMode",
    "InitializationMode",
    "EventMode",
    "ContinuousTimeMode",
    "ReconfigurationMode",
    "Terminated",
)
ALL = frozenset(CS_STATES) | frozenset(ME_STATES)

_GET = frozenset(
    {
        "Instantiated",
        "InitializationMode",
        "EventMode",
        "ContinuousTimeMode",
        "StepMode",
        "StepDiscarded",
        "IntermediateUpdateMode",
        "Terminated",
    }
)
_SET_FLOAT = frozenset(
    {
        "Instantiated",
        "ConfigurationMode",
        "InitializationMode",
        "EventMode",
        "ContinuousTimeMode",
        "StepMode",
        "IntermediateUpdateMode",
        "ReconfigurationMode",
    }
)
_SET = frozenset(
    {"Instantiated", "ConfigurationMode", "InitializationMode", "EventMode", "StepMode", "ReconfigurationMode"}
)
_DERIVATIVES = frozenset({"InitializationMode", "EventMode", "ContinuousTimeMode", "StepMode", "Terminated"})
_ME_GET = frozenset({"InitializationMode", "EventMode", "ContinuousTimeMode", "Terminated"})
NEVER = frozenset()

COMMON = {
    "fmi3SetDebugLogging": ALL,
    "fmi3Reset": ALL,
    "fmi3GetFMUState": ALL,
    "fmi3SetFMUState": ALL,
    "fmi3FreeFMUState": ALL,
    "fmi3SerializedFMUStateSize": ALL,
    "fmi3SerializeFMUState": ALL,
    "fmi3DeserializeFMUState": ALL,
    "fmi3EnterInitializationMode": frozenset({"Instantiated"}),
    "fmi3ExitInitializationMode": frozenset({"InitializationMode"}),
    "fmi3ExitConfigurationMode": frozenset({"ConfigurationMode", "ReconfigurationMode"}),
    **{f"fmi3Get{t}": _GET for t in fmi3_raw.CTYPES},
    "fmi3SetFloat32": _SET_FLOAT,
    "fmi3SetFloat64": _SET_FLOAT,
    **{f"fmi3Set{t}": _SET for t in fmi3_raw.CTYPES if t not in ("Float32", "Float64")},
    "fmi3GetClock": frozenset({"EventMode"}),
    "fmi3SetClock": frozenset({"EventMode"}),
    "fmi3GetIntervalDecimal": frozenset({"InitializationMode", "EventMode"}),
    "fmi3GetIntervalFraction": frozenset({"InitializationMode", "EventMode"}),
    **{
        f: frozenset({"InitializationMode"})
        for f in (
            "fmi3GetShiftDecimal",
            "fmi3GetShiftFraction",
            "fmi3SetIntervalDecimal",
            "fmi3SetIntervalFraction",
            "fmi3SetShiftDecimal",
            "fmi3SetShiftFraction",
        )
    },
    "fmi3GetNumberOfVariableDependencies": _GET - {"StepDiscarded"},
    "fmi3GetVariableDependencies": _GET - {"StepDiscarded"},
    "fmi3GetDirectionalDerivative": _DERIVATIVES,
    "fmi3GetAdjointDerivative": _DERIVATIVES,
    "fmi3EvaluateDiscreteStates": frozenset({"EventMode"}),
    "fmi3UpdateDiscreteStates": frozenset({"EventMode"}),
    # Scheduled execution: no co-simulation or model-exchange state allows it.
    "fmi3ActivateModelPartition": NEVER,
}
ME_ONLY = {
    "fmi3EnterContinuousTimeMode": frozenset({"EventMode"}),
    "fmi3CompletedIntegratorStep": frozenset({"ContinuousTimeMode"}),
    "fmi3SetTime": frozenset({"ContinuousTimeMode"}),
    "fmi3SetContinuousStates": frozenset({"ContinuousTimeMode"}),
    "fmi3GetContinuousStateDerivatives": _ME_GET,
    "fmi3GetEventIndicators": _ME_GET,
    "fmi3GetContinuousStates": _ME_GET,
    "fmi3GetNominalsOfContinuousStates": _ME_GET,
    "fmi3GetNumberOfEventIndicators": frozenset({"Instantiated", "EventMode"}),
    "fmi3GetNumberOfContinuousStates": frozenset({"Instantiated", "EventMode"}),
}
CS_ONLY = {
    "fmi3EnterStepMode": frozenset({"EventMode"}),
    "fmi3DoStep": frozenset({"StepMode"}),
    "fmi3GetOutputDerivatives": frozenset({"StepMode", "StepDiscarded", "IntermediateUpdateMode", "Terminated"}),
}
# Functions whose states depend on the interface.
CS_TABLE = {
    **COMMON,
    **{f: NEVER for f in ME_ONLY},
    **CS_ONLY,
    "fmi3EnterEventMode": frozenset({"StepMode"}),
    "fmi3EnterConfigurationMode": frozenset({"Instantiated", "StepMode"}),
    "fmi3Terminate": frozenset({"EventMode", "StepMode", "StepDiscarded", "ReconfigurationMode"}),
}
ME_TABLE = {
    **COMMON,
    **ME_ONLY,
    **{f: NEVER for f in CS_ONLY},
    "fmi3EnterEventMode": frozenset({"ContinuousTimeMode"}),
    "fmi3EnterConfigurationMode": frozenset({"Instantiated", "EventMode"}),
    "fmi3Terminate": frozenset({"EventMode", "ContinuousTimeMode", "ReconfigurationMode"}),
}
TABLES = {"CS": CS_TABLE, "CS-events": CS_TABLE, "ME": ME_TABLE}
OTHER_INTERFACE = {"CS": set(ME_ONLY), "CS-events": set(ME_ONLY), "ME": set(CS_ONLY)}
UNRESTRICTED = {
    "fmi3GetVersion",
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateScheduledExecution",
    "fmi3FreeInstance",
}
# The states these FMUs can be in (no structural parameters, clocks, intermediate update;
# fmi3DoStep never returns fmi3Discard); "TerminatedByError" is Terminated reached by an
# fmi3Error rather than fmi3Terminate.
REACHABLE = {
    "CS": ("Instantiated", "InitializationMode", "StepMode", "Terminated", "TerminatedByError"),
    "CS-events": ("Instantiated", "InitializationMode", "EventMode", "StepMode", "Terminated"),
    "ME": ("Instantiated", "InitializationMode", "EventMode", "ContinuousTimeMode", "Terminated", "TerminatedByError"),
}


@pytest.fixture(scope="module")
def fmi3_fmus(fmus):
    return {"plant": fmi3_raw.Fmu(FMI3_PLANT_FMU), "controller": fmi3_raw.Fmu(FMI3_CONTROLLER_FMU)}


def test_the_tables_cover_every_function_of_the_header(fmi3_fmus):
    """The tables plus the five unrestricted functions are the 75 functions of
    fmi3Functions.h, and both binaries export all of them."""
    header = set(fmi3_raw.header_functions())
    assert len(header) == 75
    for table in (CS_TABLE, ME_TABLE):
        assert set(table) | UNRESTRICTED == header
    for f in fmi3_fmus.values():
        for name in header:
            assert getattr(f.lib, name) is not None, name


def _instance(fmu, interface):
    return fmu.instance(interface="ME" if interface == "ME" else "CS", event_mode=interface == "CS-events")


def _in_state(fmu, interface, state):
    """A fresh instance brought to one of the reachable states."""
    inst = _instance(fmu, interface)
    assert inst.c, inst.messages()
    if state != "Instantiated":
        assert inst.enter(stop=10.0) == OK
    if state in ("EventMode", "ContinuousTimeMode", "StepMode", "Terminated", "TerminatedByError"):
        assert inst.exit() == OK, inst.messages()
    if interface == "CS-events" and state in ("StepMode", "Terminated"):
        assert inst.event_iteration()[0] == OK and inst.L.fmi3EnterStepMode(inst.c) == OK
    if state == "ContinuousTimeMode":
        assert inst.event_iteration()[0] == OK and inst.L.fmi3EnterContinuousTimeMode(inst.c) == OK
    if state == "Terminated":
        assert inst.L.fmi3Terminate(inst.c) == OK
    if state == "TerminatedByError":
        assert inst.get_typed("Float64", [10**6], 1)[0] == ERROR  # an unknown value reference
    inst.log.clear()
    return inst


def _first(fmu, type_, causality):
    return next(v for v in fmu.md.modelVariables if v.type == type_ and v.causality == causality)


def _call(inst, name):
    """Calls one FMI 3.0 function with valid arguments; returns its status."""
    fmu, L, c = inst.fmu, inst.L, inst.c
    n = fmu.md.numberOfContinuousStates
    z = fmu.md.numberOfEventIndicators
    none = (C.c_uint32 * 1)()
    out = fmi3_raw.size(_first(fmu, "Float64", "output"))
    if name == "fmi3SetDebugLogging":
        return L.fmi3SetDebugLogging(c, True, 0, None)
    if name == "fmi3Reset":
        return L.fmi3Reset(c)
    if name == "fmi3EnterInitializationMode":
        return inst.enter()
    if name == "fmi3ExitInitializationMode":
        return inst.exit()
    if name in (
        "fmi3EnterConfigurationMode",
        "fmi3ExitConfigurationMode",
        "fmi3Terminate",
        "fmi3EnterEventMode",
        "fmi3EvaluateDiscreteStates",
        "fmi3EnterContinuousTimeMode",
        "fmi3EnterStepMode",
    ):
        return getattr(L, name)(c)
    if name == "fmi3GetFloat64":
        return inst.get_typed("Float64", [_first(fmu, "Float64", "output").valueReference], out)[0]
    if name == "fmi3SetFloat64":
        v = _first(fmu, "Float64", "input")
        return inst.set_typed("Float64", [v.valueReference], [float(v.start.split()[0])] * fmi3_raw.size(v))
    if name in ("fmi3GetBinary", "fmi3SetBinary"):
        return getattr(L, name)(c, none, 0, None, None, 0)
    if name.startswith(("fmi3Get", "fmi3Set")) and name[7:] in fmi3_raw.CTYPES:
        return getattr(L, name)(c, none, 0, None, 0)  # an empty call: the state check only
    if name in ("fmi3GetClock", "fmi3SetClock", "fmi3GetShiftDecimal", "fmi3SetIntervalDecimal", "fmi3SetShiftDecimal"):
        return getattr(L, name)(c, none, 0, None)
    if name in ("fmi3GetIntervalDecimal", "fmi3GetShiftFraction", "fmi3SetIntervalFraction", "fmi3SetShiftFraction"):
        return getattr(L, name)(c, none, 0, None, None)
    if name == "fmi3GetIntervalFraction":
        return L.fmi3GetIntervalFraction(c, none, 0, None, None, None)
    if name == "fmi3GetNumberOfVariableDependencies":
        return L.fmi3GetNumberOfVariableDependencies(
            c, _first(fmu, "Float64", "output").valueReference, C.byref(C.c_size_t())
        )
    if name == "fmi3GetVariableDependencies":
        return inst.dependencies(_first(fmu, "Float64", "output").name)[0]
    if name == "fmi3GetFMUState":
        s, state = inst.get_state()
        if state:
            inst._made.append(state)
        return s
    if name == "fmi3SetFMUState":
        return inst.set_state(inst._donor_state)
    if name == "fmi3FreeFMUState":
        s = inst.free_state(inst._donor_state)
        if s == OK:
            inst._donor_state = None
        return s
    if name == "fmi3SerializedFMUStateSize":
        return L.fmi3SerializedFMUStateSize(c, inst._donor_state, C.byref(C.c_size_t()))
    if name == "fmi3SerializeFMUState":
        return L.fmi3SerializeFMUState(
            c, inst._donor_state, C.create_string_buffer(len(inst._donor_bytes)), len(inst._donor_bytes)
        )
    if name == "fmi3DeserializeFMUState":
        s, state = inst.deserialize(inst._donor_bytes)
        if state:
            inst._made.append(state)
        return s
    if name in ("fmi3GetDirectionalDerivative", "fmi3GetAdjointDerivative"):
        unknown = "der(qd)" if "der(qd)" in fmu.vars else _first(fmu, "Float64", "output").name
        known = _first(fmu, "Float64", "input").name
        if name == "fmi3GetDirectionalDerivative":
            return inst.directional([unknown], [known], [1.0] * fmi3_raw.size(fmu.vars[known]))[0]
        return inst.adjoint([unknown], [known], [1.0] * fmi3_raw.size(fmu.vars[unknown]))[0]
    if name == "fmi3UpdateDiscreteStates":
        return inst.update_discrete_states()[0]
    if name == "fmi3CompletedIntegratorStep":
        return inst.completed_step()[0]
    if name == "fmi3SetTime":
        return inst.set_time(0.0)
    if name == "fmi3SetContinuousStates":
        return inst.set_states([0.5] * n)  # a valid point (every joint within its stops)
    if name in ("fmi3GetContinuousStateDerivatives", "fmi3GetContinuousStates", "fmi3GetNominalsOfContinuousStates"):
        return inst.vector(name, n)[0]
    if name == "fmi3GetEventIndicators":
        return inst.vector(name, z)[0]
    if name in ("fmi3GetNumberOfEventIndicators", "fmi3GetNumberOfContinuousStates"):
        return getattr(L, name)(c, C.byref(C.c_size_t()))
    if name == "fmi3DoStep":
        return inst.step(0.0, 1e-3)[0]
    if name == "fmi3GetOutputDerivatives":
        v = _first(fmu, "Float64", "output")
        return L.fmi3GetOutputDerivatives(
            c, (C.c_uint32 * 1)(v.valueReference), 1, (C.c_int32 * 1)(1), (C.c_double * 12)(), fmi3_raw.size(v)
        )
    if name == "fmi3ActivateModelPartition":
        return L.fmi3ActivateModelPartition(c, 0, 0.0)
    raise AssertionError(f"no call for {name}")


def _prepared(fmu, interface, state):
    """An instance in `state`, holding an FMU state (and its bytes) of another instance of
    the same interface to pass."""
    donor = _in_state(fmu, interface, "Instantiated" if state == "Instantiated" else "InitializationMode")
    s, donor_state = donor.get_state()
    assert s == OK
    s, data = donor.serialize(donor_state)
    assert s == OK
    inst = _in_state(fmu, interface, state)
    inst._donor, inst._donor_state, inst._donor_bytes, inst._made = donor, donor_state, data, []
    return inst


def _release(inst):
    for st in inst._made:
        inst.free_state(st)
    if inst._donor_state is not None:
        assert inst._donor.free_state(inst._donor_state) == OK
    inst._donor.free()
    inst.free()


def _now_terminated(inst, interface):
    """The instance is in Terminated: values readable, initialization refused, fmi3Reset and a
    new run work."""
    assert inst.get_typed("Float64", [0], 1)[0] == OK, inst.messages()
    assert inst.enter() == ERROR and "not allowed in state Terminated" in inst.messages()
    assert inst.L.fmi3Reset(inst.c) == OK
    assert inst.init() == OK, inst.messages()
    if interface == "CS":  # without event mode: StepMode
        assert inst.step(0.0, 1e-3)[0] == OK, inst.messages()
    else:
        assert inst.event_iteration()[0] == OK, inst.messages()


def _cases(right: bool):
    out = []
    for interface, table in TABLES.items():
        for f, allowed in table.items():
            for state in REACHABLE[interface]:
                spec_state = "Terminated" if state == "TerminatedByError" else state
                if (spec_state in allowed) == right:
                    out.append((interface, state, f))
    return out


WRONG, RIGHT = _cases(False), _cases(True)


@pytest.mark.parametrize("which", ["plant", "controller"])
@pytest.mark.parametrize("interface,state,call", WRONG, ids=[f"{i}-{s}-{c}" for i, s, c in WRONG])
def test_calls_in_a_wrong_state_fail_say_so_and_terminate(fmi3_fmus, which, interface, state, call):
    inst = _prepared(fmi3_fmus[which], interface, state)
    assert _call(inst, call) == ERROR, inst.messages()
    text = inst.messages()
    if call in OTHER_INTERFACE[interface]:
        other = "model exchange" if interface != "ME" else "co-simulation"
        mine = "co-simulation" if interface != "ME" else "model exchange"
        assert f"{call} is a {other} function; this instance was instantiated for {mine}" in text, text
    elif call == "fmi3ActivateModelPartition":
        assert "is a scheduled execution function" in text, text
    else:
        spec_state = "Terminated" if state == "TerminatedByError" else state
        assert f"{call} is not allowed in state {spec_state}" in text, text
    _now_terminated(inst, interface)
    _release(inst)


# Functions of what these FMUs do not have: in an allowed state they fail with their reason.
UNSUPPORTED = {
    "fmi3EnterConfigurationMode": "no structural parameters",
    "fmi3GetOutputDerivatives": "not provided (maxOutputDerivativeOrder = 0)",
}


@pytest.mark.parametrize("which", ["plant", "controller"])
@pytest.mark.parametrize("interface,state,call", RIGHT, ids=[f"{i}-{s}-{c}" for i, s, c in RIGHT])
def test_calls_in_an_allowed_state_pass_the_state_check(fmi3_fmus, which, interface, state, call):
    inst = _prepared(fmi3_fmus[which], interface, state)
    status = _call(inst, call)
    text = inst.messages()
    assert "not allowed in state" not in text, text
    if call in UNSUPPORTED:
        assert status == ERROR and UNSUPPORTED[call] in text, text
    elif call in ("fmi3GetDirectionalDerivative", "fmi3GetAdjointDerivative") and which == "controller":
        assert status == ERROR and "does not provide directional derivatives" in text, text
    elif call == "fmi3EnterEventMode" and interface == "CS":
        assert status == ERROR and "eventModeUsed = false" in text, text
    else:
        assert status == OK, text
    _release(inst)


@pytest.mark.parametrize("which", ["plant", "controller"])
def test_every_call_on_a_null_instance_is_an_error(fmi3_fmus, which):
    """No instance: every function refuses a NULL instance and never dereferences it."""
    inst = _prepared(fmi3_fmus[which], "CS", "StepMode")
    c = inst.c
    inst.c = None
    for call in set(CS_TABLE):
        assert _call(inst, call) == ERROR, call
    inst.c = c
    _release(inst)


def test_free_instance_of_null_is_ignored(fmi3_fmus):
    fmi3_fmus["plant"].lib.fmi3FreeInstance(None)
