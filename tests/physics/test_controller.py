"""The controller's trajectory, poles and presets through the FMU: the quintic and septic
setpoints derived by hand, open-loop poles as eigenvalues of A (Pinocchio), frozen-time
poles as eig(A - BK) at the measured state, a custom preset equal to the tuned one."""

from __future__ import annotations

from itertools import pairwise

import numpy as np
import pytest

from pumaftc.masters import cosim
from tests.support.fmi_raw import OK

Q = [f"q[{i}]" for i in range(1, 7)]
QD = [f"qd[{i}]" for i in range(1, 7)]
TAU = [f"tau[{i}]" for i in range(1, 7)]
DER_Q = [f"der(q[{i}])" for i in range(1, 7)]
DER_QD = [f"der(qd[{i}])" for i in range(1, 7)]


# --- Trajectory, poles, presets ----------------------------------------------------------------
PAPER_START = np.ones(6)
PAPER_GOAL = np.array([1.5, 3.0, 4.0, 1.5, 1.5, 1.5])


def _blend(order, tau):
    """Rest-to-rest blends s(τ), s'(τ), s''(τ) on [0, 1], derived by hand: the quintic has
    s = 0, 1 and s' = s'' = 0 at both ends, the septic also s''' = 0."""
    tau = np.clip(tau, 0.0, 1.0)
    if order == 5:
        return (
            10 * tau**3 - 15 * tau**4 + 6 * tau**5,
            30 * tau**2 - 60 * tau**3 + 30 * tau**4,
            60 * tau - 180 * tau**2 + 120 * tau**3,
        )
    return (
        35 * tau**4 - 84 * tau**5 + 70 * tau**6 - 20 * tau**7,
        140 * tau**3 - 420 * tau**4 + 420 * tau**5 - 140 * tau**6,
        420 * tau**2 - 1680 * tau**3 + 2100 * tau**4 - 840 * tau**5,
    )


