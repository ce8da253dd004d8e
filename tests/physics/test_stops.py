"""The mechanical stops: one rigid inelastic contact law in co-simulation and model exchange
(fmu/puma/README.md, "Mechanical stops"), against an independent Pinocchio + solve_ivp reference
(tests/reference/stops_reference.py): falls at 0, 2.5 and 4 kg and start poses that bring two
joints onto their stops at once or one after the other; through fmpy (CS at 1 ms, ME under its
CVode) and through a C importer of the tests that drives CVODE (Debian's libsundials) itself.
Also: energy at and between impacts, the stop torque output, the convergence order of CS
against the reference, and runs that never touch a stop unchanged bit for bit."""

from __future__ import annotations

import itertools
import pathlib
import subprocess
import zipfile

import numpy as np
import pinocchio as pin
import pytest
from fmpy import read_model_description, simulate_fmu

from pumaftc.masters import cosim
from tests.reference import puma_pin, stops_reference
from tests.support import fmi_raw
from tests.support.build import ROOT

Q = [f"q[{i}]" for i in range(1, 7)]
QD = [f"qd[{i}]" for i in range(1, 7)]
TAU_STOP = [f"tau_stop[{i}]" for i in range(1, 7)]
T_END = 3.0
TIMES = np.round(np.arange(0.0, T_END + 1e-9, 1e-3), 9)
QMAX = puma_pin.Q_MAX

# name: (payload, q0); None is the paper's start (1 rad on every joint).
FALLS = {
    "0kg": (0.0, None),
    "2.5kg": (2.5, None),
    "4kg": (4.0, None),
    # Joints 2 and 3 start on their upper stops, pushed in by gravity: held at once.
    "two-at-once": (2.5, [1.0, QMAX[1], QMAX[2], 1.0, 1.0, 1.0]),
    # Joint 3 reaches its stop, then joint 2 while joint 3 is held: the impact takes both.
    "one-after-the-other": (2.5, [1.0, 4.0, 4.5, 1.0, 1.0, 1.0]),
    # Joints 3 and 5 held and released in turn.
    "elbow-and-wrist": (2.5, [0.0, 1.2, 4.6, 0.0, -3.4, 0.0]),
}


def _start(payload, q0):
    values = {"payload": payload}
    for i, v in enumerate(q0 or []):
        values[f"q0[{i + 1}]"] = v
    return values


@pytest.fixture(scope="module")
def references():
    """The reference falls, computed once: (q on the 1 ms grid, events, energy at events,
    energy range between events) per case."""
    return {name: stops_reference.simulate(p, T_END, TIMES, q0=q0) for name, (p, q0) in FALLS.items()}


def _rows_on_grid(res, names):
    """The rows on the output grid (fmpy adds rows at events), the last one per grid time."""
    t = np.asarray(res["time"])
    idx = [int(np.where(np.abs(t - x) < 1e-9)[0][-1]) for x in TIMES]
    return np.column_stack([res[n][idx] for n in names])


def _cs(fmu, case, step=1e-3, **extra):
    payload, q0 = FALLS[case]
    return simulate_fmu(
        str(fmu),
        fmi_type="CoSimulation",
        stop_time=T_END,
        output_interval=step,
        start_values={**_start(payload, q0), "step_size": step, **extra},
        output=Q + QD + TAU_STOP,
    )


@pytest.fixture(scope="module")
def cvode_errors(monkeypatch_module):
    """Every message of fmpy's CVODE error handler (fmpy keeps only the last one)."""
    from fmpy import sundials

    seen = []
    original = sundials.CVodeSolver.ehfun

    def record(self, line, func, file, msg, err_code, user_data, ctx):
        seen.append((int(err_code), func.decode(), msg.decode()))
        return original(self, line, func, file, msg, err_code, user_data, ctx)

    monkeypatch_module.setattr(sundials.CVodeSolver, "ehfun", record)
    return seen


@pytest.fixture(scope="module")
def monkeypatch_module():
    mp = pytest.MonkeyPatch()
    yield mp
    mp.undo()


