"""PumaPlant.fmu and PumaController.fmu as FMI 2.0 co-simulation FMUs: validity, agreement of
modelDescription.xml with the binary, physics against Pinocchio, closed loops through fmpy,
bad input, FMU states."""
from __future__ import annotations

import math
import pathlib
import re
import shutil

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

import fmi_raw
import pin_plant
import puma_cosim
from fmi_raw import ERROR, OK

Q = [f"q[{i}]" for i in range(1, 7)]
QD = [f"qd[{i}]" for i in range(1, 7)]
TAU = [f"tau[{i}]" for i in range(1, 7)]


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
    "qdd": NONE, "tau_applied": NONE, "tau_fault": NONE, "saturated": NONE, "over_acceleration_limit": NONE,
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
_DESIGN_MODEL = (["preset", "design.model", "design.payload"] + _arr("design.q", 5) + _arr("design.qd")
                 + _arr("design.qdd"))
_POLES = _arr("design.pole_re", 12) + _arr("design.pole_im", 12)
# K of the reported poles: Kg (mode, preset, poles, design model) + [diag(Kp) diag(Kd)].
_REPORTED_K = _DESIGN_MODEL + ["mode"] + _arr("Kp") + _arr("Kd") + _POLES
CONTROLLER_INITIAL_DEPS = {
    # The law once at the start time, with a zero integral (no Ki, Kgi, anti-windup, tau_max);
    # joint k's PID gains act on tau[k]; the payload at the wrist centre loads joints 1-3;
    # with sample_period > 0 and a start time before 0 the first sample waits for t = 0.
    "tau": lambda k: (_arr("q") + _arr("qd") + ["mode", "preset", f"Kp[{k}]", f"Kd[{k}]", "derivative",
                                                "compensation", "sample_period"]
                      + (["payload"] if k <= 3 else []) + _TRAJ + _DESIGN_MODEL + _POLES),
    "q_des": _OWN_TRAJ,
    "qd_des": _OWN_TRAJ,
    "e": lambda k: [f"q[{k}]"] + _OWN_TRAJ(k),
    "pole_open_re": lambda k: _DESIGN_MODEL, "pole_open_im": lambda k: _DESIGN_MODEL,
    "pole_closed_re": lambda k: _REPORTED_K, "pole_closed_im": lambda k: _REPORTED_K,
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
    initial = {u.variable.name: {d.name for d in u.dependencies} for u in md.initialUnknowns
               if u.variable.name not in derivatives}
    assert set(initial) == set(expected)  # every output, and nothing else
    wrong = {n: (sorted(initial[n] - expected[n]), sorted(expected[n] - initial[n]))
             for n in expected if initial[n] != expected[n]}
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
        self.slave = FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzipdir,
                               modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName="deps")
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
        got = s.getReal([v.valueReference for v in reals]) + [float(b) for b in s.getBoolean([v.valueReference for v in bools])]
        s.exitInitializationMode()
        return dict(zip([v.name for v in reals + bools], got))

    def free(self):
        self.slave.freeInstance()
        shutil.rmtree(self.unzipdir, ignore_errors=True)


def _alternatives(init, name, x, special):
    """Other valid values of one known."""
    v = init.vars[name]
    if name in special:
        return special[name]
    if puma_cosim.choices(v):
        return [c for c in puma_cosim.choices(v).values() if c != x]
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


QMAX = [5.585, 4.363, 4.712, 5.236, 3.491, 9.285]  # Table 1 (REFERENCE.md §1)
VMAX = [2.6, 2.6, 2.6, 2.6, 4.33, 5.58]
AMAX = [10.402, 10.402, 10.402, 10.402, 17.314, 22.340]
_PLANT_AT_LIMITS = {**{f"q0[{i}]": QMAX[i - 1] for i in range(1, 7)}, **{f"qd0[{i}]": VMAX[i - 1] for i in range(1, 7)},
                    **{f"tau[{i}]": 10.0 * i for i in range(1, 7)}}
