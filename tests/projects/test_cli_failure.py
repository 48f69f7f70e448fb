"""`mbmap analyze --actuator-failure`: every single-actuator failure along a trajectory, with
the remaining actuators' worst peak and RMS (equal to engine.redundant's), or where the motion
can no longer be carried."""
import re

import numpy as np

from mbmap.engine.redundant import single_failures
from mbmap.projects import h5file
from mbmap.projects.cli import main


def test_actuator_failure_report(tmp_path, capsys):
    path = tmp_path / "shoulder.h5"
    assert main(["new", str(path), "--modules", "2 12", "-q"]) == 0
    capsys.readouterr()
    code = main(["analyze", str(path), "--actuator-failure", "--friction", "0.2,0.05"])
    out = capsys.readouterr().out
    assert code == 2                        # the base turn is not redundant
    assert "1_base_revolute/turn failed: NOT CARRIED" in out and "from t = 0 s" in out
    for leg in range(1, 5):
        assert f"2_four_leg_shoulder/base{leg} failed: carried by the others" in out
    project = h5file.load_project(path)
    model = project.robot.build()
    traj = project.trajectories["default"].generate(model, "default")
    case = single_failures(model, traj.t, traj.q, traj.qd, traj.qdd, friction=(0.2, 0.05))[2]
    e = case.effort[:, 3]                   # base3 while base2 free-wheels
    block = out.split("2_four_leg_shoulder/base2 failed")[1]
    peak, rms = map(float, re.search(r"base3: peak (\S+) at t = \S+ s, RMS (\S+)", block).groups())
    assert np.isclose(peak, e[np.argmax(np.abs(e))], rtol=1e-3)
    assert np.isclose(rms, np.sqrt(np.mean(e * e)), rtol=1e-3)


def test_actuator_failure_bad_options(tmp_path, capsys):
    path = tmp_path / "shoulder.h5"
    assert main(["new", str(path), "--modules", "12", "-q"]) == 0
    before = path.read_bytes()
    assert main(["analyze", str(path), "--actuator-failure", "--friction", "x"]) == 2
    assert "--friction: not numbers" in capsys.readouterr().err
    assert main(["analyze", str(path), "--actuator-failure", "--weights", "1,2"]) == 2
    assert "4 positive numbers" in capsys.readouterr().err
    assert main(["analyze", str(path), "--actuator-failure", "-t", "nope"]) == 2
    assert path.read_bytes() == before


def test_actuator_failure_quiet_keeps_only_the_report(tmp_path, capsys):
    path = tmp_path / "shoulder.h5"
    assert main(["new", str(path), "--modules", "12", "-q"]) == 0
    capsys.readouterr()
    assert main(["analyze", str(path), "--actuator-failure", "-q"]) == 0
    out, err = capsys.readouterr()
    assert "single-actuator failures" not in out and err == ""
    assert out.startswith("  1_four_leg_shoulder/base1 failed: carried by the others")
