"""An FMI 3.0 foreign controller on our faulty arm: PidDeg3 (examples/foreign/controller.c built
with -DFMI3 against fmpy's FMI 3.0 headers: PidDeg's law, names and units as an FMI 3.0
co-simulation FMU) through the Rust master (the `fmi` crate's FMI 3.0 import) and through fmpy
(FMU3Slave), against the FMI 2.0 PidDeg, in an envelope beside the three built-in laws; the
refusals before any run; its runs never share a prefix (no FMI 3.0 FMU states in the Rust
master)."""

from __future__ import annotations

import csv
import json
import subprocess
import zipfile

import numpy as np
import pytest

from pumaftc import campaign, paths, wiring
from pumaftc.campaign import prefix as campaign_prefix
from pumaftc.masters import cosim, rust
from tests.campaign.test_foreign_controller import RUNS, _bad, _envelope, _rewrite
from tests.support.foreign import WIRINGS, fmpy_boundary_verdicts, worst

MODEL = "PidDeg3"
# The columns both masters record of the plant: the closed loop's whole trajectory.
PLANT_COLUMNS = [f"plant.{v}[{j}]" for v in ("q", "qd", "tau") for j in range(1, 7)]
# Those of `puma-cosim fmu`'s CSV (outputs only: the torque the plant applied, the command).
CSV_COLUMNS = [f"{v}[{j}]" for v in ("plant.q", "plant.qd", "plant.tau_applied", "controller.u") for j in range(1, 7)]


@pytest.fixture(scope="module")
def foreign(built, foreign_fmus):
    """The foreign controller FMUs (PidDeg3 among them), compiled with gcc."""
    return foreign_fmus


def _spec(i, p, c, ref, t_end=6.0) -> dict:
    return {
        "id": str(i),
        "plant": [f"{k}={rust.text(v)}" for k, v in p.items()],
        "controller": [f"{k}={rust.text(v)}" for k, v in c.items()],
        "reference": [f"{k}={rust.text(v)}" for k, v in ref.items()],
        "t_end": t_end,
        "step": 1e-3,
    }


def _rust_csv(tmp_path, fmu, wfile, p, c, ref, name) -> dict:
    """`puma-cosim fmu` on the plant and `fmu` wired by `wfile`: its CSV columns."""
    out = tmp_path / f"{name}.csv"
    cmd = [str(paths.COSIM), "fmu", "--plant", str(paths.PLANT_FMU), "--controller", str(fmu)]
    cmd += ["--wiring", str(wfile), "--t-end", "6", "--step", "0.001", "--csv", str(out)]
    for flag, values in (("--set-plant", p), ("--set-controller", c), ("--set-reference", ref)):
        if values:
            cmd += [flag, *(f"{k}={rust.text(v)}" for k, v in values.items())]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    with out.open() as f:
        rows = list(csv.reader(f))
    data = np.array(rows[1:], dtype=float)
    return {name: data[:, i] for i, name in enumerate(rows[0])}


def test_the_rust_master_equals_an_fmpy_run_of_the_fmi3_controller(foreign, tmp_path):
    """Three runs (faults on joints 2, 3 and 1, another payload, another trajectory): the Rust
    master's FMI 3.0 path and fmpy's FMU3Slave give the same closed loop and the same metrics."""
    fmu = foreign[MODEL]
    w = wiring.load(WIRINGS[MODEL], paths.PLANT_FMU, fmu, "test.toml")
    wfile = w.write(tmp_path / "wiring.json")
    specs = [_spec(i, p, c, ref) for i, (p, c, ref, _) in enumerate(RUNS)]
    results = rust.run_batch(paths.COSIM, specs, plant=paths.PLANT_FMU, controller=fmu, wiring=wfile)
    verdicts, worst_metric, worst_column = set(), 0.0, 0.0
    for i, ((p, c, ref, fault), res) in enumerate(zip(RUNS, results, strict=True)):
        assert res["status"] == "ok", res["message"]
        r = cosim.simulate_wired(p, c, w, t_end=6.0, step=1e-3, controller_fmu=fmu, reference=ref)
        assert r.status == "ok"
        mine = rust.bench_metrics_of(paths.COSIM, r, ref, fault, {})
        worst_metric = max(worst_metric, worst(mine, res["metrics"]))
        assert mine["verdict"] == res["metrics"]["verdict"]
        verdicts.add(mine["verdict"])
        cols = _rust_csv(tmp_path, fmu, wfile, p, c, ref, f"run{i}")
        assert len(cols["time"]) == len(r.time) == 6001
        for name in CSV_COLUMNS:
            worst_column = max(worst_column, float(np.abs(cols[name] - r[name]).max()))
    print(f"PidDeg3, Rust master against fmpy: worst metric difference {worst_metric:g}, worst column {worst_column:g}")
    assert worst_metric <= 1e-9 and worst_column <= 1e-9
    assert len(verdicts) > 1, verdicts  # the large joint-1 fault breaks the criterion