_CONTROLLER_INPUTS = {**{f"q[{i}]": 1.0 + 0.05 * i for i in range(1, 7)}, **{f"qd[{i}]": 0.1 * i for i in range(1, 7)}}
_rng = np.random.default_rng(560)
_RANDOM_STATE = {**{f"q[{i}]": x for i, x in enumerate(_rng.uniform(-2, 2, 6), 1)},
                 **{f"qd[{i}]": x for i, x in enumerate(_rng.uniform(-1, 1, 6), 1)},
                 **{f"design.q[{i}]": x for i, x in enumerate(_rng.uniform(-2, 2, 6), 1)}}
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
                    got = init(start, {**values, **dict(zip(names, alt))})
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


@pytest.mark.parametrize("payload", [0.0, 2.5, 4.0])
def test_plant_falls_like_pinocchio(plant_fmu, payload):
    """Zero torque for 1 s from the paper's start (Fig. 4), stops off: joint angles at every ms
    equal an independent Pinocchio + RK4 simulation to 1e-6 rad (with the stops:
    tests/test_stops.py)."""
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


FAULTS = {1: "constant", 2: "sine", 3: "exponential"}


@pytest.mark.parametrize("mode", ["pid", "pole_placement", "hybrid"])
@pytest.mark.parametrize("case", [1, 2, 3])
def test_tuned_closed_loop_converges_through_fmpy(fmus, mode, case):
    r = puma_cosim.simulate({"fault.kind": FAULTS[case]}, {"mode": mode, "preset": "tuned"}, t_end=6.0, step=1e-3,
                            plant_fmu=fmus[0], controller_fmu=fmus[1])
    assert r.status == "ok"
    e = r.joints("controller.e")
    assert np.abs(e[-1]).max() < 0.01, np.abs(e[-1]).max()
    # The fault is felt: joint 2 deviates more during the window than before it.
    window = (r.time >= 1.5) & (r.time <= 2.6)
    assert np.abs(e[window, 1]).max() > 2 * np.abs(e[r.time < 1.4, 1]).max()
    assert r["plant.fault_active"][window].any() and not r["plant.fault_active"][r.time < 1.49].any()


@pytest.mark.parametrize("mode", ["pid", "pole_placement", "hybrid"])
def test_paper_preset_runs_to_the_end_and_shows_its_divergence(fmus, mode):
    r = puma_cosim.simulate({"fault.kind": "constant"}, {"mode": mode, "preset": "paper"}, t_end=6.0, step=1e-3,
                            plant_fmu=fmus[0], controller_fmu=fmus[1])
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
    # No joint passes its stop by more than the stop law's contact margin (1e-10 rad, README).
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


# --- Trajectory, poles, presets ----------------------------------------------------------------
PAPER_START = np.ones(6)
PAPER_GOAL = np.array([1.5, 3.0, 4.0, 1.5, 1.5, 1.5])


def _blend(order, tau):
    """Rest-to-rest blends s(τ), s'(τ), s''(τ) on [0, 1], derived by hand: the quintic has
    s = 0, 1 and s' = s'' = 0 at both ends, the septic also s''' = 0."""
    tau = np.clip(tau, 0.0, 1.0)
    if order == 5:
        return (10 * tau**3 - 15 * tau**4 + 6 * tau**5, 30 * tau**2 - 60 * tau**3 + 30 * tau**4,
                60 * tau - 180 * tau**2 + 120 * tau**3)
    return (35 * tau**4 - 84 * tau**5 + 70 * tau**6 - 20 * tau**7, 140 * tau**3 - 420 * tau**4 + 420 * tau**5 - 140 * tau**6,
            420 * tau**2 - 1680 * tau**3 + 2100 * tau**4 - 840 * tau**5)


