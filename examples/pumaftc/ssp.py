"""Packs examples/ssp/SystemStructure.ssd and the built FMUs into target/fmu/PumaSystem.ssp.

    python -m pumaftc.ssp [--out PATH]

The archive holds SystemStructure.ssd at its root, the FMUs under resources/, where the ssd's
Component sources point, and the parameter values as .ssv files the ssd's ParameterBindings
reference by source, all written from one table (`FAULT_CASE_1`): resources/fault_case_1.ssv,
one named set covering both components (names `plant.payload`, `controller.mode`, …; bound to
the system, for engines that apply one parameter set per run, fmpy's `simulate_ssp` among
them), and resources/fault_case_1.<component>.ssv, each component's part unprefixed (bound to
the component: what libcosim applies). `bash fmu/build.sh` runs this after building the FMUs.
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
# The paper's fault case 1 with the tuned PID: (component, variable, SSV type, value). Coded
# choices: fault.kind 2 = constant, mode 1 = pid, preset 2 = tuned.
SET_NAME = "fault_case_1"
FAULT_CASE_1 = (
    ("plant", "payload", "Real", "2.5"),
    ("plant", "fault.kind", "Integer", "2"),
    ("plant", "fault.joint", "Integer", "2"),
    ("plant", "fault.amplitude", "Real", "40"),
    ("plant", "fault.t_on", "Real", "1.5"),
    ("plant", "fault.t_off", "Real", "2.5"),
    ("controller", "mode", "Integer", "1"),
    ("controller", "preset", "Integer", "2"),
)


def ssv(rows, prefixed: bool) -> str:
    """An SSV 1.0 parameter set of `rows`, names prefixed by their component or not."""
    body = "".join(
        f'    <ssv:Parameter name="{c + "." if prefixed else ""}{n}"><ssv:{t} value="{v}"/></ssv:Parameter>\n'
        for c, n, t, v in rows
    )
    return (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        '<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" '
        f'version="1.0" name="{SET_NAME}">\n  <ssv:Parameters>\n{body}  </ssv:Parameters>\n</ssv:ParameterSet>\n'
    )


def parameter_files() -> dict:
    """resources/… name -> text of every .ssv of the archive."""
    files = {f"resources/{SET_NAME}.ssv": ssv(FAULT_CASE_1, True)}
    for comp in ("plant", "controller"):
        files[f"resources/{SET_NAME}.{comp}.ssv"] = ssv([r for r in FAULT_CASE_1 if r[0] == comp], False)
    return files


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
        for name, text in parameter_files().items():
            z.writestr(name, text)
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
