"""The checkout and its builds as the tests see them."""

from __future__ import annotations

import os
import shlex
import subprocess

from pumaftc import paths

ROOT = paths.ROOT
PLANT_FMU = paths.PLANT_FMU
CONTROLLER_FMU = paths.CONTROLLER_FMU
# The FMI 3.0 twins of the two archives (fmu/build.sh packs them beside the FMI 2.0 ones).
FMI3_DIR = paths.FMU_DIR / "fmi3"
FMI3_PLANT_FMU = FMI3_DIR / "PumaPlant.fmu"
FMI3_CONTROLLER_FMU = FMI3_DIR / "PumaController.fmu"
# The cargo selection of tests/run_all.sh's one build (also for fmu/build.sh when the tests
# start it): a narrower one would resolve other dependency features and rebuild them.
os.environ.setdefault("PUMA_CARGO_SELECTION", "--workspace --all-targets")


def cargo_build(*packages: str) -> None:
    """Builds what the tests need (`packages`) with the one selection of the test run, which
    holds them. Nothing when tests/run_all.sh has built (PUMA_BUILT=1): clippy may hold the
    build directory meanwhile."""
    assert packages
    if os.environ.get("PUMA_BUILT") == "1":
        return
    subprocess.run(
        ["cargo", "build", "--release", "--quiet", *shlex.split(os.environ["PUMA_CARGO_SELECTION"])],
        check=True,
        cwd=ROOT,
    )


def build_fmus() -> None:
    """target/fmu/*.fmu (fmu/build.sh: a no-op when up to date)."""
    subprocess.run(["bash", str(ROOT / "fmu" / "build.sh")], check=True, cwd=ROOT)
