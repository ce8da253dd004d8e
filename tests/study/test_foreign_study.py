"""The study with a foreign controller FMU (examples/foreign/PidDeg, C against fmpy's FMI 2.0
headers): a scenario names `controller = "X.fmu"` and a [wiring] table (the campaign's format
and code); its run equals an fmpy run of the same FMU and wiring and the Rust master's batch
run; PumaController's scenarios beside it are unchanged bit for bit; bad wiring is the
campaign's one-line error."""

from __future__ import annotations

import json

import numpy as np
import pytest

from pumaftc import campaign, paths, study, wiring
from pumaftc.masters import cosim, rust
from pumaftc.study.task import DIVERGED_RAD, RECOVERED_RAD
from tests.support.foreign import WIRINGS, batch_spec, toml_wiring, worst

T_END = 3.0  # the fault window 1.5-2.5 s and half a second after it: a reduced run
FAULT = {"payload": 2.5, "fault.kind": "constant", "fault.joint": 2, "fault.amplitude": 40.0}
BENCH = {"traj.duration": 2.0, "traj.q_goal[2]": 2.5}  # another reference, for one foreign run


def _file(tmp_path, fmu, wiring_table=None, extra="") -> str:
    text = f"""
[study]
name = "mine"
title = "a foreign controller beside PID"
figures = ["residual_joint2", "torque_joint2"]

[defaults]
t_end = {T_END}
step = 0.001
plant = {{ payload = 2.5, "fault.kind" = "constant", "fault.joint" = 2, "fault.amplitude" = 40.0 }}
controller = {{ preset = "tuned" }}

[[scenario]]
name = "pid"
controller = {{ mode = "pid" }}

[[scenario]]
name = "pid_deg"
controller = "{fmu}"
"controller.Ts" = 0.002

[[scenario]]
name = "pid_deg_other_reference"
controller = "{fmu}"
"controller.Kp[2]" = 80.0
"bench.traj.duration" = {BENCH["traj.duration"]}
"bench.traj.q_goal[2]" = {BENCH["traj.q_goal[2]"]}
{extra}
"""
    return text + toml_wiring(WIRINGS["PidDeg"] if wiring_table is None else wiring_table)


@pytest.fixture(scope="module")
def foreign_study(fmus, foreign_fmus, tmp_path_factory):
    """The study of a file with PumaController's PID and PidDeg (two settings)."""
    tmp = tmp_path_factory.mktemp("foreign-study")
    f = tmp / "mine.toml"
    f.write_text(_file(tmp, foreign_fmus["PidDeg"]))
    result = study.run([f], out=tmp / "out", workers=2, recordings=False, screenshots=False)
    return result, {r["name"]: r for r in result.records}


def test_the_study_runs_a_foreign_controller_as_an_fmpy_run_of_the_same_fmu_and_wiring(foreign_study, foreign_fmus):
    result, recs = foreign_study
    assert result.problems == [] and result.counts == {"ok": 3, "diverged": 0, "failed": 0}
    w = wiring.load(WIRINGS["PidDeg"], paths.PLANT_FMU, foreign_fmus["PidDeg"], "test")
    fault = {"joint": 2, "t_off": 2.5}
    criterion = {"divergence_error": DIVERGED_RAD, "recovery_error": RECOVERED_RAD}
    for name, ctrl, bench in (
        ("pid_deg", {"Ts": 0.002}, {}),
        ("pid_deg_other_reference", {"Kp[2]": 80.0}, BENCH),
    ):
        rec = recs[name]
        assert rec["scenario"]["controller_fmu"] == str(foreign_fmus["PidDeg"])
        assert rec["scenario"]["bench"] == bench
        cols = study.read_table(result.out / rec["data"])
        r = cosim.simulate_wired(
            FAULT, ctrl, w, t_end=T_END, step=1e-3, controller_fmu=foreign_fmus["PidDeg"], reference=bench
        )
        for j in range(1, 7):
            for c in (f"plant.q[{j}]", f"plant.qd[{j}]", f"plant.tau[{j}]", f"reference.q[{j}]"):
                assert np.abs(cols[c] - r[c]).max() <= 1e-9, (name, c)
        mine = rust.bench_metrics_of(paths.COSIM, r, bench, fault, criterion)
        assert worst(rec["metrics"], mine) <= 1e-9
        # And the Rust master's batch run of the same FMU and wiring (another master).
        spec = batch_spec(name, FAULT, ctrl, bench, T_END, criterion)
        (batch,) = rust.run_batch(
            paths.COSIM,
            [spec],
            plant=paths.PLANT_FMU,
            controller=foreign_fmus["PidDeg"],
            wiring=w.write(result.out / "wiring.json"),
        )
        assert batch["status"] == "ok", batch["message"]
        assert worst(rec["metrics"], batch["metrics"]) <= 1e-9
    # The two foreign runs differ (another gain and another reference reach the FMU).
    assert recs["pid_deg"]["metrics"]["max_e"][1] != recs["pid_deg_other_reference"]["metrics"]["max_e"][1]


