"""The FMI 3.0 archives (target/fmu/fmi3/PumaPlant.fmu, PumaController.fmu) through
independent importers, against the FMI 2.0 archives built from the same model code:

- fmpy validate (the FMI 3.0 schema and rules), the terminals against the FMI 3.0 XSD;
- fmpy's simulate_fmu as model exchange (CVode, Euler) and as co-simulation with event mode
  off and on and early return allowed: equal to the FMI 2.0 runs;
- a closed loop through fmpy's FMU3Slave (step mode; event mode; event mode with early
  return and communication steps longer than the controller's period): equal to the FMI 2.0
  loop;
- arrays (nValues ≠ nValueReferences), Enumerations, directional and adjoint derivatives,
  per-element dependencies against the hand derivation of tests/fmi/test_model_description.py, FMU states,
  early return at the model's time events, eventHandlingNeeded, and bad input.

The state tables of the FMI 3.0 calls are tests/fmi3/test_state_machine.py; the C master under gcc
and mingw/Wine tests/platforms/test_fmi3_win64.py; the Rust `fmi` crate fmu/cosim/tests/fmi3.rs."""

from __future__ import annotations

import itertools
import math
import re
import zipfile

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

from pumaftc.masters import cosim
from tests.fmi.test_bad_input import INVALID
from tests.fmi.test_model_description import INITIAL_DEPS
from tests.support import fmi3_raw, fmi_raw
from tests.support.build import CONTROLLER_FMU, FMI3_CONTROLLER_FMU, FMI3_PLANT_FMU, PLANT_FMU
from tests.support.fmi3_raw import ERROR, OK

Q = [f"q[{i}]" for i in range(1, 7)]
QD = [f"qd[{i}]" for i in range(1, 7)]
TAU = [f"tau[{i}]" for i in range(1, 7)]


@pytest.fixture(scope="module")
def paths(fmus):
    """(FMI 2.0 plant, FMI 2.0 controller, FMI 3.0 plant, FMI 3.0 controller)."""
    return (*fmus, FMI3_PLANT_FMU, FMI3_CONTROLLER_FMU)


@pytest.fixture(scope="module")
def plant3(paths):
    return fmi3_raw.Fmu(paths[2])


@pytest.fixture(scope="module")
def controller3(paths):
    return fmi3_raw.Fmu(paths[3])


# ------------------------------------------------------------------------------------------
# The archives and their descriptions


@pytest.mark.parametrize("which", [2, 3])
def test_fmpy_validate_finds_no_problem(paths, which):
    assert validate_fmu(str(paths[which])) == []


def test_archives_carry_the_fmi3_platform_tuples_and_the_fmi2_ones_stay_fmi2(paths):
    for fmi2, fmi3 in ((paths[0], paths[2]), (paths[1], paths[3])):
        ident = fmi2.stem
        two, three = set(zipfile.ZipFile(fmi2).namelist()), set(zipfile.ZipFile(fmi3).namelist())
        assert f"binaries/x86_64-linux/{ident}.so" in three
        assert "terminalsAndIcons/terminalsAndIcons.xml" in three and "documentation/index.html" in three
        assert not any(n.startswith("binaries/linux64") for n in three)
        # The Windows binary comes in both or neither (fmu/build.sh builds it for both).
        assert (f"binaries/win64/{ident}.dll" in two) == (f"binaries/x86_64-windows/{ident}.dll" in three)
        # The FMI 2.0 archive is FMI 2.0 only (libcosim reads FMI 1.0 and 2.0).
        assert read_model_description(str(fmi2)).fmiVersion == "2.0"
        assert read_model_description(str(fmi3)).fmiVersion == "3.0"
        assert not any(n.startswith(("binaries/x86_64", "terminalsAndIcons")) for n in two)
        # One binary serves both standards.
        with zipfile.ZipFile(fmi2) as z2, zipfile.ZipFile(fmi3) as z3:
            assert z2.read(f"binaries/linux64/{ident}.so") == z3.read(f"binaries/x86_64-linux/{ident}.so")


def unit(v):
    """A variable's unit: its own or its declared type's (the FMUs declare units by type)."""
    return v.unit or (v.declaredType.unit if v.declaredType is not None else None)


def test_arrays_enumerations_units_and_the_independent_time(plant3, controller3):
    for f, arrays in (
        (plant3, ("q", "qd", "tau", "q0", "tau_max", "der(q)", "der(qd)")),
        (controller3, ("q", "qd", "tau", "Kp", "design.pole_re")),
    ):
        v = f.vars
        time = [x for x in f.md.modelVariables if x.causality == "independent"]
        assert [x.name for x in time] == ["time"] and time[0].valueReference == 0 and unit(time[0]) == "s"
        for name in arrays:
            assert v[name].type == "Float64" and v[name].dimensions, name
        assert [fmi3_raw.size(v[n]) for n in ("q", "qd", "tau")] == [6, 6, 6]
        assert unit(v["q"]) == "rad" and unit(v["qd"]) == "rad/s" and unit(v["tau"]) == "N.m"
    # The choices are Enumerations with the FMI 2.0 codes as item values.
    for fmi3, fmi2 in (
        (plant3, read_model_description(str(PLANT_FMU))),
        (controller3, read_model_description(str(CONTROLLER_FMU))),
    ):
        two = {x.name: x for x in fmi2.modelVariables}
        enums = [x for x in fmi3.md.modelVariables if x.type == "Enumeration"]
        assert enums
        for e in enums:
            assert fmi3.items(e.name) == cosim.choices(two[e.name]), e.name
            assert two[e.name].type == "Integer"
    assert plant3.md.numberOfContinuousStates == 12 and plant3.md.numberOfEventIndicators == 12
    assert controller3.md.numberOfContinuousStates == 0 and controller3.md.numberOfEventIndicators == 0
    assert plant3.md.coSimulation.hasEventMode and plant3.md.coSimulation.mightReturnEarlyFromDoStep
    assert plant3.md.coSimulation.canHandleVariableCommunicationStepSize


