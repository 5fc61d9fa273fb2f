"""Shared fixtures: analytic meshes and the optional real CAD data beside the project."""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
SHARED = Path(os.environ.get("SWFG_SHARED", ROOT.parent / "shared"))


@pytest.fixture(scope="session")
def hexme_dir() -> Path:
    """../shared/datasets/hexme (the HexMe STEP parts); skips the test when absent."""
    d = SHARED / "datasets" / "hexme"
    if not any(d.glob("*.st*p")):
        pytest.skip(f"HexMe data not found at {d}")
    return d


@pytest.fixture(scope="session")
def rng():
    return np.random.default_rng(0)
