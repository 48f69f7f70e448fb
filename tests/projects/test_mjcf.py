"""MJCF export, loaded into MuJoCo (optional `mujoco`; skipped without it): forward kinematics
of every body, the open tree's mass matrix and, for serial robots, inverse dynamics against
MBMAP's (1e-9 relative); for a closed chain, MuJoCo's simulated passive-joint motion under the
same actuator motion follows MBMAP's loop solution (1e-3 rad, MuJoCo's constraints are soft)."""
import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from mbmap.engine.actuator_space import mass_matrix, tree_mass_matrix  # noqa: E402
from mbmap.engine.dynamics import evaluate_chunk, inverse_dynamics  # noqa: E402
from mbmap.engine.evaluate import evaluate  # noqa: E402
from mbmap.module_library import RobotSpec  # noqa: E402
from mbmap.module_library.catalog import t3_776  # noqa: E402
from mbmap.projects.cli import main  # noqa: E402
from mbmap.projects.mjcf import to_mjcf  # noqa: E402
from mbmap.projects.urdf import link_name  # noqa: E402


def load(model, name="robot"):
    mm = mujoco.MjModel.from_xml_string(to_mjcf(model, name))
    qadr, vadr = np.zeros(model.n_tree, int), np.zeros(model.n_tree, int)
    for b, nm in enumerate(model.body_names):
        if model.coord[b] >= 0:
            j = mm.joint(f"{link_name(nm)}_joint")
            qadr[model.coord[b]], vadr[model.coord[b]] = j.qposadr[0], j.dofadr[0]
    return mm, mujoco.MjData(mm), qadr, vadr


@pytest.mark.parametrize("make", [lambda: RobotSpec.from_sequence("2 3 3 5"), t3_776],
                         ids=["2 3 3 5", "t3_776"])
def test_kinematics_and_tree_mass_matrix(make):
    model = make().build()
    mm, md, qadr, vadr = load(model)
    q = np.column_stack([np.linspace(-0.4, 0.4, 5)] * model.n_active)
    out = evaluate_chunk(model, q, 0 * q, 0 * q, None, reactions=False)
    res = evaluate(model, np.arange(5.0), q, 0 * q, 0 * q)
    M_tree = tree_mass_matrix(model, out["q_tree"])
    for k in range(5):
        md.qpos[qadr] = out["q_tree"][k]
        mujoco.mj_forward(mm, md)
        for b, nm in enumerate(model.body_names):
            i = mm.body(link_name(nm)).id
            assert np.allclose(md.xpos[i], res["body_position"][k, b], atol=1e-12)
            assert np.allclose(md.xmat[i].reshape(3, 3), res["body_rotation"][k, b], atol=1e-12)
        M = np.zeros((mm.nv, mm.nv))
        mujoco.mj_fullM(mm, md, M)
        assert np.allclose(M[np.ix_(vadr, vadr)], M_tree[k], atol=1e-9 * np.abs(M_tree).max())


def test_serial_inverse_dynamics():
    model = RobotSpec.from_sequence("2 3 3 5").build()
    mm, md, qadr, vadr = load(model)
    rng = np.random.default_rng(0)
    q, qd, qdd = (rng.uniform(-1, 1, (6, 6)) for _ in range(3))
    tau = inverse_dynamics(model, q, qd, qdd)
    assert np.allclose(mass_matrix(model, q), tree_mass_matrix(model, q), rtol=1e-12)
    for k in range(6):
        md.qpos[qadr], md.qvel[vadr], md.qacc[vadr] = q[k], qd[k], qdd[k]
        mujoco.mj_inverse(mm, md)
        assert np.allclose(md.qfrc_inverse[vadr], tau[k], atol=1e-9 * np.abs(tau).max())