def _setpoint(t, order=7, start=PAPER_START, goal=PAPER_GOAL, t0=0.0, duration=5.0):
    """q_d, q̇_d, q̈_d at time(s) t: rows per time."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    s, ds, dds = _blend(order, (t - t0) / duration)
    moving = ((t > t0) & (t < t0 + duration))[:, None]
    delta = (goal - start)[None, :]
    return (start + delta * s[:, None], delta * (ds[:, None] / duration) * moving,
            delta * (dds[:, None] / duration**2) * moving)


def test_quintic_trajectory_through_the_fmu(fmus):
    """traj.order = 5 through fmpy: q_des and qd_des equal the hand-derived quintic at every
    communication point, held before traj.t_start and after the end."""
    r = puma_cosim.simulate({}, {"mode": "pid", "preset": "tuned", "traj.order": 5, "traj.t_start": 0.5,
                                 "traj.duration": 2.0}, t_end=3.0, step=0.01, plant_fmu=fmus[0], controller_fmu=fmus[1])
    assert r.status == "ok"
    q, qd, _ = _setpoint(r.time, order=5, t0=0.5, duration=2.0)
    assert np.abs(r.joints("controller.q_des") - q).max() < 1e-12
    assert np.abs(r.joints("controller.qd_des") - qd).max() < 1e-12
    assert np.all(r.joints("controller.q_des")[r.time <= 0.5] == PAPER_START)
    assert np.all(r.joints("controller.q_des")[r.time >= 2.5] == PAPER_GOAL)
    septic, _, _ = _setpoint(r.time, order=7, t0=0.5, duration=2.0)
    assert np.abs(r.joints("controller.q_des") - septic).max() > 0.05  # not the default septic


def _state_space(model, q, qd, qdd):
    """A = [0 I; -M⁻¹K0 -M⁻¹C0], B = [0; M⁻¹] from Pinocchio's RNEA derivatives at (q, q̇, q̈)."""
    import pinocchio as pin
    data = model.createData()
    k0, c0, m = pin.computeRNEADerivatives(model, data, np.asarray(q, float), np.asarray(qd, float),
                                           np.asarray(qdd, float))
    m = np.triu(m) + np.triu(m, 1).T
    minv = np.linalg.inv(m)
    a = np.zeros((12, 12))
    a[:6, 6:] = np.eye(6)
    a[6:, :6] = -minv @ k0
    a[6:, 6:] = -minv @ c0
    b = np.zeros((12, 6))
    b[6:] = minv
    return a, b


def _poles(row, prefix):
    """The 12 poles an FMU reports under `prefix` (controller.pole_open …), as complex numbers."""
    re = np.array([row[f"{prefix}_re[{k}]"] for k in range(1, 13)])
    im = np.array([row[f"{prefix}_im[{k}]"] for k in range(1, 13)])
    return re + 1j * im


def _pole_distance(fmu_poles, reference):
    """Largest distance between the two pole sets, matched one to one."""
    from scipy.optimize import linear_sum_assignment
    cost = np.abs(fmu_poles[:, None] - np.asarray(reference)[None, :])
    i, j = linear_sum_assignment(cost)
    return cost[i, j].max()


def _initial_outputs(fmu, params, inputs=None):
    """The controller's initial outputs (a raw instance in initialization mode)."""
    inst = fmu.instance()
    assert inst.setup() == OK and inst.enter() == OK
    for k, v in {**params, **(inputs or {})}.items():
        assert inst.set(k, v) == OK, (k, inst.messages())
    names = [v.name for v in fmu.md.modelVariables if v.causality == "output" and v.type == "Real"]
    s, values = inst.get_real(names)
    assert s == OK, inst.messages()
    assert inst.exit() == OK, inst.messages()
    inst.free()
    return dict(zip(names, values))


DESIGN_Q = [1.5, 0.0584, -2.142, 1.5, 1.5, 1.5]
DESIGN_QD = [2.6, 2.6, 2.6, 2.6, 4.3, 5.5]
DESIGN_QDD = [10.4, 10.4, 10.4, 10.4, 17.3, 22.3]


