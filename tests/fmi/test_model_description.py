"""modelDescription.xml of both FMUs: fmpy's validation, agreement with the binaries (start
values, causalities, units), and the ModelStructure dependencies against hand-derived ones
and against what the initial outputs actually depend on."""

from __future__ import annotations

import re
import shutil

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

from pumaftc.masters import cosim
from tests.support import fmi_raw
from tests.support.fmi_raw import ERROR, OK
from tests.support.table1 import QMAX, VMAX

Q = [f"q[{i}]" for i in range(1, 7)]
QD = [f"qd[{i}]" for i in range(1, 7)]
TAU = [f"tau[{i}]" for i in range(1, 7)]
DER_Q = [f"der(q[{i}])" for i in range(1, 7)]
DER_QD = [f"der(qd[{i}])" for i in range(1, 7)]


@pytest.mark.parametrize("which", [0, 1])
def test_fmpy_validate_finds_no_problem(fmus, which):
    problems = validate_fmu(str(fmus[which]))
    assert problems == [], problems


def _typed_start(v):
    if v.type == "Real":
        return float(v.start)
    if v.type in ("Integer", "Enumeration"):
        return int(v.start)
    if v.type == "Boolean":
        return v.start in ("true", "1", True)
    return v.start


@pytest.mark.parametrize("which", ["plant_fmu", "controller_fmu"])
def test_model_description_agrees_with_the_binary(request, which):
    """Every variable of the XML: its value reference reads with the getter of its type and
    gives the start value; the binary's causality and variability checks match the XML."""
    fmu = request.getfixturevalue(which)
    inst = fmu.instance()
    assert inst.setup() == OK and inst.enter() == OK
    for v in fmu.md.modelVariables:
        status, value = inst.get(v.name)
        assert status == OK, (v.name, inst.messages())
        if v.start is not None:
            assert value == _typed_start(v), (v.name, value, v.start)
    # The binary knows no value reference beyond the XML's.
    n = len(fmu.md.modelVariables)
    assert [v.valueReference for v in fmu.md.modelVariables] == list(range(1, n + 1))
    bad = fmi_raw.C.c_uint * 1
    out = (fmi_raw.C.c_double * 1)()
    assert inst.L.fmi2GetReal(inst.c, bad(n + 1), 1, out) == ERROR
    assert f"unknown value reference {n + 1}" in inst.messages()
    inst.free()
    # Causality: in initialization mode inputs and parameters take their own start value
    # back, outputs refuse any value; after initialization only inputs are settable.
    for v in fmu.md.modelVariables:
        inst = fmu.instance()
        inst.setup(), inst.enter()
        value = _typed_start(v) if v.start is not None else 0
        status = inst.set(v.name, value)
        if v.causality in ("input", "parameter"):
            assert status == OK, (v.name, inst.messages())
            assert inst.exit() == OK, inst.messages()
            after = inst.set(v.name, value)
            want = OK if v.causality == "input" or v.variability == "tunable" else ERROR
            assert after == want, (v.name, v.causality, v.variability, inst.messages())
        else:
            assert status == ERROR and "cannot be set" in inst.messages(), (v.name, inst.messages())
        inst.free()
    # Types: a Real getter on a Boolean variable is refused with the variable named.
    inst = fmu.instance()
    inst.setup(), inst.enter()
    boolean = next(v for v in fmu.md.modelVariables if v.type in ("Boolean", "String", "Enumeration"))
    assert inst.L.fmi2GetReal(inst.c, bad(boolean.valueReference), 1, out) == ERROR
    assert boolean.name in inst.messages()
    inst.free()


# --- ModelStructure: which knowns each initial output depends on -----------------------------
# Derived by hand from the models (not read from the variable tables): for output element k
# (1-based), the knowns (inputs and parameters) its value in initialization mode can depend
# on. No output depends directly on an input (ModelStructure/Outputs all dependencies="").
def _arr(name, n=6, first=1):
    return [f"{name}[{i}]" for i in range(first, n + 1)]


def NONE(k):
    return []