def test_the_fmi3_pid_deg_is_the_fmi2_pid_deg(foreign, tmp_path):
    """The same law in both standards: the FMI 3.0 PidDeg3 and the FMI 2.0 PidDeg give the same
    run through fmpy (every plant column, the command) and the same metrics through the Rust
    master."""
    diffs = []
    for i, (p, c, ref, _fault) in enumerate(RUNS):
        runs = {}
        for model in ("PidDeg", MODEL):
            w = wiring.load(WIRINGS[model], paths.PLANT_FMU, foreign[model], "test.toml")
            runs[model] = cosim.simulate_wired(
                p, c, w, t_end=6.0, step=1e-3, controller_fmu=foreign[model], reference=ref
            )
            wfile = w.write(tmp_path / f"{model}-{i}.json")
            (runs[model + ".batch"],) = rust.run_batch(
                paths.COSIM, [_spec(i, p, c, ref)], plant=paths.PLANT_FMU, controller=foreign[model], wiring=wfile
            )
        a, b = runs["PidDeg"], runs[MODEL]
        diffs.append(max(float(np.abs(a[n] - b[n]).max()) for n in PLANT_COLUMNS))
        diffs.append(worst(runs["PidDeg.batch"]["metrics"], runs[MODEL + ".batch"]["metrics"]))
    print(f"PidDeg3 (FMI 3.0) against PidDeg (FMI 2.0): worst difference {max(diffs):g}")
    assert max(diffs) == 0.0


def test_an_envelope_over_joints_1_to_6_puts_the_fmi3_law_beside_the_built_in_ones(foreign, tmp_path):
    f = _envelope(tmp_path, "PidDeg", foreign[MODEL])
    f.write_text(f.read_text().replace('name = "piddeg"', 'name = "piddeg3"').replace("PidDeg =", "PidDeg3 ="))
    result = campaign.run(f, out=tmp_path / "out", workers=2, recordings=False)
    assert result.mismatched == []
    assert result.summary["check"]["checked"] >= 1
    cells = result.cells.to_pylist()
    assert len(cells) == 24
    assert {c["axis.law"] for c in cells} == {"pid", "pole_placement", "hybrid", MODEL}
    table = result.report.read_text()
    assert f"| {MODEL} |" in table and "| pid |" in table and "| hybrid |" in table
    mine = [c for c in cells if c["axis.law"] == MODEL]
    assert all(c["status"] in ("boundary", "whole_range") for c in mine), [(c["cell"], c["status"]) for c in mine]
    # The same boundaries as the FMI 2.0 PidDeg's (the same law), in a campaign of it alone.
    (tmp_path / "fmi2").mkdir()
    f2 = _envelope(tmp_path / "fmi2", "PidDeg", foreign["PidDeg"])
    lines = f2.read_text().splitlines()
    f2.write_text("\n".join(ln for ln in lines if not ln.startswith(("pid =", "pole_placement =", "hybrid ="))) + "\n")
    result2 = campaign.run(f2, out=tmp_path / "out2", workers=2, recordings=False)
    theirs = {c["plant.fault.joint"]: c for c in result2.cells.to_pylist()}
    assert len(theirs) == 6
    for c in mine:
        other = theirs[c["plant.fault.joint"]]
        assert (c["status"], c["critical"], c["last_tolerated"]) == (
            other["status"],
            other["critical"],
            other["last_tolerated"],
        )
    # The boundary, checked by fmpy on its own (two joints).
    w = result.campaign.foreign[str(foreign[MODEL])]
    for c in [c for c in mine if c["status"] == "boundary"][:2]:
        verdicts = fmpy_boundary_verdicts(c, foreign[MODEL], {"Ts": 0.002}, w)
        assert verdicts == [True, False], (c["cell"], verdicts)
    print("PidDeg3 envelope:", {int(c["plant.fault.joint"]): c["critical"] for c in mine})


