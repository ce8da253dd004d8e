"""The campaign at its limit: runs stop at their verdict and share the stretch before the fault's
onset, and the answers are those of today's full runs from t = 0, cell by cell.

The envelope and Monte Carlo files of examples/campaigns/, reduced (fewer laws, joints,
payloads and samples; the same shapes, signs, criterion and time grid) so that CI runs them
four times each: on the FMU archives and on the native loop, full (`--full-runs
--no-prefix`, the path before) and fast (the default). The reduced files still stop runs
for every reason and share prefixes in every way (computed, copied in the batch, loaded from
an earlier batch's serialized state)."""

from __future__ import annotations

import json
import math

import pytest

from pumaftc import campaign
from pumaftc.campaign import data as campaign_data
from pumaftc.campaign import limit as campaign_limit
from pumaftc.campaign import prefix as campaign_prefix

REASONS = {"error_bound", "stop_hit", "diverged", "not_recovered"}


def _run(tmp_path, name: str, text: str, fast: bool):
    tmp_path.mkdir(parents=True, exist_ok=True)
    f = tmp_path / f"{name}.toml"
    f.write_text(text)
    return campaign.run(
        f,
        out=tmp_path / ("fast" if fast else "full") / name,
        workers=2,
        recordings=False,
        report=False,
        full_runs=not fast,
        shared_prefix=fast,
    )


def _inputs(row) -> str:
    """A run's inputs without the stop flag: the same run, full or stopped."""
    d = json.loads(row["inputs"])
    d.pop("stop_at_verdict", None)
    return json.dumps(d, sort_keys=True)


METRICS = list(campaign_data.METRIC_SCALARS) + [f"{m}_{j}" for m in campaign_data.METRIC_ARRAYS for j in range(1, 7)]


def _same(a, b) -> bool:
    return (a is None and b is None) or (
        a is not None and b is not None and (a == b or (math.isnan(a) and math.isnan(b)))
    )


def _compare_runs(full, fast) -> dict:
    """Every run of the fast campaign against the same run made whole: the verdict's pass/fail
    the same, a run that went to t_end the same bit for bit, a stopped one failing in the full
    run for the reason it stopped at, with metrics that are those of a prefix of the full run."""
    full_rows = {_inputs(r): r for r in full.runs.to_pylist() if r["purpose"] != "check"}
    reasons, prefixes = set(), set()
    fast_rows = [r for r in fast.runs.to_pylist() if r["purpose"] != "check"]
    assert fast_rows
    for r in fast_rows:
        ref = full_rows[_inputs(r)]
        assert r["tolerated"] == ref["tolerated"], (r["cell"], r["inputs"])
        assert ref["stopped_at"] is None and not ref["partial"] and ref["prefix"] is None
        prefixes.add(r["prefix"])
        if not r["partial"]:
            assert r["stopped_at"] is None and r["verdict"] == ref["verdict"]
            for k in METRICS:
                assert _same(r[k], ref[k]), (k, r[k], ref[k], r["inputs"])
            continue
        reasons.add(r["stop_reason"])
        assert not ref["tolerated"] and r["verdict"] == r["stop_reason"]
        assert r["stopped_at"] == r["t_end"] < ref["t_end"] and r["points"] < ref["points"]
        crit = json.loads(r["inputs"])["criterion"]
        reason = r["stop_reason"]
        if reason == "error_bound":
            assert ref["worst_error"] > crit["max_error"] or ref["verdict"] in ("diverged", "stop_hit")
        elif reason == "stop_hit":
            assert ref["stop_time"] == r["stop_time"]
        elif reason == "diverged":
            assert ref["verdict"] == "diverged" and ref["divergence_time"] == r["divergence_time"]
        else:
            assert ref["verdict"] != "tolerated" and r["recovered"] is False
        for j in range(1, 7):  # max |e| and peak |tau| of a prefix: never above the whole run's
            assert r[f"max_e_{j}"] <= ref[f"max_e_{j}"] and r[f"peak_tau_{j}"] <= ref[f"peak_tau_{j}"]
    return {"reasons": reasons, "prefixes": prefixes}