PLANT_INITIAL_DEPS = {
    # The plant starts at (q0, qd0); qdd, the torques and the step flags start at 0 / false.
    "q": lambda k: [f"q0[{k}]"],
    "qd": lambda k: [f"qd0[{k}]"],
    "qdd": NONE,
    "tau_applied": NONE,
    "tau_fault": NONE,
    "saturated": NONE,
    "over_acceleration_limit": NONE,
    "tau_stop": NONE,  # no joint is held before the first step (or event iteration)
    # The frame-6 origin is the wrist centre (a4 = a5 = a6 = d5 = d6 = 0, and d4 lies along
    # the joint-4 axis): joints 1-3 only, and joint 1 turns it about the vertical axis.
    "ee": lambda k: ["q0[1]", "q0[2]", "q0[3]"] if k < 3 else ["q0[2]", "q0[3]"],
    "fault_active": lambda k: ["fault.kind", "fault.t_on", "fault.t_off"],
    "at_position_limit": lambda k: [f"q0[{k}]"],
    "over_velocity_limit": lambda k: [f"qd0[{k}]"],
}
_TRAJ = _arr("traj.q_start") + _arr("traj.q_goal") + ["traj.t_start", "traj.duration", "traj.order"]


def _OWN_TRAJ(k):
    return [f"traj.q_start[{k}]", f"traj.q_goal[{k}]", "traj.t_start", "traj.duration", "traj.order"]


# The design model A, B (and so Kg): its source, the point and the design payload. The arm's
# dynamics do not depend on q6 (link 6 is symmetric about its axis, the payload on it).
_DESIGN_MODEL = (
    ["preset", "design.model", "design.payload"] + _arr("design.q", 5) + _arr("design.qd") + _arr("design.qdd")
)
_POLES = _arr("design.pole_re", 12) + _arr("design.pole_im", 12)
# K of the reported poles: Kg (mode, preset, poles, design model) + [diag(Kp) diag(Kd)].
_REPORTED_K = _DESIGN_MODEL + ["mode"] + _arr("Kp") + _arr("Kd") + _POLES


def _TAU_DESIGN(k):
    """What of the design model tau[k] sees: row k of Kg = [M0·P − K0, M0·D − C0] (P, D from the
    poles alone), which is row k of M0, K0, C0. Joint 6's row of K0 = ∂τ6/∂q = Σj ∂M6j/∂q q̈j*
    + ∂h6/∂q has no q̈5*, q̈6* term: M65 = z5ᵀ I6 z6 = 0 (z6 is a principal axis of link 6 and
    its payload, and z5 ⟂ z6) and M66 = z6ᵀ I6 z6 is constant."""
    if k < 6:
        return _DESIGN_MODEL
    return [n for n in _DESIGN_MODEL if n not in ("design.qdd[5]", "design.qdd[6]")]


CONTROLLER_INITIAL_DEPS = {
    # The law once at the start time, with a zero integral (no Ki, Kgi, anti-windup, tau_max);
    # joint k's PID gains act on tau[k]; the payload at the wrist centre loads joints 1-3;
    # with sample_period > 0 and a start time before 0 the first sample waits for t = 0.
    "tau": lambda k: (
        _arr("q")
        + _arr("qd")
        + ["mode", "preset", f"Kp[{k}]", f"Kd[{k}]", "derivative", "compensation", "sample_period"]
        + (["payload"] if k <= 3 else [])
        + _TRAJ
        + _TAU_DESIGN(k)
        + _POLES
    ),
    "q_des": _OWN_TRAJ,
    "qd_des": _OWN_TRAJ,
    "e": lambda k: [f"q[{k}]"] + _OWN_TRAJ(k),
    "pole_open_re": lambda k: _DESIGN_MODEL,
    "pole_open_im": lambda k: _DESIGN_MODEL,
    "pole_closed_re": lambda k: _REPORTED_K,
    "pole_closed_im": lambda k: _REPORTED_K,
    # Linearized at the measured state (not q[6]) and the desired acceleration (every
    # joint's trajectory), on the controller's model (payload).
    "pole_frozen_re": lambda k: _arr("q", 5) + _arr("qd") + ["payload"] + _TRAJ + _REPORTED_K,
    "pole_frozen_im": lambda k: _arr("q", 5) + _arr("qd") + ["payload"] + _TRAJ + _REPORTED_K,
}
INITIAL_DEPS = {"PumaPlant": PLANT_INITIAL_DEPS, "PumaController": CONTROLLER_INITIAL_DEPS}


def _group_and_element(name):
    m = re.fullmatch(r"(.+)\[(\d+)\]", name)
    return (m.group(1), int(m.group(2))) if m else (name, 1)


def _expected_deps(md):
    table = INITIAL_DEPS[md.modelName]
    out = {}
    for v in md.modelVariables:
        if v.causality == "output":
            group, k = _group_and_element(v.name)
            out[v.name] = set(table[group](k))
    return out