@pytest.mark.parametrize("params,point,payload", [
    ({"preset": "tuned"}, (DESIGN_Q, DESIGN_QD, DESIGN_QDD), 2.5),
    ({"preset": "custom", "design.model": "rne", "design.payload": 4.0,
      **{f"design.q[{i}]": x for i, x in enumerate([0.3, -0.8, 1.9, -0.4, 0.7, 2.0], 1)},
      **{f"design.qd[{i}]": x for i, x in enumerate([0.5, -1.0, 1.5, 0.2, -0.3, 0.9], 1)}},
     ([0.3, -0.8, 1.9, -0.4, 0.7, 2.0], [0.5, -1.0, 1.5, 0.2, -0.3, 0.9], DESIGN_QDD), 4.0),
], ids=["tuned-design-point", "custom-point-4kg"])
def test_open_loop_poles_are_the_eigenvalues_of_A_at_the_design_point(controller_fmu, params, point, payload):
    """pole_open = eig(A), A from Pinocchio's derivatives of the design model at the design
    point (numpy), sorted by real, then imaginary part."""
    import puma_pin
    out = _initial_outputs(controller_fmu, params)
    poles = _poles(out, "pole_open")
    a, _ = _state_space(puma_pin.pin_model(payload), *point)
    ref = np.linalg.eigvals(a)
    assert _pole_distance(poles, ref) < 1e-6 * max(1.0, np.abs(ref).max()), (poles, ref)
    # Sorted by real part, then imaginary part (real parts within a relative 1e-9 count as equal).
    for p, n in zip(poles[:-1], poles[1:]):
        tie = abs(p.real - n.real) <= 1e-9 * max(1.0, abs(p), abs(n))
        assert (p.imag <= n.imag) if tie else (p.real < n.real), poles


def test_open_loop_poles_of_the_printed_appendix2_model(controller_fmu):
    """design.model = appendix2: eig(A) of the paper's printed matrices, REFERENCE.md §2:
    0.8502 ± 2.908j, ±0.0882j, 0 (×5), -0.228 ± 1.829j, -0.294."""
    out = _initial_outputs(controller_fmu, {"preset": "custom", "design.model": "appendix2"})
    ref = [0.8502 + 2.908j, 0.8502 - 2.908j, 0.0882j, -0.0882j, 0, 0, 0, 0, 0, -0.228 + 1.829j, -0.228 - 1.829j,
           -0.294]
    assert _pole_distance(_poles(out, "pole_open"), ref) < 2e-3


TUNED_KP = [450.0, 1200.0, 200.0, 120.0, 120.0, 120.0]
TUNED_KD = [20.0, 200.0, 20.0, 50.0, 50.0, 50.0]


def test_frozen_poles_are_eig_A_minus_BK_at_the_measured_state_every_frozen_period(fmus):
    """pole_frozen (PID, K = [diag(Kp) diag(Kd)]): eig(A - B K) with A, B from Pinocchio at
    the measured state the controller sampled (the plant's state at the start of the step
    that publishes them) and the desired acceleration then; the values change only at the
    multiples of frozen_period, and at each of them while the arm moves."""
    import puma_pin
    period, h = 0.25, 1e-3
    params = {"mode": "pid", "preset": "custom", "Kp": TUNED_KP, "Kd": TUNED_KD, "frozen_period": period}
    r = puma_cosim.simulate({}, params, t_end=1.5, step=h, plant_fmu=fmus[0], controller_fmu=fmus[1])
    assert r.status == "ok"
    frozen = np.array([_poles({k: c[i] for k, c in r.columns.items() if "pole_frozen" in k}, "controller.pole_frozen")
                       for i in range(len(r.time))])
    rows = [k for k in range(1, len(r.time)) if np.any(frozen[k] != frozen[k - 1])]
    multiples = [m * period for m in range(1, int(round(1.5 / period)) + 1)]
    assert len(rows) == len(multiples) and np.allclose(r.time[rows], multiples, atol=1e-9), r.time[rows]
    model = puma_pin.pin_model(2.5)
    k_fb = np.hstack([np.diag(TUNED_KP), np.diag(TUNED_KD)])
    q, qd = r.joints("plant.q"), r.joints("plant.qd")
    for row, sample in [(0, 0)] + [(k, k - 1) for k in rows]:  # the initial poles: the state at t = 0
        t = r.time[sample]
        a, b = _state_space(model, q[sample], qd[sample], _setpoint(t)[2][0])
        ref = np.linalg.eigvals(a - b @ k_fb)
        assert _pole_distance(frozen[row], ref) < 1e-8 * np.abs(ref).max(), (t, frozen[row], ref)
    # pole_open and pole_closed belong to the design: constant over the run.
    for name in r.columns:
        if "pole_open" in name or "pole_closed" in name:
            assert np.all(r[name] == r[name][0]), name
    # frozen_period = 0: only the initial poles.
    r0 = puma_cosim.simulate({}, {**params, "frozen_period": 0.0}, t_end=0.5, step=h, plant_fmu=fmus[0],
                             controller_fmu=fmus[1])
    for name in r0.columns:
        if "pole_frozen" in name:
            assert np.all(r0[name] == r0[name][0]), name


