"""Sizing figures stored with a result equal the engine's figures of the same arrays, and
`mbmap info` shows them."""
import h5py
import numpy as np

from mbmap.engine.sizing import sizing_figures
from mbmap.projects import h5sizing
from mbmap.projects.cli import main
from mbmap.projects.h5file import read_result


def test_stored_figures_match_the_result(tmp_path, capsys):
    path = tmp_path / "arm.h5"
    assert main(["new", str(path), "--modules", "2 8 5", "--run", "-q"]) == 0
    result = read_result(str(path), "default")
    expected = sizing_figures(result)
    with h5py.File(path, "r") as f:
        stored = h5sizing.read(f["results"]["default"])
        assert f["results"]["default"]["sizing"]["peak_effort"].attrs["unit"] == "joint effort"
    for key in h5sizing.FIGURES:
        assert np.allclose(stored[key], expected[key], rtol=1e-12), key
        if key.startswith("peak"):
            assert np.allclose(stored[key + "_time"], expected[key + "_time"]), key
    assert main(["info", str(path)]) == 0
    out = capsys.readouterr().out
    assert "2_seven_bar/A: peak" in out and "largest pin force" in out