def test_closed_chain_passive_motion_follows_the_closure():
    """T3-776: MBMAP's efforts plus a light PD on the actives drive MuJoCo along a trajectory;
    the seven-bar's passive joints follow MBMAP's loop solution to 1e-3 rad over 0.5 s."""
    model = t3_776().build()
    mm, md, qadr, vadr = load(model, "t3")
    mm.opt.timestep = 1e-4
    t = np.arange(0.0, 0.5 + 1e-9, mm.opt.timestep)
    A, w = 0.3, 2 * np.pi
    q = A * np.sin(w * t)[:, None] * np.ones(6)
    qd = A * w * np.cos(w * t)[:, None] * np.ones(6)
    qdd = -A * w * w * np.sin(w * t)[:, None] * np.ones(6)
    res = evaluate(model, t, q, qd, qdd)
    md.qpos[qadr] = np.concatenate([q[0], res["q_passive"][0]])
    md.qvel[vadr] = np.concatenate([qd[0], res["qd_passive"][0]])
    mujoco.mj_forward(mm, md)
    M = np.zeros((mm.nv, mm.nv))
    mujoco.mj_fullM(mm, md, M)
    inertia = np.diag(M)[vadr[:6]]
    worst = 0.0
    for k in range(len(t) - 1):
        md.ctrl[:] = res["effort"][k] + inertia * (400 * (q[k] - md.qpos[qadr[:6]])
                                                   + 40 * (qd[k] - md.qvel[vadr[:6]]))
        mujoco.mj_step(mm, md)
        if k % 250 == 0:
            worst = max(worst, np.abs(md.qpos[qadr[6:]] - res["q_passive"][k + 1]).max())
    assert worst <= 1e-3


def test_cli_exports_mjcf(tmp_path):
    project = tmp_path / "arm.h5"
    assert main(["new", str(project), "--modules", "2 8 5", "-q"]) == 0
    out = tmp_path / "arm.xml"
    assert main(["export", str(project), "--mjcf", str(out)]) == 0
    assert mujoco.MjModel.from_xml_path(str(out)).neq == 2


def test_stewart_platform_exports_ball_connects_that_hold_at_the_loop_solution():
    """Gough–Stewart platform: five `connect` equalities (one per ball cut) whose two sites
    coincide (1e-10 m) when MuJoCo is put at MBMAP's loop solution, and its mass matrix of the
    open tree equals MBMAP's (1e-9 relative)."""
    model = RobotSpec.from_sequence("11").build()
    mm, md, qadr, vadr = load(model, "hexapod")
    assert mm.neq == 5
    t = np.linspace(0.0, 1.0, 4)
    q = np.column_stack([0.02 * np.sin((i + 2) * t) for i in range(6)])
    out = evaluate_chunk(model, q, 0 * q, 0 * q, None, reactions=False)
    M_tree = tree_mass_matrix(model, out["q_tree"])
    for k in range(len(t)):
        md.qpos[qadr] = out["q_tree"][k]
        mujoco.mj_forward(mm, md)
        for e in range(mm.neq):
            name = mm.equality(e).name
            gap = md.site(f"{name}_a").xpos - md.site(f"{name}_b").xpos
            assert np.abs(gap).max() <= 1e-10
        M = np.zeros((mm.nv, mm.nv))
        mujoco.mj_fullM(mm, md, M)
        assert np.allclose(M[np.ix_(vadr, vadr)], M_tree[k], atol=1e-9 * np.abs(M_tree).max())


def test_four_legged_shoulder_exports_four_motors_and_three_loops():
    """The redundant fourth base joint gets a motor too; legs 2–4 close by three equalities.
    (Read as XML: the arc links' default inertia, thin arcs of point masses, sits on MuJoCo's
    A + B >= C bound, as module 9's does.)"""
    import xml.etree.ElementTree as ET
    root = ET.fromstring(to_mjcf(RobotSpec.from_sequence("12").build(), "shoulder"))
    motors = [m.get("joint") for m in root.iter("motor")]
    assert motors == [f"1_four_leg_shoulder__proximal_{i}_joint" for i in range(1, 5)]
    assert len(list(root.iter("connect"))) == 3
