"""Exports that other tools load: every bundled example and every module type, exported to
URDF and MJCF, compiles in MuJoCo (both files) and loads in Pinocchio (URDF), and the three
agree on the open tree's inverse dynamics to 1e-9 relative (MuJoCo's loop constraints switched
off: the open tree is what is compared). For serial robots the figure is MBMAP's own inverse
dynamics of the exported robot (its inertias as written: see projects/export_inertia.py)."""
import dataclasses
import warnings

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")
pin = pytest.importorskip("pinocchio")

from mbmap.engine.actuator_space import tree_mass_matrix  # noqa: E402
from mbmap.engine.dynamics import inverse_dynamics  # noqa: E402
from mbmap.engine.errors import PhysicsWarning, ProjectFileError  # noqa: E402
from mbmap.module_library.catalog import EXAMPLES  # noqa: E402
from mbmap.module_library.registry import all_types  # noqa: E402
from mbmap.module_library.robot import RobotSpec  # noqa: E402
from mbmap.projects.export_inertia import as_exported, exported_inertial  # noqa: E402
from mbmap.projects.mjcf import export_mjcf  # noqa: E402
from mbmap.projects.urdf import export_urdf, link_name  # noqa: E402
from tests.projects.test_urdf import load as load_pinocchio  # noqa: E402

ROBOTS = {f"example {k}": f for k, f in EXAMPLES.items()}
ROBOTS.update({f"module {c.number} {n}": (lambda s=f"2 {c.number}" if c.number != 2 else "2":
                                          RobotSpec.from_sequence(s))
               for n, c in all_types().items()})


def mujoco_addresses(mm, model):
    qadr, vadr = np.zeros(model.n_tree, int), np.zeros(model.n_tree, int)
    for b, nm in enumerate(model.body_names):
        if model.coord[b] >= 0:
            j = mm.joint(f"{link_name(nm)}_joint")
            qadr[model.coord[b]], vadr[model.coord[b]] = j.qposadr[0], j.dofadr[0]
    return qadr, vadr


def mujoco_tree_inverse(path, model, q, qd, qdd):
    mm = mujoco.MjModel.from_xml_path(str(path))
    mm.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONSTRAINT
    md = mujoco.MjData(mm)
    qadr, vadr = mujoco_addresses(mm, model)
    tau = np.zeros_like(q)
    for k in range(len(q)):
        md.qpos[qadr], md.qvel[vadr], md.qacc[vadr] = q[k], qd[k], qdd[k]
        mujoco.mj_inverse(mm, md)
        tau[k] = md.qfrc_inverse[vadr]
    return tau


@pytest.mark.parametrize("name", ROBOTS)
def test_export_compiles_in_mujoco_and_pinocchio_with_the_same_dynamics(tmp_path, name):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PhysicsWarning)
        model = ROBOTS[name]().build()
        urdf, xml = tmp_path / "robot.urdf", tmp_path / "robot.xml"
        export_urdf(model, urdf, "robot")
        export_mjcf(model, xml, "robot")
        exported = as_exported(model)
    n = model.n_tree
    rng = np.random.default_rng(7)
    q, qd, qdd = (rng.uniform(-0.5, 0.5, (4, n)) for _ in range(3))
    pm, q_of, v_of, coords = load_pinocchio(urdf, model)     # coords: tree index of each v
    pd = pm.createData()
    tau_pin = np.array([pin.rnea(pm, pd, q_of(q[k]), v_of(qd[k]), v_of(qdd[k])) for k in range(4)])
    tau_pin_tree = np.zeros_like(q)
    tau_pin_tree[:, coords] = tau_pin
    tau_mjcf = mujoco_tree_inverse(xml, model, q, qd, qdd)
    tau_urdf = mujoco_tree_inverse(urdf, model, q, qd, qdd)
    scale = max(np.abs(tau_pin).max(), 1.0)
    assert np.allclose(tau_mjcf, tau_pin_tree, rtol=0, atol=1e-9 * scale)
    assert np.allclose(tau_urdf, tau_pin_tree, rtol=0, atol=1e-9 * scale)
    if n == model.n_active:                       # serial: MBMAP's inverse dynamics too
        tau = inverse_dynamics(exported, q, qd, qdd)
        assert np.allclose(tau, tau_pin_tree, rtol=0, atol=1e-9 * scale)
    elif n:
        M = tree_mass_matrix(exported, q)
        upper = np.array([pin.crba(pm, pd, q_of(q[k])) for k in range(4)])
        pin_M = np.triu(upper) + np.swapaxes(np.triu(upper, 1), 1, 2)
        M_tree = np.zeros_like(M)
        M_tree[:, np.ix_(coords, coords)[0], np.ix_(coords, coords)[1]] = pin_M
        assert np.allclose(M, M_tree, rtol=0, atol=1e-9 * np.abs(M).max())


