"""The harness of the FMI 2.0 state-machine tests: instances brought to each state a master can
reach, every state-restricted function called with valid arguments, and the checks that a
refused call left the instance where it was (co-simulation; the model-exchange tests bring
their instances to their states and reuse the calls)."""

from __future__ import annotations

from tests.support import fmi_raw
from tests.support.fmi_raw import ERROR, MODEL_EXCHANGE, OK

# The states a master can bring these FMUs into. fmi2DoStep never returns fmi2Pending or
# fmi2Discard, so stepInProgress, stepCanceled and stepFailed do not occur; fatal needs a
# panic inside the FMU.
REACHABLE = ("instantiated", "initializationMode", "stepComplete", "terminated", "error")


def in_state(fmu, state):
    """A fresh instance brought to one of the REACHABLE states."""
    inst = fmu.instance()
    if state != "instantiated":
        assert inst.setup(stop=10.0) == OK and inst.enter() == OK
    if state in ("stepComplete", "terminated", "error"):
        assert inst.exit() == OK, inst.messages()
    if state == "terminated":
        assert inst.L.fmi2Terminate(inst.c) == OK
    if state == "error":
        assert inst.step(0.0, -1.0) == ERROR  # a refused argument: the instance is in Error
    inst.log.clear()
    return inst


def first_variable(fmu, *, types, causalities):
    """The name of the first variable of one of `types` with one of `causalities`."""
    return next(v.name for v in fmu.md.modelVariables if v.type in types and v.causality in causalities)


def sets_tunable(fmu, name) -> bool:
    """Whether `call(inst, name)` sets a tunable parameter (PumaPlant's first Integer
    parameter, fault.kind, is tunable: it acts only after the fault's onset)."""
    if name != "fmi2SetInteger":
        return False
    integer = first_variable(fmu, types=("Integer", "Enumeration"), causalities=("parameter",))
    return next(v.variability for v in fmu.md.modelVariables if v.name == integer) == "tunable"


def call(inst, name):
    """Calls one FMI function with valid arguments; returns its status."""
    fmu, L, c = inst.fmu, inst.L, inst.c
    C = fmi_raw.C

    def vr(n):
        return (C.c_uint * 1)(inst.vr(n))

    real_out = first_variable(fmu, types=("Real",), causalities=("output",))
    real_in = first_variable(fmu, types=("Real",), causalities=("input",))
    integer = first_variable(fmu, types=("Integer", "Enumeration"), causalities=("parameter",))
    boolean = first_variable(fmu, types=("Boolean",), causalities=("parameter",))
    if name == "fmi2SetDebugLogging":
        return L.fmi2SetDebugLogging(c, 1, 0, None)
    if name == "fmi2SetupExperiment":
        return inst.setup()
    if name == "fmi2EnterInitializationMode":
        return inst.enter()
    if name == "fmi2ExitInitializationMode":
        return inst.exit()
    if name == "fmi2Terminate":
        return L.fmi2Terminate(c)
    if name == "fmi2Reset":
        return L.fmi2Reset(c)
    if name == "fmi2GetReal":
        return L.fmi2GetReal(c, vr(real_out), 1, (C.c_double * 1)())
    if name == "fmi2GetInteger":
        return L.fmi2GetInteger(c, vr(integer), 1, (C.c_int * 1)())
    if name == "fmi2GetBoolean":
        return L.fmi2GetBoolean(c, vr(boolean), 1, (C.c_int * 1)())
    if name == "fmi2GetString":
        return L.fmi2GetString(c, vr("telemetry"), 1, (C.c_char_p * 1)())
    if name == "fmi2SetReal":
        return L.fmi2SetReal(c, vr(real_in), 1, (C.c_double * 1)(0.0))
    if name == "fmi2SetInteger":
        return L.fmi2SetInteger(c, vr(integer), 1, (C.c_int * 1)(int(fmu.vars[integer].start)))
    if name == "fmi2SetBoolean":
        return L.fmi2SetBoolean(c, vr(boolean), 1, (C.c_int * 1)(int(fmu.vars[boolean].start == "true")))
    if name == "fmi2SetString":
        return L.fmi2SetString(c, vr("telemetry"), 1, (C.c_char_p * 1)(b""))
    if name == "fmi2GetFMUstate":
        s, state = inst.get_state()
        if state:
            inst._made_states.append(state)
        return s
    if name in ("fmi2SetFMUstate", "fmi2FreeFMUstate", "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate"):
        state = inst._donor_state
        if name == "fmi2SetFMUstate":
            return inst.set_state(state)
        if name == "fmi2FreeFMUstate":
            s = inst.free_state(state)
            if s == OK:
                inst._donor_state = None  # freed by this call
            return s
        size = C.c_size_t()
        if name == "fmi2SerializedFMUstateSize":
            return L.fmi2SerializedFMUstateSize(c, state, C.byref(size))
        buf = C.create_string_buffer(inst._donor_bytes_len)
        return L.fmi2SerializeFMUstate(c, state, buf, inst._donor_bytes_len)
    if name == "fmi2DeSerializeFMUstate":
        s, state = inst.deserialize(inst._donor_bytes)
        if state:
            inst._made_states.append(state)
        return s
    if name == "fmi2GetDirectionalDerivative":
        return L.fmi2GetDirectionalDerivative(
            c, vr(real_out), 1, vr(real_in), 1, (C.c_double * 1)(1.0), (C.c_double * 1)()
        )
    if name == "fmi2SetRealInputDerivatives":
        return L.fmi2SetRealInputDerivatives(c, vr(real_in), 1, (C.c_int * 1)(1), (C.c_double * 1)(0.0))
    if name == "fmi2GetRealOutputDerivatives":
        return L.fmi2GetRealOutputDerivatives(c, vr(real_out), 1, (C.c_int * 1)(1), (C.c_double * 1)())
    if name == "fmi2DoStep":
        return inst.step(0.0, 1e-3)
    if name == "fmi2CancelStep":
        return L.fmi2CancelStep(c)
    if name == "fmi2GetStatus":
        return L.fmi2GetStatus(c, 0, C.byref(C.c_int()))  # fmi2DoStepStatus
    if name == "fmi2GetRealStatus":
        return L.fmi2GetRealStatus(c, 2, C.byref(C.c_double()))  # fmi2LastSuccessfulTime
    if name == "fmi2GetIntegerStatus":
        return L.fmi2GetIntegerStatus(c, 0, C.byref(C.c_int()))
    if name == "fmi2GetBooleanStatus":
        return L.fmi2GetBooleanStatus(c, 3, C.byref(C.c_int()))  # fmi2Terminated
    if name == "fmi2GetStringStatus":
        return L.fmi2GetStringStatus(c, 1, C.byref(C.c_char_p()))  # fmi2PendingStatus
    raise AssertionError(f"no call for {name}")


