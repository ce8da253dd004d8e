#!/usr/bin/env python3
"""Regenerates the reference data the `puma` crate's tests compare against.

    python tests/reference/make_core_reference.py [--out tests/data]

Writes (all little-endian float64 .npy, seeded, so reruns give the same states):
- dynamics_reference.npy: per row payload, q, v, a, tau, then Pinocchio's rnea, M (crba),
  gravity, aba, dtau_dq, dtau_dv (computeRNEADerivatives), then rtb's rne, inertia,
  gravload, accel. 1000 random states for each payload 0, 2.5 and 4 kg.
- placement_reference.npy: per row a model id, A (12x12), B (12x6), the requested poles
  and the poles scipy.signal.place_poles achieves (as re, im), column-major as Rust reads.
- closed_loop_reference.npy: an independent closed-loop run (Pinocchio aba + RK4, tuned
  PID, fault case 1 on joint 2, 2.5 kg), see closed_loop_reference.py.
"""
from __future__ import annotations

import argparse
import pathlib
import sys
import warnings

import numpy as np
import pinocchio as pin
import scipy.signal

sys.path.insert(0, str(pathlib.Path(__file__).parent))
import closed_loop_reference  # noqa: E402
import puma_pin  # noqa: E402

PAYLOADS = (0.0, 2.5, 4.0)
STATES_PER_PAYLOAD = 1000

# Columns of dynamics_reference.npy, in order (name, width).
DYN_COLUMNS = [
    ("payload", 1), ("q", 6), ("v", 6), ("a", 6), ("tau", 6),
    ("pin_rnea", 6), ("pin_mass", 36), ("pin_gravity", 6), ("pin_aba", 6),
    ("pin_dtau_dq", 36), ("pin_dtau_dv", 36),
    ("rtb_rne", 6), ("rtb_inertia", 36), ("rtb_gravload", 6), ("rtb_accel", 6),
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
                [payload], q, v, a, tau, rnea, flat(mass), grav, aba, flat(dq.copy()), flat(dv.copy()),
                robot.rne(q, v, a), flat(robot.inertia(q)), robot.gravload(q), robot.accel(q, v, tau),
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


APPENDIX2_M0 = np.array([
    [4.3280, 0.1902, 0.1300, 0, 0, 0], [0.1902, 4.4814, 0.3707, 0, 0, 0], [0.1300, 0.3707, 1.1600, 0, 0, 0],
    [0, 0, 0, 0.2, 0, 0], [0, 0, 0, 0, 0.18, 0], [0, 0, 0, 0, 0, 0.19]])
APPENDIX2_C0 = np.zeros((6, 6))
APPENDIX2_C0[:3, :3] = [[-2.6770, 1.0832, -1.9746], [2.5259, -1.9130, -3.8261], [2.0094, 1.9130, 0]]
APPENDIX2_K0 = np.zeros((6, 6))
APPENDIX2_K0[:5] = [[0, -20.1559, -3.7029, 0, 0, 0], [0, 27.5016, -5.7046, 0, 0.0005, 0],
                    [0, 6.6769, 3.1350, 0, 0.0005, 0], [0] * 6, [0, 0.0005, 0.0005, 0, 0.0014, 0]]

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
            rows.append(np.concatenate([
                [model_id], flat(A), flat(B), poles.real, poles.imag, achieved.real, achieved.imag]))
    return np.array(rows)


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
    print(f"reference data written to {out}")


if __name__ == "__main__":
    main()