def test_rotor_inertia_made_valid_without_changing_the_dynamics():
    """The PUMA 560's base rotor is mass 0, diag(0, 0, 0.35) kg m² (MuJoCo refuses it): it is
    written with transverse moments, which leave a fixed-base robot's efforts unchanged."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PhysicsWarning)
        model = EXAMPLES["puma560"]().build()
    rotor = model.body_names.index("1_base_revolute/rotor")
    written = exported_inertial(model, rotor)
    assert np.linalg.eigvalsh(written.inertia).min() > 0 and written.mass > 0
    assert written.note and written.inertia[2, 2] == model.inertia[rotor][2, 2]
    inertia = np.array(model.inertia)
    inertia[rotor] = written.inertia
    mass = np.array(model.mass)
    mass[rotor] = written.mass
    changed = dataclasses.replace(model, inertia=inertia, mass=mass)
    rng = np.random.default_rng(3)
    q, qd, qdd = (rng.uniform(-1, 1, (8, 6)) for _ in range(3))
    tau = inverse_dynamics(model, q, qd, qdd)
    assert np.abs(tau[:, 0]).max() > 0.1
    assert np.allclose(inverse_dynamics(changed, q, qd, qdd), tau, rtol=0, atol=1e-9 * np.abs(tau).max())


def test_unrealisable_inertia_is_raised_least_with_a_warning():
    """The PUMA 560's third link (moments 0.0125, 0.066, 0.086 kg m²) breaks the triangle
    inequality: the two smaller moments rise by the same least amount, with a warning."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PhysicsWarning)
        model = EXAMPLES["puma560"]().build()
    arm = model.body_names.index("3_elbow_revolute/arm")
    with pytest.warns(PhysicsWarning, match="3_elbow_revolute/arm"):
        written = exported_inertial(model, arm)
    before, after = np.linalg.eigvalsh(model.inertia[arm]), np.linalg.eigvalsh(written.inertia)
    assert after[0] + after[1] >= after[2]
    assert after[0] + after[1] - after[2] < 2e-9 * after[2]
    assert np.allclose(after - before, [0.00375, 0.00375, 0.0], atol=1e-10)


def test_an_export_mujoco_refuses_is_not_written(tmp_path, monkeypatch):
    """The self-check: a file MuJoCo would refuse leaves the previous file as it was."""
    import mbmap.projects.mjcf as mjcf
    out = tmp_path / "robot.xml"
    out.write_text("previous")
    monkeypatch.setattr(mjcf, "to_mjcf", lambda model, name: "<mujoco><worldbody><body>"
                        "<joint type='hinge'/><inertial pos='0 0 0' mass='0' diaginertia='0 0 1'/>"
                        "</body></worldbody></mujoco>")
    with pytest.raises(ProjectFileError, match=r"robot\.xml: MuJoCo refuses the exported MJCF"):
        mjcf.export_mjcf(RobotSpec.from_sequence("2").build(), out)
    assert out.read_text() == "previous"
    assert [p.name for p in tmp_path.iterdir()] == ["robot.xml"]


@pytest.mark.parametrize("name", ["example t3_776", "example puma560"])
def test_ros_flavour(tmp_path, name, cli):
    """--ros: base_link and tool0, named materials, no double underscores; it loads in
    Pinocchio and MuJoCo with the same inverse dynamics as the plain flavour."""
    import xml.etree.ElementTree as ET
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PhysicsWarning)
        model = ROBOTS[name]().build()
        plain, ros = tmp_path / "plain.urdf", tmp_path / "ros.urdf"
        export_urdf(model, plain, "robot")
        export_urdf(model, ros, "robot", ros=True)
    root = ET.parse(ros).getroot()
    links = {e.get("name") for e in root.iter("link")}
    joints = [e.get("name") for e in root.iter("joint")]
    assert {"base_link", "tool0"} <= links and "base" not in links
    assert all("__" not in n for n in links | set(joints))
    assert {m.get("name") for m in root.findall("material")} == {"mbmap_moving", "mbmap_fixed"}
    assert all(v.find("material") is not None for v in root.iter("visual"))
    assert next(j for j in root.iter("joint") if j.find("child").get("link") == "tool0") \
        .find("parent").get("link").endswith("_wrist_flange")
    mm = mujoco.MjModel.from_xml_path(str(ros))
    a, b = pin.buildModelFromUrdf(str(plain)), pin.buildModelFromUrdf(str(ros))
    assert a.nv == b.nv == mm.nv == model.n_tree
    q = np.random.default_rng(1).uniform(-0.5, 0.5, a.nq)
    v = np.random.default_rng(2).uniform(-0.5, 0.5, a.nv)
    tau_a = pin.rnea(a, a.createData(), q, v, v)
    tau_b = pin.rnea(b, b.createData(), q, v, v)
    assert np.allclose(tau_a, tau_b, rtol=0, atol=1e-12 * max(1.0, np.abs(tau_a).max()))


def test_ros_only_with_urdf(cli, t3_file):
    code, _, err = cli("export", t3_file, "--mjcf", "x.xml", "--ros")
    assert code == 64 and "--ros applies to --urdf only" in err
