"""Any controller FMU on our faulty arm: two controllers not built by fmu/fmi2 (C against
fmpy's FMI 2.0 headers, compiled here by examples/foreign/build.py), wired by name with unit
conversions, through the Rust master and fmpy, in an envelope beside the three built-in laws;
bad wiring stops before any run; PumaController's metrics are unchanged by the bench owning
the reference."""

from __future__ import annotations

import math
import pathlib
import zipfile

import pytest

from pumaftc import campaign, paths, wiring
from pumaftc.campaign import file as campaign_file
from pumaftc.masters import cosim, rust
from tests.support.foreign import WIRINGS, fmpy_boundary_verdicts, metric_values, toml_wiring, worst


@pytest.fixture(scope="module")
def foreign(built, foreign_fmus):
    """Both foreign controller FMUs, compiled with gcc against fmpy's headers."""
    return foreign_fmus


RUNS = [  # (plant, controller settings by model, bench reference, fault window)
    ({"fault.kind": "constant"}, {}, {}, {"joint": 2, "t_off": 2.5}),
    (
        {"fault.kind": "sine", "fault.joint": 3, "payload": 4.0, "fault.amplitude": 30.0},
        {},
        {"traj.q_goal": [1.2, 2.0, 3.0, 1.4, 1.3, 1.1], "traj.duration": 3.0},
        {"joint": 3, "t_off": 2.5},
    ),
    ({"fault.kind": "constant", "fault.joint": 1, "fault.amplitude": 150.0}, {}, {}, {"joint": 1, "t_off": 2.5}),
]


@pytest.mark.parametrize("model", ["PidDeg", "PdGravity"])
def test_the_rust_master_equals_an_fmpy_run_of_the_same_fmu_and_wiring(foreign, tmp_path, model):
    fmu = foreign[model]
    w = wiring.load(WIRINGS[model], paths.PLANT_FMU, fmu, "test.toml")
    wfile = w.write(tmp_path / "wiring.json")
    specs = [
        {
            "id": str(i),
            "plant": [f"{k}={rust.text(v)}" for k, v in p.items()],
            "controller": [f"{k}={rust.text(v)}" for k, v in c.items()],
            "reference": [f"{k}={rust.text(v)}" for k, v in ref.items()],
            "t_end": 6.0,
            "step": 1e-3,
        }
        for i, (p, c, ref, _) in enumerate(RUNS)
    ]
    results = rust.run_batch(paths.COSIM, specs, plant=paths.PLANT_FMU, controller=fmu, wiring=wfile)
    verdicts = set()
    for (p, c, ref, fault), res in zip(RUNS, results, strict=True):
        assert res["status"] == "ok", res["message"]
        r = cosim.simulate_wired(p, c, w, t_end=6.0, step=1e-3, controller_fmu=fmu, reference=ref)
        assert r.status == "ok"
        mine = rust.bench_metrics_of(paths.COSIM, r, ref, fault, {})
        assert worst(mine, res["metrics"]) <= 1e-9
        assert mine["verdict"] == res["metrics"]["verdict"]
        verdicts.add(mine["verdict"])
    # The runs are not all alike: the large joint-1 fault breaks the criterion.
    assert len(verdicts) > 1, verdicts


def test_a_declared_conversion_takes_its_factor_from_the_xml_units(foreign):
    w = wiring.load(WIRINGS["PidDeg"], paths.PLANT_FMU, foreign["PidDeg"], "test.toml")
    by_to = {link.to: link for link in w.links}
    # deg is BaseUnit rad with factor pi/180 in PidDeg's XML: rad -> deg multiplies by 180/pi.
    assert math.isclose(by_to["controller.theta[3]"].factor, 180 / math.pi, rel_tol=1e-15)
    assert by_to["controller.omega_ref[6]"].source == "reference.qd[6]"
    assert math.isclose(by_to["controller.omega_ref[6]"].factor, 180 / math.pi, rel_tol=1e-15)
    assert by_to["plant.tau[2]"].factor == 1.0 and by_to["plant.tau[2]"].source == "controller.u[2]"