@pytest.mark.parametrize("which", [0, 1])
def test_model_structure_dependencies_are_the_hand_derived_ones(fmus, which):
    md = read_model_description(str(fmus[which]))
    expected = _expected_deps(md)
    names = {v.name for v in md.modelVariables}
    assert all(d <= names for d in expected.values())
    # The state derivatives der(q), der(qd) are initial unknowns too, declared as depending
    # on every known (no dependencies attribute).
    derivatives = [u.variable.name for u in md.initialUnknowns if u.variable.derivative is not None]
    assert derivatives == [d.variable.name for d in md.derivatives]
    assert all(u.dependencies is None for u in md.initialUnknowns if u.variable.name in derivatives)
    initial = {
        u.variable.name: {d.name for d in u.dependencies}
        for u in md.initialUnknowns
        if u.variable.name not in derivatives
    }
    assert set(initial) == set(expected)  # every output, and nothing else
    wrong = {
        n: (sorted(initial[n] - expected[n]), sorted(expected[n] - initial[n]))
        for n in expected
        if initial[n] != expected[n]
    }
    assert not wrong, wrong  # output: (declared but not expected, expected but not declared)
    assert [u.variable.name for u in md.outputs] == [v.name for v in md.modelVariables if v.causality == "output"]
    assert all(u.dependencies == [] for u in md.outputs)


class _Initialization:
    """An fmpy slave run up to initialization mode with given known values: its outputs."""

    def __init__(self, path):
        self.md = read_model_description(str(path))
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.outputs = [v for v in self.md.modelVariables if v.causality == "output"]
        self.knowns = [v for v in self.md.modelVariables if v.causality in ("input", "parameter")]
        self.unzipdir = extract(str(path))
        self.slave = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self.unzipdir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName="deps",
        )
        self.slave.instantiate(loggingOn=False)

    def value(self, name, values):
        if name in values:
            return values[name]
        return _typed_start(self.vars[name])

    def __call__(self, start, values):
        s = self.slave
        s.reset()
        s.setupExperiment(startTime=start)
        s.enterInitializationMode()
        for name, x in values.items():
            v = self.vars[name]
            if v.type == "Real":
                s.setReal([v.valueReference], [float(x)])
            elif v.type in ("Integer", "Enumeration"):
                s.setInteger([v.valueReference], [int(x)])
            elif v.type == "Boolean":
                s.setBoolean([v.valueReference], [bool(x)])
            else:
                s.setString([v.valueReference], [str(x)])
        reals = [v for v in self.outputs if v.type == "Real"]
        bools = [v for v in self.outputs if v.type == "Boolean"]
        got = s.getReal([v.valueReference for v in reals]) + [
            float(b) for b in s.getBoolean([v.valueReference for v in bools])
        ]
        s.exitInitializationMode()
        return dict(zip([v.name for v in reals + bools], got, strict=True))

    def free(self):
        self.slave.freeInstance()
        shutil.rmtree(self.unzipdir, ignore_errors=True)


def _alternatives(init, name, x, special):
    """Other valid values of one known."""
    v = init.vars[name]
    if name in special:
        return special[name]
    if cosim.choices(v):
        return [c for c in cosim.choices(v).values() if c != x]
    if v.type == "Real":
        d = 0.05 * (1 + abs(x))
        return [x + d] if v.min is not None and x - d < float(v.min) else [x - d, x + d]
    if v.type == "Boolean":
        return [not x]
    if v.type == "String":
        return ["127.0.0.1:9"]  # only read by the first fmi2DoStep
    raise AssertionError(f"no alternative for {name}")


def _perturbations(init, values, special):
    """(names, [values…]) units; a conjugate pole pair moves together (a single design pole
    breaks the self-conjugate set and the design fails)."""
    units = []
    for v in init.knowns:
        m = re.fullmatch(r"design\.pole_(re|im)\[(\d+)\]", v.name)
        if m and int(m.group(2)) % 2 == 0:
            continue
        if m:
            pair = (v.name, f"design.pole_{m.group(1)}[{int(m.group(2)) + 1}]")
            a, b = (init.value(n, values) for n in pair)
            if m.group(1) == "re":  # both parts of the pair move together
                units.append((pair, [(a + d, b + d) for d in (-0.5, 0.5)]))
            else:  # -w, +w → -(w ± 0.5), +(w ± 0.5)
                units.append((pair, [(a - d, b + d) for d in (-0.5, 0.5)]))
        else:
            x = init.value(v.name, values)
            units.append(((v.name,), [(a,) for a in _alternatives(init, v.name, x, special)]))
    return units