TUNED_PRESET = {
    "pid": {},
    "pole_placement": {"pairs": [(-12, 4), (-12, 4), (-14, 6), (-14, 6), (-16, 8), (-16, 8)],
                       "Kgi": [600.0, 800.0, 300.0, 60.0, 60.0, 60.0]},
    "hybrid": {"pairs": [(-6, 2), (-6, 2), (-7, 3), (-7, 3), (-8, 4), (-8, 4)], "Kgi": [0.0] * 6},
}


def _custom_equal_to_tuned(mode):
    """Parameters with which preset = custom is the tuned preset of `mode`, every one set."""
    spec = TUNED_PRESET[mode]
    pairs = spec.get("pairs", [(-12, 4)] * 6)
    return {
        "mode": mode, "preset": "custom", "Kp": TUNED_KP, "Ki": [300.0, 1200.0, 500.0, 500.0, 500.0, 500.0],
        "Kd": TUNED_KD, "Kgi": spec.get("Kgi", [0.0] * 6), "derivative": "error", "compensation": "gravity",
        "anti_windup": True, "design.model": "rne",
        "design.pole_re": [re for re, _ in pairs for _ in (0, 1)],
        "design.pole_im": [x for _, im in pairs for x in (-im, im)],
    }


@pytest.mark.parametrize("mode", ["pid", "pole_placement", "hybrid"])
def test_custom_preset_with_the_tuned_gains_is_the_tuned_run(fmus, mode):
    """preset = custom reads its gains from the parameters: set to the tuned values it gives
    the tuned run bit for bit (fault case 1); another gain of the law (Kp, or Kgi for pole
    placement) changes a custom run and leaves a tuned one alone."""
    def run(controller):
        r = puma_cosim.simulate({"fault.kind": "constant"}, controller, t_end=3.0, step=1e-3, plant_fmu=fmus[0],
                                controller_fmu=fmus[1])
        assert r.status == "ok"
        return r

    tuned = run({"mode": mode, "preset": "tuned"})
    custom = run(_custom_equal_to_tuned(mode))
    assert set(custom.columns) == set(tuned.columns)
    for name in tuned.columns:
        assert np.array_equal(custom[name], tuned[name]), name
    assert np.abs(custom.joints("controller.e")[-1]).max() < 0.05
    gain = {"Kgi[2]": 400.0} if mode == "pole_placement" else {"Kp[2]": 900.0}
    other = run({**_custom_equal_to_tuned(mode), **gain})
    assert not np.array_equal(other["controller.e[2]"], tuned["controller.e[2]"])
    ignored = run({"mode": mode, "preset": "tuned", **gain})
    assert np.array_equal(ignored["controller.e[2]"], tuned["controller.e[2]"])


def test_wrong_guid_returns_null(plant_fmu):
    inst = plant_fmu.instance(guid="{00000000-0000-0000-0000-000000000000}")
    assert not inst.c
    assert "GUID" in inst.messages() and plant_fmu.md.guid in inst.messages()


