"""Pole placement through PumaController.fmu, against scipy.signal.place_poles and Pinocchio:
the design report in the FMU's log (κ(X) of the closed-loop eigenvectors and Kg, category
logDesign) for the presets and for sets with repeated poles, and the continuity of the design
and of the 6 s fault run in design.payload and in the poles (issue 20: one ulp of
design.payload used to move the tuned pole-placement run of fault case 1 by 4.9e-3 rad)."""

from __future__ import annotations

import ast
import math
import re
import warnings

import numpy as np
import pytest
import scipy.signal

from pumaftc.masters import cosim
from tests.reference import make_core_reference as core
from tests.reference import placement_reference, puma_pin

OK = 0
KAPPA = re.compile(r"κ\(X\) = (\S+) ")
TUNED = placement_reference.from_pairs(placement_reference.TUNED)
HYBRID = placement_reference.from_pairs(placement_reference.HYBRID)
Q = [f"plant.q[{i}]" for i in range(1, 7)]


@pytest.fixture(scope="module")
def design_ab():
    """Pinocchio's (A, B) at the §5.3 design point with 2.5 kg."""
    return core.linear_ab(puma_pin.pin_model(2.5), core.DESIGN_Q, core.DESIGN_QD, core.DESIGN_QDD)


def design_report(controller_fmu, params: dict) -> tuple[float, np.ndarray]:
    """Initializes the controller with debug logging and returns the κ(X) and Kg it logged."""
    inst = controller_fmu.instance(logging_on=True)
    try:
        assert inst.init(params) == OK, inst.messages()
        lines = [m for _, cat, m in inst.log if cat == "logDesign"]
    finally:
        inst.free()
    assert len(lines) == 2, lines
    kappa = float(KAPPA.search(lines[0]).group(1))
    gain = np.array(ast.literal_eval(lines[1].removeprefix("Kg = ")))
    assert gain.shape == (6, 12)
    return kappa, gain


def custom(mode: str, poles: np.ndarray) -> dict:
    params = {"mode": mode, "preset": "custom"}
    for i, p in enumerate(poles, start=1):
        params[f"design.pole_re[{i}]"] = p.real
        params[f"design.pole_im[{i}]"] = p.imag
    return params


