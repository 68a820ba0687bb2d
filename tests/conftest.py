"""Shared fixtures."""

from __future__ import annotations

import pytest

import gpm


@pytest.fixture(scope="session")
def robot() -> gpm.Robot:
    """The paper's GPM2002 (read-only: do not mutate its params or modes)."""
    return gpm.Robot()