def test_terminals_follow_the_fmi3_schema_and_connect_the_two_fmus(paths):
    from lxml import etree

    schema = etree.XMLSchema(
        etree.parse(str(fmi3_raw.HEADER.parents[1] / "schema" / "fmi3" / "fmi3TerminalsAndIcons.xsd"))
    )
    terminals = {}
    for p in paths[2:]:
        with zipfile.ZipFile(p) as z:
            doc = etree.fromstring(z.read("terminalsAndIcons/terminalsAndIcons.xml"))
        schema.assertValid(doc)
        t = doc.find("Terminals/Terminal")
        assert t.get("name") == "joints" and t.get("matchingRule") == "plug"
        md = read_model_description(str(p))
        v = {x.name: x for x in md.modelVariables}
        terminals[p.stem] = {m.get("memberName"): v[m.get("variableName")] for m in t.findall("TerminalMemberVariable")}
    plant, ctrl = terminals["PumaPlant"], terminals["PumaController"]
    assert set(plant) == set(ctrl) == {"q", "qd", "tau"}
    for m in plant:
        assert {plant[m].causality, ctrl[m].causality} == {"input", "output"}, m
        assert fmi3_raw.size(plant[m]) == fmi3_raw.size(ctrl[m]) and unit(plant[m]) == unit(ctrl[m]), m


def test_the_model_description_agrees_with_the_binary(plant3, controller3):
    """Every variable of the XML reads with its type's getter (arrays with their length as
    nValues) and gives its start value in Instantiated; inputs and parameters take their own
    start value back in initialization mode, outputs refuse any; after initialization only
    inputs and tunable parameters are settable."""
    for f in (plant3, controller3):
        inst = f.instance()
        for v in f.md.modelVariables:
            s, value = inst.get(v.name)
            assert s == OK, (v.name, inst.messages())
            if v.start is not None:
                want = _typed_start(f, v)
                assert value == want, (v.name, value, want)
        inst.free()
        for v in f.md.modelVariables:
            if v.causality == "independent":
                continue
            inst = f.instance()
            assert inst.enter() == OK
            value = _typed_start(f, v) if v.start is not None else ([0.0] * fmi3_raw.size(v) if v.dimensions else 0.0)
            status = inst.set(v.name, value)
            if v.causality in ("input", "parameter"):
                assert status == OK, (v.name, inst.messages())
                assert inst.exit() == OK, inst.messages()
                settable = v.causality == "input" or v.variability == "tunable"
                assert inst.set(v.name, value) == (OK if settable else ERROR), v.name
            else:
                assert status == ERROR and (
                    "cannot be set" in inst.messages() or "computed by the FMU" in inst.messages()
                ), (v.name, inst.messages())
            inst.free()


def _typed_start(f, v):
    n = fmi3_raw.size(v)
    if v.type == "String":
        return v.start
    parts = str(v.start).split()
    conv = {"Float64": float, "Int32": int, "Enumeration": int, "Boolean": lambda x: x in ("true", "1")}[v.type]
    values = [conv(x) for x in parts] * (n if len(parts) == 1 else 1)
    return values if v.dimensions else values[0]


# ------------------------------------------------------------------------------------------
# fmpy's simulate_fmu: FMI 3.0 against FMI 2.0


def _flat(res, name, n):
    """An array output of an FMI 3.0 result (rows × n) or the scalar columns of FMI 2.0."""
    if name in res.dtype.names:
        return np.asarray(res[name]).reshape(len(res), n)
    return np.column_stack([res[f"{name}[{i}]"] for i in range(1, n + 1)])


PLANT_CASE = {
    "payload": 4.0,
    "fault.kind": 3,
    "fault.amplitude": 30.0,
    "fault.joint": 2,
    "fault.t_on": 0.5,
    "fault.t_off": 1.5,
}


@pytest.mark.parametrize("solver", ["CVode", "Euler"])
def test_model_exchange_through_fmpy_equals_fmi2(paths, solver):
    """The plant falling onto its stops with a sine fault on joint 2 (time events, state
    events), and the controller alone (time events): the same solver on the same model code
    gives the same run."""
    kw = dict(fmi_type="ModelExchange", solver=solver, stop_time=2.0, output_interval=1e-3)
    if solver == "CVode":
        kw["relative_tolerance"] = 1e-10
    else:
        kw["step_size"] = 2e-4
    two = simulate_fmu(str(paths[0]), start_values=PLANT_CASE, output=Q + QD + ["fault_active"], **kw)
    three = simulate_fmu(str(paths[2]), start_values=PLANT_CASE, output=["q", "qd", "fault_active"], **kw)
    assert np.array_equal(two["time"], three["time"])
    for n in ("q", "qd"):
        worst = np.abs(_flat(three, n, 6) - _flat(two, n, 6)).max()
        assert worst <= 1e-12, (n, worst)
    assert np.array_equal(np.asarray(two["fault_active"], bool), np.asarray(three["fault_active"], bool))
    assert np.asarray(three["fault_active"], bool).any()
    ctrl = dict(kw, stop_time=0.2)
    two = simulate_fmu(str(paths[1]), output=TAU + [f"e[{i}]" for i in range(1, 7)], **ctrl)
    three = simulate_fmu(str(paths[3]), output=["tau", "e"], **ctrl)
    assert np.array_equal(two["time"], three["time"])
    assert np.array_equal(_flat(two, "tau", 6), _flat(three, "tau", 6))
    assert np.array_equal(_flat(two, "e", 6), _flat(three, "e", 6))


