#!/usr/bin/env python3
"""Measures the study's wall time with 1 and with all worker processes, in one run, and
prints the parallel efficiency (speed-up / workers):

    python examples/study_speed.py [--scenarios examples/scenarios/05_fault_cases.toml]
"""
from __future__ import annotations

import argparse
import os
import pathlib
import sys
import tempfile
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import study  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenarios", default=str(study.SCENARIOS / "05_fault_cases.toml"))
    ap.add_argument("--workers", type=int, default=os.cpu_count() or 1)
    args = ap.parse_args()
    scenarios = study.load_study(pathlib.Path(args.scenarios)).scenarios
    times = {}
    for workers in (1, args.workers):
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            study.run_all(scenarios, pathlib.Path(tmp), workers, None, None, progress=False)
            times[workers] = time.perf_counter() - t0
    speedup = times[1] / times[args.workers]
    print(f"{len(scenarios)} scenarios: 1 worker {times[1]:.1f} s, {args.workers} workers {times[args.workers]:.1f} s; "
          f"speed-up {speedup:.2f}, parallel efficiency {100 * speedup / args.workers:.0f}% (aim >= 90%)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