def _simulated_seconds(full, fast, slack: float) -> dict:
    """The simulated seconds of both paths (`pumaftc.campaign.limit`): before, every run whole
    from t = 0 to t_end; now, at most `slack` above the least its verdicts need."""
    before, now = campaign_limit.simulated_of(full), campaign_limit.simulated_of(fast)
    whole = [r for r in full.runs.to_pylist() if r["purpose"] != "check" and r["t_end"] is not None]
    assert before["made"] == pytest.approx(len(whole) * full.campaign.t_end, rel=1e-12)
    assert now["least"] <= now["made"] <= (1 + slack) * now["least"], now
    print(f"simulated seconds: before {before['made']:.0f}, now {now['made']:.0f}, least {now['least']:.0f}")
    return {"before": before["made"], "now": now["made"], "least": now["least"]}


@pytest.mark.parametrize("backend", ["fmu", "native"])
def test_the_envelope_stopped_and_shared_gives_todays_cells_bit_for_bit(built, tmp_path, backend):
    text = campaign_limit.reduced_envelope(backend)
    full = _run(tmp_path, "envelope", text, fast=False)
    fast = _run(tmp_path, "envelope", text, fast=True)
    a, b = full.cells.to_pylist(), fast.cells.to_pylist()
    assert len(a) == len(b) == 40
    for x, y in zip(a, b, strict=True):  # every cell: status, critical value, intervals, runs
        assert x == y, (x, y)
    assert {c["status"] for c in a} >= {"boundary", "fails_at_start", "not_applicable"}
    seen = _compare_runs(full, fast)
    # The FMU backend computes a prefix about once per worker process and key (its state is
    # shipped to later waves); the native loop once per batch and key.
    sim = _simulated_seconds(full, fast, slack=0.02 if backend == "fmu" else 0.1)
    assert sim["before"] / sim["now"] > 2.5  # a quarter shared, most runs of a cell stopped soon after the onset
    # Under the paper's criterion a run breaks max |e| before it diverges or meets a stop.
    assert seen["reasons"] == {"error_bound", "not_recovered"}, seen
    # The FMU backend keeps prefixes between waves (serialized); the native loop within a batch.
    assert seen["prefixes"] >= ({"computed", "shared", "loaded"} if backend == "fmu" else {"computed", "shared"})
    assert fast.summary["check"]["mismatched"] == [] == full.summary["check"]["mismatched"]
    if backend == "fmu":  # the fmpy check ran from the prefix state too, and agreed
        assert fast.summary["check"]["from_prefix"] > 0
        assert fast.summary["check"]["worst"] <= 1e-9


@pytest.mark.parametrize("backend", ["fmu", "native"])
def test_monte_carlo_stopped_and_shared_gives_todays_pass_counts(built, tmp_path, backend):
    text = campaign_limit.reduced_monte_carlo(backend)
    full = _run(tmp_path, "monte_carlo", text, fast=False)
    fast = _run(tmp_path, "monte_carlo", text, fast=True)
    assert full.cells.to_pylist() == fast.cells.to_pylist()  # runs, passed, probability, interval
    seen = _compare_runs(full, fast)
    sim = _simulated_seconds(full, fast, slack=0.0)
    assert sim["now"] == pytest.approx(sim["least"], rel=1e-12)  # nothing shared: every onset its own
    assert seen["reasons"] >= {"error_bound"}
    assert "partial" in campaign_data.schema({}).names
    assert fast.summary["check"]["mismatched"] == []


