"""The study with an FMI 3.0 foreign controller (examples/foreign/ PidDeg3: PidDeg's law built
with -DFMI3 against fmpy's FMI 3.0 headers): a scenario names `controller = "PidDeg3.fmu"` and the
same [wiring] table as for PidDeg; its runs equal an fmpy run of the same FMU and wiring, the
Rust master's batch run and the FMI 2.0 PidDeg's runs; a refused FMI 3.0 archive is a problem
of its file, named as the campaign names it."""

from __future__ import annotations

import numpy as np
import pytest

from pumaftc import paths, study, wiring
from pumaftc.masters import cosim, rust
from pumaftc.study.task import DIVERGED_RAD, RECOVERED_RAD
from tests.study.test_foreign_study import BENCH, FAULT, T_END, _file
from tests.support.foreign import WIRINGS, batch_spec, worst

MODEL = "PidDeg3"


@pytest.fixture(scope="module")
def fmi3_study(fmus, foreign_fmus, tmp_path_factory):
    """The study of one file with PumaController's PID and PidDeg3 (two settings), and of the
    same file with the FMI 2.0 PidDeg."""
    tmp = tmp_path_factory.mktemp("foreign-study-fmi3")
    out = {}
    for model in (MODEL, "PidDeg"):
        f = tmp / f"{model.lower()}.toml"
        f.write_text(_file(tmp, foreign_fmus[model]).replace('name = "mine"', f'name = "{model.lower()}"'))
        result = study.run([f], out=tmp / f"out-{model}", workers=2, recordings=False, screenshots=False)
        out[model] = (result, {r["name"]: r for r in result.records})
    return out


def test_the_study_runs_an_fmi3_controller_as_fmpy_and_the_rust_master_do(fmi3_study, foreign_fmus):
    result, recs = fmi3_study[MODEL]
    assert result.problems == [] and result.counts == {"ok": 3, "diverged": 0, "failed": 0}
    fmu = foreign_fmus[MODEL]
    w = wiring.load(WIRINGS[MODEL], paths.PLANT_FMU, fmu, "test")
    fault = {"joint": 2, "t_off": 2.5}
    criterion = {"divergence_error": DIVERGED_RAD, "recovery_error": RECOVERED_RAD}
    for name, ctrl, bench in (("pid_deg", {"Ts": 0.002}, {}), ("pid_deg_other_reference", {"Kp[2]": 80.0}, BENCH)):
        rec = recs[name]
        assert rec["scenario"]["controller_fmu"] == str(fmu)
        cols = study.read_table(result.out / rec["data"])
        r = cosim.simulate_wired(FAULT, ctrl, w, t_end=T_END, step=1e-3, controller_fmu=fmu, reference=bench)
        for j in range(1, 7):
            for c in (f"plant.q[{j}]", f"plant.qd[{j}]", f"plant.tau[{j}]", f"reference.q[{j}]", f"controller.u[{j}]"):
                assert np.abs(cols[c] - r[c]).max() <= 1e-9, (name, c)
        assert worst(rec["metrics"], rust.bench_metrics_of(paths.COSIM, r, bench, fault, criterion)) <= 1e-9
        spec = batch_spec(name, FAULT, ctrl, bench, T_END, criterion)
        (batch,) = rust.run_batch(
            paths.COSIM, [spec], plant=paths.PLANT_FMU, controller=fmu, wiring=w.write(result.out / "wiring.json")
        )
        assert batch["status"] == "ok", batch["message"]
        assert worst(rec["metrics"], batch["metrics"]) <= 1e-9
    assert "| pid_deg | ok |" in result.report.read_text()


def test_its_study_runs_are_those_of_the_fmi2_pid_deg(fmi3_study):
    """The same law in FMI 3.0 and FMI 2.0: the same Parquet columns and metrics, bit for bit."""
    (r3, recs3), (r2, recs2) = fmi3_study[MODEL], fmi3_study["PidDeg"]
    for name in ("pid", "pid_deg", "pid_deg_other_reference"):
        a = study.read_table(r3.out / recs3[name]["data"])
        b = study.read_table(r2.out / recs2[name]["data"])
        assert set(a) == set(b)
        assert all(np.array_equal(a[c], b[c]) for c in a), name
        assert worst(recs3[name]["metrics"], recs2[name]["metrics"]) == 0.0, name


def test_a_scenario_naming_an_fmi3_model_exchange_archive_names_its_key(fmus, foreign_fmus, tmp_path):
    import zipfile

    me = tmp_path / "PidDeg3ME.fmu"
    with zipfile.ZipFile(foreign_fmus[MODEL]) as zi, zipfile.ZipFile(me, "w") as zo:
        for item in zi.infolist():
            data = zi.read(item.filename)
            if item.filename == "modelDescription.xml":
                data = data.replace(b"<CoSimulation ", b"<ModelExchange ")
            zo.writestr(item, data)
    f = tmp_path / "me.toml"
    f.write_text(_file(tmp_path, me))
    with pytest.raises(wiring.WiringError) as e:
        study.load_study(f)
    assert str(e.value).startswith(f"{f}: scenario[2] (pid_deg).controller: {me} (PidDeg3) is not an FMI 3.0")