def test_its_runs_never_share_a_prefix(foreign, tmp_path):
    """The campaign asks no prefix of an FMI 3.0 controller; asked anyway, the Rust master runs
    each run whole and says why, with the metrics of a run without the prefix."""
    fmu = foreign[MODEL]
    assert campaign_prefix.can_share(foreign["PidDeg"]) is False  # no FMU states in its XML
    # Even declaring them, an FMI 3.0 controller does not share (the master has no such calls).
    declared = _rewrite(
        fmu,
        tmp_path / "PidDeg3States.fmu",
        lambda n, d: (
            d.replace(
                b'canGetAndSetFMUState="false" canSerializeFMUState="false"',
                b'canGetAndSetFMUState="true" canSerializeFMUState="true"',
            )
            if n == "modelDescription.xml"
            else d
        ),
    )
    assert b'canGetAndSetFMUState="true"' in zipfile.ZipFile(declared).read("modelDescription.xml")
    assert campaign_prefix.can_share(declared) is False
    w = wiring.load(WIRINGS[MODEL], paths.PLANT_FMU, fmu, "test.toml")
    wfile = w.write(tmp_path / "wiring.json")
    p = {"fault.kind": "constant", "fault.amplitude": 30.0}
    plain = _spec("plain", p, {}, {}, t_end=3.0)
    shared = [
        {
            **_spec(f"s{k}", {**p, "fault.amplitude": a}, {}, {}, t_end=3.0),
            "prefix": {"key": "k", "t_on": 1.5, "tune": [f"fault.amplitude={a!r}"], "export": True},
        }
        for k, a in enumerate((30.0, 35.0))
    ]
    results = rust.run_batch(paths.COSIM, [plain, *shared], plant=paths.PLANT_FMU, controller=fmu, wiring=wfile)
    assert all(r["status"] == "ok" for r in results), [r["message"] for r in results]
    for r in results[1:]:
        assert r["prefix"] == "whole" and "prefix_state" not in r
        assert "FMI 3.0" in r["prefix_note"] and "FMU-state" in r["prefix_note"], r["prefix_note"]
    assert worst(results[0]["metrics"], results[1]["metrics"]) == 0.0
    # A serialized state offered to it is not used either (the run still runs whole).
    offered = {**shared[0], "id": "offered", "prefix": {**shared[0]["prefix"], "state": "AAAA", "export": False}}
    (r,) = rust.run_batch(paths.COSIM, [offered], plant=paths.PLANT_FMU, controller=fmu, wiring=wfile)
    assert r["status"] == "ok" and r["prefix"] == "whole"


# ------------------------------------------------------------------------------------------
# Refusals before any run: one error naming the file, the key and the variable.


def _edit_xml(fmu, dst, edit):
    return _rewrite(fmu, dst, lambda n, d: edit(d) if n == "modelDescription.xml" else d)


def test_an_fmi3_model_exchange_only_archive_is_refused(built, foreign, tmp_path):
    me = _edit_xml(
        foreign[MODEL], tmp_path / "PidDeg3ME.fmu", lambda d: d.replace(b"<CoSimulation ", b"<ModelExchange ")
    )
    msg = _bad(tmp_path, foreign, WIRINGS[MODEL], me)
    assert "campaign.controller" in msg and "(PidDeg3) is not an FMI 3.0 co-simulation FMU" in msg
    assert "no <CoSimulation>" in msg


def test_an_fmi3_archive_without_its_x86_64_linux_binary_is_refused(built, foreign, tmp_path):
    fmu = _rewrite(
        foreign[MODEL],
        tmp_path / "PidDeg3Win.fmu",
        lambda n, d: d if not n.startswith("binaries/") else None,
    )
    msg = _bad(tmp_path, foreign, WIRINGS[MODEL], fmu)
    assert "campaign.controller" in msg and "binaries/x86_64-linux/PidDeg3.so is missing" in msg
    assert "(it has no binaries)" in msg
    # Another platform's binary only: named as what it has.
    other = tmp_path / "PidDeg3Other.fmu"
    with zipfile.ZipFile(foreign[MODEL]) as zi, zipfile.ZipFile(other, "w") as zo:
        for item in zi.infolist():
            name = item.filename.replace("binaries/x86_64-linux/PidDeg3.so", "binaries/x86_64-windows/PidDeg3.dll")
            zo.writestr(name, zi.read(item.filename))
    msg = _bad(tmp_path, foreign, WIRINGS[MODEL], other)
    assert "binaries/x86_64-linux/PidDeg3.so is missing (it has x86_64-windows)" in msg