# Stuck actuators on joints 2-5 under two other criteria: a wide error bound (a joint meets
# its stop first) and a divergence threshold below it (divergence first).
REASONS_GRID = """
[campaign]
name = "reasons"
mode = "grid"
backend = "{backend}"
check_fraction = 0.0

[fixed]
"controller.preset" = "tuned"
"controller.mode" = "pid"
"plant.fault.kind" = "constant"
"plant.fault.mode" = "replace"

[axes]
"plant.fault.joint" = [2, 3, 4, 5]

[criterion]
max_error = {max_error}
divergence_error = {divergence_error}

[search]
range = [0.0, 20.0]
resolution = 20.0
"""


@pytest.mark.parametrize("backend", ["fmu", "native"])
def test_runs_stop_for_every_reason_with_the_full_runs_answers(built, tmp_path, backend):
    reasons = set()
    for n, (max_error, divergence_error) in enumerate(((3.0, 5.0), (2.0, 0.3))):
        text = REASONS_GRID.format(backend=backend, max_error=max_error, divergence_error=divergence_error)
        full = _run(tmp_path / str(n), "reasons", text, fast=False)
        fast = _run(tmp_path / str(n), "reasons", text, fast=True)
        assert full.cells.to_pylist() == fast.cells.to_pylist()
        reasons |= _compare_runs(full, fast)["reasons"]
    assert reasons == REASONS


def test_the_prefix_key_leaves_out_exactly_the_tunable_fault_parameters(built):
    from pumaftc import paths
    from pumaftc.campaign import file as campaign_file

    plant = campaign_file.read_parameters(paths.PLANT_FMU)
    tunable = {name for name, v in plant.items() if v.tunable}
    assert tunable == set(campaign_prefix.AFTER_ONSET)
    assert not plant[campaign_prefix.ONSET].tunable
    controller = campaign_file.read_parameters(paths.CONTROLLER_FMU)
    assert not any(v.tunable for v in controller.values())


def test_a_prefix_computed_by_one_fault_shape_serves_another(built):
    """The runs of a prefix key differ in every fault parameter: a loss fault (its amplitude a
    fraction ≤ 1) computes the prefix, a 25 N·m lock-in goes on from it. The tunable values
    reach the plant together (at the next step), so no mix of the two is ever refused."""
    from pumaftc import paths
    from pumaftc.masters import rust

    faults = [["fault.kind=loss", "fault.amplitude=0.5"], ["fault.kind=constant", "fault.amplitude=25.0"]]
    tune_all = ["fault.joint=2", "fault.mode=add", "fault.omega=0.3", "fault.decay=0.5", "fault.t_off=2.5"]

    def spec(i, f, prefix):
        s = {"id": str(i), "plant": f, "controller": ["mode=hybrid", "preset=tuned"], "t_end": 6.0, "step": 1e-3}
        if prefix:
            s["prefix"] = {"key": "k", "t_on": 1.5, "tune": sorted(f + tune_all), "export": False}
        return s

    kw = {"plant": paths.PLANT_FMU, "controller": paths.CONTROLLER_FMU}
    whole = rust.run_batch(paths.COSIM, [spec(i, f, False) for i, f in enumerate(faults)], **kw)
    shared = rust.run_batch(paths.COSIM, [spec(i, f, True) for i, f in enumerate(faults)], **kw)
    assert [r["prefix"] for r in shared] == ["computed", "shared"]
    for a, b in zip(whole, shared, strict=True):
        assert a["status"] == b["status"] == "ok", (a["message"], b["message"])
        assert a["metrics"] == b["metrics"]
    # A refused set of values fails the run that sets them, clearly, and the next run is whole.
    bad = [
        spec(0, faults[1], True),
        spec(1, ["fault.kind=loss", "fault.amplitude=25.0"], True),
        spec(2, faults[0], True),
    ]
    out = rust.run_batch(paths.COSIM, bad, **kw)
    assert out[1]["status"] == "failed" and "refused" in out[1]["message"] and "fault.amplitude" in out[1]["message"]
    assert out[2]["status"] == "ok" and out[2]["metrics"] == whole[0]["metrics"]
