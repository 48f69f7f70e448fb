"""Shared test set-up: Qt offscreen and the reference data (tests/data/, see its README).

The tests import MBMAP as installed (`import mbmap...`); nothing here touches sys.path.
"""
import os
from pathlib import Path

import pytest

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

DATA = Path(__file__).resolve().parent / "data"


@pytest.fixture(scope="session")
def reference_dir() -> Path:
    """tests/data/: figures computed independently of MBMAP (Pinocchio, published parameters)."""
    return DATA
