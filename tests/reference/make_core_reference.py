#!/usr/bin/env python3
"""Regenerates the reference data the `puma` crate's tests compare against.

    python -m tests.reference.make_core_reference [--out tests/data]    (from the checkout's root)

Writes (all little-endian float64 .npy, seeded, so reruns give the same states):
- dynamics_reference.npy: per row payload, q, v, a, tau, then Pinocchio's rnea, M (crba),
  gravity, aba, dtau_dq, dtau_dv (computeRNEADerivatives), then rtb's rne, inertia,
  gravload, accel. 1000 random states for each payload 0, 2.5 and 4 kg.
- placement_reference.npy: per row a model id, A (12x12), B (12x6), the requested poles
  and the poles scipy.signal.place_poles achieves (as re, im), column-major as Rust reads.
- closed_loop_reference.npy: an independent closed-loop run (Pinocchio aba + RK4, tuned
  PID, fault case 1 on joint 2, 2.5 kg), see closed_loop_reference.py.
- kinematics_reference.npy: per row q (uniform in Table 1's ±q_max), rtb's fkine_all link
  frames 1..6, rtb's fkine, Pinocchio's joint frames oMi[1..6] and oMi[6]·X6 (the flange);
  each pose as R (column-major) then p, 12 numbers. 256 configurations.
- friction_reference.npy: per row payload, q, v, a, tau (about one velocity in seven exactly
  zero), then rtb's friction-on Puma560: rne, accel and its own friction(v) (rtb's sign:
  the torque the friction applies, −(B·G²·q̇ + |G|·Tc±)), rtb's viscous coefficient B·G²
  per joint, and Pinocchio's dtau_dv (no friction). 150 states for each payload.
- placement_condition_reference.npy: scipy's place_poles (YT and KNV0) on pole sets with
  repeated poles, the presets and the paper's set: κ(X) of its eigenvectors and the poles
  it achieves, see placement_reference.py.
- control_reference.npy: setpoints of rest-to-rest trajectories (5th and 7th degree,
  computed here from the polynomials) with Pinocchio's rnea at the setpoint and its gravity
  at a measured q, for the controller's feed-forward and gravity compensation.

The new data sets draw from their own seeded generators, so adding one leaves the others
byte for byte unchanged. Writing into tests/data also writes tests/data/reference.stamp
(see stamp.py): tests/run_all.sh regenerates the data only when the stamp says it is stale.
"""

from __future__ import annotations

import argparse
import pathlib
import warnings

import numpy as np
import pinocchio as pin
import scipy.signal

from tests.reference import closed_loop_reference, puma_pin, stamp

PAYLOADS = (0.0, 2.5, 4.0)
STATES_PER_PAYLOAD = 1000

# Columns of dynamics_reference.npy, in order (name, width).
DYN_COLUMNS = [
    ("payload", 1),
    ("q", 6),
    ("v", 6),
    ("a", 6),
    ("tau", 6),
    ("pin_rnea", 6),
    ("pin_mass", 36),
    ("pin_gravity", 6),
    ("pin_aba", 6),
    ("pin_dtau_dq", 36),
    ("pin_dtau_dv", 36),
    ("rtb_rne", 6),
    ("rtb_inertia", 36),
    ("rtb_gravload", 6),
    ("rtb_accel", 6),
]


def flat(m: np.ndarray) -> np.ndarray:
    """Column-major flattening, the order nalgebra's from_column_slice reads."""
    return np.asarray(m).reshape(-1, order="F") if np.ndim(m) == 2 else np.asarray(m)


