"""One implementation of the run metrics (puma::metrics), against an independent numpy one; the
batch runner (the Rust master on the archives, the native loop) against fmpy."""

from __future__ import annotations

import numpy as np
import pytest

from pumaftc import paths
from pumaftc.campaign import file as campaign_file
from pumaftc.campaign import task as tasks
from pumaftc.masters import cosim, rust


def _numpy_metrics(r, joint: int, t_off: float) -> dict:
    """The study's former numpy implementation, kept as the reference."""
    t = r.time
    e, tau = r.joints("controller.e"), r.joints("controller.tau")
    sat = r.joints("plant.saturated") > 0.5
    dt = np.diff(t, prepend=t[0])
    above = (t >= t_off) & (np.abs(e[:, joint - 1]) >= 0.005)
    if not above.any():
        rec = 0.0
    elif above[-1]:
        rec = None
    else:
        rec = float(t[np.where(above)[0][-1]] - t_off)
    bad = np.where(~np.isfinite(e).all(axis=1) | (np.abs(e) > 0.5).any(axis=1))[0]
    return {
        "max_e": np.abs(e).max(axis=0),
        "rms_e": np.sqrt((e**2).mean(axis=0)),
        "e_end": np.abs(e[-1]),
        "peak_tau": np.abs(tau).max(axis=0),
        "t_saturated": (sat * dt[:, None]).sum(axis=0),
        "t_any_saturated": float((sat.any(axis=1) * dt).sum()),
        "recovery_time": rec,
        "divergence_time": float(t[bad[0]]) if len(bad) else None,
    }


@pytest.mark.parametrize(
    "plant,ctrl",
    [
        ({"fault.kind": "constant"}, {"mode": "pid"}),
        ({"fault.kind": "sine", "fault.joint": 3, "fault.amplitude": -150.0}, {"mode": "hybrid"}),
        ({"fault.kind": "constant", "fault.amplitude": 200.0}, {"mode": "pole_placement"}),
        ({"fault.kind": "constant"}, {"mode": "pid", "preset": "paper"}),
    ],
    ids=["pid-case1", "hybrid-sine-j3", "pp-saturating", "paper-diverging"],
)
def test_the_rust_metrics_equal_an_independent_numpy_computation(built, plant, ctrl):
    r = cosim.simulate(plant, ctrl, t_end=6.0, step=1e-3)
    joint, t_off = plant.get("fault.joint", 2), 2.5
    m = rust.metrics_of(paths.COSIM, r, {"joint": joint, "t_off": t_off})
    ref = _numpy_metrics(r, joint, t_off)
    for k in ("max_e", "rms_e", "e_end", "peak_tau", "t_saturated"):
        assert np.allclose(m[k], ref[k], rtol=1e-13, atol=1e-15), (k, m[k], ref[k])
    assert m["t_any_saturated"] == pytest.approx(ref["t_any_saturated"], abs=1e-12)
    assert m["recovery_time"] == (
        None if ref["recovery_time"] is None else pytest.approx(ref["recovery_time"], abs=1e-12)
    )
    assert m["divergence_time"] == ref["divergence_time"]
    # The criterion, by hand from the reference values.
    stop = bool(r.joints("plant.at_position_limit").any())
    tolerated = (
        ref["divergence_time"] is None
        and not stop
        and ref["max_e"].max() <= 0.05
        and ref["recovery_time"] is not None
        and ref["recovery_time"] <= 2.0
    )
    assert m["tolerated"] == tolerated


def test_the_batch_runner_measures_the_same_run_as_fmpy_to_1e9(built):
    """The Rust master on the archives, the native loop and fmpy + the same metrics."""
    run = tasks.Run(
        {"fault.kind": "constant", "fault.amplitude": 120.0},
        {"mode": "hybrid"},
        6.0,
        1e-3,
        dict(campaign_file.CRITERION_DEFAULTS),
        "fmu",
        {"joint": 2, "t_off": 2.5},
    )
    cosim_bin = paths.COSIM
    (fmu,) = rust.run_batch(cosim_bin, [run.spec("a")], plant=paths.PLANT_FMU, controller=paths.CONTROLLER_FMU)
    (native,) = rust.run_batch(cosim_bin, [run.spec("b")], native=True)
    r = cosim.simulate(run.plant, run.controller, t_end=6.0, step=1e-3)
    ref = rust.metrics_of(cosim_bin, r, run.fault, run.criterion)
    for other in (fmu["metrics"], native["metrics"]):
        for k, v in ref.items():
            if isinstance(v, list):
                assert np.allclose(other[k], v, rtol=0, atol=1e-9), k
            elif isinstance(v, float):
                assert other[k] == pytest.approx(v, abs=1e-9), k
            else:
                assert other[k] == v, k
    (bad,) = rust.run_batch(cosim_bin, [{**run.spec("c"), "plant": ["payload=-1"]}], native=True)
    assert bad["status"] == "failed" and "payload" in bad["message"]
