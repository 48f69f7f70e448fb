"""URDF export, loaded back into Pinocchio (optional `pin`; skipped without it): forward
kinematics of every body and of the tool, the open tree's mass matrix and, for serial robots,
inverse dynamics against MBMAP's (1e-9 relative); for closed chains the cut frames coincide
at MBMAP's loop solution."""
import json

import numpy as np
import pytest

pin = pytest.importorskip("pinocchio")

from mbmap.engine.dynamics import evaluate_chunk, inverse_dynamics  # noqa: E402
from mbmap.engine.evaluate import evaluate  # noqa: E402
from mbmap.engine.actuator_space import mass_matrix, tree_mass_matrix  # noqa: E402
from mbmap.module_library.catalog import puma560_from_dh, scara, t3_776  # noqa: E402
from mbmap.projects.cli import main  # noqa: E402
from mbmap.projects.export_inertia import as_exported  # noqa: E402
from mbmap.projects.urdf import export_urdf, link_name  # noqa: E402
from tests.engine.test_against_pinocchio import random_serial_robot  # noqa: E402


def load(path, model):
    """Pinocchio model and a function mapping MBMAP tree coordinates to Pinocchio's q / v."""
    pm = pin.buildModelFromUrdf(str(path))
    body_of = {f"{link_name(b)}_joint": k for k, b in enumerate(model.body_names)}
    slots = []
    for jid in range(1, pm.njoints):
        body = body_of[pm.names[jid]]
        slots.append((pm.idx_qs[jid], pm.nqs[jid], pm.idx_vs[jid], int(model.coord[body])))

    def q_of(q_tree):
        q = np.zeros(pm.nq)
        for iq, nq, _, c in slots:
            q[iq:iq + nq] = [np.cos(q_tree[c]), np.sin(q_tree[c])] if nq == 2 else q_tree[c]
        return q

    def v_of(v_tree):
        v = np.zeros(pm.nv)
        for _, _, iv, c in slots:
            v[iv] = v_tree[c]
        return v
    return pm, q_of, v_of, [s[3] for s in sorted(slots, key=lambda s: s[2])]


def frame_pose(pm, pd, name):
    return pd.oMf[pm.getFrameId(name)]


@pytest.mark.parametrize("make", [puma560_from_dh, scara, lambda: random_serial_robot(3),
                                  lambda: random_serial_robot(7)],
                         ids=["puma560", "scara", "random3", "random7"])
def test_serial_robot_round_trip(tmp_path, make):
    spec = make()
    model = spec.build()
    path = tmp_path / "robot.urdf"
    export_urdf(model, path, spec.name)
    pm, q_of, v_of, order = load(path, model)
    pm.gravity.linear = np.asarray(model.gravity, float)
    pd = pm.createData()
    rng = np.random.default_rng(0)
    q = rng.uniform(-1, 1, (8, model.n_active))
    q[:, [model.kind[b] == 2 for b in model.coord_body[:model.n_active]]] = 0.1
    qd, qdd = rng.normal(size=q.shape), rng.normal(size=q.shape)
    res = evaluate(model, np.arange(8.0), q, qd, qdd)
    written = as_exported(model)       # realisable inertias (projects/export_inertia.py)
    tau = inverse_dynamics(written, q, qd, qdd)
    M = mass_matrix(written, q)
    for k in range(8):
        pin.forwardKinematics(pm, pd, q_of(q[k]))
        pin.updateFramePlacements(pm, pd)
        for b, name in enumerate(model.body_names):
            X = frame_pose(pm, pd, link_name(name))
            assert np.allclose(X.translation, res["body_position"][k, b], atol=1e-12)
            assert np.allclose(X.rotation, res["body_rotation"][k, b], atol=1e-12)
        X = frame_pose(pm, pd, "tool")
        assert np.allclose(X.translation, res["tool_position"][k], atol=1e-12)
        t_pin = pin.rnea(pm, pd, q_of(q[k]), v_of(qd[k]), v_of(qdd[k]))
        assert np.allclose(t_pin[np.argsort(order)], tau[k], rtol=0, atol=1e-9 * np.abs(tau).max())
        Mp = pin.crba(pm, pd, q_of(q[k]))
        Mp = np.triu(Mp) + np.triu(Mp, 1).T
        assert np.allclose(Mp[np.ix_(np.argsort(order), np.argsort(order))], M[k],
                           atol=1e-9 * np.abs(M).max())