def dynamics(rng: np.random.Generator) -> np.ndarray:
    rows = []
    for payload in PAYLOADS:
        model = puma_pin.pin_model(payload)
        data = model.createData()
        robot = puma_pin.rtb_model(payload)
        for _ in range(STATES_PER_PAYLOAD):
            q = rng.uniform(-np.pi, np.pi, 6)
            v = rng.uniform(-3.0, 3.0, 6)
            a = rng.uniform(-10.0, 10.0, 6)
            tau = rng.uniform(-150.0, 150.0, 6)
            rnea = pin.rnea(model, data, q, v, a).copy()
            mass = puma_pin.mass_matrix(model, data, q)
            grav = pin.computeGeneralizedGravity(model, data, q).copy()
            aba = pin.aba(model, data, q, v, tau).copy()
            dq, dv, _ = pin.computeRNEADerivatives(model, data, q, v, a)
            row = [
                [payload],
                q,
                v,
                a,
                tau,
                rnea,
                flat(mass),
                grav,
                aba,
                flat(dq.copy()),
                flat(dv.copy()),
                robot.rne(q, v, a),
                flat(robot.inertia(q)),
                robot.gravload(q),
                robot.accel(q, v, tau),
            ]
            rows.append(np.concatenate([np.ravel(x) for x in row]))
    out = np.array(rows)
    assert out.shape[1] == sum(w for _, w in DYN_COLUMNS)
    return out


def linear_ab(model: pin.Model, q, v, a):
    data = model.createData()
    dq, dv, M = pin.computeRNEADerivatives(model, data, np.array(q), np.array(v), np.array(a))
    M = np.triu(M) + np.triu(M, 1).T
    return state_space(M, dv, dq)


def state_space(M, C, K):
    Minv = np.linalg.inv(M)
    A = np.zeros((12, 12))
    A[:6, 6:] = np.eye(6)
    A[6:, :6] = -Minv @ K
    A[6:, 6:] = -Minv @ C
    B = np.zeros((12, 6))
    B[6:, :] = Minv
    return A, B


APPENDIX2_M0 = np.array(
    [
        [4.3280, 0.1902, 0.1300, 0, 0, 0],
        [0.1902, 4.4814, 0.3707, 0, 0, 0],
        [0.1300, 0.3707, 1.1600, 0, 0, 0],
        [0, 0, 0, 0.2, 0, 0],
        [0, 0, 0, 0, 0.18, 0],
        [0, 0, 0, 0, 0, 0.19],
    ]
)
APPENDIX2_C0 = np.zeros((6, 6))
APPENDIX2_C0[:3, :3] = [[-2.6770, 1.0832, -1.9746], [2.5259, -1.9130, -3.8261], [2.0094, 1.9130, 0]]
APPENDIX2_K0 = np.zeros((6, 6))
APPENDIX2_K0[:5] = [
    [0, -20.1559, -3.7029, 0, 0, 0],
    [0, 27.5016, -5.7046, 0, 0.0005, 0],
    [0, 6.6769, 3.1350, 0, 0.0005, 0],
    [0] * 6,
    [0, 0.0005, 0.0005, 0, 0.0014, 0],
]

DESIGN_Q = [1.5, 0.0584, -2.142, 1.5, 1.5, 1.5]
DESIGN_QD = [2.6, 2.6, 2.6, 2.6, 4.3, 5.5]
DESIGN_QDD = [10.4, 10.4, 10.4, 10.4, 17.3, 22.3]


def random_poles(rng: np.random.Generator) -> np.ndarray:
    """A random self-conjugate set of 12 poles; one set in four repeats poles (≤ 3 times)."""
    n_pairs = int(rng.integers(0, 7))
    poles = []
    for _ in range(n_pairs):
        re, im = -rng.uniform(0.3, 12.0), rng.uniform(0.1, 8.0)
        poles += [complex(re, im), complex(re, -im)]
    while len(poles) < 12:
        poles.append(complex(-rng.uniform(0.3, 12.0), 0.0))
    poles = np.array(poles)
    if rng.uniform() < 0.25:
        # Repeat: copy a few entries over others, keeping conjugate symmetry.
        real_idx = [i for i, p in enumerate(poles) if p.imag == 0]
        if len(real_idx) >= 3:
            poles[real_idx[1]] = poles[real_idx[0]]
            poles[real_idx[2]] = poles[real_idx[0]]
        elif n_pairs >= 2:
            poles[2], poles[3] = poles[0], poles[1]
    return poles


