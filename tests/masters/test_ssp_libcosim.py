"""target/fmu/PumaSystem.ssp: a valid SSP 1.0 archive, and the closed loop it describes, run
by libcosim (pumaftc.masters.libcosim), equals the fmpy master (pumaftc.masters.cosim)."""

from __future__ import annotations

import zipfile

import numpy as np
import pytest
from fmpy.ssp.ssd import read_ssd

from pumaftc import paths
from pumaftc.masters import cosim, libcosim

SSP = paths.SSP
COMPARED = [f"plant.{x}[{i}]" for x in ("q", "qd") for i in range(1, 7)] + [f"controller.tau[{i}]" for i in range(1, 7)]
PAPER = {
    "plant": {
        "payload": 2.5,
        "fault.kind": 2,
        "fault.joint": 2,
        "fault.amplitude": 40.0,
        "fault.t_on": 1.5,
        "fault.t_off": 2.5,
    },
    "controller": {"mode": 1, "preset": 2},
}  # coded choices: constant, pid, tuned


@pytest.fixture(scope="session")
def ssp(fmus):
    """conftest's `fmus` runs `bash fmu/build.sh` once per session, which also builds the .ssp."""
    assert SSP.exists(), "fmu/build.sh did not write target/fmu/PumaSystem.ssp"
    return SSP


def _bindings(ssd) -> dict:
    """Component name -> {parameter: value} of its inline ParameterBindings, typed."""
    cast = {"Real": float, "Integer": int, "Boolean": lambda v: v in ("true", "1"), "String": str}
    return {
        c.name: {
            p.name: cast[p.type](p.value) for b in c.parameterBindings for s in b.parameterValues for p in s.parameters
        }
        for c in ssd.system.elements
    }


def test_ssp_is_valid_ssp_1_0_with_the_built_fmus_and_the_paper_parameters(ssp):
    with zipfile.ZipFile(ssp) as z:
        assert sorted(z.namelist()) == [
            "SystemStructure.ssd",
            "resources/PumaController.fmu",
            "resources/PumaPlant.fmu",
            "resources/fault_case_1.controller.ssv",
            "resources/fault_case_1.plant.ssv",
            "resources/fault_case_1.ssv",
        ]
        for name in ("PumaPlant.fmu", "PumaController.fmu"):
            assert z.read(f"resources/{name}") == (paths.FMU_DIR / name).read_bytes()
    # fmpy has no read_ssp; read_ssd reads the .ssp's SystemStructure.ssd and validates it
    # against the SSP 1.0 XML schemas (it raises on any violation)
    ssd = read_ssd(str(ssp), validate=True)
    assert ssd.version == "1.0"
    assert {c.name: c.source for c in ssd.system.elements} == {
        "plant": "resources/PumaPlant.fmu",
        "controller": "resources/PumaController.fmu",
    }
    links = {(c.startElement, c.startConnector, c.endElement, c.endConnector) for c in ssd.system.connections}
    expected = {("controller", f"tau[{i}]", "plant", f"tau[{i}]") for i in range(1, 7)}
    expected |= {("plant", f"{x}[{i}]", "controller", f"{x}[{i}]") for x in ("q", "qd") for i in range(1, 7)}
    assert links == expected and len(ssd.system.connections) == 18
    assert _bindings(ssd) == PAPER  # each component's set, by source (fmpy reads the .ssv)
    # One named set covering both components, bound to the system.
    (one,) = [s for b in ssd.system.parameterBindings for s in b.parameterValues]
    assert one.name == "fault_case_1"
    cast = {"Real": float, "Integer": int}
    assert {p.name: cast[p.type](p.value) for p in one.parameters} == {
        f"{c}.{k}": v for c, params in PAPER.items() for k, v in params.items()
    }