def test_our_controller_beside_it_is_unchanged_bit_for_bit(foreign_study):
    """PumaController's scenario of the same file: its Parquet columns and metrics are those of
    the two FMUs through fmpy measured from its own outputs, as the study always had them, and
    its record has no foreign controller's fields."""
    result, recs = foreign_study
    rec = recs["pid"]
    assert set(rec["scenario"]) == {"study", "name", "kind", "t_end", "step", "plant", "controller"}
    r = cosim.simulate(FAULT, {"preset": "tuned", "mode": "pid"}, t_end=T_END, step=1e-3)
    cols = study.read_table(result.out / rec["data"])
    assert set(cols) == {"time", *r.columns}
    assert all(np.array_equal(cols[c], r[c]) for c in r.columns)
    own = rust.metrics_of(
        paths.COSIM, r, {"joint": 2, "t_off": 2.5}, {"divergence_error": DIVERGED_RAD, "recovery_error": RECOVERED_RAD}
    )
    assert {k: rec["metrics"][k] for k in own} == own


def test_the_report_puts_the_foreign_law_beside_ours(foreign_study):
    result, recs = foreign_study
    report = result.report.read_text()
    for name in ("pid", "pid_deg", "pid_deg_other_reference"):
        assert f"| {name} | ok |" in report
    for fig in ("mine-residual_joint2.png", "mine-torque_joint2.png"):
        assert (result.out / "plots" / fig).stat().st_size > 10_000
    # The figures draw the foreign run's residual as the metrics judge it.
    d = study.read_table(result.out / recs["pid_deg"]["data"])
    e2 = d["reference.q[2]"] - d["plant.q[2]"]
    assert np.abs(np.concatenate([e2[:1], e2[:-1]])).max() == pytest.approx(
        recs["pid_deg"]["metrics"]["max_e"][1], rel=1e-12
    )
    assert json.loads((result.out / "results.json").read_text())[1]["scenario"]["controller_fmu"]


# ------------------------------------------------------------------------------------------
# Bad wiring in a scenario file: the campaign's one error, naming the file, the key and the
# variable; the file's scenarios do not run, the others do.