def prepared(fmu, state, bring=None, donor_in="stepComplete"):
    """An instance in `state`, with an FMU state of another instance (and its bytes) to pass;
    `bring` (default `in_state`) and `donor_in` bring instances of another interface to their
    states."""
    bring = bring or in_state
    donor = bring(fmu, donor_in)
    s, donor_state = donor.get_state()
    assert s == OK
    s, data = donor.serialize(donor_state)
    assert s == OK
    inst = bring(fmu, state)
    inst._donor, inst._donor_state, inst._donor_bytes, inst._donor_bytes_len = donor, donor_state, data, len(data)
    inst._made_states = []
    return inst


def release(inst):
    """Frees an instance made by `prepared`, its donor and every FMU state made on the way."""
    for st in inst._made_states:
        inst.free_state(st)
    if inst._donor_state is not None:
        assert inst._donor.free_state(inst._donor_state) == OK
    inst._donor.free()
    inst.free()


def still_in(inst, state):
    """The instance is still in `state`: a call only that state allows succeeds."""
    probe = {
        "instantiated": lambda: inst.setup(),
        "initializationMode": lambda: inst.exit(),
        "stepComplete": lambda: inst.step(0.0, 1e-3),
        "terminated": lambda: inst.L.fmi2GetBooleanStatus(inst.c, 3, fmi_raw.C.byref(fmi_raw.C.c_int())),
        "error": lambda: inst.L.fmi2GetReal(inst.c, (fmi_raw.C.c_uint * 1)(1), 1, (fmi_raw.C.c_double * 1)()),
    }[state]
    assert probe() == OK, (state, inst.messages())
    if state in ("terminated", "error"):  # and one it forbids fails
        assert inst.step(0.0, 1e-3) == ERROR


def me_instance(fmu, params=None, start=0.0, stop=None):
    """A model-exchange instance after initialization and the first event iteration, in
    continuous-time mode."""
    inst = fmu.instance(fmu_type=MODEL_EXCHANGE)
    assert inst.c, inst.messages()
    assert inst.init(params, stop=stop) == OK, inst.messages()
    s, info, _ = inst.event_iteration()
    assert s == OK and inst.enter_continuous_time_mode() == OK, inst.messages()
    return inst
