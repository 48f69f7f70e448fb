"""Design analyses stored in the project: reach map and payload capacity, kept across runs and
saves, reported stale when the robot changes."""
from dataclasses import replace

import h5py
import numpy as np

from mbmap.projects import analysis_store
from mbmap.projects.cli import main
from mbmap.projects.h5file import load_project, save_project


def test_analyses_are_stored_kept_and_go_stale(tmp_path, capsys):
    path = tmp_path / "arm.h5"
    assert main(["new", str(path), "--modules", "2 8 5", "-q"]) == 0
    assert main(["analyze", str(path), "--reach", "500", "--payload-limits",
                 "200,300,200,20,20,10"]) == 0
    with h5py.File(path, "r") as f:
        reach = f["analysis"]["reach_map"]
        assert reach["points"].shape == (500, 3) and reach["points"].attrs["unit"] == "m"
        mass = f["analysis"]["payload_capacity"].attrs["mass"]
    assert mass > 0
    assert main(["run", str(path), "-q"]) == 0                  # a run keeps the analyses
    analyses = analysis_store.read_analyses(path)
    assert set(analyses) == {"reach_map", "payload_capacity"}
    assert all(current for _, current in analyses.values())
    project = load_project(path)
    changed = replace(project, robot=project.robot.with_param(1, "l1", 0.5))
    save_project(changed, str(path))
    assert not any(current for _, current in analysis_store.read_analyses(path).values())
    assert main(["info", str(path)]) == 0
    assert "STALE (robot changed since" in capsys.readouterr().out


def test_payload_capacity_matches_the_engine(tmp_path):
    from mbmap.engine.model import Payload
    from mbmap.engine.sizing import payload_capacity
    path = tmp_path / "arm.h5"
    assert main(["new", str(path), "--modules", "2 3 3 5", "-q"]) == 0
    limits = [150.0, 250.0, 120.0, 15.0, 15.0, 8.0]
    got = analysis_store.store_payload_capacity(path, limits)
    project = load_project(path)
    model = project.robot.build()
    unit = replace(project.robot, payload=Payload(mass=1.0)).build()
    q = project.trajectories["default"].generate(model).q
    assert np.isclose(got["mass"], payload_capacity(model, unit, q, limits)["mass"], rtol=1e-12)


def test_bad_analysis_requests(tmp_path, capsys):
    path = tmp_path / "arm.h5"
    assert main(["new", str(path), "--modules", "2 3", "-q"]) == 0
    before = path.read_bytes()
    assert main(["analyze", str(path)]) == 2
    assert main(["analyze", str(path), "--payload-limits", "1,2,3"]) == 2
    assert "expected 2 positive values" in capsys.readouterr().err
    assert main(["analyze", str(path), "--payload-limits", "a,b"]) == 2
    assert path.read_bytes() == before
