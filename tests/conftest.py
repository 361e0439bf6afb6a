"""Shared fixtures: domains and seeded generators."""

from __future__ import annotations

import numpy as np
import pytest

from dm_core.domain import load_domain


@pytest.fixture(scope="session")
def towninfo():
    return load_domain("towninfo")


@pytest.fixture(scope="session")
def camrest():
    return load_domain("camrestaurants")


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