def placement(rng: np.random.Generator, per_model: int = 120) -> np.ndarray:
    models = [
        state_space(APPENDIX2_M0, APPENDIX2_C0, APPENDIX2_K0),
        linear_ab(puma_pin.pin_model(0.0), DESIGN_Q, DESIGN_QD, DESIGN_QDD),
        linear_ab(puma_pin.pin_model(2.5), DESIGN_Q, DESIGN_QD, DESIGN_QDD),
    ]
    rows = []
    for model_id, (A, B) in enumerate(models):
        for _ in range(per_model):
            poles = random_poles(rng)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                res = scipy.signal.place_poles(A, B, poles, method="YT", maxiter=100)
            achieved = np.linalg.eigvals(A - B @ res.gain_matrix)
            rows.append(
                np.concatenate([[model_id], flat(A), flat(B), poles.real, poles.imag, achieved.real, achieved.imag])
            )
    return np.array(rows)


KIN_STATES = 256
FRICTION_STATES_PER_PAYLOAD = 150

KIN_COLUMNS = [("q", 6), ("rtb_links", 72), ("rtb_fkine", 12), ("pin_joints", 72), ("pin_flange", 12)]
FRICTION_COLUMNS = [
    ("payload", 1),
    ("q", 6),
    ("v", 6),
    ("a", 6),
    ("tau", 6),
    ("rtb_rne", 6),
    ("rtb_accel", 6),
    ("rtb_friction", 6),
    ("rtb_viscous", 6),
    ("pin_dtau_dv", 36),
]
CONTROL_COLUMNS = [
    ("payload", 1),
    ("order", 1),
    ("start", 6),
    ("goal", 6),
    ("t_start", 1),
    ("duration", 1),
    ("t", 1),
    ("q_meas", 6),
    ("qd_meas", 6),
    ("q_des", 6),
    ("qd_des", 6),
    ("qdd_des", 6),
    ("pin_rnea_des", 6),
    ("pin_gravity_meas", 6),
]


def pose(R, p) -> np.ndarray:
    return np.concatenate([flat(np.asarray(R)), np.asarray(p)])


def kinematics(rng: np.random.Generator) -> np.ndarray:
    """Link frames and flange pose: rtb's fkine_all/fkine and Pinocchio's joint placements
    (kinematics do not depend on the payload)."""
    model = puma_pin.pin_model(0.0)
    data = model.createData()
    robot = puma_pin.rtb_model(0.0)
    d6, a6, alpha6 = puma_pin.PUMA[5][:3]
    ca, sa = np.cos(alpha6), np.sin(alpha6)
    flange = pin.SE3(np.array([[1, 0, 0], [0, ca, -sa], [0, sa, ca]]), np.array([a6, 0.0, d6]))
    rows = []
    for _ in range(KIN_STATES):
        q = rng.uniform(-puma_pin.Q_MAX, puma_pin.Q_MAX)
        links = robot.fkine_all(q)
        assert len(links) == 7 and np.allclose(links[0].A, np.eye(4))
        ee = robot.fkine(q)
        pin.forwardKinematics(model, data, q)
        joints = [data.oMi[i] for i in range(1, 7)]
        tip = data.oMi[6] * flange
        row = [q]
        row += [pose(T.R, T.t) for T in links[1:]]
        row += [pose(ee.R, ee.t)]
        row += [pose(M.rotation, M.translation) for M in joints]
        row += [pose(tip.rotation, tip.translation)]
        rows.append(np.concatenate(row))
    out = np.array(rows)
    assert out.shape[1] == sum(w for _, w in KIN_COLUMNS)
    return out


def rtb_with_friction(payload: float):
    """rtb's Puma560 with its own viscous and Coulomb friction (payload set first, as in
    puma_pin.rtb_model)."""
    import roboticstoolbox as rtb

    robot = rtb.models.DH.Puma560()
    if payload:
        robot.payload(payload)
    return robot


