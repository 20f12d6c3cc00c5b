"""Shared seeded fixtures."""

import numpy as np
import pytest

import goalassist as ga


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


@pytest.fixture(scope="session")
def default_subject():
    return ga.Subject()
