"""A campaign from Python: runs a campaign file (default the paper's envelope, several
thousand runs; any file of examples/campaigns/ or your own) and prints the critical fault of
every cell, from the table `campaign.run` returns:

    .venv/bin/python examples/envelope_table.py [examples/campaigns/envelope.toml] [--workers 2]
"""

import argparse

from pumaftc import campaign, paths

ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
ap.add_argument("file", nargs="?", default=str(paths.CAMPAIGNS / "envelope.toml"))
ap.add_argument("--workers", type=int, default=None)
ap.add_argument("--out", default=None, help="parent of the campaign's folder (default out/campaign)")
args = ap.parse_args()

result = campaign.run(args.file, workers=args.workers, out=args.out, recordings=False, progress=True)
for cell in result.cells.to_pylist():  # or result.cells.to_pandas() where pandas is installed
    value = "n/a" if cell["critical"] is None else f"{cell['critical']:g}"
    print(f"{cell['cell']:<60} {cell['status']:<15} critical {value}")
print(f"{len(result.runs)} runs in the dataset {result.folder / 'dataset'}; report: {result.report}")
