"""Shared pytest setup: import paths and one build of the FMUs per session."""
from __future__ import annotations

import os
import pathlib
import shlex
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
for sub in ("tests", "tests/reference", "examples"):
    sys.path.insert(0, str(ROOT / sub))

PLANT_FMU = ROOT / "target" / "fmu" / "PumaPlant.fmu"
CONTROLLER_FMU = ROOT / "target" / "fmu" / "PumaController.fmu"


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
    subprocess.run(["cargo", "build", "--release", "--quiet", *shlex.split(os.environ["PUMA_CARGO_SELECTION"])],
                   check=True, cwd=ROOT)


@pytest.fixture(scope="session")
def fmus():
    """Builds target/fmu/*.fmu and the master `puma-cosim` (the run metrics of the study and
    the campaign), a no-op when up to date, and returns the FMUs' paths."""
    subprocess.run(["bash", str(ROOT / "fmu" / "build.sh")], check=True, cwd=ROOT)
    cargo_build("puma-cosim")
    return PLANT_FMU, CONTROLLER_FMU


@pytest.fixture(scope="session")
def plant_fmu(fmus):
    import fmi_raw
    return fmi_raw.Fmu(fmus[0])


@pytest.fixture(scope="session")
def controller_fmu(fmus):
    import fmi_raw
    return fmi_raw.Fmu(fmus[1])


@pytest.fixture(scope="session")
def logger_bin():
    """Builds the Rerun sidecar `target/release/puma-logger` (a no-op when up to date)."""
    cargo_build("puma-logger")
    return ROOT / "target" / "release" / "puma-logger"
