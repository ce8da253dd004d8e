"""The campaign tests' build: the FMUs, the sidecar and the Rust master."""

import pytest

from tests.support.build import cargo_build


@pytest.fixture(scope="module")
def built(fmus, logger_bin):
    cargo_build("puma-cosim")
    return fmus
