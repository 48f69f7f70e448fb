"""The example projects: the script rebuilds them, and the files in resources/examples load,
are small and hold current results."""
import importlib.util
from pathlib import Path

import pytest

from mbmap.module_library.catalog import EXAMPLES
from mbmap.projects import h5file

EXAMPLES_DIR = Path(__file__).resolve().parents[2] / "resources" / "examples"


def _script():
    spec = importlib.util.spec_from_file_location("make_examples", EXAMPLES_DIR / "make_examples.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_script_builds_every_example(tmp_path, capsys):
    assert _script().main(["--out", str(tmp_path), "--rate", "20"]) == 0
    for name in EXAMPLES:
        p = h5file.load_project(tmp_path / f"{name}.h5")
        assert list(p.trajectories) == ["default", "reach"]
        assert all(p.status(n) == "current" for n in p.trajectories)
        assert p.results["default"].n_samples == 41


@pytest.mark.parametrize("name", list(EXAMPLES))
def test_checked_in_examples(name):
    path = EXAMPLES_DIR / f"{name}.h5"
    if not path.exists():
        pytest.skip(f"{path} not built (python resources/examples/make_examples.py)")
    assert path.stat().st_size < 2e6
    p = h5file.load_project(path)
    stale = p.stale_results()
    assert not stale, (f"{path}: results {stale} are stale (the library changed): rebuild with "
                       "python resources/examples/make_examples.py")
    assert h5file.read_result(path, "default").n_samples == p.results["default"].n_samples