def _setpoint(t, order=7, start=PAPER_START, goal=PAPER_GOAL, t0=0.0, duration=5.0):
    """q_d, q̇_d, q̈_d at time(s) t: rows per time."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    s, ds, dds = _blend(order, (t - t0) / duration)
    moving = ((t > t0) & (t < t0 + duration))[:, None]
    delta = (goal - start)[None, :]
    return (
        start + delta * s[:, None],
        delta * (ds[:, None] / duration) * moving,
        delta * (dds[:, None] / duration**2) * moving,
    )


def test_quintic_trajectory_through_the_fmu(fmus):
    """traj.order = 5 through fmpy: q_des and qd_des equal the hand-derived quintic at every
    communication point, held before traj.t_start and after the end."""
    r = cosim.simulate(
        {},
        {"mode": "pid", "preset": "tuned", "traj.order": 5, "traj.t_start": 0.5, "traj.duration": 2.0},
        t_end=3.0,
        step=0.01,
        plant_fmu=fmus[0],
        controller_fmu=fmus[1],
    )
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
    k0, c0, m = pin.computeRNEADerivatives(
        model, data, np.asarray(q, float), np.asarray(qd, float), np.asarray(qdd, float)
    )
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
    return dict(zip(names, values, strict=True))


DESIGN_Q = [1.5, 0.0584, -2.142, 1.5, 1.5, 1.5]
DESIGN_QD = [2.6, 2.6, 2.6, 2.6, 4.3, 5.5]
DESIGN_QDD = [10.4, 10.4, 10.4, 10.4, 17.3, 22.3]


@pytest.mark.parametrize(
    "params,point,payload",
    [
        ({"preset": "tuned"}, (DESIGN_Q, DESIGN_QD, DESIGN_QDD), 2.5),
        (
            {
                "preset": "custom",
                "design.model": "rne",
                "design.payload": 4.0,
                **{f"design.q[{i}]": x for i, x in enumerate([0.3, -0.8, 1.9, -0.4, 0.7, 2.0], 1)},
                **{f"design.qd[{i}]": x for i, x in enumerate([0.5, -1.0, 1.5, 0.2, -0.3, 0.9], 1)},
            },
            ([0.3, -0.8, 1.9, -0.4, 0.7, 2.0], [0.5, -1.0, 1.5, 0.2, -0.3, 0.9], DESIGN_QDD),
            4.0,
        ),
    ],
    ids=["tuned-design-point", "custom-point-4kg"],
)
def test_open_loop_poles_are_the_eigenvalues_of_A_at_the_design_point(controller_fmu, params, point, payload):
    """pole_open = eig(A), A from Pinocchio's derivatives of the design model at the design
    point (numpy), sorted by real, then imaginary part."""
    from tests.reference import puma_pin

    out = _initial_outputs(controller_fmu, params)
    poles = _poles(out, "pole_open")
    a, _ = _state_space(puma_pin.pin_model(payload), *point)
    ref = np.linalg.eigvals(a)
    assert _pole_distance(poles, ref) < 1e-6 * max(1.0, np.abs(ref).max()), (poles, ref)
    # Sorted by real part, then imaginary part (real parts within a relative 1e-9 count as equal).
    for p, n in pairwise(poles):
        tie = abs(p.real - n.real) <= 1e-9 * max(1.0, abs(p), abs(n))
        assert (p.imag <= n.imag) if tie else (p.real < n.real), poles


def test_open_loop_poles_of_the_printed_appendix2_model(controller_fmu):
    """design.model = appendix2: eig(A) of the paper's printed matrices, REFERENCE.md §2:
    0.8502 ± 2.908j, ±0.0882j, 0 (×5), -0.228 ± 1.829j, -0.294."""
    out = _initial_outputs(controller_fmu, {"preset": "custom", "design.model": "appendix2"})
    ref = [0.8502 + 2.908j, 0.8502 - 2.908j, 0.0882j, -0.0882j, 0, 0, 0, 0, 0, -0.228 + 1.829j, -0.228 - 1.829j, -0.294]
    assert _pole_distance(_poles(out, "pole_open"), ref) < 2e-3


TUNED_KP = [450.0, 1200.0, 200.0, 120.0, 120.0, 120.0]
TUNED_KD = [20.0, 200.0, 20.0, 50.0, 50.0, 50.0]


def test_frozen_poles_are_eig_A_minus_BK_at_the_measured_state_every_frozen_period(fmus):
    """pole_frozen (PID, K = [diag(Kp) diag(Kd)]): eig(A - B K) with A, B from Pinocchio at
    the measured state the controller sampled (the plant's state at the start of the step
    that publishes them) and the desired acceleration then; the values change only at the
    multiples of frozen_period, and at each of them while the arm moves."""
    from tests.reference import puma_pin

    period, h = 0.25, 1e-3
    params = {"mode": "pid", "preset": "custom", "Kp": TUNED_KP, "Kd": TUNED_KD, "frozen_period": period}
    r = cosim.simulate({}, params, t_end=1.5, step=h, plant_fmu=fmus[0], controller_fmu=fmus[1])
    assert r.status == "ok"
    frozen = np.array(
        [
            _poles({k: c[i] for k, c in r.columns.items() if "pole_frozen" in k}, "controller.pole_frozen")
            for i in range(len(r.time))
        ]
    )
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
    r0 = cosim.simulate(
        {}, {**params, "frozen_period": 0.0}, t_end=0.5, step=h, plant_fmu=fmus[0], controller_fmu=fmus[1]
    )
    for name in r0.columns:
        if "pole_frozen" in name:
            assert np.all(r0[name] == r0[name][0]), name


TUNED_PRESET = {
    "pid": {},
    "pole_placement": {
        "pairs": [(-12, 4), (-12, 4), (-14, 6), (-14, 6), (-16, 8), (-16, 8)],
        "Kgi": [600.0, 800.0, 300.0, 60.0, 60.0, 60.0],
    },
    "hybrid": {"pairs": [(-6, 2), (-6, 2), (-7, 3), (-7, 3), (-8, 4), (-8, 4)], "Kgi": [0.0] * 6},
}


def _custom_equal_to_tuned(mode):
    """Parameters with which preset = custom is the tuned preset of `mode`, every one set."""
    spec = TUNED_PRESET[mode]
    pairs = spec.get("pairs", [(-12, 4)] * 6)
    return {
        "mode": mode,
        "preset": "custom",
        "Kp": TUNED_KP,
        "Ki": [300.0, 1200.0, 500.0, 500.0, 500.0, 500.0],
        "Kd": TUNED_KD,
        "Kgi": spec.get("Kgi", [0.0] * 6),
        "derivative": "error",
        "compensation": "gravity",
        "anti_windup": True,
        "design.model": "rne",
        "design.pole_re": [re for re, _ in pairs for _ in (0, 1)],
        "design.pole_im": [x for _, im in pairs for x in (-im, im)],
    }


@pytest.mark.parametrize("mode", ["pid", "pole_placement", "hybrid"])
def test_custom_preset_with_the_tuned_gains_is_the_tuned_run(fmus, mode):
    """preset = custom reads its gains from the parameters: set to the tuned values it gives
    the tuned run bit for bit (fault case 1); another gain of the law (Kp, or Kgi for pole
    placement) changes a custom run and leaves a tuned one alone."""

    def run(controller):
        r = cosim.simulate(
            {"fault.kind": "constant"}, controller, t_end=3.0, step=1e-3, plant_fmu=fmus[0], controller_fmu=fmus[1]
        )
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
