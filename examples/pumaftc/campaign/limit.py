"""The campaign at its limit, measured in one run on this machine: each campaign file once the
way it ran before (every run whole from t = 0: `--full-runs --no-prefix`) and once the way it
runs now (runs stop at their verdict, the stretch before the fault's onset shared), checked
to give the same cells, with

- the wall time of each and their ratio (the whole campaign: search, fmpy check, dataset;
  no recordings, no report) and, apart, the fmpy check's share;
- the simulated seconds: what each simulates (every run's stretch; a shared prefix counted
  where it was computed), per verdict, and the limit — the least a verdict needs: a failing
  run up to the point that decides it, a passing one to t_end, the stretch before the onset
  once per prefix key;
- runs per second per core, and where the time goes (inside the Rust master's runs, the
  rest: processes, FMU loading, Python, Parquet).

    python -m pumaftc.campaign.limit [examples/campaigns/envelope.toml ...] [--workers 2]
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import subprocess
import sys
import tempfile
import time

from pumaftc import campaign, paths
from pumaftc.campaign import prefix as campaign_prefix

FILES = [paths.ROOT / "examples" / "campaigns" / n for n in ("envelope.toml", "monte_carlo.toml")]


def simulated(rows: list[dict], step: float, default_t_on: float) -> dict:
    """Simulated seconds of a campaign's runs: as made (a run from its prefix counts from the
    prefix's end, the prefix where it was computed) and the least its verdicts need."""
    made, least, keys = 0.0, 0.0, set()
    for r in rows:
        if r["t_end"] is None:  # refused at initialization: nothing simulated, no verdict to need
            continue
        end = r["t_end"]  # the last point reached
        t_on = float(json.loads(r["inputs"])["plant"].get(campaign_prefix.ONSET, default_t_on))
        # The prefix ends at the last point before t_on (fmu/cosim/src/prefix.rs).
        t_k = max(0.0, (round(t_on / step + 0.5) - 1) * step) if r.get("prefix") else 0.0
        shared = r.get("prefix") in ("shared", "loaded", "computed")
        made += end - t_k if shared else end
        if r.get("prefix") == "computed":
            made += t_k
        key = json.loads(r["inputs"])
        key["plant"] = {k: v for k, v in key["plant"].items() if k not in campaign_prefix.AFTER_ONSET}
        key["plant"].setdefault(campaign_prefix.ONSET, t_on)
        key.pop("stop_at_verdict", None)
        key = json.dumps(key, sort_keys=True)
        needed = r["stopped_at"] if r["stopped_at"] is not None else end
        before = min(t_on, needed)
        least += needed - before
        if key not in keys:
            keys.add(key)
            least += before
    return {"made": made, "least": least, "prefix_keys": len(keys)}


def _one(file: pathlib.Path, out: pathlib.Path, workers: int, fast: bool) -> dict:
    t0 = time.perf_counter()
    r = campaign.run(
        file,
        out=out,
        workers=workers,
        recordings=False,
        report=False,
        full_runs=not fast,
        shared_prefix=fast,
    )
    wall = time.perf_counter() - t0
    rows = [x for x in r.runs.to_pylist() if x["purpose"] != "check"]
    return {
        "result": r,
        "wall": wall,
        "check_wall": r.summary["check_wall_s"],
        "runs": len(rows),
        "inside": sum(x["wall_s"] or 0.0 for x in rows),
        "sim": simulated(rows, r.campaign.step, r.campaign.parameters["plant"][campaign_prefix.ONSET].start),
        "partial": sum(bool(x["partial"]) for x in rows),
        "shared": sum(x["prefix"] in ("shared", "loaded") for x in rows),
    }


def main(argv=None) -> int:
    """The command line: measures and prints the figures."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("files", nargs="*", default=[str(f) for f in FILES])
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    args = ap.parse_args(argv)
    load = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    print(f"{args.workers} workers; machine: {load}")
    with tempfile.TemporaryDirectory() as tmp:
        for f in map(pathlib.Path, args.files):
            before = _one(f, pathlib.Path(tmp) / "before", args.workers, fast=False)
            after = _one(f, pathlib.Path(tmp) / "after", args.workers, fast=True)
            same = before["result"].cells.to_pylist() == after["result"].cells.to_pylist()
            print(f"\n{f.name}: {after['runs']} runs, cells identical: {same}")
            for name, m in (("before (--full-runs --no-prefix)", before), ("after", after)):
                sim = m["sim"]
                print(
                    f"  {name}: {m['wall']:.1f} s wall (fmpy check {m['check_wall']:.1f} s), "
                    f"{m['runs'] / m['wall'] / args.workers:.1f} runs/s/core; simulated {sim['made']:.0f} s, "
                    f"{sim['made'] / m['runs']:.2f} s per verdict; runs inside the master {m['inside']:.1f} s "
                    f"({100 * m['inside'] / (m['wall'] * args.workers):.0f} % of the cores' time); "
                    f"{m['partial']} stopped at the verdict, {m['shared']} from a shared prefix"
                )
            least = after["sim"]["least"]
            print(
                f"  speed-up {before['wall'] / after['wall']:.2f} x wall "
                f"({(before['wall'] - before['check_wall']) / (after['wall'] - after['check_wall']):.2f} x without "
                f"the fmpy check); simulated {before['sim']['made'] / after['sim']['made']:.2f} x less; the limit: "
                f"the verdicts need at least {least:.0f} s ({least / after['runs']:.2f} s per verdict, "
                f"{after['sim']['prefix_keys']} prefix keys), the campaign simulates {after['sim']['made']:.0f} s "
                f"({after['sim']['made'] / least:.2f} x the limit; before {before['sim']['made'] / least:.1f} x)"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
