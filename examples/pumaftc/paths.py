"""Where the package finds what the checkout builds and holds: one place for every path.

The package runs from its checkout (`.ci/setup --python` installs it editable), so every
path is the checkout's: `ROOT` is the directory above examples/. The Rust builds go to
`$CARGO_TARGET_DIR` (relative to ROOT) or ROOT/target, as cargo and fmu-pack put them. On a
Dask worker these paths mean nothing: a task finds its files through `pool.local_path`.
"""

from __future__ import annotations

import os
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[2]
TARGET = ROOT / (os.environ.get("CARGO_TARGET_DIR") or "target")
FMU_DIR = TARGET / "fmu"
PLANT_FMU = FMU_DIR / "PumaPlant.fmu"
CONTROLLER_FMU = FMU_DIR / "PumaController.fmu"
SSP = FMU_DIR / "PumaSystem.ssp"
COSIM = TARGET / "release" / "puma-cosim"  # the Rust master and the run metrics
LOGGER = TARGET / "release" / "puma-logger"  # the Rerun sidecar
EXAMPLES = ROOT / "examples"
SCENARIOS = EXAMPLES / "scenarios"
CAMPAIGNS = EXAMPLES / "campaigns"
SSD = EXAMPLES / "ssp" / "SystemStructure.ssd"
MODEL_DESCRIPTIONS = ROOT / "modelDescription"
OUT = ROOT / "out"
VENV_BIN = ROOT / ".venv" / "bin"


class NotBuilt(FileNotFoundError):
    """A build the study or the campaign needs (the FMUs, the Rust master) is missing; the
    message says how to build it."""