def test_a_unit_mismatch_in_an_fmi3_xml_names_both_variables_and_units(built, foreign, tmp_path):
    # theta takes its unit from its declared type (Float64Type Angle, deg).
    t = {**WIRINGS[MODEL], "controller.theta[i]": "plant.q[i]"}
    msg = _bad(tmp_path, foreign, t, foreign[MODEL])
    assert "wiring.controller.theta[i]" in msg and "plant.q[1] is in rad, controller.theta[1] in deg" in msg
    # The declared type's unit changed to one of other base units: no conversion possible.
    fmu = _edit_xml(
        foreign[MODEL],
        tmp_path / "PidDeg3Torque.fmu",
        lambda d: d.replace(b'<Float64Type name="Angle" unit="deg"/>', b'<Float64Type name="Angle" unit="N.m"/>'),
    )
    msg = _bad(tmp_path, foreign, WIRINGS[MODEL], fmu)
    assert "wiring.controller.theta[i]" in msg
    assert "cannot convert plant.q[1] (rad) to controller.theta[1] (N.m): different base units" in msg


def test_a_wired_fmi3_array_is_refused_by_the_python_and_the_rust_side(built, foreign, tmp_path):
    """theta as one FMI 3.0 array (<Dimension>): the wiring says so by name; a hand-written
    wiring file naming it stops the Rust master before any run."""

    def arrays(d: bytes) -> bytes:
        text = d.decode()
        lines = [ln for ln in text.splitlines(keepends=True) if 'name="theta[' not in ln or 'name="theta[1]"' in ln]
        text = (
            "".join(lines)
            .replace('name="theta[1]" valueReference="1"', 'name="theta" valueReference="1"')
            .replace(
                'declaredType="Angle" start="57.29577951308232"/>',
                'declaredType="Angle" start="57.29577951308232"><Dimension start="6"/></Float64>',
                1,
            )
        )
        return text.encode()

    fmu = _edit_xml(foreign[MODEL], tmp_path / "PidDeg3Array.fmu", arrays)
    assert b'<Float64 name="theta" valueReference="1"' in zipfile.ZipFile(fmu).read("modelDescription.xml")
    msg = _bad(tmp_path, foreign, WIRINGS[MODEL], fmu)
    assert "wiring.controller.theta[i]" in msg and "has no scalar 'theta[1]'" in msg
    assert "theta is an FMI 3.0 Float64 array" in msg
    links = json.loads(wiring.load(WIRINGS[MODEL], paths.PLANT_FMU, foreign[MODEL], "t").to_json())["links"]
    links = [x for x in links if not x["to"].startswith("controller.theta[")]
    links.append({"to": "controller.theta", "from": "plant.q[1]", "factor": 1.0, "offset": 0.0})
    wfile = tmp_path / "array.json"
    wfile.write_text(json.dumps({"links": links}))
    cmd = [str(paths.COSIM), "batch", "--plant", str(paths.PLANT_FMU), "--controller", str(fmu), "--wiring", str(wfile)]
    proc = subprocess.run(cmd, input="", capture_output=True, text=True)
    assert proc.returncode != 0
    assert "controller.theta" in proc.stderr and "Float64 array" in proc.stderr, proc.stderr


def test_the_rust_master_names_an_fmi3_array_it_is_asked_to_couple(built):
    # Our own FMI 3.0 PumaController, coupled by its own names (q[1] …): its q is one array.
    fmu = paths.FMU_DIR / "fmi3" / "PumaController.fmu"
    proc = subprocess.run(
        [str(paths.COSIM), "fmu", "--controller", str(fmu), "--t-end", "0.01"], capture_output=True, text=True
    )
    assert proc.returncode != 0
    assert "PumaController has no scalar q[1]: q is an FMI 3.0 Float64 array" in proc.stderr, proc.stderr
    # An FMI 3.0 plant is refused by name: the plant is the FMI 2.0 PumaPlant.fmu.
    plant = paths.FMU_DIR / "fmi3" / "PumaPlant.fmu"
    proc = subprocess.run(
        [str(paths.COSIM), "fmu", "--plant", str(plant), "--t-end", "0.01"], capture_output=True, text=True
    )
    assert proc.returncode != 0 and "is an FMI 3.0 FMU; the plant must be the FMI 2.0 PumaPlant.fmu" in proc.stderr
