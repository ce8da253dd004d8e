"""Shared pytest setup: import paths and one build of the FMUs per session."""
from __future__ import annotations

import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
for sub in ("tests", "tests/reference", "examples"):
    sys.path.insert(0, str(ROOT / sub))

PLANT_FMU = ROOT / "target" / "fmu" / "PumaPlant.fmu"
CONTROLLER_FMU = ROOT / "target" / "fmu" / "PumaController.fmu"


@pytest.fixture(scope="session")
def fmus():
    """Builds target/fmu/*.fmu (a no-op when up to date) and returns their paths."""
    subprocess.run(["bash", str(ROOT / "fmu" / "build.sh")], check=True, cwd=ROOT)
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
    subprocess.run(["cargo", "build", "--release", "-p", "puma-logger"], check=True, cwd=ROOT)
    return ROOT / "target" / "release" / "puma-logger"
