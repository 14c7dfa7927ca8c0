"""Shared fixtures: seeded generators only (tests never use unseeded randomness)."""

import numpy as np
import pytest


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261212)