def _me(fmu, case, rtol=1e-10):
    payload, q0 = FALLS[case]
    return simulate_fmu(
        str(fmu),
        fmi_type="ModelExchange",
        solver="CVode",
        relative_tolerance=rtol,
        stop_time=T_END,
        output_interval=1e-3,
        start_values=_start(payload, q0),
        output=Q + QD + TAU_STOP,
    )


@pytest.mark.parametrize("case", FALLS)
def test_co_simulation_falls_like_the_reference(fmus, references, case):
    q_ref, events, _, _ = references[case]
    assert events, "every case reaches a stop"
    res = _cs(fmus[0], case)
    worst = np.abs(_rows_on_grid(res, Q) - q_ref).max()
    assert worst <= 1e-6, worst


@pytest.mark.parametrize("case", FALLS)
def test_model_exchange_falls_like_the_reference_under_cvode(fmus, references, cvode_errors, case):
    q_ref, _, _, _ = references[case]
    before = len(cvode_errors)
    res = _me(fmus[0], case)
    worst = np.abs(_rows_on_grid(res, Q) - q_ref).max()
    assert worst <= 1e-6, worst
    assert cvode_errors[before:] == []


@pytest.mark.parametrize("case", FALLS)
def test_energy_never_rises_at_an_impact_and_is_kept_between(references, case):
    """With no torque and no friction: in the reference, E = kinetic + potential is constant
    between events to 1e-9 (relative) and never rises at one."""
    _, events, at_events, between = references[case]
    scale = max(abs(e) for seg in between for e in seg)
    for lo, hi in between:
        assert hi - lo <= 1e-9 * scale, (lo, hi)
    for t, e_minus, e_plus in at_events:
        assert e_plus - e_minus <= 1e-9 * scale, (t, e_minus, e_plus)
    # A real impact dissipates: the first contact of every fall loses kinetic energy.
    assert at_events[0, 2] - at_events[0, 1] < -1e-3 * scale or FALLS[case][1] is not None


def _energy(model, data, q, v):
    M = puma_pin.mass_matrix(model, data, q)
    return 0.5 * v @ M @ v + pin.computePotentialEnergy(model, data, q)


@pytest.mark.parametrize("case", ["4kg", "one-after-the-other"])
def test_energy_in_model_exchange(fmus, references, case):
    """The same through fmpy's CVode: between the reference's events the energy of the ME
    run is constant to 1e-9 (relative), and at each event it falls as the reference's does."""
    payload, _ = FALLS[case]
    _, events, at_events, _ = references[case]
    res = _me(fmus[0], case, rtol=1e-12)
    model = puma_pin.pin_model(payload)
    data = model.createData()
    t = np.asarray(res["time"])
    q, v = (np.column_stack([res[n] for n in names]) for names in (Q, QD))
    e = np.array([_energy(model, data, q[i], v[i]) for i in range(len(t))])
    scale = np.abs(e).max()
    cuts = [0.0] + [float(te) for te in at_events[:, 0]] + [T_END]
    for a, b in itertools.pairwise(cuts):
        inside = (t > a + 1e-9) & (t < b - 1e-9)
        if inside.sum() > 1:
            assert np.ptp(e[inside]) <= 1e-9 * scale, (a, b, np.ptp(e[inside]) / scale)
    for te, e_minus, e_plus in at_events:
        k = np.searchsorted(t, te - 1e-7)
        before, after = e[max(k - 1, 0)], e[min(np.searchsorted(t, te + 1e-7), len(t) - 1)]
        assert after - before <= 1e-9 * scale
        assert abs((after - before) - (e_plus - e_minus)) <= 1e-6 * scale, (te, after - before, e_plus - e_minus)


