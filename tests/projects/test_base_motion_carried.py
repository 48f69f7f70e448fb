"""The robot's base motion, payload, tool wrench and gravity travel with the model: the same
JSON robot through Python and through `mbmap run` gives identical arrays; an explicit base
motion replaces the robot's with a warning."""
from dataclasses import replace

import numpy as np
import pytest

import mbmap
from mbmap.engine.base_motion import BaseMotion
from mbmap.engine.errors import OverrideWarning
from mbmap.engine.model import Payload
from mbmap.projects import h5file, robot_json

MOVING = BaseMotion(omega=(0.1, -0.2, 0.5), omega_dot=(0.3, -0.2, 0.1), accel=(1.0, -0.5, 2.0),
                    velocity=(0.2, 0.0, 0.1))


def _robot():
    return replace(mbmap.RobotSpec.from_sequence("2 3 3 5", name="moving arm"),
                   base_motion=MOVING, gravity=(0.0, 0.5, -9.7),
                   payload=Payload(mass=2.0, com=(0.0, 0.0, 0.05), force=(1.0, 2.0, -3.0),
                                   moment=(0.1, 0.0, -0.2)))


def test_same_json_robot_through_python_and_the_command_line(cli, tmp_path):
    robot_json.save(_robot(), tmp_path / "arm.json")
    p = tmp_path / "arm.h5"
    assert cli("new", p, "--robot", tmp_path / "arm.json", "--quiet")[0] == 0
    assert cli("run", p, "--quiet")[0] == 0
    stored = h5file.read_result(p, "default")

    model = robot_json.load(tmp_path / "arm.json").build()
    traj = h5file.load_project(p).trajectories["default"].generate(model)
    ours = mbmap.evaluate(model, traj.t, traj.q, traj.qd, traj.qdd)
    for name in ("effort", "joint_force", "joint_moment", "interface_force", "base_power",
                 "tool_power", "kinetic_energy"):
        np.testing.assert_array_equal(ours[name], stored[name], err_msg=name)
    still = mbmap.evaluate(replace(model, base_motion=None), traj.t, traj.q, traj.qd, traj.qdd)
    assert np.abs(still["effort"] - ours["effort"]).max() > 0.1     # the base motion matters


def test_an_explicit_base_motion_replaces_the_robots_and_says_so():
    model = _robot().build()
    assert model.base_motion is MOVING
    t = np.linspace(0.0, 1.0, 11)
    q = np.tile(np.linspace(-0.3, 0.3, model.n_active), (11, 1))
    z = np.zeros_like(q)
    with pytest.warns(OverrideWarning, match="replaces the robot's own base motion") as caught:
        still = mbmap.evaluate(model, t, q, z, z, BaseMotion())
    assert caught[0].filename == __file__
    bare = replace(model, base_motion=None)
    np.testing.assert_array_equal(still["effort"], mbmap.evaluate(bare, t, q, z, z)["effort"])
    np.testing.assert_array_equal(mbmap.evaluate(model, t, q, z, z)["effort"],
                                  mbmap.evaluate(bare, t, q, z, z, MOVING)["effort"])
