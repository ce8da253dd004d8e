"""The study from Python: runs scenario files (default the paper's fault cases) and prints one
line per run from the table `study.run` returns:

    .venv/bin/python examples/study_table.py [examples/scenarios/05_fault_cases.toml ...] [--workers 2]
"""

import argparse

from pumaftc import paths, study

ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
ap.add_argument("files", nargs="*", default=[str(paths.SCENARIOS / "05_fault_cases.toml")])
ap.add_argument("--workers", type=int, default=None)
ap.add_argument("--out", default=str(paths.OUT / "study_table"))
args = ap.parse_args()

result = study.run(args.files, out=args.out, workers=args.workers, screenshots=False, progress=True)
table = result.table()
for row in table.to_pylist():  # or table.to_pandas() where pandas is installed
    worst = "–" if row.get("worst_error") is None else f"{row['worst_error']:.4f} rad"
    print(
        f"{row['study']}/{row['scenario']:<40} {row['status']:<9} worst |e| {worst}, "
        f"recovery {row.get('recovery_time')} s"
    )
print(f"{table.num_rows} runs; report: {result.report}")
