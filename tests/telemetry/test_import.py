"""`puma-logger import`: a result CSV and an fmpy result file of one FMU give the same recording
as the live run."""

from __future__ import annotations

import pathlib
import subprocess
import sys

import numpy as np

from tests.support.telemetry import (
    check_matches,
    entity,
    read_entities,
    read_events,
    read_scalars,
    run,
    verify,
)


def test_import_of_a_result_csv_gives_the_same_recording(fmus, sidecar_bin, tmp_path):
    r = run(None, t_end=1.0)
    csv = tmp_path / "run.csv"
    r.to_csv(csv)
    rrd = tmp_path / "imported.rrd"
    p = subprocess.run([str(sidecar_bin), "import", str(csv), "--save", str(rrd)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "imported 1001 rows of 2 producers" in p.stderr
    verify(rrd)
    check_matches(read_scalars(rrd), r)
    assert read_entities(rrd).get("arm/actual/link3", 0) > 0


def read_fmpy_csv(path) -> tuple[list[str], np.ndarray]:
    """fmpy's result file: quoted names, Booleans as True/False."""
    lines = pathlib.Path(path).read_text().splitlines()
    names = [n.strip('"') for n in lines[0].split(",")]
    conv = {"True": 1.0, "False": 0.0}
    data = np.array([[conv[x] if x in conv else float(x) for x in ln.split(",")] for ln in lines[1:] if ln])
    return names, data


def test_import_of_an_fmpy_result_file_of_one_fmu(fmus, sidecar_bin, tmp_path):
    """`fmpy simulate X.fmu --output-file x.csv` writes plain variable names: the importer maps
    them by the FMU's outputs (or by --model), units and types from its variable table."""
    fmpy = pathlib.Path(sys.executable).parent / "fmpy"
    files = {}
    for name, fmu, extra in (
        ("plant", fmus[0], ["--start-values", "fault.kind", "2", "fault.t_on", "0.1"]),
        ("controller", fmus[1], []),
    ):
        csv = tmp_path / f"{name}.csv"
        run = subprocess.run(
            [
                str(fmpy),
                "simulate",
                str(fmu),
                "--stop-time",
                "0.5",
                "--output-interval",
                "0.001",
                "--output-file",
                str(csv),
                *extra,
            ],
            capture_output=True,
            text=True,
        )
        assert run.returncode == 0, (run.stdout, run.stderr)
        files[name] = csv
        names, data = read_fmpy_csv(csv)
        assert names[0] == "time" and not any("." in n for n in names[1:]), names[:5]
        rrd = tmp_path / f"{name}.rrd"
        p = subprocess.run([str(sidecar_bin), "import", str(csv), "--save", str(rrd)], capture_output=True, text=True)
        assert p.returncode == 0, p.stderr
        assert f"imported {len(data)} rows of 1 producers" in p.stderr, p.stderr
        verify(rrd)
        scalars = read_scalars(rrd)
        t_ns = np.round(data[:, 0] * 1e9).astype(np.int64)
        for i, col in enumerate(names[1:], start=1):
            e, k = entity(f"{name}.{col}")
            assert e in scalars, f"{col}: no entity {e}"
            t, v = scalars[e]
            # Read as the viewer does: the latest kept row at every output time.
            latest = np.searchsorted(t, t_ns, side="right") - 1
            np.testing.assert_array_equal(v[latest, k], data[:, i], err_msg=e)
        events = [t for _, _, t in read_events(rrd)]
        if name == "plant":
            assert read_entities(rrd).get("arm/actual/link3", 0) > 0
            # The Booleans were read as flags: the fault window is an event.
            assert any(t.startswith("fault starts") for t in events), events
            assert any(t.startswith("PumaPlant 'plant' from file ") and " connected: " in t for t in events), events
        else:
            assert read_entities(rrd).get("poles/plane/closed", 0) > 0
            assert any(t.startswith("PumaController 'controller' from file ") for t in events), events
    # A file of the controller's inputs (q[1] is also a plant output): --model says whose.
    inputs = tmp_path / "inputs.csv"
    subprocess.run(
        [
            str(fmpy),
            "simulate",
            str(fmus[1]),
            "--stop-time",
            "0.01",
            "--output-interval",
            "0.001",
            "--output-variables",
            "q[1]",
            "Kp[1]",
            "--output-file",
            str(inputs),
        ],
        check=True,
        capture_output=True,
    )
    rrd = tmp_path / "inputs.rrd"
    p = subprocess.run(
        [str(sidecar_bin), "import", str(inputs), "--model", "controller", "--save", str(rrd)],
        capture_output=True,
        text=True,
    )
    assert p.returncode == 0, p.stderr
    assert set(read_scalars(rrd)) == {"other/controller/q", "other/controller/Kp"}
    # Names of neither FMU are refused with what to do.
    bad = tmp_path / "other.csv"
    bad.write_text('"time","x"\n0,1\n')
    p = subprocess.run(
        [str(sidecar_bin), "import", str(bad), "--save", str(tmp_path / "x.rrd")], capture_output=True, text=True
    )
    assert p.returncode != 0 and "neither a variable of PumaPlant or PumaController" in p.stderr, p.stderr
    assert "--model plant" in p.stderr
