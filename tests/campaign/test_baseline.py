"""A baseline that fails is not a fault that fails: each searched cell's fault-free run comes
first; a cell whose loop breaks the criterion without a fault is "baseline_fails", apart from
"fails_at_start"; the report says what the payload axis means."""

from __future__ import annotations

from pumaftc import campaign

FILE = """
[campaign]
name = "baseline"
check_fraction = 0.0
[fixed]
"controller.preset" = "tuned"
"controller.mode" = "pid"
"plant.fault.joint" = 2
[axes.payload]
mismatch_0 = {{ "plant.payload" = 0.0 }}
designed_0 = {{ "plant.payload" = 0.0, "controller.payload" = 0.0, "controller.design.payload" = 0.0 }}
[axes.shape]
lock_in = {{ "plant.fault.kind" = "constant" }}
stuck = {{ "plant.fault.kind" = "constant", "plant.fault.mode" = "replace" }}
[search]
probe = 4
resolution = {resolution}
[report]
rows = "payload"
columns = "shape"
"""


def test_a_failing_baseline_is_reported_apart_from_a_fault_that_fails_at_start(built, tmp_path):
    f = tmp_path / "baseline.toml"
    f.write_text(FILE.format(resolution=5.0))
    result = campaign.run(f, out=tmp_path / "out", workers=2, recordings=False)
    cells = {(c["axis.payload"], c["axis.shape"]): c for c in result.cells.to_pylist()}
    # The tuned PID designed for 2.5 kg carrying 0 kg: without any fault, e2 is still above the
    # 5 mrad recovery bound 2 s after the fault window (its recovery takes longer than 2 s).
    for shape in ("lock_in", "stuck"):
        c = cells[("mismatch_0", shape)]
        assert c["status"] == "baseline_fails"
        assert c["baseline_verdict"] == "not_recovered" and c["baseline_recovery_time"] > 2.0
        assert c["runs"] == 0 and c["critical"] is None
    # Designed for the 0 kg it carries, the baseline passes: the lock-in has a boundary, and a
    # stuck actuator at 0 N·m drops the arm: it fails at the start of its range, its baseline
    # does not.
    assert cells[("designed_0", "lock_in")]["baseline_verdict"] == "tolerated"
    assert cells[("designed_0", "lock_in")]["status"] == "boundary"
    assert cells[("designed_0", "stuck")]["status"] == "fails_at_start"
    assert cells[("designed_0", "stuck")]["baseline_verdict"] == "tolerated"
    # Shapes of one law, joint and payload share one baseline run.
    baselines = [r for r in result.runs.to_pylist() if r["purpose"] == "baseline"]
    assert len(baselines) == 2
    report = result.report.read_text()
    assert "baseline fails (not_recovered" in report
    assert "2 break the criterion without any fault" in report
    assert "the axis is the mismatch between design and actual payload" in report
