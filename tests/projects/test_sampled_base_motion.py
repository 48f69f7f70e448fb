"""Sampled base motion (ω, ω̇, a₀, v and the platform's orientation per sample) travels with a "samples" trajectory: through a
CSV import, the project file and `mbmap run`, identical to the Python API."""
import numpy as np
import pytest

import mbmap
from mbmap.engine.base_motion import BaseMotion
from mbmap.engine.errors import TrajectoryError
from mbmap.engine.model import Placement
from mbmap.projects import h5file, robot_json
from mbmap.projects.trajectory_spec import TrajectorySpec


def _motion(n=81):
    t = np.linspace(0.0, 0.8, n)
    q = np.stack([0.4 * np.sin(3 * t), 0.3 * np.cos(2 * t)], axis=1)
    base = {"base_omega": np.stack([0.2 * np.sin(t), 0.1 * t, 0.5 * np.cos(t)], axis=1),
            "base_omega_dot": np.stack([0.2 * np.cos(t), 0.1 + 0 * t, -0.5 * np.sin(t)], axis=1),
            "base_accel": np.stack([np.sin(4 * t), 0.5 + 0 * t, 2 * np.cos(t)], axis=1),
            "base_velocity": np.stack([0.1 * t, 0 * t, 0.2 + 0 * t], axis=1),
            "base_orientation": np.stack([0.3 * np.sin(t), 0.2 * t, 0.1 + 0 * t], axis=1)}
    return t, q, base


def _csv(path, t, q, base):
    head = ["time [s]", "1_base_revolute/turn [rad]", "2_elbow_revolute/pitch [rad]"]
    units = {"base_omega": "rad/s", "base_omega_dot": "rad/s^2", "base_accel": "m/s^2",
             "base_velocity": "m/s", "base_orientation": "rad"}
    cols = [t, q[:, 0], q[:, 1]]
    for k, u in units.items():
        for i, a in enumerate("xyz"):
            head.append(f"{k}:{a} [{u}]")
            cols.append(base[k][:, i])
    rows = [",".join(repr(float(x)) for x in r) for r in np.stack(cols, axis=1)]
    path.write_text("\n".join([",".join(head), *rows]) + "\n")


def test_csv_project_and_command_line_carry_sampled_base_motion(cli, tmp_path):
    t, q, base = _motion()
    _csv(tmp_path / "moving.csv", t, q, base)
    p = tmp_path / "arm.h5"
    assert cli("new", p, "--modules", "2 3", "--quiet")[0] == 0
    code, _, err = cli("import-csv", p, tmp_path / "moving.csv")
    assert code == 0, err
    spec = h5file.load_project(p).trajectories["moving"]
    for k, a in base.items():
        np.testing.assert_array_equal(spec.params[k], a)           # stored unchanged
    assert cli("run", p, "--quiet")[0] == 0
    stored = h5file.read_result(p, "moving")

    model = mbmap.RobotSpec.from_sequence("2 3").build()
    traj = spec.generate(model)
    motion = BaseMotion(omega=base["base_omega"], omega_dot=base["base_omega_dot"],
                        accel=base["base_accel"], velocity=base["base_velocity"],
                        orientation=base["base_orientation"])
    ours = mbmap.evaluate(model, traj.t, traj.q, traj.qd, traj.qdd, motion)
    for name in ("effort", "joint_force", "base_power", "kinetic_energy"):
        np.testing.assert_array_equal(stored[name], ours[name], err_msg=name)
    still = mbmap.evaluate(model, traj.t, traj.q, traj.qd, traj.qdd)
    assert np.abs(still["effort"] - ours["effort"]).max() > 0.1      # it matters
    level = mbmap.evaluate(model, traj.t, traj.q, traj.qd, traj.qdd,
                           BaseMotion(motion.omega, motion.omega_dot, motion.accel, motion.velocity))
    assert np.abs(level["effort"] - ours["effort"]).max() > 0.1      # and so does the turn


def test_bad_base_samples_name_the_parameter():
    t, q, base = _motion()
    spec = TrajectorySpec("samples", {"t": t, "q": q, "base_omega": base["base_omega"][:-1]})
    model = mbmap.RobotSpec.from_sequence("2 3").build()
    with pytest.raises(TrajectoryError, match=r"'base_omega' must have shape \(81, 3\)"):
        spec.generate(model)


def test_a_constant_platform_tilt_is_a_tilted_base_placement_and_survives_json():
    tilt = (0.4, -0.3, 1.1)
    T = np.linspace(0.0, 1.0, 51)
    q = 0.4 * np.sin(np.outer(T, [1.0, 2.0, 3.0, 1.5]))
    qd, qdd = np.cos(q), -q
    modules = (mbmap.ModuleSpec("elbow_revolute"), mbmap.ModuleSpec("wrist"))
    placed = mbmap.RobotSpec(modules, base=Placement(euler=tilt)).build()
    on_platform = mbmap.RobotSpec(modules, base_motion=BaseMotion(orientation=tilt))
    again = robot_json.loads(robot_json.dumps(on_platform))
    assert tuple(again.base_motion.orientation) == tilt
    a = mbmap.evaluate(placed, T, q, qd, qdd)["effort"]
    b = mbmap.evaluate(again.build(), T, q, qd, qdd)["effort"]
    np.testing.assert_allclose(b, a, rtol=0, atol=1e-12 * np.abs(a).max())
