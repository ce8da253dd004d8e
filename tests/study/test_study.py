"""The study runner: its table values against an independent simulation, failure handling,
determinism, and the Dask path."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from pumaftc import study
from pumaftc.study import engine as study_engine
from pumaftc.study import report as study_report
from tests.reference import closed_loop_reference

SMALL = """
[study]
name = "small"
title = "small study"
figures = ["residual_joint2"]

[defaults]
t_end = 1.0
step = 0.001
controller = { mode = "pid", preset = "tuned" }

[defaults.plant]
payload = 2.5
"fault.kind" = "constant"
"fault.joint" = 2
"fault.amplitude" = 40.0
"fault.t_on" = 0.3
"fault.t_off" = 0.6

[[scenario]]
name = "ok"

[[scenario]]
name = "diverging"
controller = { preset = "paper" }

[[scenario]]
name = "invalid"
plant = { payload = -1.0 }
"""


def _reference_metrics(fault: str, sample_period: float = 0.0) -> dict:
    """Table values of the independent Pinocchio + RK4 run, with the controller's output
    timing: the FMU reports at t_k+1 the residual e_k = q_des(t_k) - q_k it sampled at t_k
    (also between the samples of a sampled law)."""
    rows = closed_loop_reference.run(fault=fault, sample_period=sample_period)
    t, q = rows[:, 0], rows[:, 1:7]
    qd = np.array([closed_loop_reference.septic(x)[0] for x in t])
    e = qd - q
    reported = np.vstack([e[:1], e[:-1]])
    # Recovery: the last time after the fault window (t_off = 2.5 s) that |e2| >= 0.005 rad.
    late = (t >= 2.5) & (np.abs(reported[:, 1]) >= 0.005)
    recovery = float(t[late][-1] - 2.5) if late.any() else 0.0
    return {
        "max_e": np.abs(reported).max(axis=0),
        "rms_e": np.sqrt((reported**2).mean(axis=0)),
        "e_end": np.abs(reported[-1]),
        "peak_tau": np.abs(rows[:, 13:19]).max(axis=0),
        "recovery_time": recovery,
    }


@pytest.mark.parametrize("fault,sample_period", [("constant", 0.0), ("exponential", 0.0), ("constant", 0.005)])
def test_table_values_match_an_independent_simulation(fmus, tmp_path, fault, sample_period):
    sc = study.Scenario(
        study="key",
        name=f"{fault}-{sample_period}",
        t_end=6.0,
        step=1e-3,
        plant={"payload": 2.5, "fault.kind": fault, "fault.joint": 2, "fault.amplitude": 40.0},
        controller={"mode": "pid", "preset": "tuned", "sample_period": sample_period},
    )
    rec = study.run_scenario(sc, str(tmp_path), None)
    assert rec["status"] == "ok", rec["message"]
    ref = _reference_metrics(fault, sample_period)
    m = rec["metrics"]
    for k in ("max_e", "rms_e", "e_end"):
        diff = np.abs(np.array(m[k]) - ref[k]).max()
        assert diff <= 1e-6, (k, diff)
    # Torques: 1e-6 relative (a torque of ~60 N·m moves by Kp·1e-9 rad when q does).
    assert np.abs(np.array(m["peak_tau"]) - ref["peak_tau"]).max() <= 1e-6 * ref["peak_tau"].max()
    assert m["recovered"] and m["recovery_time"] == pytest.approx(ref["recovery_time"], abs=1e-9)
    assert m["t_any_saturated"] == 0.0 and m["divergence_time"] is None


def test_diverging_and_invalid_scenarios_are_reported_and_the_rest_finish(fmus, tmp_path):
    (tmp_path / "small.toml").write_text(SMALL)
    (tmp_path / "broken.toml").write_text("[study\nname = ")
    out = tmp_path / "out"
    assert (
        study.main(
            [
                str(tmp_path / "small.toml"),
                str(tmp_path / "broken.toml"),
                "--out",
                str(out),
                "--workers",
                "2",
                "--no-recordings",
                "--quiet",
            ]
        )
        == 0
    )
    recs = {r["name"]: r for r in json.loads((out / "results.json").read_text())}
    assert recs["ok"]["status"] == "ok"
    assert recs["diverging"]["status"] == "diverged" and recs["diverging"]["metrics"]["divergence_time"] < 1.0
    assert recs["invalid"]["status"] == "failed" and "payload" in recs["invalid"]["message"]
    report = (out / "report.md").read_text()
    assert "broken.toml: invalid scenario file" in report
    assert "**diverged**" in report and "**failed**" in report
    assert (out / recs["ok"]["data"]).exists() and recs["ok"]["csv"] is None


def test_every_run_keeps_its_own_files(fmus, logger_bin, tmp_path):
    """Scenario names hold dots (sample_period=0.005): each run must still write its own
    Parquet file, CSV (--csv) and recording, which hold that run's data."""
    (tmp_path / "dots.toml").write_text(
        SMALL.split("[[scenario]]")[0].replace('name = "small"', 'name = "dots"')
        + '[matrix]\n"controller.sample_period" = [0.0, 0.005, 0.05]\n'
    )
    out = tmp_path / "out"
    assert (
        study.main(
            [str(tmp_path / "dots.toml"), "--out", str(out), "--workers", "2", "--no-screenshots", "--quiet", "--csv"]
        )
        == 0
    )
    recs = json.loads((out / "results.json").read_text())
    assert len(recs) == 3
    for key in ("csv", "data", "rrd"):
        paths = [r[key] for r in recs]
        assert all(paths) and len(set(paths)) == 3, (key, paths)
    for r in recs:
        cols = study.read_table(out / r["data"])
        assert np.abs(cols["controller.e[2]"]).max() == pytest.approx(max(r["metrics"]["max_e"][1], 0), rel=1e-12)
        csv = np.genfromtxt(out / r["csv"], delimiter=",", names=True, deletechars="")
        assert np.array_equal(csv["controller.e[2]"], cols["controller.e[2]"])