def test_fmpy_ssp_with_the_named_set_simulates_fault_case_1(ssp):
    """fmpy's simulate_ssp applies no binding of the file, only the one set it is given: with
    the system's named set (read from its .ssv) it runs fault case 1. Its schedule is not ours
    (its connectors start at 0, so the controller's first sample sees q = 0), hence not 1e-9:
    it must be much nearer the fault-case-1 loop of our master than the fault-free loop."""
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import read_ssv

    named = read_ssv(str(ssp), resource="resources/fault_case_1.ssv")
    out = simulate_ssp(str(ssp), stop_time=4.0, step_size=1e-3, parameter_set=named)
    bare = simulate_ssp(str(ssp), stop_time=4.0, step_size=1e-3)
    fault = cosim.simulate(PAPER["plant"], PAPER["controller"], 4.0, 1e-3)
    free = cosim.simulate({}, PAPER["controller"], 4.0, 1e-3)
    n = min(len(out), len(fault.time))
    to_fault = np.abs(out["plant.q[2]"][:n] - fault["plant.q[2]"][:n]).max()
    to_free = np.abs(out["plant.q[2]"][:n] - free["plant.q[2]"][:n]).max()
    bare_to_free = np.abs(bare["plant.q[2]"][:n] - free["plant.q[2]"][:n]).max()
    # Measured: 8.6e-4 rad from fault case 1, 0.027 from the fault-free loop; without the set
    # fmpy runs the fault-free loop (5e-4 from ours), as the issue found.
    assert to_fault < 2e-3 and to_free > 0.02, (to_fault, to_free)
    assert bare_to_free < 2e-3, bare_to_free


def test_libcosim_alone_sees_every_parameter_of_the_file(ssp):
    """libcosim loads the .ssp as it is (not through pumaftc.masters.libcosim) and knows every variable the
    ParameterBindings name, the coded choices included: a user's libcosim run gets the fault."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    log_output_level(CosimLogLevel.ERROR)
    ex = CosimExecution.from_ssp_file(str(ssp), step_size=1_000_000)
    names = {s.name.decode(): {v.name.decode() for v in ex.slave_variables(s.index)} for s in ex.slave_infos()}
    for comp, params in PAPER.items():
        for name in params:
            assert name in names[comp], (comp, name)


@pytest.mark.parametrize(
    "override",
    [
        {},
        {"plant": {"fault.kind": "sine"}, "controller": {"mode": "hybrid"}},
    ],
    ids=["paper", "hybrid-sine"],
)
def test_libcosim_run_equals_fmpy_run(ssp, override):
    """6 s at 1 ms. Row k of both runs is t_k = k*h, k = 0..6000: libcosim's time-series
    observer records t = 0 (after initialization) as step 0 and every step after, as
    the fmpy master does, so rows align one to one without shifting or dropping any. Their time
    stamps differ by rounding only (libcosim: k*10^6 ns / 1e9; fmpy: k*0.001)."""
    lc = libcosim.simulate(override.get("plant"), override.get("controller"), 6.0, 1e-3, ssp=ssp)
    params = {c: {**PAPER[c], **override.get(c, {})} for c in PAPER}
    fm = cosim.simulate(params["plant"], params["controller"], 6.0, 1e-3)
    assert lc.status == fm.status == "ok"
    assert len(lc.time) == len(fm.time) == 6001
    assert np.abs(lc.time - fm.time).max() < 1e-12
    real_columns = {k for k in fm.columns if not any(b in k for b in ("saturated", "limit", "fault_active"))}
    assert set(lc.columns) == real_columns  # every Real output of both, named as the fmpy master names them
    diff = max(np.abs(lc[k] - fm[k]).max() for k in COMPARED)
    # Not 0: libcosim hands the FMUs t_k = k*1e6 ns / 1e9 and h_k = t_{k+1} - t_k (h_k != 0.001
    # at 99.9 % of the steps, by up to 5.5e-16 s), fmpy k*0.001 and 0.001. Measured: q, qd
    # 4e-14; tau[2] 2.6e-11 N.m (paper), 3.4e-11 N.m (hybrid-sine). Given libcosim's t_k and
    # h_k, the fmpy master reproduces libcosim's run bit for bit.
    assert diff < 1e-9, diff
    assert np.abs(lc.joints("controller.e")[-1]).max() < 0.01
    # the enumeration parameters reached the plant: the fault torque has the chosen shape
    t, f = lc.time, lc["plant.tau_fault[2]"]
    window = (t > 1.6) & (t < 2.4)
    shape = 40 * np.sin(0.3 * t[window]) if override else 40.0
    assert np.allclose(f[window], shape, atol=1e-6) and np.all(f[(t < 1.4) | (t > 2.6)] == 0)
