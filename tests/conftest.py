"""Shared pytest fixtures: one build of the FMUs per session, the FMUs loaded through ctypes,
the sidecar."""

from __future__ import annotations

import importlib.util

import pytest

from pumaftc import paths
from tests.support import fmi_raw
from tests.support.build import CONTROLLER_FMU, PLANT_FMU, build_fmus, cargo_build


@pytest.fixture(scope="session")
def fmus():
    """Builds target/fmu/*.fmu and the master `puma-cosim` (the run metrics of the study and
    the campaign), a no-op when up to date, and returns the FMUs' paths."""
    build_fmus()
    cargo_build("puma-cosim")
    return PLANT_FMU, CONTROLLER_FMU


@pytest.fixture(scope="session")
def plant_fmu(fmus):
    return fmi_raw.Fmu(fmus[0])


@pytest.fixture(scope="session")
def controller_fmu(fmus):
    return fmi_raw.Fmu(fmus[1])


@pytest.fixture(scope="session")
def logger_bin():
    """Builds the Rerun sidecar `target/release/puma-logger` (a no-op when up to date)."""
    cargo_build("puma-logger")
    return paths.LOGGER


@pytest.fixture(scope="session")
def foreign_fmus(fmus, tmp_path_factory):
    """The foreign controller FMUs of examples/foreign/ (PidDeg, PdGravity: FMI 2.0; PidDeg3:
    the same law as PidDeg in FMI 3.0), compiled with gcc against fmpy's FMI 2.0 and 3.0
    headers by examples/foreign/build.py, by model name."""
    spec = importlib.util.spec_from_file_location("foreign_build", paths.EXAMPLES / "foreign" / "build.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    out = tmp_path_factory.mktemp("foreign")
    return {m: mod.build(m, out) for m in ("PidDeg", "PdGravity", "PidDeg3")}
