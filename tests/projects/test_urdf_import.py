"""Import of serial URDFs as chains of modules: round trips through the URDF export reproduce
the original robot's dynamics (1e-9 relative), and unsupported URDF features are refused with
a message naming the joint or link."""
import numpy as np
import pytest

from mbmap.engine.dynamics import inverse_dynamics
from mbmap.engine.errors import ProjectFileError
from mbmap.engine.measures import tool_kinematics
from mbmap.module_library.catalog import puma560_from_dh, scara
from mbmap.projects.cli import main
from mbmap.projects.export_inertia import as_exported
from mbmap.projects.urdf import export_urdf
from mbmap.projects.urdf_import import robot_from_urdf


@pytest.mark.parametrize("make", [puma560_from_dh, scara], ids=["puma560", "scara"])
def test_round_trip_through_urdf(tmp_path, make):
    spec = make()
    model = spec.build()
    path = tmp_path / "robot.urdf"
    export_urdf(model, path, spec.name)
    imported = robot_from_urdf(path)
    back = imported.build()
    assert back.n_active == model.n_active
    rng = np.random.default_rng(1)
    q = rng.uniform(-1, 1, (10, model.n_active))
    prism = [model.kind[b] == 2 for b in model.coord_body[:model.n_active]]
    q[:, prism] = 0.1
    qd, qdd = rng.normal(size=q.shape), rng.normal(size=q.shape)
    # the URDF carries physically realisable inertias (projects/export_inertia.py)
    tau, tau_back = inverse_dynamics(as_exported(model), q, qd, qdd), inverse_dynamics(back, q, qd, qdd)
    assert np.abs(tau - tau_back).max() <= 1e-9 * np.abs(tau).max()
    a, b = tool_kinematics(model, q), tool_kinematics(back, q)
    assert np.abs(a["position"] - b["position"]).max() <= 1e-12
    kinds = {m.type for m in imported.modules}
    assert kinds <= {"revolute", "prismatic", "constant_link"}


URDF_HEAD = '<robot name="r"><link name="a"/><link name="b"/><link name="c"/><link name="d"/>'


@pytest.mark.parametrize("body, words", [
    ('<joint name="j1" type="revolute"><parent link="a"/><child link="b"/><mimic joint="j0"/></joint>',
     "joint 'j1': mimic joints are not supported"),
    ('<joint name="j1" type="floating"><parent link="a"/><child link="b"/></joint>',
     "joint 'j1': floating joints are not supported"),
    ('<joint name="j1" type="revolute"><parent link="a"/><child link="b"/></joint>'
     '<joint name="j2" type="revolute"><parent link="a"/><child link="c"/></joint>'
     '<joint name="j3" type="revolute"><parent link="c"/><child link="d"/></joint>',
     "link 'a' has more than one child joint"),
    ('<joint name="j1" type="revolute"><parent link="a"/><child link="b"/>'
     '<origin xyz="0 zero 0"/></joint><joint name="j2" type="revolute"><parent link="b"/>'
     '<child link="c"/></joint><joint name="j3" type="revolute"><parent link="c"/>'
     '<child link="d"/></joint>', "joint 'j1': '0 zero 0' is not 3 numbers"),
])
def test_unsupported_urdf_features(tmp_path, body, words):
    path = tmp_path / "bad.urdf"
    path.write_text(URDF_HEAD + body + "</robot>")
    with pytest.raises(ProjectFileError, match=words):
        robot_from_urdf(path)


def test_not_a_urdf(tmp_path):
    path = tmp_path / "x.urdf"
    path.write_text("<mujoco/>")
    with pytest.raises(ProjectFileError, match="not a URDF"):
        robot_from_urdf(path)
    path.write_text("<robot")
    with pytest.raises(ProjectFileError, match="cannot read the URDF"):
        robot_from_urdf(path)


def test_cli_new_from_urdf(tmp_path):
    urdf = tmp_path / "puma.urdf"
    export_urdf(puma560_from_dh().build(), urdf, "puma")
    out = tmp_path / "puma.h5"
    assert main(["new", str(out), "--urdf", str(urdf), "-q"]) == 0
    assert main(["run", str(out), "-q"]) == 0
