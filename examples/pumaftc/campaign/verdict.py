"""Stop at the verdict: a run whose failure is decided stops at that point (`puma-cosim batch`
with `stop_at_verdict`; the rule is `puma::metrics::Accumulator::decided`).

Decided means a condition no later point can undo: max |e| above `max_error`, a position
stop touched while `forbid_stops`, divergence, or — only once its deadline has passed — the
faulty joint still above `recovery_error` more than `recovery_time` after the window. A run
that passes is only decided at its last point, so it always runs whole, and whether a run
passes (`tolerated`) is the same as in a full run: the envelope's critical values and the
Monte Carlo pass counts do not change (tested cell by cell).

The dataset row of a stopped run has `stopped_at` (the last point's time), `stop_reason`
(the failure it stopped at), and `partial` = true: its metrics are those of the points up to
there, and its `verdict` is the one those points give (a full run may name a reason of
higher rank that comes later, e.g. divergence after the error bound). `[campaign] full_runs
= true` (or `--full-runs`) runs every run to t_end, for plots and studies of whole runs.
"""

from __future__ import annotations

import pyarrow as pa

# The dataset's columns of this module, after the metrics.
FIELDS = [
    ("stopped_at", pa.float64()),
    ("stop_reason", pa.string()),
    ("partial", pa.bool_()),
    ("prefix", pa.string()),  # how the run used its shared prefix: computed/shared/loaded/whole
    # An fmpy check from the serialized prefix: its largest metric difference to the whole run.
    ("prefix_difference", pa.float64()),
]


def columns(result: dict) -> dict:
    """A runner result's stop and prefix columns."""
    stopped = result.get("stopped_at")
    return {
        "stopped_at": None if stopped is None else float(stopped),
        "stop_reason": result.get("stop_reason"),
        "partial": stopped is not None if result.get("metrics") else None,
        "prefix": result.get("prefix"),
        "prefix_difference": result.get("prefix_difference"),
    }
