import os
import shutil
import subprocess

import numpy as np
import pytest

import skinspace


@pytest.fixture(scope="session")
def table():
    return skinspace.Table()


@pytest.fixture(scope="session")
def typical_tones():
    """1000 tones uniform in the warped axes over MODEL.md's typical-skin box (fixed seed)."""
    rng = np.random.default_rng(7)
    lo = np.array([0.005, 0.70, 0.001, 0.6, 50.0])
    hi = np.array([0.43, 0.78, 0.2, 0.9, 250.0])
    power = np.array([3, 1, 4, 1, 1])  # the default table's warps (cbrt, linear, quartic root, ...)
    u = rng.uniform(lo ** (1 / power), hi ** (1 / power), size=(1000, 5))
    return u ** power


@pytest.fixture()
def cli():
    path = os.environ.get("SKINSPACE_CLI") or shutil.which("skinspace")
    if not path:
        pytest.skip("the skinspace CLI is not known (set SKINSPACE_CLI)")
    return lambda *args: subprocess.run([path, *args], capture_output=True, text=True)
