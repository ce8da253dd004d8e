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


def cargo_build(*packages: str) -> None:
    """`cargo build --release -p PACKAGE …`, or, when tests/run_all.sh set
    PUMA_CARGO_SELECTION, the selection it built everything with (a narrower one would
    resolve other dependency features and rebuild them): a no-op when up to date."""
    selection = os.environ.get("PUMA_CARGO_SELECTION")
    args = shlex.split(selection) if selection else [a for p in packages for a in ("-p", p)]
    subprocess.run(["cargo", "build", "--release", "--quiet", *args], check=True, cwd=ROOT)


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
    cargo_build("puma-logger")
    return ROOT / "target" / "release" / "puma-logger"
