"""Shared fixtures of the Python package's tests."""

import numpy as np
import pytest


@pytest.fixture
def rng():
    return np.random.default_rng(20261221)


def sorted_dgm(d):
    """A diagram's rows in (birth, death) order: Ripser versions list intervals in different orders."""
    d = np.asarray(d, dtype=np.float64).reshape(-1, 2)
    return d[np.lexsort((d[:, 1], d[:, 0]))]