def scipy_best(A, B, poles) -> float:
    """The smaller κ of scipy's YT and (real poles only) KNV0, as place_poles is called."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        kappas = [np.linalg.cond(scipy.signal.place_poles(A, B, poles, method="YT").X)]
        if np.all(poles.imag == 0):
            kappas.append(np.linalg.cond(scipy.signal.place_poles(A, B, poles, method="KNV0").X))
    return min(kappas)


def max_pole_error(got, want) -> float:
    """Greedy matching distance between two pole sets, relative to max(1, |p|)."""
    free = list(got)
    worst = 0.0
    for w in want:
        d = [abs(g - w) / max(1.0, abs(w)) for g in free]
        worst = max(worst, min(d))
        free.pop(int(np.argmin(d)))
    return worst


def _random_sets():
    rng = np.random.default_rng(2020)
    return [placement_reference.random_set(kind, rng) for kind in (4, 5, 7, 8)]


CASES = [("pole_placement", "tuned", TUNED), ("hybrid", "tuned", HYBRID)] + [
    ("pole_placement", "custom", p) for p in _random_sets()
]


@pytest.mark.parametrize(
    "mode, preset, poles", CASES, ids=["tuned", "tuned hybrid", "pairs x2", "pairs x3", "reals x3", "mixed"]
)
def test_the_logged_design_places_the_poles_as_robustly_as_scipy(controller_fmu, design_ab, mode, preset, poles):
    A, B = design_ab
    params = {"mode": mode, "preset": preset} if preset != "custom" else custom(mode, poles)
    kappa, gain = design_report(controller_fmu, params)
    # The logged Kg places the poles on Pinocchio's linearization (numpy's eigenvalues).
    err = max_pole_error(np.linalg.eigvals(A - B @ gain), poles)
    assert err <= 1e-9, err
    best = scipy_best(A, B, poles)
    print(f"{mode} {preset}: κ(X) ours {kappa:.4f}, scipy's best {best:.4f}, ratio {kappa / best:.3f}")
    assert kappa <= 2 * best


def test_the_printed_gains_report_the_kappa_of_their_eigenvectors(controller_fmu):
    """The paper preset uses K_ge, K_ged as printed: its κ is that of the eigenvectors of
    A − BK on the Appendix 2 model (distinct poles, so the basis is unique up to scale)."""
    kappa, gain = design_report(controller_fmu, {"mode": "pole_placement", "preset": "paper"})
    A, B = core.state_space(core.APPENDIX2_M0, core.APPENDIX2_C0, core.APPENDIX2_K0)
    vals, vecs = np.linalg.eig(A - B @ gain)
    assert max_pole_error(vals, placement_reference.from_pairs(placement_reference.PAPER)) <= 1e-3
    want = np.linalg.cond(vecs / np.linalg.norm(vecs, axis=0))
    assert kappa == pytest.approx(want, rel=1e-4), (kappa, want)


def _ulps(x: float, k: int) -> float:
    for _ in range(abs(k)):
        x = math.nextafter(x, math.inf if k > 0 else -math.inf)
    return x


def _nudged(poles: np.ndarray) -> np.ndarray:
    """Each conjugate pair's real and imaginary part moved by 1–4 ulps (both members alike)."""
    out = poles.copy()
    for i in range(0, len(poles), 2):
        k = (3, -2, 1, -4, 2, -1)[i // 2]
        re, im = _ulps(poles[i].real, k), _ulps(abs(poles[i].imag), -k)
        out[i], out[i + 1] = complex(re, -im), complex(re, im)
    return out


@pytest.mark.parametrize("mode, poles", [("pole_placement", TUNED), ("hybrid", HYBRID)])
def test_a_few_ulps_of_payload_or_poles_move_the_gain_and_the_fault_run_by_round_off_only(
    fmus, controller_fmu, mode, poles
):
    """Fault case 1 (40 N·m lock-in on joint 2, 1.5–2.5 s), 6 s at 1 ms, tuned law: designed for
    design.payload = 2.5, one ulp above and below, and for poles a few ulps off (preset custom,
    whose defaults are the tuned law's)."""
    base = {"mode": mode, "preset": "tuned"}
    variants = {
        "design.payload + 1 ulp": {**base, "design.payload": math.nextafter(2.5, 3.0)},
        "design.payload - 1 ulp": {**base, "design.payload": math.nextafter(2.5, 2.0)},
        "poles a few ulps off": custom(mode, _nudged(poles)),
    }
    plant = {"fault.kind": "constant"}
    _, k0 = design_report(controller_fmu, base)
    q0 = cosim.simulate(plant, base, t_end=6.0, step=1e-3, plant_fmu=fmus[0], controller_fmu=fmus[1])
    # The custom preset with the tuned poles is the tuned law, bit for bit.
    same = cosim.simulate(plant, custom(mode, poles), t_end=6.0, step=1e-3, plant_fmu=fmus[0], controller_fmu=fmus[1])
    assert all(np.array_equal(same[n], q0[n]) for n in Q)
    for what, params in variants.items():
        _, k = design_report(controller_fmu, params)
        dk = np.linalg.norm(k - k0) / np.linalg.norm(k0)
        run = cosim.simulate(plant, params, t_end=6.0, step=1e-3, plant_fmu=fmus[0], controller_fmu=fmus[1])
        dq = max(np.abs(run[n] - q0[n]).max() for n in Q)
        print(f"{mode}, {what}: |ΔKg|/|Kg| = {dk:.2e}, max |Δq| over 6 s = {dq:.2e} rad")
        assert dk <= 1e-9, (what, dk)
        assert dq <= 1e-9, (what, dq)
