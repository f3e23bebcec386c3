"""Shared fixtures: the analysis package on sys.path and small synthetic archives."""
import os
import sys

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
ANALYSIS = os.path.dirname(HERE)
sys.path.insert(0, ANALYSIS)

from sphero_analysis import synthetic  # noqa: E402


@pytest.fixture(scope="session")
def demo_path(tmp_path_factory):
    """A complete synthetic archive (alphas 0 and 4, two seeds, five rates, all quantities)."""
    path = str(tmp_path_factory.mktemp("demo") / "demo.h5")
    synthetic.demo_archive(path, alphas=(0.0, 4.0), seeds=(1, 2), rng=np.random.default_rng(7))
    return path


def binomial_ok(hits, n, p=0.6827, z=3.0):
    """|hits/n - p| within z binomial standard deviations (the coverage tests' bound)."""
    return abs(hits / n - p) <= z * np.sqrt(p * (1 - p) / n)