@pytest.mark.parametrize("event_mode,early_return", [(False, False), (True, False), (False, True), (True, True)])
def test_co_simulation_through_fmpy_equals_fmi2(paths, event_mode, early_return):
    """fmpy's co-simulation loop with and without event mode and early return: the plant's
    run (fault window edges on the output grid) is the FMI 2.0 run, value for value (to
    1e-12: with early return a step ends at each stop contact, and the plant's RK4 then takes
    the rest of it as a step of its own); in event mode, and with early return at the stop
    contacts, fmpy adds a row at each event."""
    kw = dict(fmi_type="CoSimulation", stop_time=2.0, output_interval=1e-3)
    two = simulate_fmu(str(paths[0]), start_values=PLANT_CASE, output=Q + ["at_position_limit[3]"], **kw)
    three = simulate_fmu(
        str(paths[2]),
        start_values=PLANT_CASE,
        output=["q", "at_position_limit"],
        use_event_mode=event_mode,
        early_return_allowed=early_return,
        **kw,
    )
    t2, t3 = np.asarray(two["time"]), np.asarray(three["time"])
    # Rows at the output grid (event mode records each event instant a second time).
    last = {round(t, 9): i for i, t in enumerate(t3)}
    idx = [last[round(t, 9)] for t in t2]
    worst = np.abs(_flat(three, "q", 6)[idx] - _flat(two, "q", 6)).max()
    assert worst <= 1e-12, worst
    assert np.diff(np.asarray(two["at_position_limit[3]"], int)).any()  # joint 3 reaches its stop
    times, counts = np.unique(np.round(t3, 9), return_counts=True)
    extra = set(times[counts > 1])  # the instants recorded twice: events
    assert (len(t3) > len(t2)) == (event_mode or early_return), (len(t3), len(t2))
    if event_mode:  # the fault's edges are among the events
        assert 0.5 in extra and 1.5 in extra, extra


def test_early_return_at_a_fault_edge_inside_a_step(plant3, paths):
    """A fault window opening inside a communication step: with earlyReturnAllowed the step
    ends there (earlyReturn, lastSuccessfulTime = t_on; eventHandlingNeeded in event mode),
    and the run equals FMI 2.0 steps cut at t_on by hand; without, the step runs through."""
    params = {"fault.kind": "constant", "fault.t_on": 0.0105, "fault.t_off": 0.5}
    for event_mode, early in ((False, False), (False, True), (True, True), (True, False)):
        inst = plant3.instance(event_mode=event_mode, early_return=early)
        assert inst.init(params) == OK, inst.messages()
        if event_mode:
            assert inst.event_iteration()[-1] == 0.0105  # nextEventTime: the fault's onset
            assert inst.L.fmi3EnterStepMode(inst.c) == OK
        assert inst.step(0.0, 0.01)[1:] == (False, False, False, 0.01)
        s, event, term, early_return, last = inst.step(0.01, 0.01)
        assert s == OK and not term
        assert early_return == early and math.isclose(last, 0.0105 if early else 0.02, rel_tol=1e-15)
        assert event == event_mode, (event_mode, early)  # the step reached or passed the edge
        if early:
            if event_mode:
                assert inst.L.fmi3EnterEventMode(inst.c) == OK and inst.event_iteration()[0] == OK
                assert inst.L.fmi3EnterStepMode(inst.c) == OK
            assert inst.step(last, 0.02 - last)[1:4] == (False, False, False)
        s, q3 = inst.get("q")
        inst.free()
        two = fmi_raw.Fmu(paths[0]).instance()
        assert two.init(params) == OK
        cuts = [0.0, 0.01, 0.0105, 0.02] if early else [0.0, 0.01, 0.02]
        for a, b in itertools.pairwise(cuts):
            assert two.step(a, b - a) == OK, two.messages()
        _, q2 = two.get_real(Q)
        two.free()
        assert q3 == q2, (event_mode, early)