_PLANT_AT_LIMITS = {
    **{f"q0[{i}]": QMAX[i - 1] for i in range(1, 7)},
    **{f"qd0[{i}]": VMAX[i - 1] for i in range(1, 7)},
    **{f"tau[{i}]": 10.0 * i for i in range(1, 7)},
}
_CONTROLLER_INPUTS = {**{f"q[{i}]": 1.0 + 0.05 * i for i in range(1, 7)}, **{f"qd[{i}]": 0.1 * i for i in range(1, 7)}}
_rng = np.random.default_rng(560)
_RANDOM_STATE = {
    **{f"q[{i}]": x for i, x in enumerate(_rng.uniform(-2, 2, 6), 1)},
    **{f"qd[{i}]": x for i, x in enumerate(_rng.uniform(-1, 1, 6), 1)},
    **{f"design.q[{i}]": x for i, x in enumerate(_rng.uniform(-2, 2, 6), 1)},
}
# (start time, known values): each dependency changes its output in at least one of them.
DEP_BASELINES = {
    "PumaPlant": [
        # In the fault window, at the stops and the velocity limits: the flags flip both ways.
        (2.0, {"fault.kind": 2, "fault.amplitude": 0.5, **_PLANT_AT_LIMITS}),
        (0.0, {"fault.amplitude": 0.5}),  # (kind = loss takes a fraction)
    ],
    "PumaController": [
        # Mid-trajectory, everything coupled: custom hybrid law with feed-forward.
        (1.0, {"preset": 3, "mode": 3, "compensation": 3, **_CONTROLLER_INPUTS}),
        # Before t = 0: a sample period holds the first command.
        (-0.5, {"preset": 3, "mode": 3, **_CONTROLLER_INPUTS}),
        (3.0, {"preset": 2, "mode": 2, "design.model": 2, "derivative": 2, **_CONTROLLER_INPUTS}),
        (2.2, {"preset": 3, "mode": 1, "compensation": 2, **_RANDOM_STATE}),
        (0.0, {}),
    ],
}
DEP_SPECIAL = {
    "PumaPlant": {"fault.t_on": [2.1], "fault.t_off": [1.9], "step_size": [2e-3], "fault.joint": [1, 3]},
    "PumaController": {"traj.order": [5], "sample_period": [0.0, 0.05]},
}


@pytest.mark.parametrize("which", [0, 1])
def test_initial_outputs_change_with_exactly_their_dependencies(fmus, which):
    """Numerically, with fmpy: perturbing any known outside an output's dependencies leaves
    its initial value bit for bit unchanged, in every baseline; each dependency of each
    output changes it in some baseline (for the pole sets: some element of the set)."""
    init = _Initialization(fmus[which])
    try:
        expected = _expected_deps(init.md)
        changed = {}
        for start, values in DEP_BASELINES[init.md.modelName]:
            base = init(start, values)
            special = DEP_SPECIAL[init.md.modelName]
            for names, alternatives in _perturbations(init, values, special):
                for alt in alternatives:
                    got = init(start, {**values, **dict(zip(names, alt, strict=True))})
                    for out, deps in expected.items():
                        differs = got[out] != base[out]
                        if not deps & set(names):
                            assert not differs, (out, names, alt, start, base[out], got[out])
                        for n in deps & set(names):
                            changed[out, n] = changed.get((out, n), False) or differs
        poles = re.compile(r"(pole_\w+)_(re|im)\[\d+\]")
        never = set()
        for out, deps in expected.items():
            m = poles.fullmatch(out)
            for n in deps:
                if m:  # a set of sorted eigenvalues: some element moves
                    group = [o for o in expected if poles.fullmatch(o) and poles.fullmatch(o).group(1) == m.group(1)]
                    if not any(changed.get((o, n)) for o in group):
                        never.add((m.group(1), n))
                elif not changed.get((out, n)):
                    never.add((out, n))
        assert not never, sorted(never)
    finally:
        init.free()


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
    assert names == [(f"der(q[{i}])", f"q[{i}]") for i in range(1, 7)] + [
        (f"der(qd[{i}])", f"qd[{i}]") for i in range(1, 7)
    ]
    deps = {d.variable.name: sorted(v.name for v in d.dependencies) for d in plant.derivatives}
    assert deps["der(q[3])"] == ["qd[3]"]
    # q̈ does not depend on q1 (the base turns about the vertical) nor on q6 (link 6 and the
    # payload are symmetric about its axis).
    assert deps["der(qd[2])"] == sorted(Q[1:5] + QD + TAU)
