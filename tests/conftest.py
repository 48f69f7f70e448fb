"""Shared test set-up: the repository root on sys.path, Qt offscreen, reference data paths."""
import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")


def _find_reference() -> Path:
    env = os.environ.get("MBMAP_REFERENCE")
    candidates = [Path(env)] if env else []
    candidates += [ROOT.parent / "shared" / "reference", ROOT / ".." / ".." / "shared" / "reference"]
    for c in candidates:
        if (c / "puma560_reference.json").exists():
            return c.resolve()
    return candidates[0] if candidates else ROOT


REFERENCE = _find_reference()


@pytest.fixture(scope="session")
def reference_dir() -> Path:
    if not (REFERENCE / "puma560_reference.json").exists():
        pytest.fail(f"reference data not found (looked in {REFERENCE}); set MBMAP_REFERENCE")
    return REFERENCE