def test_closed_chain_tree_and_cut_frames(tmp_path):
    """T3-776: the open tree's bodies where MBMAP puts them, and each cut's two frames meeting
    in the module plane at MBMAP's loop solution."""
    model = t3_776().build()
    path = tmp_path / "t3.urdf"
    written = export_urdf(model, path, "t3")
    loops = json.loads((tmp_path / "t3.urdf.loops.json").read_text())
    assert len(written) == 2 and [c["cut"] for c in loops["cuts"]] == ["E", "H"]
    assert "loop closure" in path.read_text()
    pm, q_of, _, order = load(path, model)
    pd = pm.createData()
    q = np.column_stack([np.linspace(-0.5, 0.5, 6)] * 6) * 0.5
    out = evaluate_chunk(model, q, 0 * q, 0 * q, None, reactions=False)
    res = evaluate(model, np.arange(6.0), q, 0 * q, 0 * q)
    M_tree = tree_mass_matrix(model, out["q_tree"])
    back = np.argsort(order)
    for k in range(6):
        Mp = pin.crba(pm, pd, q_of(out["q_tree"][k]))
        Mp = np.triu(Mp) + np.triu(Mp, 1).T
        assert np.allclose(Mp[np.ix_(back, back)], M_tree[k], atol=1e-9 * np.abs(M_tree).max())
        pin.forwardKinematics(pm, pd, q_of(out["q_tree"][k]))
        pin.updateFramePlacements(pm, pd)
        for b, name in enumerate(model.body_names):
            X = frame_pose(pm, pd, link_name(name))
            assert np.allclose(X.translation, res["body_position"][k, b], atol=1e-12)
        for c in loops["cuts"]:
            pa = frame_pose(pm, pd, c["frame_a"]).translation
            pb = frame_pose(pm, pd, c["frame_b"]).translation
            plane = c["module_plane"]
            normal = frame_pose(pm, pd, plane["frame_link"]).rotation @ np.array(plane["normal_in_frame"])
            gap = (pa - pb) - normal * ((pa - pb) @ normal)
            assert np.abs(gap).max() <= 1e-10


def test_cli_exports_urdf(tmp_path):
    project = tmp_path / "arm.h5"
    assert main(["new", str(project), "--modules", "2 7 5", "-q"]) == 0
    out = tmp_path / "arm.urdf"
    assert main(["export", str(project), "--urdf", str(out)]) == 0
    assert out.exists() and (tmp_path / "arm.urdf.loops.json").exists()
    pin.buildModelFromUrdf(str(out))


def test_stewart_platform_ball_cuts_meet_in_space(tmp_path):
    """Gough–Stewart platform on a base joint: the five ball cuts export as point loops whose two
    frames coincide in space at MBMAP's loop solution (1e-10 m)."""
    from mbmap.module_library import RobotSpec
    model = RobotSpec.from_sequence("2 11").build()
    path = tmp_path / "hexapod.urdf"
    export_urdf(model, path, "hexapod")
    loops = json.loads((tmp_path / "hexapod.urdf.loops.json").read_text())
    assert [(c["cut"], c["kind"]) for c in loops["cuts"]] == [(f"ball{i}", "point") for i in range(2, 7)]
    assert len(loops["cuts"][0]["passive_joints"]) == 15
    pm, q_of, _, _ = load(path, model)
    pd = pm.createData()
    t = np.linspace(0.0, 1.0, 5)
    q = np.column_stack([0.5 * t] + [0.02 * np.sin((i + 2) * t) for i in range(6)])
    out = evaluate_chunk(model, q, 0 * q, 0 * q, None, reactions=False)
    for k in range(len(t)):
        pin.forwardKinematics(pm, pd, q_of(out["q_tree"][k]))
        pin.updateFramePlacements(pm, pd)
        for c in loops["cuts"]:
            gap = frame_pose(pm, pd, c["frame_a"]).translation - frame_pose(pm, pd, c["frame_b"]).translation
            assert np.abs(gap).max() <= 1e-10


def test_four_legged_shoulder_names_its_redundant_actuator(tmp_path):
    """The loop description lists the three axis cuts and the fourth base joint as a driven
    (redundant) joint; the axis-cut frames' z axes coincide at MBMAP's loop solution (1e-10)."""
    from mbmap.module_library import RobotSpec
    model = RobotSpec.from_sequence("2 12").build()
    path = tmp_path / "shoulder.urdf"
    export_urdf(model, path, "shoulder")
    loops = json.loads((tmp_path / "shoulder.urdf.loops.json").read_text())
    assert [c["cut"] for c in loops["cuts"]] == ["platform2", "platform3", "platform4"]
    assert loops["redundant_actuators"] == [f"{link_name('2_four_leg_shoulder/proximal 4')}_joint"]
    pm, q_of, _, _ = load(path, model)
    pd = pm.createData()
    q = np.column_stack([np.linspace(-0.3, 0.3, 4)] * 4)
    out = evaluate_chunk(model, q, 0 * q, 0 * q, None, reactions=False)
    for k in range(4):
        pin.forwardKinematics(pm, pd, q_of(out["q_tree"][k]))
        pin.updateFramePlacements(pm, pd)
        for c in loops["cuts"]:
            za = frame_pose(pm, pd, c["frame_a"]).rotation[:, 2]
            zb = frame_pose(pm, pd, c["frame_b"]).rotation[:, 2]
            assert np.abs(za - zb).max() <= 1e-10