BAD = {
    "unknown variable": (
        lambda t: {**{k: v for k, v in t.items() if k != "controller.theta[i]"}, "controller.thetta[i]": "plant.q[i]"},
        ["wiring.controller.thetta[i]", "no variable 'thetta[1]'"],
    ),
    "into an output": (
        lambda t: {**t, "controller.u[i]": "plant.q[i]"},
        ["wiring.controller.u[i]", "controller.u[1] is a Real output, not a Real input"],
    ),
    "unit mismatch": (
        lambda t: {**t, "controller.theta[i]": "plant.q[i]"},
        ["wiring.controller.theta[i]", "plant.q[1] is in rad, controller.theta[1] in deg"],
    ),
    "unconnected input": (
        lambda t: {k: v for k, v in t.items() if k != "controller.omega_ref[i]"},
        ["wiring:", "the controller input omega_ref[1]", "not connected"],
    ),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_wiring_in_a_scenario_is_the_campaigns_error(fmus, foreign_fmus, tmp_path, case):
    edit, words = BAD[case]
    table = edit(WIRINGS["PidDeg"])
    f = tmp_path / "bad.toml"
    f.write_text(
        f'[campaign]\ncontroller = "{foreign_fmus["PidDeg"]}"\n[axes]\n"plant.fault.joint" = [2]\n' + toml_wiring(table)
    )
    with pytest.raises(campaign.CampaignError) as by_campaign:
        campaign.load(f, paths.PLANT_FMU, paths.CONTROLLER_FMU)
    f.write_text(_file(tmp_path, foreign_fmus["PidDeg"], table))
    with pytest.raises(wiring.WiringError) as by_study:
        study.load_study(f)
    msg = str(by_study.value)
    assert msg == str(by_campaign.value) and "\n" not in msg
    assert msg.startswith(f"{f}: ") and all(w in msg for w in words), msg
    # Through the study: a problem of that file, none of its scenarios run, the others do.
    good = tmp_path / "good.toml"
    good.write_text(_file(tmp_path, foreign_fmus["PidDeg"]).replace('name = "mine"', 'name = "good"'))
    result = study.run([f, good], out=tmp_path / "out", workers=1, recordings=False, screenshots=False)
    assert result.problems == [f"bad.toml: invalid scenario file: {msg}"]
    assert {r["study"] for r in result.records} == {"good"}


def test_a_scenario_naming_an_fmu_that_is_not_co_simulation_names_its_key(fmus, foreign_fmus, tmp_path):
    import zipfile

    me = tmp_path / "PidDegME.fmu"
    with zipfile.ZipFile(foreign_fmus["PidDeg"]) as zi, zipfile.ZipFile(me, "w") as zo:
        for item in zi.infolist():
            data = zi.read(item.filename)
            if item.filename == "modelDescription.xml":
                data = data.replace(b"<CoSimulation ", b"<ModelExchange ")
            zo.writestr(item, data)
    f = tmp_path / "me.toml"
    f.write_text(_file(tmp_path, me))
    with pytest.raises(wiring.WiringError) as e:
        study.load_study(f)
    assert str(e.value).startswith(f"{f}: scenario[2] (pid_deg).controller: {me} (PidDeg) is not an FMI 2.0")


def test_a_foreign_controllers_unknown_parameter_names_the_file_and_key(fmus, foreign_fmus, tmp_path):
    f = tmp_path / "param.toml"
    f.write_text(_file(tmp_path, foreign_fmus["PidDeg"]).replace('"controller.Ts"', '"controller.Tss"'))
    with pytest.raises(campaign.CampaignError) as e:
        study.load_study(f)
    assert str(e.value).startswith(f"{f}: scenario[2] (pid_deg).controller.Tss: controller has no parameter 'Tss'")
    assert "Ts" in str(e.value).split("did you mean")[1]


def test_a_wiring_without_a_foreign_controller_and_a_foreign_controller_without_wiring(fmus, foreign_fmus, tmp_path):
    f = tmp_path / "w.toml"
    text = _file(tmp_path, foreign_fmus["PidDeg"])
    f.write_text(text.split("[wiring]")[0])
    with pytest.raises(ValueError, match=r"scenario\[2\] \(pid_deg\)\.controller: PidDeg.fmu is not PumaController"):
        study.load_study(f)
    ours = text.split('[[scenario]]\nname = "pid_deg"')[0]
    f.write_text(ours + toml_wiring(WIRINGS["PidDeg"]))
    with pytest.raises(ValueError, match="wiring: is for a foreign controller"):
        study.load_study(f)