def friction(rng: np.random.Generator) -> np.ndarray:
    rows = []
    for payload in PAYLOADS:
        robot = rtb_with_friction(payload)
        bare = puma_pin.rtb_model(payload)
        model = puma_pin.pin_model(payload)
        data = model.createData()
        viscous = np.array([-link.friction(1.0, coulomb=False) for link in robot.links])
        for _ in range(FRICTION_STATES_PER_PAYLOAD):
            q = rng.uniform(-np.pi, np.pi, 6)
            v = rng.uniform(-3.0, 3.0, 6)
            v[rng.uniform(size=6) < 0.15] = 0.0  # Coulomb friction is zero at exactly q̇ = 0
            a = rng.uniform(-10.0, 10.0, 6)
            tau = rng.uniform(-150.0, 150.0, 6)
            rne = robot.rne(q, v, a)
            accel = robot.accel(q, v, tau)
            fr = robot.friction(v)
            # rtb's convention, checked rather than assumed: rne adds −friction(q̇).
            assert np.allclose(rne, bare.rne(q, v, a) - fr, rtol=0, atol=1e-10)
            _, dv, _ = pin.computeRNEADerivatives(model, data, q, v, a)
            row = [[payload], q, v, a, tau, rne, accel, fr, viscous, flat(dv.copy())]
            rows.append(np.concatenate([np.ravel(x) for x in row]))
    out = np.array(rows)
    assert out.shape[1] == sum(w for _, w in FRICTION_COLUMNS)
    return out


def blend(order: int, x: float):
    """Normalised rest-to-rest polynomial s, s', s'' (the 5th and 7th degree of trajectory.rs)."""
    if order == 5:
        return (10 * x**3 - 15 * x**4 + 6 * x**5, 30 * x**2 - 60 * x**3 + 30 * x**4, 60 * x - 180 * x**2 + 120 * x**3)
    return (
        35 * x**4 - 84 * x**5 + 70 * x**6 - 20 * x**7,
        140 * x**3 - 420 * x**4 + 420 * x**5 - 140 * x**6,
        420 * x**2 - 1680 * x**3 + 2100 * x**4 - 840 * x**5,
    )


def setpoint(order: int, start, goal, t0: float, duration: float, t: float):
    if t <= t0:
        s, ds, dds = 0.0, 0.0, 0.0
    elif t >= t0 + duration:
        s, ds, dds = 1.0, 0.0, 0.0
    else:
        s, ds, dds = blend(order, (t - t0) / duration)
    delta = goal - start
    return start + delta * s, delta * ds / duration, delta * dds / duration**2


def control(rng: np.random.Generator) -> np.ndarray:
    rows = []
    for payload in PAYLOADS:
        model = puma_pin.pin_model(payload)
        data = model.createData()
        for order in (5, 7):
            start = rng.uniform(-2.0, 2.0, 6)
            goal = rng.uniform(-2.0, 2.0, 6)
            t0, duration = 0.5, 2.0
            for t in (0.2, 0.9, 1.3, 1.5, 2.1, 2.6):
                qd_, vd_, ad_ = setpoint(order, start, goal, t0, duration, t)
                q = qd_ + rng.uniform(-0.2, 0.2, 6)
                v = vd_ + rng.uniform(-0.5, 0.5, 6)
                rnea = pin.rnea(model, data, qd_, vd_, ad_).copy()
                grav = pin.computeGeneralizedGravity(model, data, q).copy()
                row = [[payload, order], start, goal, [t0, duration, t], q, v, qd_, vd_, ad_, rnea, grav]
                rows.append(np.concatenate([np.ravel(x) for x in row]))
    out = np.array(rows)
    assert out.shape[1] == sum(w for _, w in CONTROL_COLUMNS)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=str(pathlib.Path(__file__).parents[1] / "data"))
    args = ap.parse_args()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(20261214)
    np.save(out / "dynamics_reference.npy", dynamics(rng))
    np.save(out / "placement_reference.npy", placement(rng))
    np.save(out / "closed_loop_reference.npy", closed_loop_reference.run())
    np.save(out / "kinematics_reference.npy", kinematics(np.random.default_rng(20261215)))
    np.save(out / "friction_reference.npy", friction(np.random.default_rng(20261216)))
    np.save(out / "control_reference.npy", control(np.random.default_rng(20261217)))
    from tests.reference import placement_reference  # imports this module: here, not at the top

    np.save(out / "placement_condition_reference.npy", placement_reference.run())
    if out.resolve() == stamp.DATA.resolve():
        stamp.write()  # tests/data/reference.stamp: what made these files
    print(f"reference data written to {out}")


if __name__ == "__main__":
    main()
