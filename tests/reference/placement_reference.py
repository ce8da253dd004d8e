"""Robustness reference of pole placement: scipy.signal.place_poles on pole sets with
repeated poles, for the `puma` crate's placement tests (tests/data/placement_condition_reference.npy,
written by make_core_reference.py).

Per row: kind, model, A (12x12), B (12x6), the requested poles (re, im), then scipy's
κ(X) = np.linalg.cond(X) of its eigenvector basis with method="YT" and with method="KNV0"
(NaN where KNV0 refuses complex poles), each run to maxiter=100, rtol=1e-6, and the poles
YT's gain achieves (re, im). Column-major matrices, as nalgebra reads them.

Kinds: 0 the `tuned` pole-placement preset (−12±4j, −14±6j, −16±8j, each twice), 1 the
`tuned` hybrid preset (−6±2j, −7±3j, −8±4j, each twice), 2 the poles the paper's printed
gains place (six distinct pairs), 3 six distinct random pairs, 4 three random pairs each
twice, 5 two random pairs each three times, 6 six random real poles each twice, 7 four
random real poles each three times, 8 mixed: one to three pairs (one of them possibly
twice) and real poles with one double and one triple.

Models: 0 the paper's Appendix 2 (A, B); 1 Pinocchio's linearization at the §5.3 design
point with 2.5 kg (the second-order form [0 I; A21 A22], [0; M0⁻¹]); 2 model 1 in other
state coordinates x' = T x, T a random orthogonal matrix (A' = T A Tᵀ, B' = T B: the same
poles and the same κ for every basis, but not of the second-order form, so the general
path of the placement).
"""

from __future__ import annotations

import warnings

import numpy as np
import scipy.signal
import scipy.stats

from tests.reference import make_core_reference as core
from tests.reference import puma_pin

SEED = 20261218
PER_KIND = 10
GENERAL = 10
RE = (-16.0, -0.3)
IM = (0.1, 8.0)
COLUMNS = [
    ("kind", 1),
    ("model", 1),
    ("A", 144),
    ("B", 72),
    ("pole_re", 12),
    ("pole_im", 12),
    ("kappa_yt", 1),
    ("kappa_knv0", 1),
    ("achieved_re", 12),
    ("achieved_im", 12),
]

TUNED = [(-12, 4), (-12, 4), (-14, 6), (-14, 6), (-16, 8), (-16, 8)]
HYBRID = [(-6, 2), (-6, 2), (-7, 3), (-7, 3), (-8, 4), (-8, 4)]
PAPER = [(-0.5, 0.1), (-1.5, 1.5), (-2.0, 2.0), (-2.8, 2.26), (-3.2, 2.6), (-3.6, 3.6)]


def from_pairs(pairs) -> np.ndarray:
    """(re, im) → re − j·im, re + j·im, as poles_from_pairs in control.rs."""
    return np.array([complex(re, s * im) for re, im in pairs for s in (-1, 1)])


def _pair(rng) -> tuple[float, float]:
    return rng.uniform(*RE), rng.uniform(*IM)


def random_set(kind: int, rng: np.random.Generator) -> np.ndarray:
    if kind == 3:
        return from_pairs([_pair(rng) for _ in range(6)])
    if kind == 4:
        return from_pairs([p for p in (_pair(rng) for _ in range(3)) for _ in range(2)])
    if kind == 5:
        return from_pairs([p for p in (_pair(rng) for _ in range(2)) for _ in range(3)])
    if kind == 6:
        return np.repeat(rng.uniform(*RE, 6), 2).astype(complex)
    if kind == 7:
        return np.repeat(rng.uniform(*RE, 4), 3).astype(complex)
    assert kind == 8
    n_pairs = int(rng.integers(1, 4))
    pairs = [_pair(rng) for _ in range(n_pairs)]
    if n_pairs >= 2 and rng.uniform() < 0.5:
        pairs[1] = pairs[0]
    reals = list(rng.uniform(*RE, 12 - 2 * n_pairs - 3))
    reals += [reals[0], reals[1], reals[1]]  # a double and a triple
    return np.concatenate([from_pairs(pairs), np.array(reals, dtype=complex)])


def _place(A, B, poles, method):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # "convergence was not reached" on repeated poles
        return scipy.signal.place_poles(A, B, poles, method=method, rtol=1e-6, maxiter=100)


def row(kind: int, model: int, A, B, poles) -> np.ndarray:
    yt = _place(A, B, poles, "YT")
    knv0 = _place(A, B, poles, "KNV0").X if np.all(poles.imag == 0) else None
    achieved = np.linalg.eigvals(A - B @ yt.gain_matrix)
    return np.concatenate(
        [
            [kind, model],
            core.flat(A),
            core.flat(B),
            poles.real,
            poles.imag,
            [np.linalg.cond(yt.X), np.nan if knv0 is None else np.linalg.cond(knv0)],
            achieved.real,
            achieved.imag,
        ]
    )


def run() -> np.ndarray:
    rng = np.random.default_rng(SEED)
    appendix2 = core.state_space(core.APPENDIX2_M0, core.APPENDIX2_C0, core.APPENDIX2_K0)
    design = core.linear_ab(puma_pin.pin_model(2.5), core.DESIGN_Q, core.DESIGN_QD, core.DESIGN_QDD)
    rows = [
        row(0, 1, *design, from_pairs(TUNED)),
        row(1, 1, *design, from_pairs(HYBRID)),
        row(2, 1, *design, from_pairs(PAPER)),
        row(2, 0, *appendix2, from_pairs(PAPER)),
    ]
    for kind in range(3, 9):
        rows += [row(kind, 1, *design, random_set(kind, rng)) for _ in range(PER_KIND)]
    A, B = design
    for i in range(GENERAL):
        T = scipy.stats.ortho_group.rvs(12, random_state=rng)
        kind = 3 + i % 6
        rows.append(row(kind, 2, T @ A @ T.T, T @ B, random_set(kind, rng)))
    out = np.array(rows)
    assert out.shape[1] == sum(w for _, w in COLUMNS)
    return out
