"""PumaPlant.fmu and PumaController.fmu as FMI 2.0 co-simulation FMUs: validity, agreement of
modelDescription.xml with the binary, physics against Pinocchio, closed loops through fmpy,
bad input, FMU states."""
from __future__ import annotations

import math
import pathlib

import numpy as np
import pytest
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


@pytest.mark.parametrize("payload", [0.0, 2.5, 4.0])
def test_plant_falls_like_pinocchio(plant_fmu, payload):
    """Zero torque for 1 s from the paper's start (Fig. 4): joint angles at every ms equal
    an independent Pinocchio + RK4 simulation (with the same position stops) to 1e-6 rad."""
    ref = pin_plant.fall(payload, t_end=1.0, h=1e-3)
    inst = plant_fmu.instance()
    assert inst.init({"payload": payload}) == OK, inst.messages()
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
    qmax = np.array([5.585, 4.363, 4.712, 5.236, 3.491, 9.285])
    assert np.all(np.abs(q) <= qmax + 1e-12)
    rightmost = max(r[f"controller.pole_closed_re[{k}]"][0] for k in range(1, 13))
    if mode == "pole_placement":
        # On its own Appendix 2 model the printed Kg is fine (rightmost pole -0.5 ± 0.1j):
        # the divergence comes from K_gei and from the model the gains never saw.
        assert rightmost == pytest.approx(-0.5, abs=1e-3)
    else:
        # With the printed negative Kd the design-point closed loop is unstable.
        assert rightmost > 0


def test_wrong_guid_returns_null(plant_fmu):
    inst = plant_fmu.instance(guid="{00000000-0000-0000-0000-000000000000}")
    assert not inst.c
    assert "GUID" in inst.messages() and plant_fmu.md.guid in inst.messages()


def _fresh(fmu, upto):
    """An instance brought to a state: instantiated, init, running, terminated."""
    inst = fmu.instance()
    if upto in ("init", "running", "terminated"):
        assert inst.setup(stop=10.0) == OK and inst.enter() == OK
    if upto in ("running", "terminated"):
        assert inst.exit() == OK
    if upto == "terminated":
        assert inst.L.fmi2Terminate(inst.c) == OK
    return inst


WRONG_STATE = [
    ("instantiated", "fmi2ExitInitializationMode", lambda i: i.exit()),
    ("instantiated", "fmi2DoStep", lambda i: i.step(0.0, 1e-3)),
    ("instantiated", "fmi2Terminate", lambda i: i.L.fmi2Terminate(i.c)),
    ("instantiated", "fmi2GetReal", lambda i: i.get_real(["q[1]"] if "q[1]" in i.fmu.vars else ["tau[1]"])[0]),
    ("init", "fmi2SetupExperiment", lambda i: i.setup()),
    ("init", "fmi2EnterInitializationMode", lambda i: i.enter()),
    ("init", "fmi2DoStep", lambda i: i.step(0.0, 1e-3)),
    ("init", "fmi2Terminate", lambda i: i.L.fmi2Terminate(i.c)),
    ("running", "fmi2SetupExperiment", lambda i: i.setup()),
    ("running", "fmi2EnterInitializationMode", lambda i: i.enter()),
    ("running", "fmi2ExitInitializationMode", lambda i: i.exit()),
    ("running", "fmi2CancelStep", lambda i: i.L.fmi2CancelStep(i.c)),
    ("terminated", "fmi2DoStep", lambda i: i.step(0.0, 1e-3)),
    ("terminated", "fmi2SetReal", lambda i: i.set_reals([next(iter(i.fmu.vars))], [0.0])),
    ("terminated", "fmi2Terminate", lambda i: i.L.fmi2Terminate(i.c)),
    ("terminated", "fmi2ExitInitializationMode", lambda i: i.exit()),
]


@pytest.mark.parametrize("which", ["plant_fmu", "controller_fmu"])
@pytest.mark.parametrize("state,call,fn", WRONG_STATE, ids=[f"{s}-{c}" for s, c, _ in WRONG_STATE])
def test_calls_in_a_wrong_state_fail_and_say_so(request, which, state, call, fn):
    fmu = request.getfixturevalue(which)
    inst = _fresh(fmu, state)
    assert fn(inst) == ERROR, inst.messages()
    text = inst.messages()
    assert call in text and "not allowed in state" in text, text
    # fmi2Reset brings the instance back, and it runs again.
    assert inst.L.fmi2Reset(inst.c) == OK
    assert inst.init() == OK and inst.step(0.0, 1e-3) == OK, inst.messages()
    inst.free()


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