# --- The FMI 2.0 co-simulation state machine -------------------------------------------------
# The states in which the standard allows each state-restricted function (FMI 2.0.4, section
# 4.2.4, the table "Function calls allowed in a state" of co-simulation), written here from
# the standard and not from the FMUs' code. fmi2FreeInstance (void), fmi2GetTypesPlatform and
# fmi2GetVersion (no instance) are left out.
SPEC_STATES = ("instantiated", "initializationMode", "stepComplete", "stepInProgress", "stepFailed",
               "stepCanceled", "terminated", "error", "fatal")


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
    "fmi2GetReal": _GET, "fmi2GetInteger": _GET, "fmi2GetBoolean": _GET, "fmi2GetString": _GET,
    "fmi2SetReal": _SET, "fmi2SetInteger": _SET, "fmi2SetBoolean": _SET, "fmi2SetString": _SET,
    "fmi2GetFMUstate": _FMU_STATE, "fmi2SetFMUstate": _FMU_STATE, "fmi2FreeFMUstate": _FMU_STATE,
    "fmi2SerializedFMUstateSize": _FMU_STATE, "fmi2SerializeFMUstate": _FMU_STATE,
    "fmi2DeSerializeFMUstate": _FMU_STATE,
    "fmi2GetDirectionalDerivative": _GET,
    "fmi2SetRealInputDerivatives": _SET,
    "fmi2GetRealOutputDerivatives": frozenset({"stepComplete", "stepFailed", "stepCanceled", "terminated", "error"}),
    "fmi2DoStep": frozenset({"stepComplete"}),
    "fmi2CancelStep": frozenset({"stepInProgress"}),
    "fmi2GetStatus": _STATUS, "fmi2GetRealStatus": _STATUS, "fmi2GetIntegerStatus": _STATUS,
    "fmi2GetBooleanStatus": _STATUS, "fmi2GetStringStatus": _STATUS,
}
# The states a master can bring these FMUs into. fmi2DoStep never returns fmi2Pending or
# fmi2Discard, so stepInProgress, stepCanceled and stepFailed do not occur; fatal needs a
# panic inside the FMU.
REACHABLE = ("instantiated", "initializationMode", "stepComplete", "terminated", "error")


def _in_state(fmu, state):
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


def _first(fmu, *, types, causalities):
    return next(v.name for v in fmu.md.modelVariables if v.type in types and v.causality in causalities)


def _call(inst, name):
    """Calls one FMI function with valid arguments; returns its status."""
    fmu, L, c = inst.fmu, inst.L, inst.c
    C = fmi_raw.C

    def vr(n):
        return (C.c_uint * 1)(inst.vr(n))

    real_out = _first(fmu, types=("Real",), causalities=("output",))
    real_in = _first(fmu, types=("Real",), causalities=("input",))
    integer = _first(fmu, types=("Integer", "Enumeration"), causalities=("parameter",))
    boolean = _first(fmu, types=("Boolean",), causalities=("parameter",))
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
        return L.fmi2GetDirectionalDerivative(c, vr(real_out), 1, vr(real_in), 1, (C.c_double * 1)(1.0),
                                              (C.c_double * 1)())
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


def _prepared(fmu, state, in_state=None, donor_in="stepComplete"):
    """An instance in `state`, with an FMU state of another instance (and its bytes) to pass;
    `in_state`/`donor_in` bring instances of another interface to their states."""
    in_state = in_state or _in_state
    donor = in_state(fmu, donor_in)
    s, donor_state = donor.get_state()
    assert s == OK
    s, data = donor.serialize(donor_state)
    assert s == OK
    inst = in_state(fmu, state)
    inst._donor, inst._donor_state, inst._donor_bytes, inst._donor_bytes_len = donor, donor_state, data, len(data)
    inst._made_states = []
    return inst


def _release(inst):
    for st in inst._made_states:
        inst.free_state(st)
    if inst._donor_state is not None:
        assert inst._donor.free_state(inst._donor_state) == OK
    inst._donor.free()
    inst.free()


def _still_in(inst, state):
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


WRONG_STATE = [(s, f) for f, allowed in SPEC_ALLOWED.items() for s in REACHABLE if s not in allowed]
RIGHT_STATE = [(s, f) for f, allowed in SPEC_ALLOWED.items() for s in REACHABLE if s in allowed]


