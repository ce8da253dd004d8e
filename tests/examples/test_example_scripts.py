"""The example scripts of examples/, run as a user runs them (`.venv/bin/python examples/X.py`)
from another directory: they import the package as installed, and what they print is what
the package computes."""

from __future__ import annotations

import json
import re
import subprocess
import sys

import pytest

from pumaftc import paths
from pumaftc.masters import cosim, rust
from tests.support.build import ROOT, cargo_build

EXAMPLES = ROOT / "examples"


@pytest.fixture(scope="module")
def built(fmus):
    cargo_build("puma-cosim")
    return fmus


def _run(tmp_path, script: str, *args) -> str:
    proc = subprocess.run(
        [sys.executable, str(EXAMPLES / script), *map(str, args)],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return proc.stdout


def test_the_paper_run_prints_the_same_metrics_through_fmpy_and_the_rust_master(built, tmp_path):
    out = _run(tmp_path, "paper_run.py", "--mode", "hybrid")
    found = dict(re.findall(r"^\s*(fmpy|Rust master): worst \|e\| ([0-9.]+) rad", out, re.M))
    assert set(found) == {"fmpy", "Rust master"}, out
    r = cosim.simulate(
        {"fault.kind": "constant", "fault.joint": 2, "fault.amplitude": 40.0},
        {"mode": "hybrid", "preset": "tuned"},
        t_end=6.0,
        step=1e-3,
    )
    m = rust.metrics_of(paths.COSIM, r, {"joint": 2, "t_off": 2.5})
    assert found["fmpy"] == found["Rust master"] == f"{m['worst_error']:.4f}", (out, m["worst_error"])


def test_the_study_example_prints_one_line_per_run_of_results_json(built, tmp_path):
    scenarios = tmp_path / "two.toml"
    scenarios.write_text(
        '[study]\nname = "two"\n[defaults]\nt_end = 1.0\n'
        'controller = { preset = "tuned" }\n[matrix]\n"controller.mode" = ["pid", "hybrid"]\n'
    )
    out = _run(tmp_path, "study_table.py", scenarios, "--out", tmp_path / "study", "--workers", "2")
    recs = json.loads((tmp_path / "study" / "results.json").read_text())
    assert len(recs) == 2 and f"{len(recs)} runs; report: {tmp_path / 'study' / 'report.md'}" in out, out
    for rec in recs:
        assert f"two/{rec['name']:<40} {rec['status']:<9} worst |e| {rec['metrics']['worst_error']:.4f} rad" in out


def test_the_envelope_example_prints_the_critical_value_of_every_cell(built, tmp_path):
    f = tmp_path / "two_cells.toml"
    f.write_text(
        '[campaign]\nname = "two_cells"\ncheck_fraction = 0.0\n[fixed]\n"controller.preset" = "tuned"\n'
        '"plant.fault.kind" = "constant"\n[axes]\n"controller.mode" = ["pid", "hybrid"]\n'
        '"plant.fault.joint" = [6]\n[search]\nresolution = 2.0\nprobe = 4\n'
    )
    out = _run(tmp_path, "envelope_table.py", f, "--out", tmp_path / "campaign", "--workers", "2")
    from pumaftc import campaign

    cells = campaign.run(f, out=tmp_path / "campaign", recordings=False, report=False).cells.to_pylist()
    assert len(cells) == 2
    for c in cells:
        assert re.search(rf"^{re.escape(c['cell'])}\s+{c['status']}\s+critical {c['critical']:g}$", out, re.M), out