@pytest.mark.parametrize("interface", ["CoSimulation", "ModelExchange"])
def test_the_stop_torque_holds_the_joint_and_is_zero_when_free(fmus, interface):
    """tau_stop equals M q̈ + h − τ on a held joint (Pinocchio, with q̈ = 0 on it and the free
    joints' q̈ from M_FF q̈_F = −h_F) and 0 on a free one."""
    res = _cs(fmus[0], "two-at-once") if interface == "CoSimulation" else _me(fmus[0], "two-at-once")
    model = puma_pin.pin_model(2.5)
    data = model.createData()
    t = np.asarray(res["time"])
    held_rows = 0
    for i in range(0, len(t), 97):
        q = np.array([res[n][i] for n in Q])
        v = np.array([res[n][i] for n in QD])
        s = np.array([res[n][i] for n in TAU_STOP])
        held = (np.abs(q - QMAX) == 0) & (v == 0) & (s != 0)
        assert (s[~held] == 0).all(), (t[i], s)
        if held.any():
            held_rows += 1
            M = puma_pin.mass_matrix(model, data, q)
            h = pin.rnea(model, data, q, v, np.zeros(6))
            free = ~held
            qdd = np.zeros(6)
            qdd[free] = np.linalg.solve(M[np.ix_(free, free)], -h[free])
            want = (M @ qdd + h)[held]
            assert np.abs(s[held] - want).max() <= 1e-9 * np.abs(want).max(), (t[i], s, want)
            assert (s[held] < 0).all(), "an upper stop pushes down"
    assert held_rows > 10


def test_co_simulation_converges_to_the_reference_at_fourth_order(fmus, references):
    """RK4 with every contact and release located inside its step: the error against the
    reference falls by 2⁴ with each halving of the step (measured orders in fmu/puma/README.md)."""
    q_ref, _, _, _ = references["4kg"]
    errors = []
    steps = (4e-3, 2e-3, 1e-3)
    for h in steps:
        res = _cs(fmus[0], "4kg", step=h)
        t = np.asarray(res["time"])
        idx = [int(np.where(np.abs(t - x) < 1e-9)[0][-1]) for x in TIMES[::4]]
        q = np.column_stack([res[n][idx] for n in Q])
        errors.append(np.abs(q - q_ref[::4]).max())
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert (orders > 3.5).all(), (errors, orders)


@pytest.fixture(scope="module")
def cvode_master(tmp_path_factory):
    """tests/support/cvode_me_master.c built against fmpy's FMI headers and Debian's libsundials,
    which .ci/setup unpacks into .venv/sundials."""
    import fmpy

    sundials = ROOT / ".venv" / "sundials"
    exe = tmp_path_factory.mktemp("cvode") / "cvode_me_master"
    subprocess.run(
        [
            "gcc",
            "-std=c11",
            "-O2",
            "-Wall",
            "-Werror",
            "-I",
            str(pathlib.Path(fmpy.__file__).parent / "c-code"),
            "-I",
            str(sundials / "include"),
            str(ROOT / "tests" / "support" / "cvode_me_master.c"),
            str(sundials / "lib" / "libsundials_cvode.a"),
            "-ldl",
            "-lm",
            "-o",
            str(exe),
        ],
        check=True,
    )
    return exe