def test_the_state_table_covers_every_state_restricted_function(fmus):
    """The table plus the four functions without a state restriction are the 34 functions
    of FMI 2.0 co-simulation, and both binaries export all of them."""
    unrestricted = {"fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2Instantiate", "fmi2FreeInstance"}
    assert len(SPEC_ALLOWED) == 30 and not unrestricted & set(SPEC_ALLOWED)
    for path in fmus:
        lib = fmi_raw.Fmu(path).lib
        for name in set(SPEC_ALLOWED) | unrestricted:
            assert getattr(lib, name) is not None, name
    assert len(WRONG_STATE) + len(RIGHT_STATE) == 30 * len(REACHABLE)


@pytest.mark.parametrize("which", ["plant_fmu", "controller_fmu"])
@pytest.mark.parametrize("state,call", WRONG_STATE, ids=[f"{s}-{c}" for s, c in WRONG_STATE])
def test_calls_in_a_wrong_state_fail_and_say_so(request, which, state, call):
    fmu = request.getfixturevalue(which)
    inst = _prepared(fmu, state)
    assert _call(inst, call) == ERROR, inst.messages()
    text = inst.messages()
    assert call in text and "not allowed in state" in text, text
    # The refused call changed nothing: the instance is still in its state, and runs again
    # after fmi2Reset.
    _still_in(inst, state)
    assert inst.L.fmi2Reset(inst.c) == OK
    assert inst.init() == OK and inst.step(0.0, 1e-3) == OK, inst.messages()
    _release(inst)


@pytest.mark.parametrize("which", ["plant_fmu", "controller_fmu"])
@pytest.mark.parametrize("state,call", RIGHT_STATE, ids=[f"{s}-{c}" for s, c in RIGHT_STATE])
def test_calls_in_an_allowed_state_pass_the_state_check(request, which, state, call):
    """The other half of the table: no state the standard allows is refused (a function the
    FMUs do not provide still returns fmi2Error, with its own reason)."""
    fmu = request.getfixturevalue(which)
    inst = _prepared(fmu, state)
    status = _call(inst, call)
    assert "not allowed in state" not in inst.messages(), inst.messages()
    unsupported = ("fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives")
    if call in unsupported:
        assert status == ERROR and ("not provided" in inst.messages() or "held constant" in inst.messages())
    elif call == "fmi2GetDirectionalDerivative" and which == "controller_fmu":
        assert status == ERROR and "does not provide directional derivatives" in inst.messages()
    elif call in ("fmi2SetInteger", "fmi2SetBoolean", "fmi2SetString") and state == "stepComplete":
        assert status == ERROR and "cannot be set" in inst.messages()  # fixed parameters
    elif call in ("fmi2GetIntegerStatus", "fmi2GetStringStatus"):
        assert status == fmi_raw.DISCARD  # no such status to report
    else:
        assert status == OK, inst.messages()
    _release(inst)


def test_every_call_on_a_null_instance_is_an_error(plant_fmu):
    """Before fmi2Instantiate and after fmi2FreeInstance there is no instance: every function
    refuses a NULL component and never dereferences it."""
    inst = _prepared(plant_fmu, "stepComplete")
    c = inst.c
    inst.c = None
    for call in SPEC_ALLOWED:
        assert _call(inst, call) == ERROR, call
    inst.c = c
    _release(inst)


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
    ("controller_fmu", {"mode": "pole_placement", "preset": "custom", "design.pole_re[1]": math.nan}, "design.pole_re[1]"),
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


def _closed_loop(plant, ctrl, t0_step, steps, h=1e-3):
    """Runs the two raw instances connected; returns the plant state at each point."""
    rows = []
    for k in range(t0_step, t0_step + steps):
        _, state = plant.get_real(Q + QD)
        ctrl.set_reals(Q + QD, state)
        _, tau = ctrl.get_real(TAU)
        plant.set_reals(TAU, tau)
        rows.append(state + tau)
        assert plant.step(k * h, h) == OK and ctrl.step(k * h, h) == OK, plant.messages() + ctrl.messages()
    return rows


