"""Configuration comparison: the same tool task on several candidates, figures side by side."""
import csv

import numpy as np
import pytest

from mbmap.engine.errors import MBMAPError
from mbmap.module_library import RobotSpec
from mbmap.projects import compare
from mbmap.projects.cli import main
from mbmap.projects.trajectory_spec import default_trajectory_spec


def test_same_tool_task_on_two_structures():
    a, b = RobotSpec.from_sequence("2 3 3 5"), RobotSpec.from_sequence("2 8 5")
    task = compare.default_task(a)
    rows = compare.compare([("serial", a), ("seven-bar", b)], task)
    assert [r["label"] for r in rows] == ["serial", "seven-bar"]
    assert rows[0]["peak_pin_force"] == 0 and rows[1]["peak_pin_force"] > 0
    assert all(r["peak_effort"] == max(r["per_actuator_peak_effort"]) for r in rows)
    # both robots really visit the task's tool points: check at the waypoints
    from mbmap.engine.measures import tool_kinematics
    for spec in (a, b):
        model = spec.build()
        traj = compare.follow_tool_task(model, task, "x")
        idx = np.linspace(0, traj.n_samples - 1, len(task.points)).round().astype(int)
        reached = tool_kinematics(model, traj.q[idx])["position"]
        assert np.abs(reached - task.points).max() <= 1e-8


def test_joint_space_task_needs_matching_joints():
    spec = RobotSpec.from_sequence("2 3 3 5")
    task = default_trajectory_spec(spec.build())
    with pytest.raises(MBMAPError, match="candidate small: the joint-space task has 6 joints"):
        compare.compare([("big", spec), ("small", RobotSpec.from_sequence("2 3"))], task)


def test_cli_table_and_csv(tmp_path, capsys):
    out = tmp_path / "cmp.csv"
    assert main(["compare", "2 3 3 5", "2 7 5", "--csv", str(out)]) == 0
    text = capsys.readouterr().out
    assert "peak effort (max) [N m]" in text and "smallest peak actuator effort:" in text
    rows = list(csv.DictReader(out.open()))
    assert [r["label"] for r in rows] == ["2 3 3 5", "2 7 5"]


def test_cli_bad_candidates_and_points(tmp_path, capsys):
    assert main(["compare", "2 42"]) == 2
    assert "candidate '2 42'" in capsys.readouterr().err
    far = tmp_path / "far.csv"
    far.write_text("x,y,z\n5,0,0\n6,0,0\n")
    assert main(["compare", "2 3 3 5", "--points", str(far)]) == 2
    assert "out of reach" in capsys.readouterr().err
