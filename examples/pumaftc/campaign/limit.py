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
    python -m pumaftc.campaign.limit --reduced    the reduced copies the tests check (20 s)

It exits with 1 when a file's cells differ between the two paths.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import re
import subprocess
import sys
import tempfile
import time

from pumaftc import campaign, paths
from pumaftc.campaign import prefix as campaign_prefix

CAMPAIGNS = paths.ROOT / "examples" / "campaigns"
FILES = [CAMPAIGNS / n for n in ("envelope.toml", "monte_carlo.toml")]


def _substitute(text: str, pairs) -> str:
    for pattern, value in pairs:
        text, n = re.subn(pattern, value, text)
        if n != 1:
            raise ValueError(f"{pattern!r} is not in the campaign file once (found {n} times)")
    return text


def reduced_envelope(backend: str = "fmu") -> str:
    """`envelope.toml` reduced for CI (two laws, joints 2 and 4, 2.5 kg: 40 cells; the same
    fault shapes, signs, criterion and time grid), on `backend`, with a 1 % fmpy check."""
    text = _substitute(
        (CAMPAIGNS / "envelope.toml").read_text(),
        (
            (r'"controller.mode" = \[.*\]', '"controller.mode" = ["pid", "pole_placement"]'),
            (r'"plant.fault.joint" = \[.*\]', '"plant.fault.joint" = [2, 4]'),
            (r'\n"0" = \{ "plant.payload" = 0.0.*\}', ""),  # the payload axis: 2.5 kg only
            (r'\n"4" = \{ "plant.payload" = 4.0.*\}', ""),
        ),
    )
    return text.replace('mode = "envelope"', f'mode = "envelope"\nbackend = "{backend}"\ncheck_fraction = 0.01')


def reduced_monte_carlo(backend: str = "fmu") -> str:
    """`monte_carlo.toml` reduced for CI (40 faults per law, PID and hybrid), on `backend`,
    with a 5 % fmpy check."""
    text = _substitute(
        (CAMPAIGNS / "monte_carlo.toml").read_text(),
        ((r"runs = \d+", "runs = 40"), (r'"controller.mode" = \[.*\]', '"controller.mode" = ["pid", "hybrid"]')),
    )
    return text.replace('mode = "monte_carlo"', f'mode = "monte_carlo"\nbackend = "{backend}"\ncheck_fraction = 0.05')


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


def simulated_of(result) -> dict:
    """`simulated` of a finished campaign (`pumaftc.campaign.run`'s result), its fmpy check
    left out."""
    rows = [x for x in result.runs.to_pylist() if x["purpose"] != "check"]
    t_on = result.campaign.parameters["plant"][campaign_prefix.ONSET].start
    return simulated(rows, result.campaign.step, t_on)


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
        "sim": simulated_of(r),
        "partial": sum(bool(x["partial"]) for x in rows),
        "shared": sum(x["prefix"] in ("shared", "loaded") for x in rows),
    }


def main(argv=None) -> int:
    """The command line: measures and prints the figures."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("files", nargs="*", default=[str(f) for f in FILES])
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--reduced", action="store_true", help="the reduced copies of both files (as the tests run them)")
    args = ap.parse_args(argv)
    load = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    print(f"{args.workers} workers; machine: {load}")
    differ = []
    with tempfile.TemporaryDirectory() as tmp:
        files = list(map(pathlib.Path, args.files))
        if args.reduced:
            files = [pathlib.Path(tmp) / "envelope_reduced.toml", pathlib.Path(tmp) / "monte_carlo_reduced.toml"]
            files[0].write_text(reduced_envelope())
            files[1].write_text(reduced_monte_carlo())
        for f in files:
            before = _one(f, pathlib.Path(tmp) / "before", args.workers, fast=False)
            after = _one(f, pathlib.Path(tmp) / "after", args.workers, fast=True)
            same = before["result"].cells.to_pylist() == after["result"].cells.to_pylist()
            print(f"\n{f.name}: {after['runs']} runs, cells identical: {same}")
            if not same:
                differ.append(f.name)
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
    if differ:
        print(f"the cells differ between the two paths: {', '.join(differ)}", file=sys.stderr)
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