def _envelope(tmp_path, model, fmu) -> pathlib.Path:
    extra = {"PidDeg": '"controller.Ts" = 0.002', "PdGravity": '"controller.period" = 0.001'}[model]
    f = tmp_path / f"{model}.toml"
    f.write_text(
        f"""
[campaign]
name = "{model.lower()}"
check_fraction = 0.04
[axes.law]
pid = {{ "controller.mode" = "pid", "controller.preset" = "tuned" }}
pole_placement = {{ "controller.mode" = "pole_placement", "controller.preset" = "tuned" }}
hybrid = {{ "controller.mode" = "hybrid", "controller.preset" = "tuned" }}
{model} = {{ controller = "{fmu}", {extra} }}
[axes]
"plant.fault.joint" = [1, 2, 3, 4, 5, 6]
[fixed]
"plant.fault.kind" = "constant"
[search]
probe = 4
resolution = 2.0
[report]
rows = "law"
"""
        + toml_wiring(WIRINGS[model])
    )
    return f


@pytest.mark.parametrize("model", ["PidDeg", "PdGravity"])
def test_an_envelope_over_joints_1_to_6_puts_the_foreign_law_beside_the_built_in_ones(foreign, tmp_path, model):
    f = _envelope(tmp_path, model, foreign[model])
    result = campaign.run(f, out=tmp_path / "out", workers=2, recordings=False)
    assert result.mismatched == []
    assert result.summary["check"]["checked"] >= 1
    cells = result.cells.to_pylist()
    assert len(cells) == 24
    laws = {c["axis.law"] for c in cells}
    assert laws == {"pid", "pole_placement", "hybrid", model}
    table = result.report.read_text()
    assert f"| {model} |" in table and "| pid |" in table
    mine = [c for c in cells if c["axis.law"] == model]
    assert all(c["status"] in ("boundary", "whole_range") for c in mine), [(c["cell"], c["status"]) for c in mine]
    # The boundary, checked by fmpy on its own: the critical fault breaks the criterion, the last
    # tolerated one does not (two joints, to keep the cost small).
    w = result.campaign.foreign[str(foreign[model])]
    for c in [c for c in mine if c["status"] == "boundary"][:2]:
        params = {"Ts": 0.002} if model == "PidDeg" else {"period": 0.001}
        verdicts = fmpy_boundary_verdicts(c, foreign[model], params, w)
        assert verdicts == [True, False], (c["cell"], verdicts)


# ------------------------------------------------------------------------------------------
# Bad wiring: one error naming the file, the key and the variable, before any run.


def _bad(tmp_path, foreign, table: dict, fmu=None) -> str:
    f = tmp_path / "bad.toml"
    f.write_text(
        f"""
[campaign]
name = "bad"
controller = "{fmu or foreign["PidDeg"]}"
[axes]
"plant.fault.joint" = [2]
"""
        + toml_wiring(table)
    )
    with pytest.raises(campaign_file.CampaignError) as e:
        campaign.run(f, out=tmp_path / "out", workers=1, recordings=False)
    assert not (tmp_path / "out").exists()  # stopped before any run
    msg = str(e.value)
    assert str(f) in msg
    return msg


def test_bad_wiring_an_unknown_variable(built, foreign, tmp_path):
    t = dict(WIRINGS["PidDeg"])
    t["controller.thetta[i]"] = t.pop("controller.theta[i]")
    msg = _bad(tmp_path, foreign, t)
    assert "wiring.controller.thetta[i]" in msg and "no variable 'thetta[1]'" in msg


def test_bad_wiring_into_an_output(built, foreign, tmp_path):
    t = {**WIRINGS["PidDeg"], "controller.u[i]": "plant.q[i]"}
    msg = _bad(tmp_path, foreign, t)
    assert "wiring.controller.u[i]" in msg and "controller.u[1] is a Real output, not a Real input" in msg


def test_bad_wiring_a_unit_mismatch_names_both_variables_and_units(built, foreign, tmp_path):
    t = {**WIRINGS["PidDeg"], "controller.theta[i]": "plant.q[i]"}
    msg = _bad(tmp_path, foreign, t)
    assert "wiring.controller.theta[i]" in msg
    assert "plant.q[1] is in rad, controller.theta[1] in deg" in msg


def test_bad_wiring_an_unconnected_controller_input(built, foreign, tmp_path):
    t = dict(WIRINGS["PidDeg"])
    del t["controller.omega_ref[i]"]
    msg = _bad(tmp_path, foreign, t)
    assert "wiring" in msg and "the controller input omega_ref[1]" in msg and "not connected" in msg