def test_a_stop_contact_ends_the_step_early_and_raises_event_handling_needed(plant3):
    """The 4 kg fall without torque, in 1 ms steps: with early return every stop contact
    ends its step there (earlyReturn, lastSuccessfulTime = the contact) and asks for event
    handling, at the instants the independent reference finds (stops_reference.py, to
    1e-9 s); without early return the contact is handled inside the step, whose end reports
    eventHandlingNeeded."""
    from tests.reference import stops_reference

    _, ref_events, _, _ = stops_reference.simulate(4.0, 1.5, np.array([0.0]))
    ref_times = sorted({t for t, _, _ in ref_events})
    for early_return in (True, False):
        inst = plant3.instance(event_mode=True, early_return=early_return)
        assert inst.init({"payload": 4.0}) == OK
        assert inst.event_iteration()[-1] is None  # no time events without a fault
        assert inst.L.fmi3EnterStepMode(inst.c) == OK
        t, k, early_times, event_steps = 0.0, 0, [], []
        while t < 1.5 - 1e-12:
            target = (k + 1) * 1e-3
            s, event, _, early, last = inst.step(t, target - t)
            assert s == OK
            if early:
                assert event and last < target
                early_times.append(last)
            if event:
                event_steps.append(last)
                assert inst.L.fmi3EnterEventMode(inst.c) == OK and inst.event_iteration()[0] == OK
                assert inst.L.fmi3EnterStepMode(inst.c) == OK
            t = last
            if not early:
                k += 1
        inst.free()
        if early_return:
            assert len(early_times) == len(ref_times), (early_times, ref_times)
            assert np.abs(np.array(early_times) - ref_times).max() <= 1e-9
        else:
            assert early_times == [] and len(event_steps) == len(ref_times)
            for te, step_end in zip(ref_times, event_steps, strict=True):
                assert step_end - 1e-3 < te <= step_end + 1e-12


def test_controller_samples_are_events_in_event_mode(controller3):
    """Event mode with early return and 2.5 ms communication steps: the controller ends each
    step at its next 1 ms sample and asks for event handling there; fmi3UpdateDiscreteStates
    gives the next sample as nextEventTime. Without event mode it samples at each step's
    start, as in FMI 2.0, and never returns early."""
    inst = controller3.instance(event_mode=True, early_return=True)
    assert inst.init() == OK
    assert inst.event_iteration()[-1] == pytest.approx(1e-3, abs=1e-15)
    assert inst.L.fmi3EnterStepMode(inst.c) == OK
    t, reached = 0.0, []
    for _ in range(5):
        s, event, _, early, last = inst.step(t, 2.5e-3)
        assert s == OK and early and event
        reached.append(last)
        assert inst.L.fmi3EnterEventMode(inst.c) == OK
        assert inst.event_iteration()[-1] == pytest.approx(last + 1e-3, abs=1e-12)
        assert inst.L.fmi3EnterStepMode(inst.c) == OK
        t = last
    assert reached == pytest.approx([1e-3, 2e-3, 3e-3, 4e-3, 5e-3], abs=1e-12)
    inst.free()
    inst = controller3.instance(early_return=True)
    assert inst.init() == OK
    assert inst.step(0.0, 2.5e-3)[1:] == (False, False, False, 2.5e-3)
    inst.free()


# ------------------------------------------------------------------------------------------
# The closed loop through fmpy's FMI 3.0 classes