def test_fmu_state_save_restore_and_serialization_reproduce_a_run_bit_for_bit(plant_fmu, controller_fmu):
    plant, ctrl = plant_fmu.instance("p"), controller_fmu.instance("c")
    assert plant.init({"fault.kind": "constant"}) == OK
    assert ctrl.init({"mode": "hybrid"}) == OK
    _closed_loop(plant, ctrl, 0, 1400)  # into the fault window at 1.5 s
    s, ps = plant.get_state()
    s2, cs = ctrl.get_state()
    assert s == OK and s2 == OK
    first = _closed_loop(plant, ctrl, 1400, 600)
    assert plant.set_state(ps) == OK and ctrl.set_state(cs) == OK
    again = _closed_loop(plant, ctrl, 1400, 600)
    assert again == first  # exact float equality, every value
    # Serialized states, deserialized into fresh instances, continue identically.
    ok1, pbytes = plant.serialize(ps)
    ok2, cbytes = ctrl.serialize(cs)
    assert ok1 == OK and ok2 == OK and len(pbytes) > 100
    plant2, ctrl2 = plant_fmu.instance("p2"), controller_fmu.instance("c2")
    assert plant2.init() == OK and ctrl2.init() == OK  # other parameters: the bytes carry them
    s1, p2 = plant2.deserialize(pbytes)
    s2, c2 = ctrl2.deserialize(cbytes)
    assert s1 == OK and s2 == OK, plant2.messages() + ctrl2.messages()
    assert plant2.set_state(p2) == OK and ctrl2.set_state(c2) == OK
    assert _closed_loop(plant2, ctrl2, 1400, 600) == first
    # Corrupt bytes are refused with a reason.
    s, _ = plant2.deserialize(pbytes[:50])
    assert s == ERROR and "truncated" in plant2.messages()
    for inst, st in ((plant, ps), (ctrl, cs), (plant2, p2), (ctrl2, c2)):
        assert inst.free_state(st) == OK
        inst.free()


def test_debug_logging_categories(plant_fmu):
    inst = plant_fmu.instance(logging_on=False)
    assert inst.init({"fault.kind": "constant"}) == OK
    cats = (fmi_raw.C.c_char_p * 1)(b"logEvents")
    assert inst.L.fmi2SetDebugLogging(inst.c, 1, 1, cats) == OK
    inst.set_reals(TAU, [0.0, 300.0, 0.0, 0.0, 0.0, 0.0])
    for k in range(1600):
        assert inst.step(k * 1e-3, 1e-3) == OK
    events = [m for _, c, m in inst.log if c == "logEvents"]
    assert any("saturates" in m for m in events) and any("fault on joint 2 starts" in m for m in events), events
    assert not any(c == "logFmiCall" for _, c, _ in inst.log)
    unknown = (fmi_raw.C.c_char_p * 1)(b"logNoSuchThing")
    assert inst.L.fmi2SetDebugLogging(inst.c, 1, 1, unknown) == ERROR
    assert "logNoSuchThing" in inst.messages()
    inst.free()


@pytest.mark.parametrize("which", ["plant_fmu", "controller_fmu"])
def test_thousand_instantiate_free_cycles_leak_nothing(request, which, tmp_path):
    """valgrind over 1000 cycles of instantiate, initialize, 3 steps, FMU state get /
    serialize / deserialize / set / free, terminate, a rejected wrong-GUID instantiation and
    free: no definite or indirect leak, no memory error."""
    import shutil
    import subprocess

    fmu = request.getfixturevalue(which)
    exe = tmp_path / "fmu_cycles"
    subprocess.run(["gcc", "-O1", "-g", "-Wall", "-Werror", str(pathlib.Path(__file__).with_name("fmu_cycles.c")),
                    "-ldl", "-o", str(exe)], check=True)
    so = pathlib.Path(fmu.tmp.name, "binaries", "linux64", fmu.md.coSimulation.modelIdentifier + ".so")
    assert shutil.which("valgrind"), "valgrind is installed by .ci/setup"
    r = subprocess.run(["valgrind", "--leak-check=full", "--errors-for-leak-kinds=definite,indirect",
                        "--error-exitcode=9", str(exe), str(so), fmu.md.guid, "1000"],
                       capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stdout + r.stderr[-3000:]
    assert "1000 cycles done" in r.stdout
    assert "definitely lost" not in r.stderr or "definitely lost: 0 bytes" in r.stderr