def _rewrite(src: pathlib.Path, dst: pathlib.Path, edit) -> pathlib.Path:
    with zipfile.ZipFile(src) as zi, zipfile.ZipFile(dst, "w") as zo:
        for item in zi.infolist():
            data = edit(item.filename, zi.read(item.filename))
            if data is not None:
                zo.writestr(item, data)
    return dst


def test_bad_wiring_an_fmu_that_is_not_co_simulation(built, foreign, tmp_path):
    def me_only(name, data):
        if name != "modelDescription.xml":
            return data
        return data.replace(b"<CoSimulation ", b"<ModelExchange ")

    fmu = _rewrite(foreign["PidDeg"], tmp_path / "PidDegME.fmu", me_only)
    msg = _bad(tmp_path, foreign, WIRINGS["PidDeg"], fmu)
    assert "campaign.controller" in msg and "PidDeg" in msg and "is not an FMI 2.0 co-simulation FMU" in msg


def test_an_fmi3_controller_with_array_variables_is_refused_naming_the_array(built, foreign, tmp_path):
    # Our own FMI 3.0 PumaController declares q, qd, tau as arrays (<Dimension>): accepted as
    # an FMI 3.0 co-simulation FMU, its arrays are not scalars the wiring can connect.
    fmu = paths.FMU_DIR / "fmi3" / "PumaController.fmu"
    t = {"controller.q[i]": "plant.q[i]", "controller.qd[i]": "plant.qd[i]", "plant.tau[i]": "controller.tau[i]"}
    msg = _bad(tmp_path, foreign, t, fmu)
    assert "wiring.controller.q[i]" in msg and "PumaController has no scalar 'q[1]'" in msg
    assert "q is an FMI 3.0 Float64 array" in msg and "export q as scalars" in msg


def test_bad_wiring_a_missing_platform_binary(built, foreign, tmp_path):
    fmu = _rewrite(
        foreign["PidDeg"], tmp_path / "PidDegNoBin.fmu", lambda n, d: None if n.startswith("binaries/") else d
    )
    msg = _bad(tmp_path, foreign, WIRINGS["PidDeg"], fmu)
    assert "campaign.controller" in msg and "binaries/linux64/PidDeg.so is missing" in msg


# ------------------------------------------------------------------------------------------
# PumaController: the bench's metrics are the ones its own outputs gave, bit for bit.

OURS = [
    ({"fault.kind": "constant"}, {"mode": "pid", "preset": "tuned"}),
    ({"fault.kind": "sine", "fault.joint": 3, "payload": 4.0}, {"mode": "hybrid", "preset": "tuned"}),
    (
        {"fault.kind": "exponential", "fault.joint": 5},
        {"mode": "pole_placement", "preset": "tuned", "sample_period": 0.005, "traj.q_goal": 2.0, "traj.order": 5},
    ),
]


def test_our_controllers_metrics_are_bit_identical_to_those_of_its_own_outputs(built):
    specs = [
        {
            "id": str(i),
            "plant": [f"{k}={rust.text(v)}" for k, v in p.items()],
            "controller": [f"{k}={rust.text(v)}" for k, v in c.items()],
            "t_end": 6.0,
            "step": 1e-3,
        }
        for i, (p, c) in enumerate(OURS)
    ]
    by_fmu = rust.run_batch(paths.COSIM, specs, plant=paths.PLANT_FMU, controller=paths.CONTROLLER_FMU)
    by_native = rust.run_batch(paths.COSIM, specs, native=True)
    for (p, c), a, b in zip(OURS, by_fmu, by_native, strict=True):
        j = p.get("fault.joint", 2)
        fault = {"joint": j, "t_off": 2.5}
        r = cosim.simulate(p, c, t_end=6.0, step=1e-3)
        # The metrics as they were: from the controller's own outputs e and tau.
        own = rust.metrics_of(paths.COSIM, r, fault, {})
        # And from the plant and the bench only (its traj.* settings are the bench's).
        bench = rust.bench_metrics_of(paths.COSIM, r, {k: v for k, v in c.items() if k.startswith("traj.")}, fault, {})
        for m in (a["metrics"], b["metrics"], bench):
            assert metric_values(m) == metric_values(own)
            assert m["verdict"] == own["verdict"]
