#!/usr/bin/env python3
"""Times the `puma` core against native C++ Pinocchio on the same arm, in one run.

    python fmu/puma/benches/compare_pinocchio.py [--no-build]

Builds ../shared/bench/bench.cpp against the pip `pin` package (headers under
site-packages/cmeel.prefix, -O3 -march=native, as the file's authors built it) into
target/pinbench/, runs it, runs `cargo bench -p puma --bench core -- --output-format
bencher` (our default, portable build: no target-cpu flags), and prints our median time over
Pinocchio's for rnea/rnea, forward_dynamics/aba, mass_matrix/crba and
linearize/computeRNEADerivatives. Exits 1 if any ratio exceeds 1.0. Also times
scipy.signal.place_poles (method "YT", its defaults) on the same (A, B) and poles as our
`place_poles` bench (Pinocchio's linearization at the §5.3 point, 2.5 kg, the tuned poles)
and prints our median over scipy's (for the record; no aim).
"""

from __future__ import annotations

import argparse
import pathlib
import re
import subprocess
import sys
import sysconfig

ROOT = pathlib.Path(__file__).resolve().parents[3]
BENCH_CPP = ROOT.parent / "shared" / "bench" / "bench.cpp"
PAIRS = [
    ("rnea", "rnea"),
    ("forward_dynamics", "aba"),
    ("mass_matrix", "crba (upper triangle)"),
    ("linearize", "computeRNEADerivatives"),
]


def build_pinocchio(out: pathlib.Path) -> None:
    prefix = pathlib.Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix"
    if not (prefix / "include" / "pinocchio").is_dir():
        sys.exit(f"Pinocchio headers not found under {prefix}: pip install pin==4.1.0 cmeel-eigen")
    out.parent.mkdir(parents=True, exist_ok=True)
    cmd = [
        "g++",
        "-O3",
        "-march=native",
        "-DNDEBUG",
        "-std=c++17",
        "-DBOOST_MPL_LIMIT_LIST_SIZE=30",
        "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30",
        "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS",
        "-DBOOST_FUSION_INVOKE_MAX_ARITY=12",
        f"-I{prefix / 'include'}",
        f"-I{prefix / 'include' / 'eigen3'}",
        f"-I{BENCH_CPP.parent}",
        str(BENCH_CPP),
        "-o",
        str(out),
    ]
    print("building the Pinocchio benchmark (about 3 min) ...", flush=True)
    subprocess.run(cmd, check=True, stderr=subprocess.DEVNULL)


def pinocchio_times(exe: pathlib.Path) -> dict[str, float]:
    text = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout
    times = {}
    for line in text.splitlines():
        m = re.match(r"(.+?)\s+median\s+([\d.]+) us", line)
        if m:
            times[m.group(1).strip()] = float(m.group(2)) * 1000.0
    return times


def puma_times() -> dict[str, float]:
    text = subprocess.run(
        ["cargo", "bench", "-p", "puma", "--bench", "core", "--", "--output-format", "bencher"],
        cwd=ROOT,
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    times = {}
    for line in text.splitlines():
        m = re.match(r"test (\S+) \.\.\. bench:\s+([\d,]+) ns/iter", line)
        if m:
            times[m.group(1)] = float(m.group(2).replace(",", ""))
    return times


# The scipy side of the place_poles timing runs in a child interpreter started in the
# checkout's root, where the reference generators import as the package tests.reference.
SCIPY_PLACE_POLES = """
import statistics, sys, time, warnings

import scipy.signal

from tests.reference import make_core_reference as core, placement_reference, puma_pin

A, B = core.linear_ab(puma_pin.pin_model(2.5), core.DESIGN_Q, core.DESIGN_QD, core.DESIGN_QDD)
poles = placement_reference.from_pairs(placement_reference.TUNED)
times = []
for _ in range(int(sys.argv[1])):
    t = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        scipy.signal.place_poles(A, B, poles)
    times.append(time.perf_counter() - t)
print(statistics.median(times) * 1e9)
"""


def scipy_place_poles_ns(repeats: int = 5) -> float:
    """Median time of scipy.signal.place_poles(A, B, tuned poles) in ns."""
    run = subprocess.run(
        [sys.executable, "-c", SCIPY_PLACE_POLES, str(repeats)], cwd=ROOT, check=True, capture_output=True, text=True
    )
    return float(run.stdout.split()[-1])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--no-build", action="store_true", help="reuse target/pinbench/bench")
    args = ap.parse_args()
    exe = ROOT / "target" / "pinbench" / "bench"
    if not args.no_build or not exe.exists():
        if not exe.exists() or exe.stat().st_mtime < BENCH_CPP.stat().st_mtime:
            build_pinocchio(exe)
    pin = pinocchio_times(exe)
    ours = puma_times()
    print(f"\n{'puma':<18}{'ns':>8}   {'Pinocchio':<24}{'ns':>8}   ratio")
    worst = 0.0
    for mine, theirs in PAIRS:
        ratio = ours[mine] / pin[theirs]
        worst = max(worst, ratio)
        print(f"{mine:<18}{ours[mine]:>8.0f}   {theirs:<24}{pin[theirs]:>8.0f}   {ratio:5.2f}")
    scipy_place = scipy_place_poles_ns()
    if "place_poles" in ours:
        print(
            f"{'place_poles':<18}{ours['place_poles']:>8.0f}   {'scipy place_poles (YT)':<24}{scipy_place:>8.0f}   "
            f"{ours['place_poles'] / scipy_place:5.2f}"
        )
    if "rk4_step" in ours:
        print(f"{'rk4_step':<18}{ours['rk4_step']:>8.0f}")
    print(f"\nworst ratio {worst:.2f} ({'OK' if worst <= 1.0 else 'SLOWER THAN PINOCCHIO'}; aim 0.5)")
    return 0 if worst <= 1.0 else 1


if __name__ == "__main__":
    sys.exit(main())