def _run_cvode_master(exe, fmu, tmp_path, payload, q0=None):
    md = read_model_description(str(fmu))
    with zipfile.ZipFile(fmu) as z:
        z.extractall(tmp_path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    lib = tmp_path / "binaries" / "linux64" / f"{md.modelExchange.modelIdentifier}.so"
    sets = [f"{vr['payload']}={payload!r}"] + [f"{vr[f'q0[{i + 1}]']}={x!r}" for i, x in enumerate(q0 or [])]
    out = subprocess.run(
        [
            str(exe),
            str(lib),
            md.guid,
            (tmp_path / "resources").as_uri(),
            str(md.numberOfContinuousStates),
            str(md.numberOfEventIndicators),
            str(T_END),
            "1e-10",
            "1e-3",
            ",".join(str(vr[n]) for n in Q),
            *sets,
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    return out


@pytest.mark.parametrize("case", ["0kg", "2.5kg", "4kg", "one-after-the-other"])
def test_a_cvode_importer_runs_the_falls_with_no_warning(fmus, references, cvode_master, tmp_path, case):
    """The falls through CVODE driven the way a tool's ME importer drives it: no CVODE warning
    (indicators identically zero after an event) and no error (a root found again at and very
    near the event), and the same motion as the reference."""
    payload, q0 = FALLS[case]
    out = _run_cvode_master(cvode_master, fmus[0], tmp_path, payload, q0)
    lines = out.stdout.splitlines()
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr
    assert [ln for ln in lines if ln.startswith("cvode")] == []
    assert any(ln.startswith("event") for ln in lines)
    rows = np.array([[float(x) for x in ln.split()[1:]] for ln in lines if ln.startswith("row")])
    assert len(rows) == len(TIMES) and np.allclose(rows[:, 0], TIMES, atol=1e-12, rtol=0)
    worst = np.abs(rows[:, 1:] - references[case][0]).max()
    assert worst <= 1e-6, worst


def test_indicators_are_never_zero_right_after_an_event(plant_fmu):
    """At every event of the 4 kg fall (the events of an ME run at 0.1 ms Euler steps), the
    event indicators after the event iteration are all positive: the contact margin and the
    release margin (fmu/puma/README.md) keep a switch from triggering again."""
    inst = plant_fmu.instance(fmu_type=fmi_raw.MODEL_EXCHANGE)
    assert inst.init({"payload": 4.0}) == fmi_raw.OK
    s, _, _ = inst.event_iteration()
    assert s == fmi_raw.OK and inst.enter_continuous_time_mode() == fmi_raw.OK
    h, t = 1e-4, 0.0
    s, x = inst.states()
    s, z = inst.indicators()
    events = 0
    while t < T_END:
        s, dx = inst.derivatives()
        x = list(np.array(x) + h * np.array(dx))
        t += h
        assert inst.set_time(t) == fmi_raw.OK and inst.set_states(x) == fmi_raw.OK
        s, z_new = inst.indicators()
        if any(a > 0 >= b for a, b in zip(z, z_new, strict=True)):
            events += 1
            assert inst.enter_event_mode() == fmi_raw.OK
            s, _, _ = inst.event_iteration()
            assert s == fmi_raw.OK and inst.enter_continuous_time_mode() == fmi_raw.OK
            s, x = inst.states()
            s, z_new = inst.indicators()
            assert min(z_new) > 0, (t, z_new)
        z = z_new
    inst.free()
    assert events >= 3


def test_runs_that_never_touch_a_stop_are_unchanged(fmus):
    """The stops act only at contact: the tuned laws on the paper's fault cases (the study's
    tolerated runs) are bit-identical with the stops on and off."""
    for mode in ("pid", "pole_placement", "hybrid"):
        for kind in ("constant", "sine", "exponential"):
            runs = [
                cosim.simulate(
                    {"fault.kind": kind, "stops": on}, {"mode": mode, "preset": "tuned"}, t_end=6.0, step=1e-3
                )
                for on in (True, False)
            ]
            a, b = (r.joints("plant.q") for r in runs)
            assert np.array_equal(a, b), (mode, kind)
            assert not np.asarray(runs[0].joints("plant.at_position_limit")).any()


@pytest.mark.parametrize("interface", ["CoSimulation", "ModelExchange"])
@pytest.mark.parametrize("case", ["0kg", "4kg", "elbow-and-wrist"])
def test_the_angular_momentum_about_the_vertical_axis_is_kept_through_the_impacts(fmus, interface, case):
    """Joint 1 turns about the vertical: gravity does no work on it, no torque acts on it, and
    a stop pushes only its own joint. So its generalized momentum (M q̇)_1, the arm's angular
    momentum about the base axis, stays at its start value 0 through every impact (Pinocchio's
    M on the FMU's q, q̇). Zeroing a stopped joint's velocity instead lost up to 6 N·m·s here."""
    payload, _ = FALLS[case]
    res = _cs(fmus[0], case) if interface == "CoSimulation" else _me(fmus[0], case, rtol=1e-12)
    model = puma_pin.pin_model(payload)
    data = model.createData()
    q, v = (np.column_stack([res[n] for n in names]) for names in (Q, QD))
    momentum = np.array([puma_pin.mass_matrix(model, data, q[i]) @ v[i] for i in range(len(q))])
    scale = np.abs(momentum).max()
    assert scale > 5.0, "the arm really moves"
    worst = np.abs(momentum[:, 0]).max()
    assert worst <= (1e-10 if interface == "CoSimulation" else 1e-8) * scale, worst / scale
