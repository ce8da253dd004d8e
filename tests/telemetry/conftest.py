"""The telemetry tests' sidecar."""

import pytest


@pytest.fixture(scope="session")
def sidecar_bin(logger_bin):
    """The release sidecar (built by conftest's `logger_bin`)."""
    return logger_bin