def test_without_the_sidecar_the_study_runs_the_same_and_the_report_says_how_to_record(
    fmus, logger_bin, tmp_path, monkeypatch, capsys
):
    """The main job's default (examples/run_study.sh builds no sidecar): the study runs
    without error, report.md links no recording, screenshot or missing file and says how to
    add them, and every run's values (results, tables, Parquet) are those of the same runs
    recorded through the sidecar: the telemetry changes nothing."""
    (tmp_path / "small.toml").write_text(SMALL)
    small = str(tmp_path / "small.toml")
    recorded = tmp_path / "recorded"
    args = ["--workers", "2", "--quiet"]
    assert study.main([small, "--out", str(recorded), "--recordings", "--no-screenshots", *args]) == 0
    monkeypatch.setattr(study_engine, "LOGGER", tmp_path / "not-built" / "puma-logger")
    plain = tmp_path / "plain"
    assert study.main([small, "--out", str(plain), *args]) == 0  # the default: record if built
    assert "note:" not in capsys.readouterr().err

    report = (plain / "report.md").read_text()
    assert study_report.NO_RECORDINGS in report and "run_study.sh --recordings" in report
    assert not re.search(r"[\w/-]+\.rrd", report) and "screenshots/" not in report and "> note" not in report
    links = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", report)
    assert links and all((plain / link).is_file() for link in links), links
    assert not list(plain.rglob("*.rrd")) and not (plain / "screenshots").exists()
    assert study_report.tables_section(report) == study_report.tables_section((recorded / "report.md").read_text())

    with_sidecar = {r["name"]: r for r in json.loads((recorded / "results.json").read_text())}
    without = {r["name"]: r for r in json.loads((plain / "results.json").read_text())}
    assert with_sidecar.keys() == without.keys() == {"ok", "diverging", "invalid"}
    assert with_sidecar["ok"]["rrd"] and (recorded / with_sidecar["ok"]["rrd"]).stat().st_size > 0
    for name, r in without.items():
        s = with_sidecar[name]
        assert r["rrd"] is None and (r["status"], r["message"], r.get("metrics")) == (
            s["status"],
            s["message"],
            s.get("metrics"),
        )
        if s["data"]:
            a, b = study.read_table(recorded / s["data"]), study.read_table(plain / r["data"])
            assert list(a) == list(b) and len(a["time"]) > 100
            assert all(np.array_equal(a[c], b[c]) for c in a), name

    # Asked for explicitly, a missing sidecar is an error that says how to build it.
    assert study.main([small, "--out", str(tmp_path / "asked"), "--recordings", *args]) == 1
    assert "run_study.sh --recordings" in capsys.readouterr().err


