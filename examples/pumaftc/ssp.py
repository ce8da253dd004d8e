"""Packs examples/ssp/SystemStructure.ssd and the built FMUs into target/fmu/PumaSystem.ssp.

    python -m pumaftc.ssp [--out PATH]

The archive holds SystemStructure.ssd at its root and the FMUs under resources/, where the
ssd's Component sources point. `bash fmu/build.sh` runs this after building the FMUs.
"""

from __future__ import annotations

import argparse
import pathlib
import sys
import zipfile

from . import paths

SSD = paths.SSD
FMU_DIR = paths.FMU_DIR
FMUS = ("PumaPlant.fmu", "PumaController.fmu")
DEFAULT_SSP = paths.SSP


def build(out: pathlib.Path = DEFAULT_SSP) -> pathlib.Path:
    """Writes the .ssp and returns its path; FileNotFoundError if an FMU is not built."""
    missing = [str(FMU_DIR / f) for f in FMUS if not (FMU_DIR / f).exists()]
    if missing:
        raise FileNotFoundError(f"missing {', '.join(missing)}: run bash fmu/build.sh")
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(".ssp.tmp")  # write then rename: a reader never sees half an archive
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        z.write(SSD, "SystemStructure.ssd")
        for f in FMUS:
            z.write(FMU_DIR / f, f"resources/{f}")
    tmp.replace(out)
    return out


def main(argv=None) -> int:
    """The command line: packs the .ssp; 1 if an FMU is not built."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=pathlib.Path, default=DEFAULT_SSP)
    args = ap.parse_args(argv)
    try:
        print(f"wrote {build(args.out)}")
    except FileNotFoundError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
