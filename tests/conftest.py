"""Shared fixtures: the repository root and the paper's setting."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


@pytest.fixture
def paper_phi() -> np.ndarray:
    a = math.pi / 6
    return np.array([a, -a, -a, 0, 0, a, a, 0, 0])


@pytest.fixture
def paper_head() -> np.ndarray:
    return np.array([0.0, 0.0, math.pi])


def installed_program(name: str) -> str:
    """Path of a program that `pip install .` installs (next to the interpreter, or on PATH)."""
    import shutil
    import sys

    here = Path(sys.executable).parent / name
    if here.exists():
        return str(here)
    found = shutil.which(name)
    if not found:
        raise RuntimeError(f"{name} is not installed (pip install . puts it next to python)")
    return found