class Slave3:
    """An FMI 3.0 co-simulation instance through fmpy's FMU3Slave."""

    def __init__(self, path, name, event_mode, early_return):
        self.md = read_model_description(str(path))
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.s = FMU3Slave(
            guid=self.md.guid,
            unzipDirectory=extract(str(path)),
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.s.instantiate(eventModeUsed=event_mode, earlyReturnAllowed=early_return)
        self.event_mode = event_mode

    def vr(self, *names):
        return [self.vars[n].valueReference for n in names]

    def set(self, name, value):
        v = self.vars[name]
        if v.type == "Enumeration":
            t = next(t for t in self.md.typeDefinitions if t.name == v.declaredType.name)
            self.s.setInt64([v.valueReference], [{i.name: int(i.value) for i in t.items}[value]])
        elif v.type == "Boolean":
            self.s.setBoolean([v.valueReference], [bool(value)])
        else:
            n = fmi3_raw.size(v)
            self.s.setFloat64([v.valueReference], list(value) if isinstance(value, list) else [float(value)] * n)

    def events(self):
        """In event mode: fmi3UpdateDiscreteStates until no further update is needed, then
        fmi3EnterStepMode."""
        while self.s.updateDiscreteStates()[0]:
            pass
        self.s.enterStepMode()


def closed_loop3(paths, plant_params, ctrl_params, t_end=6.0, step=1e-3, event_mode=False, early_return=False):
    """The loop of pumaftc.masters.cosim over FMI 3.0; with early return the controller steps
    first and the plant follows it to the time it reached. Returns (times, q, qd, tau, e)."""
    plant = Slave3(paths[2], "plant", event_mode, early_return)
    ctrl = Slave3(paths[3], "controller", event_mode, early_return)
    for x in (plant, ctrl):
        x.s.enterInitializationMode(startTime=0.0, stopTime=t_end)
    for k, v in plant_params.items():
        plant.set(k, v)
    for k, v in ctrl_params.items():
        ctrl.set(k, v)
    pq, cq, ctau, ptau, ce = plant.vr("q", "qd"), ctrl.vr("q", "qd"), ctrl.vr("tau"), plant.vr("tau"), ctrl.vr("e")
    ctrl.s.setFloat64(cq, plant.s.getFloat64(pq, 12))
    for x in (plant, ctrl):
        x.s.exitInitializationMode()
        if event_mode:
            x.events()
    rows, t, pending = [], 0.0, {"plant": False, "controller": False}
    while True:
        state = plant.s.getFloat64(pq, 12)
        ctrl.s.setFloat64(cq, state)
        if pending["controller"]:
            ctrl.s.enterEventMode()
            ctrl.events()
        tau = ctrl.s.getFloat64(ctau, 6)
        plant.s.setFloat64(ptau, tau)
        if pending["plant"]:
            plant.s.enterEventMode()
            plant.events()
        rows.append([t] + state + tau + ctrl.s.getFloat64(ce, 6))
        if t >= t_end - 1e-9:
            break
        h = step if t + step <= t_end + 1e-9 else t_end - t
        event, _, early, reached = ctrl.s.doStep(t, h)
        assert early or math.isclose(reached, t + h, rel_tol=1e-12, abs_tol=1e-15)
        pending["controller"] = event
        event, _, early_plant, plant_reached = plant.s.doStep(t, reached - t if early else h)
        assert not early_plant and plant_reached == pytest.approx(reached, abs=1e-12)
        pending["plant"] = event
        # The next communication point: where an early return ended, else on the grid of
        # `step` (as the FMI 2.0 masters count it).
        t = reached if early else round((t + h) / step) * step
    for x in (plant, ctrl):
        x.s.terminate()
        x.s.freeInstance()
    a = np.array(rows)
    return a[:, 0], a[:, 1:7], a[:, 7:13], a[:, 13:19], a[:, 19:25]


@pytest.mark.parametrize(
    "event_mode,early_return,step", [(False, False, 1e-3), (True, False, 1e-3), (True, True, 1e-3), (True, True, 4e-3)]
)
def test_the_closed_loop_through_fmpy_fmi3_classes_equals_fmi2(paths, event_mode, early_return, step):
    """Tuned PID, fault case 1, 6 s: FMI 3.0 in step mode, in event mode (the controller's
    samples are events), and in event mode with early return — with 4 ms communication steps
    the controller ends each one at its next 1 ms sample — against the FMI 2.0 loop at 1 ms."""
    plant, ctrl = {"fault.kind": "constant"}, {"mode": "pid", "preset": "tuned"}
    ref = cosim.simulate(plant, ctrl, t_end=6.0, step=1e-3, plant_fmu=paths[0], controller_fmu=paths[1])
    t, q, qd, tau, e = closed_loop3(paths, plant, ctrl, step=step, event_mode=event_mode, early_return=early_return)
    assert len(t) == len(ref.time) and np.allclose(t, ref.time, rtol=0, atol=1e-12)
    # Relative to the value's size: with 4 ms steps cut at the 1 ms samples the plant steps
    # by differences of sample times, which round differently from a fixed 1 ms.
    worst = {}
    for n, x, fmu in (("q", q, "plant"), ("qd", qd, "plant"), ("tau", tau, "controller"), ("e", e, "controller")):
        r = ref.joints(f"{fmu}.{n}")
        worst[n] = float((np.abs(x - r) / np.maximum(1.0, np.abs(r))).max())
    print(
        f"event_mode={event_mode} early_return={early_return} step={step}: max |FMI 3 - FMI 2| / max(1, |FMI 2|) "
        f"{worst}"
    )
    # The same schedule agrees to the last bits; the 4 ms schedule's rounded step sizes leave
    # a few 1e-12 after 6 s.
    assert max(worst.values()) <= (1e-12 if step == 1e-3 else 1e-11), worst
    assert np.abs(e[-1]).max() < 0.01


# ------------------------------------------------------------------------------------------
# Derivatives and dependencies


def test_directional_and_adjoint_derivatives_equal_fmi2(plant3, paths):
    """At the same point the FMI 3.0 Jacobian of der(q), der(qd) by q, qd, tau (arrays as
    unknowns and knowns) is FMI 2.0's element for element, in model exchange and
    co-simulation; the adjoint gives seedᵀ·J."""
    rng = np.random.default_rng(7)
    x = list(rng.uniform(-1.5, 1.5, 12))
    tau = list(rng.uniform(-20, 20, 6))
    two = fmi_raw.Fmu(paths[0]).instance(fmu_type=fmi_raw.MODEL_EXCHANGE)
    assert two.init({"payload": 2.5}) == OK and two.event_iteration()[0] == OK
    assert two.enter_continuous_time_mode() == OK and two.set_time(0.1) == OK and two.set_states(x) == OK
    assert two.set_reals(TAU, tau) == OK
    three = plant3.instance(interface="ME")
    assert three.init({"payload": 2.5}) == OK and three.event_iteration()[0] == OK
    assert three.L.fmi3EnterContinuousTimeMode(three.c) == OK and three.set_time(0.1) == OK
    assert three.set_states(x) == OK and three.set("tau", tau) == OK
    knowns2 = Q + QD + TAU
    der2 = [f"der(q[{i}])" for i in range(1, 7)] + [f"der(qd[{i}])" for i in range(1, 7)]
    J2 = np.column_stack([two.directional_derivative(der2, knowns2, np.eye(18)[k])[1] for k in range(18)])
    J3 = np.column_stack(
        [three.directional(["der(q)", "der(qd)"], ["q", "qd", "tau"], np.eye(18)[k])[1] for k in range(18)]
    )
    assert np.array_equal(J2, J3)
    assert np.abs(J3[6:]).max() > 1.0  # not trivially zero
    # The variable <EventIndicator> names holds fmi3GetEventIndicators' values (FMI 2.0's).
    s, z3 = three.get("event_indicators")
    assert s == OK and z3 == three.indicators()[1] == two.indicators()[1]
    seed = rng.normal(size=12)
    s, adj = three.adjoint(["der(q)", "der(qd)"], ["q", "qd", "tau"], list(seed))
    assert s == OK
    assert np.allclose(adj, seed @ J3, rtol=1e-14, atol=1e-14 * np.abs(J3).max())
    # nSeed must be the knowns' values (18), nSensitivity the unknowns' (12).
    s, _ = three.directional(["der(q)", "der(qd)"], ["q", "qd", "tau"], [1.0] * 17)
    assert s == ERROR and "knowns (nSeed) hold 18 values, the call passes 17" in three.messages()
    two.free()
    three.free()


def _names(fmu, deps):
    """fmi3GetVariableDependencies entries → FMI 2.0-style element names."""
    by_vr = {v.valueReference: v for v in fmu.md.modelVariables}
    out = set()
    for _, known, element, kind in deps:
        v = by_vr[known]
        assert kind == 5  # fmi3Dependent
        if v.dimensions:
            out |= (
                {f"{v.name}[{i}]" for i in range(1, fmi3_raw.size(v) + 1)} if element == 0 else {f"{v.name}[{element}]"}
            )
        else:
            out.add(v.name)
    return out


@pytest.mark.parametrize("which", ["plant", "controller"])
def test_per_element_dependencies_are_the_hand_derived_ones(plant3, controller3, which):
    """fmi3GetVariableDependencies in initialization mode, element by element, against the
    hand derivation of tests/fmi/test_model_description.py (the same knowns each initial output depends on);
    after initialization no output depends on a known (no direct feedthrough), and
    der(qd)[k] on q[2…5], every qd and every tau; ModelStructure's whole-variable lists are
    the unions."""
    f = plant3 if which == "plant" else controller3
    table = INITIAL_DEPS[f.md.modelName]
    inst = f.instance()
    assert inst.enter() == OK
    outputs = [v for v in f.md.modelVariables if v.causality == "output"]
    structure = {
        u.variable.name: {d.name for d in u.dependencies} for u in f.md.initialUnknowns if u.dependencies is not None
    }
    for v in outputs:
        s, deps = inst.dependencies(v.name)
        assert s == OK, inst.messages()
        by_element = {}
        for element, known, ke, kind in deps:
            by_element.setdefault(element, []).append((element, known, ke, kind))
        n = fmi3_raw.size(v)
        for k in range(1, n + 1):
            got = _names(f, by_element.get(k if v.dimensions else 0, []))
            assert got == set(table[v.name](k)), (v.name, k, sorted(got ^ set(table[v.name](k))))
        want_vars = {re.sub(r"\[\d+\]$", "", x) for k in range(1, n + 1) for x in table[v.name](k)}
        assert structure[v.name] == want_vars, v.name
    assert inst.exit() == OK
    for v in outputs:
        assert inst.dependencies(v.name) == (OK, [])
    if which == "plant":
        s, deps = inst.dependencies("der(qd)")
        by_element = {}
        for d in deps:
            by_element.setdefault(d[0], []).append(d)
        for k in range(1, 7):
            assert _names(f, by_element[k]) == set(Q[1:5] + QD + TAU), k
        s, deps = inst.dependencies("der(q)")
        assert [(e, f.vars["qd"].valueReference, ke) for e, _, ke, _ in deps] == [
            (k, f.vars["qd"].valueReference, k) for k in range(1, 7)
        ]
    inst.free()


# ------------------------------------------------------------------------------------------
# FMU states


def _loop(p, c, k0, n, h=1e-3):
    """Steps a plant and a controller instance in step mode from point k0 for n points; the
    rows (q, q̇, τ) of each point."""
    rows = []
    for k in range(k0, k0 + n):
        _, x = p.get_many(["q", "qd"])
        assert c.set("q", x[:6]) == OK and c.set("qd", x[6:]) == OK
        _, tau = c.get("tau")
        assert p.set("tau", tau) == OK
        rows.append(x + tau)
        assert p.step(k * h, h)[0] == OK and c.step(k * h, h)[0] == OK, p.messages() + c.messages()
    return rows


def test_fmu_state_save_restore_and_serialization_reproduce_a_run_bit_for_bit(plant3, controller3, paths):
    p, c = plant3.instance("p"), controller3.instance("c")
    assert p.init({"fault.kind": "constant"}) == OK and c.init({"mode": "hybrid"}) == OK
    _loop(p, c, 0, 1400)
    (s1, ps), (s2, cs) = p.get_state(), c.get_state()
    assert s1 == s2 == OK
    first = _loop(p, c, 1400, 600)
    assert p.set_state(ps) == OK and c.set_state(cs) == OK
    assert _loop(p, c, 1400, 600) == first
    (o1, pb), (o2, cb) = p.serialize(ps), c.serialize(cs)
    assert o1 == o2 == OK
    p2, c2 = plant3.instance("p2"), controller3.instance("c2")
    assert p2.init() == OK and c2.init() == OK
    (d1, ps2), (d2, cs2) = p2.deserialize(pb), c2.deserialize(cb)
    assert d1 == d2 == OK, p2.messages() + c2.messages()
    assert p2.set_state(ps2) == OK and c2.set_state(cs2) == OK
    assert _loop(p2, c2, 1400, 600) == first
    # Truncated bytes, and an FMI 2.0 state of the same model, are refused with a reason.
    assert p2.deserialize(pb[:50])[0] == ERROR and "truncated" in p2.messages()
    two = fmi_raw.Fmu(paths[0]).instance()
    assert two.init() == OK
    _, st = two.get_state()
    _, fmi2_bytes = two.serialize(st)
    p3 = plant3.instance("p3")
    assert p3.deserialize(fmi2_bytes)[0] == ERROR and "not a serialized FMU state of this layer" in p3.messages()
    for inst, st_ in ((p, ps), (c, cs), (p2, ps2), (c2, cs2)):
        assert inst.free_state(st_) == OK
        inst.free()
    two.free_state(st)
    two.free()
    p3.free()


def test_tunable_fault_parameters_set_in_step_mode_after_a_restore_reach_the_model(plant3, controller3):
    """The campaign's shared prefix through FMI 3.0: a state saved before the fault's onset by a
    run with one fault (a loss), restored, and the fault's tunable parameters set in step mode
    (a 25 N·m lock-in) runs as the lock-in run made whole, bit for bit; a refused set (a loss of
    25, above 1) fails the step, names the parameter, and the values before it come back."""

    lock_in = {"fault.kind": "constant", "fault.amplitude": 25.0}
    p, c = plant3.instance("whole"), controller3.instance("cw")
    assert p.init(lock_in) == OK and c.init({"mode": "hybrid"}) == OK
    whole = _loop(p, c, 0, 2600)
    p2, c2 = plant3.instance("prefix"), controller3.instance("cp")
    assert p2.init({"fault.kind": "loss", "fault.amplitude": 0.5}) == OK and c2.init({"mode": "hybrid"}) == OK
    assert _loop(p2, c2, 0, 1400) == whole[:1400]  # before the onset (1.5 s) the faults do nothing
    (_, ps), (_, cs) = p2.get_state(), c2.get_state()
    for name, value in lock_in.items():
        assert p2.set(name, value) == OK, p2.messages()
    assert _loop(p2, c2, 1400, 1200) == whole[1400:]
    # A refused set: the step fails naming the parameter; after a restore the old values hold.
    assert p2.set_state(ps) == OK and c2.set_state(cs) == OK
    assert p2.set("fault.kind", "loss") == OK and p2.set("fault.amplitude", 25.0) == OK
    status, *_ = p2.step(1.4, 1e-3)
    assert status == ERROR and "refused" in p2.messages() and "fault.amplitude" in p2.messages()
    _, amplitude = p2.get("fault.amplitude")
    assert amplitude == 0.5
    for inst, st in ((p2, ps), (c2, cs)):
        inst.free_state(st)
    for inst in (p, c, p2, c2):
        inst.free()


# ------------------------------------------------------------------------------------------
# Bad input


def _fmi3_params(params: dict) -> dict:
    """FMI 2.0-style parameters (`Kp[3]`) as FMI 3.0 ones (the whole array, that element changed)."""
    out = {}
    for name, value in params.items():
        m = re.fullmatch(r"(.+)\[(\d+)\]", name)
        if m:
            out[(m.group(1), int(m.group(2)))] = value
        else:
            out[name] = value
    return out


@pytest.mark.parametrize("which,params,name", INVALID, ids=[f"{w[:-4]}-{n}" for w, _, n in INVALID])
def test_invalid_parameters_are_refused_naming_the_parameter(plant3, controller3, which, params, name):
    f = plant3 if which == "plant_fmu" else controller3
    inst = f.instance()
    assert inst.enter() == OK
    status = OK
    for key, value in _fmi3_params(params).items():
        if isinstance(key, tuple):
            base, k = key
            _, values = inst.get(base)
            values[k - 1] = value
            status = inst.set(base, values)
        else:
            status = inst.set(key, value)
        if status != OK:
            break
    if status == OK:
        status = inst.exit()
    assert status == ERROR, inst.messages()
    assert name in inst.messages(), inst.messages()
    inst.free()


def test_nan_inputs_wrong_lengths_types_and_references_are_refused(plant3):
    inst = plant3.instance()
    assert inst.init() == OK
    assert inst.set("tau", [1.0, 40.0, 2.0, 0.5, 0.1, 0.0]) == OK
    assert inst.step(0.0, 1e-3)[0] == OK
    _, before = inst.get_many(["q", "qd", "tau"])
    assert inst.set("tau", [0.0, math.nan, 0.0, 0.0, 0.0, 0.0]) == ERROR
    assert "tau[2] = NaN rejected" in inst.messages() and "unchanged" in inst.messages()
    assert inst.get_many(["q", "qd", "tau"]) == (OK, before)  # readable in Terminated, unchanged
    cases = [
        (lambda i: i.set_typed("Float64", [i.vr("tau")], [1.0] * 5), "hold 6 values, the call passes nValues = 5"),
        (
            lambda i: i.get_typed("Float64", [i.vr("q"), i.vr("qd")], 6)[0],
            "hold 12 values, the call passes nValues = 6",
        ),
        (lambda i: i.get_typed("Int32", [i.vr("q")], 6)[0], "q (value reference 2) is a Float64 variable"),
        (lambda i: i.get_typed("Float64", [i.vr("fault.joint")], 1)[0], "is an Int32 variable"),
        (lambda i: i.get_typed("Int32", [i.vr("fault.kind")], 1)[0], "is an Enumeration variable"),
        (lambda i: i.set_typed("Int64", [i.vr("fault.kind")], [7]), "fault.kind = 7 is not an item of FaultKind"),
        (lambda i: i.set_typed("Int32", [i.vr("fault.joint")], [0]), "fault.joint = 0 is below its minimum 1"),
        (lambda i: i.get_typed("Float64", [999], 1)[0], "unknown value reference 999"),
        (lambda i: i.set_typed("Float64", [0], [1.0]), "time (value reference 0) is computed by the FMU"),
        (lambda i: i.set("q", [0.0] * 6), "q has causality output"),
        (lambda i: i.set_typed("Float64", [i.vr("event_indicators")], [0.0] * 12), "is computed by the FMU"),
        (lambda i: i.set_typed("String", [i.vr("telemetry")], [None]), "telemetry = NULL rejected"),
    ]
    for call, message in cases:
        inst = plant3.instance()
        assert inst.enter() == OK
        assert call(inst) == ERROR, message
        assert message in inst.messages(), (message, inst.messages())
        assert inst.enter() == ERROR  # Terminated
        inst.free()
    # Steps: a non-positive size, a wrong communication point, past stopTime.
    for t, h, message in (
        (0.0, 0.0, "communicationStepSize must be > 0"),
        (0.5, 1e-3, "differs from the FMU time"),
        (0.0, 2.0, "goes past stopTime 1"),
    ):
        inst = plant3.instance()
        assert inst.init(stop=1.0) == OK
        assert inst.step(t, h)[0] == ERROR and message in inst.messages(), inst.messages()
        inst.free()


def test_model_exchange_bad_calls_are_errors(plant3, controller3):
    inst = plant3.instance(interface="ME")
    assert inst.init() == OK and inst.event_iteration()[0] == OK
    assert inst.L.fmi3EnterContinuousTimeMode(inst.c) == OK
    assert inst.set_time(0.5) == OK and inst.completed_step()[0] == OK
    assert inst.set_time(0.4) == ERROR and "goes back before 0.5" in inst.messages()
    inst.free()
    for bad, message in (
        (lambda i, x: i.set_states(x[:11]), "12 continuous states, the call passes 11"),
        (lambda i, x: i.set_states([math.nan] + x[1:]), "states must be finite"),
        (lambda i, x: i.derivatives(13)[0], "12 continuous states, the call passes 13"),
    ):
        inst = plant3.instance(interface="ME")
        assert inst.init() == OK and inst.event_iteration()[0] == OK
        assert inst.L.fmi3EnterContinuousTimeMode(inst.c) == OK
        _, x = inst.states()
        assert bad(inst, x) == ERROR and message in inst.messages(), inst.messages()
        inst.free()
    inst = controller3.instance(interface="ME")
    assert inst.init({"sample_period": 0.0}) == ERROR
    assert "sample_period" in inst.messages() and "model exchange" in inst.messages()
    inst.free()


def test_instantiation_accepts_any_resource_path_and_refuses_what_it_cannot_serve(plant3):
    for res in (str(plant3.dir / "resources") + "/", str(plant3.dir / "resources"), None):
        for interface in ("CS", "ME"):
            inst = plant3.instance(interface=interface, resources=res)
            assert inst.c and inst.init() == OK, (res, inst.messages())
            inst.free()
    for kwargs, message in ((dict(token="{wrong}"), "instantiationToken"), (dict(name=""), "instanceName")):
        inst = plant3.instance(**kwargs)
        assert not inst.c and message in inst.messages(), inst.messages()
    import ctypes as C

    log = []
    cb = fmi3_raw.LOG_MESSAGE(lambda env, st, cat, msg: log.append(msg.decode()))
    L = plant3.lib
    assert not L.fmi3InstantiateScheduledExecution(
        b"se", plant3.md.guid.encode(), None, False, False, None, cb, None, None, None
    )
    assert "does not provide scheduled execution" in log[-1]
    assert not L.fmi3InstantiateCoSimulation(
        b"iu", plant3.md.guid.encode(), None, False, False, False, False, (C.c_uint32 * 1)(1), 1, None, cb, None
    )
    assert "requiredIntermediateVariables" in log[-1]


def test_logging_follows_logging_on_and_the_categories(plant3, controller3):
    """FMI 3.0: with loggingOn = false only error conditions are logged (a warning is not);
    loggingOn = true or fmi3SetDebugLogging switch categories on; an unknown category is an
    error."""
    import ctypes as C

    for on in (False, True):
        inst = controller3.instance(logging_on=on)
        assert inst.init({"preset": "paper", "mode": "pid"}) == OK  # unstable at the design point: a warning
        assert any("unstable" in m for _, _, m in inst.log) == on, inst.log
        inst.free()
    inst = plant3.instance()
    assert inst.init({"fault.kind": "constant"}) == OK
    assert inst.L.fmi3SetDebugLogging(inst.c, True, 1, (C.c_char_p * 1)(b"logEvents")) == OK
    assert inst.set("tau", [0.0, 300.0, 0.0, 0.0, 0.0, 0.0]) == OK
    for k in range(1600):
        assert inst.step(k * 1e-3, 1e-3)[0] == OK
    events = [m for _, c, m in inst.log if c == "logEvents"]
    assert any("saturates" in m for m in events) and any("fault on joint 2 starts" in m for m in events), events
    assert not any(c == "logFmiCall" for _, c, _ in inst.log)
    assert inst.L.fmi3SetDebugLogging(inst.c, True, 1, (C.c_char_p * 1)(b"logNoSuchThing")) == ERROR
    assert "logNoSuchThing" in inst.messages()
    inst.free()