def test_running_the_study_twice_gives_identical_tables(fmus, tmp_path):
    (tmp_path / "small.toml").write_text(SMALL)
    tables = []
    for k in range(2):
        out = tmp_path / f"out{k}"
        study.main([str(tmp_path / "small.toml"), "--out", str(out), "--workers", "2", "--no-recordings", "--quiet"])
        tables.append(study_report.tables_section((out / "report.md").read_text()))
    assert tables[0] == tables[1] and "| ok | ok |" in tables[0]


def test_the_dask_path_runs_on_a_local_cluster(fmus, tmp_path):
    from dask.distributed import LocalCluster

    (tmp_path / "small.toml").write_text(SMALL)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        out = tmp_path / "dask"
        assert (
            study.main(
                [
                    str(tmp_path / "small.toml"),
                    "--out",
                    str(out),
                    "--scheduler",
                    cluster.scheduler_address,
                    "--no-recordings",
                    "--quiet",
                ]
            )
            == 0
        )
    recs = {r["name"]: r for r in json.loads((out / "results.json").read_text())}
    assert [recs[n]["status"] for n in ("ok", "diverging", "invalid")] == ["ok", "diverged", "failed"]
    local = tmp_path / "local"
    study.main([str(tmp_path / "small.toml"), "--out", str(local), "--workers", "1", "--no-recordings", "--quiet"])
    assert study_report.tables_section((out / "report.md").read_text()) == study_report.tables_section(
        (local / "report.md").read_text()
    )


def test_the_api_returns_every_run_as_results_json_has_it(fmus, tmp_path):
    """`study.run` from Python: the run table holds every record of results.json, its
    per-joint metrics spread over columns, and the problems of invalid files."""
    (tmp_path / "small.toml").write_text(SMALL)
    (tmp_path / "broken.toml").write_text("[study\n")
    result = study.run(
        [tmp_path / "small.toml", tmp_path / "broken.toml"],
        out=tmp_path / "out",
        workers=2,
        recordings=False,
        screenshots=False,
    )
    assert result.report == tmp_path / "out" / "report.md" and result.report.exists()
    assert [p.split(":")[0] for p in result.problems] == ["broken.toml"]
    recs = json.loads((tmp_path / "out" / "results.json").read_text())
    table = result.table()
    rows = {r["scenario"]: r for r in table.to_pylist()}
    assert table.num_rows == len(recs) == 3 and result.counts == {"ok": 1, "diverged": 1, "failed": 1}
    for rec in recs:
        row = rows[rec["name"]]
        assert (row["study"], row["status"], row["message"], row["data"]) == (
            rec["study"],
            rec["status"],
            rec["message"],
            rec["data"],
        )
        for k, v in (rec.get("metrics") or {}).items():
            if isinstance(v, list) and not isinstance(v[0], list):
                assert [row[f"{k}_{j}"] for j in range(1, 7)] == v, k
            elif not isinstance(v, list):
                assert row[k] == v, k
    assert rows["invalid"]["worst_error"] is None and rows["ok"]["worst_error"] > 0
