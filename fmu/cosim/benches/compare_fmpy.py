#!/usr/bin/env python3
"""The whole paper run (fault case 1, tuned PID, 6 s at 1 ms) through the Rust master and
through fmpy, with and without telemetry, in one run:

    python fmu/cosim/benches/compare_fmpy.py [--repeat 5]

Builds the sidecar, runs `cargo bench -p puma-cosim --bench cosim -- run/ --output-format
bencher` (the Rust master on the two FMU archives, without telemetry, with telemetry into a
receiver that only decodes, and into the `puma-logger` sidecar recording an .rrd; and the
same scenario natively in-process; then telemetry's cost measured in interleaved pairs of
runs, which this noisy VM needs for a ratio of a few per cent), then times
`pumaftc.masters.cosim.simulate` (fmpy, every output recorded, FMU extraction included) on the
same scenario and prints the medians and their ratios. Needs the FMUs (`bash fmu/build.sh`).
"""

from __future__ import annotations

import argparse
import re
import statistics
import subprocess
import sys
import time

from pumaftc import paths
from pumaftc.masters import cosim as fmpy_master

ROOT = paths.ROOT

PLANT = {"fault.kind": "constant", "fault.joint": 2}
CONTROLLER = {"preset": "tuned", "mode": "pid"}  # the benchmark's fault_case_1()


PAIRED = re.compile(
    r"summary \((\d+) interleaved pairs\): Rust master ([\d.]+) ms without telemetry, ([\d.]+) ms "
    r"into a receiver that only decodes; telemetry cost \(median of the pairs' ratios\) ([+-][\d.]+) % "
    r"\(quartiles ([+-][\d.]+) % … ([+-][\d.]+) %\)"
)


def rust_times() -> tuple[dict[str, float], re.Match]:
    subprocess.run(["cargo", "build", "--release", "--quiet", "-p", "puma-logger"], cwd=ROOT, check=True)
    text = subprocess.run(
        ["cargo", "bench", "-p", "puma-cosim", "--bench", "cosim", "--", "run/", "--output-format", "bencher"],
        cwd=ROOT,
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    out = {}
    for line in text.splitlines():
        m = re.match(r"test (\S+) \.\.\. bench:\s+([\d,]+) ns/iter", line)
        if m:
            out[m.group(1)] = float(m.group(2).replace(",", "")) * 1e-9
    paired = PAIRED.search(text)
    if paired is None:
        sys.exit("the cosim benchmark printed no paired summary:\n" + text)
    return out, paired


def fmpy_time(repeat: int) -> tuple[float, fmpy_master.Result]:
    times, result = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = fmpy_master.simulate(PLANT, CONTROLLER, t_end=6.0, step=1e-3)
        times.append(time.perf_counter() - t0)
    return statistics.median(times), result


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    rust, paired = rust_times()
    fmpy, result = fmpy_time(args.repeat)
    if result.status != "ok":
        print(f"the fmpy run did not finish: {result.status} {result.message}", file=sys.stderr)
        return 1
    master, native = rust["run/fmu_master_paper_fault1_6s"], rust["run/native_paper_fault1_6s"]
    print(
        f"paper run, 6000 steps: native loop {1e3 * native:.1f} ms, Rust master on the FMUs {1e3 * master:.1f} ms "
        f"({master / native:.2f}x native), fmpy {1e3 * fmpy:.0f} ms ({fmpy / master:.0f}x the Rust master)"
    )
    discard, sidecar = rust["run/fmu_master_telemetry_discard"], rust["run/fmu_master_telemetry_sidecar"]
    print(
        f"Rust master with telemetry (criterion): {1e3 * discard:.1f} ms into a receiver that only decodes "
        f"({100 * (discard / master - 1):+.0f} %), {1e3 * sidecar:.1f} ms into the sidecar recording "
        f"({sidecar / master:.2f}x)"
    )
    rounds, off, on, cost, q1, q3 = paired.groups()
    print(
        f"telemetry's cost to the Rust master, {rounds} interleaved pairs: {off} ms off, {on} ms into the "
        f"decode-only receiver, {cost} % by the median of the pairs' ratios (quartiles {q1} … {q3} %; aim <= +10 %)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
