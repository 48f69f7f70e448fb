"""Module 11, the Gough–Stewart platform: forward kinematics against the closed-form inverse
kinematics, static leg forces against hand-derived ones, efforts against the per-sample
Pinocchio route on the cut tree, leg-length limits and singular poses named by time."""
import numpy as np
import pytest

from mbmap.engine.dynamics import evaluate_chunk
from mbmap.engine.errors import ConditioningWarning, TrajectoryError
from mbmap.engine.evaluate import evaluate
from mbmap.engine.model import Payload, Placement
from mbmap.engine.trajectory import check_limits, from_samples
from mbmap.module_library import ModuleSpec, RobotSpec, lookup
from mbmap.module_library.stewart import home_legs, joint_circles

G = 9.81
STEWART = lookup("stewart_platform")


def rotations(a, b, c):
    """Rz(c) Ry(b) Rx(a) for angle arrays (N,) -> (N, 3, 3)."""
    ca, sa, cb, sb, cc, sc = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(c), np.sin(c)
    one, zero = np.ones_like(a), np.zeros_like(a)
    Rx = np.stack([one, zero, zero, zero, ca, -sa, zero, sa, ca], 1).reshape(-1, 3, 3)
    Ry = np.stack([cb, zero, sb, zero, one, zero, -sb, zero, cb], 1).reshape(-1, 3, 3)
    Rz = np.stack([cc, -sc, zero, sc, cc, zero, zero, zero, one], 1).reshape(-1, 3, 3)
    return Rz @ Ry @ Rx


def ik_lengths(v, R, p):
    """Leg lengths (N, 6) written out here from the joint circles: |p + R P_i − B_i|."""
    B, P = joint_circles(v)
    return np.stack([np.linalg.norm(p + R @ P[i] - B[i], axis=1) for i in range(6)], axis=1)


def pose_path(v, t):
    """A platform pose path about home: position (N, 3) and rotation (N, 3, 3)."""
    p = np.stack([0.02 * np.sin(2 * t), 0.015 * np.sin(3 * t + 1), v["h"] + 0.01 * np.sin(5 * t)], 1)
    R = rotations(0.08 * np.sin(3 * t), 0.06 * np.sin(2 * t + 0.5), 0.1 * np.sin(4 * t))
    return p, R


def stewart_alone(params=None, **kw):
    return RobotSpec((ModuleSpec("stewart_platform", params or {}),), **kw)


def test_forward_kinematics_reproduces_the_closed_form_inverse_kinematics():
    """Leg lengths from a platform pose path (closed-form IK) drive the module: its output frame
    follows the path to 1e-10 m / 1e-10, and the loops close to 1e-10 m."""
    v = STEWART.validate({})
    t = np.linspace(0.0, 2.0, 400)
    p, R = pose_path(v, t)
    _, _, L0 = home_legs(v)
    q = ik_lengths(v, R, p) - L0
    res = evaluate(stewart_alone().build(), t, q, 0 * q, 0 * q)
    assert np.abs(res["tool_position"] - p).max() <= 1e-10
    assert np.abs(res["tool_rotation"] - R).max() <= 1e-10
    assert res["closure_residual"].max() <= 1e-10


def test_home_pose_payload_against_hand_derived_leg_forces():
    """Massless legs and platform, payload M at the platform centre, home pose: by symmetry each
    leg carries M g / 6 vertically, so its force is M g L0 / (6 h) (pushing out). 1e-9 relative."""
    massless = {f"{b}_{k}": 0.0 for b in ("cylinder", "piston", "platform")
                for k in ("mass", "ixx", "iyy", "izz")}
    M = 3.0
    model = stewart_alone(massless, payload=Payload(mass=M)).build()
    v = STEWART.validate(massless)
    _, _, L0 = home_legs(v)
    zero = np.zeros((1, 6))
    res = evaluate(model, np.zeros(1), zero, zero, zero)
    expected = M * G * L0 / (6 * v["h"])
    assert np.abs(res["effort"][0] - expected).max() <= 1e-9 * expected.max()


def test_tilted_pose_payload_against_the_line_geometry_statics():
    """Massless legs, payload off centre, a tilted and shifted pose: the leg forces f solve the
    six-line statics Σ f_i s_i = W_f, Σ f_i (P_i × s_i) = W_m (s_i the unit leg directions,
    P_i the platform joints in the world, W the payload weight and its moment about the
    origin), written here from the joint circles alone; 1e-9 relative."""
    massless = {f"{b}_{k}": 0.0 for b in ("cylinder", "piston", "platform")
                for k in ("mass", "ixx", "iyy", "izz")}
    M, com = 2.0, np.array([0.03, -0.02, 0.05])
    model = stewart_alone(massless, payload=Payload(mass=M, com=tuple(com))).build()
    v = STEWART.validate(massless)
    p, R = np.array([[0.015, -0.01, v["h"] + 0.02]]), rotations(np.array([0.1]), np.array([-0.07]),
                                                                  np.array([0.2]))
    _, _, L0 = home_legs(v)
    q = ik_lengths(v, R, p) - L0
    res = evaluate(model, np.zeros(1), q, 0 * q, 0 * q)
    B, P = joint_circles(v)
    tips = p[0] + P @ R[0].T
    s = (tips - B) / np.linalg.norm(tips - B, axis=1, keepdims=True)
    lines = np.vstack([s.T, np.cross(tips, s).T])                    # (6, 6): column i = leg i
    c_world = p[0] + R[0] @ com
    weight = np.array([0.0, 0.0, M * G])                             # the legs hold the payload up
    expected = np.linalg.solve(lines, np.concatenate([weight, np.cross(c_world, weight)]))
    assert np.abs(res["effort"][0] - expected).max() <= 1e-9 * np.abs(expected).max()


def test_efforts_against_the_pinocchio_route():
    """Masses everywhere, base placement turned, a pose path with accelerations: efforts
    against the per-sample Pinocchio route (closure Newton on ball-joint frame placements,
    tree RNEA, virtual-work projection); 1e-8 relative."""
    pytest.importorskip("pinocchio")
    from tests.pinocchio_models import closed_route
    v = STEWART.validate({})
    model = stewart_alone(base=Placement((0.1, -0.2, 0.3), (0.2, -0.3, 0.4)),
                          payload=Payload(mass=1.5, com=(0.01, 0.02, 0.03))).build()
    t = np.linspace(0.0, 1.0, 25)
    _, _, L0 = home_legs(v)
    A, w = np.linspace(0.01, 0.03, 6), np.linspace(3.0, 8.0, 6)
    q = A * np.sin(w * t[:, None])
    qd = A * w * np.cos(w * t[:, None])
    qdd = -A * w * w * np.sin(w * t[:, None])
    out = evaluate_chunk(model, q, qd, qdd, None, reactions=False)
    tau_route = closed_route(model, q, qd, qdd, out["q_tree"][0])
    assert np.abs(out["tau"] - tau_route).max() <= 1e-8 * np.abs(tau_route).max()


def test_pin_forces_are_three_component_ball_forces():
    """The five cut balls report (x, y, z) forces; at the massless home payload case the cut
    forces are the legs' axial forces along their directions (1e-9 relative)."""
    massless = {f"{b}_{k}": 0.0 for b in ("cylinder", "piston", "platform")
                for k in ("mass", "ixx", "iyy", "izz")}
    model = stewart_alone(massless, payload=Payload(mass=3.0)).build()
    zero = np.zeros((1, 6))
    res = evaluate(model, np.zeros(1), zero, zero, zero)
    assert res["pin_force"].shape == (1, 5, 3)
    assert res.labels["cuts"] == [f"1_stewart_platform/ball{i}" for i in range(2, 7)]
    B, P_home, L0 = home_legs(STEWART.validate(massless))
    s = (P_home - B) / L0[:, None]
    # the ball pushes the piston back against its force along the leg
    expected = -res["effort"][0, 1:, None] * s[1:]
    assert np.abs(res["pin_force"][0] - expected).max() <= 1e-9 * np.abs(expected).max()


def test_leg_length_limit_names_the_leg_and_time():
    model = stewart_alone({"stroke_max": 0.02}).build()
    t = np.linspace(0.0, 1.0, 11)
    q = np.zeros((11, 6))
    q[:, 3] = 0.03 * t
    traj = from_samples(t, q)
    with pytest.raises(TrajectoryError, match=r"leg4.*t = 0\.7"):
        check_limits(traj, lower=model.coord_lower[:6], upper=model.coord_upper[:6],
                     joint_names=list(model.active_names))


def test_platform_turned_into_the_singular_pose_names_the_time():
    """Turning the platform about its vertical axis by 90° from home reaches the classic
    singularity of the symmetric platform: the warning names the module and the time."""
    v = STEWART.validate({"stroke_min": -1.0, "stroke_max": 1.0})
    t = np.linspace(0.0, 1.0, 101)
    turn = np.radians(100.0) * t
    p = np.tile([0.0, 0.0, v["h"]], (len(t), 1))
    R = rotations(0 * t, 0 * t, turn)
    _, _, L0 = home_legs(v)
    q = ik_lengths(v, R, p) - L0
    model = stewart_alone({"stroke_min": -1.0, "stroke_max": 1.0}).build()
    with pytest.warns(ConditioningWarning, match=r"1_stewart_platform.*singular.*t = 0\.9 s"):
        evaluate(model, t, q, 0 * q, 0 * q)



def test_planar_and_ball_cuts_in_one_robot_share_xyz_pin_forces():
    """A five-bar on a Stewart platform held at home: the five-bar's (x, z) cut force reads
    (x, 0, z), equal to its value in a robot without ball cuts (1e-9 relative)."""
    t = np.linspace(0.0, 1.0, 5)
    alone = RobotSpec.from_sequence("7").build()
    mixed = RobotSpec.from_sequence("11 7").build()
    q = np.zeros((5, 8))
    q[:, 6:] = 0.2 * np.sin(3 * t)[:, None]
    ref = evaluate(alone, t, q[:, 6:], 0 * q[:, 6:], 0 * q[:, 6:])["pin_force"]
    got = evaluate(mixed, t, q, 0 * q, 0 * q)["pin_force"]
    assert got.shape == (5, 6, 3)
    assert np.abs(got[:, 5, 1]).max() == 0.0
    assert np.abs(got[:, 5, [0, 2]] - ref[:, 0]).max() <= 1e-9 * np.abs(ref).max()


def test_axis_cuts_beside_ball_cuts_keep_their_moments_in_pin_moment():
    """A spherical shoulder on a Stewart platform held at home: the shoulder's axis cuts have
    zero force in the three-component pin_force and their constraint moments in pin_moment,
    equal to those of the shoulder alone (1e-9 relative); the ball cuts have no moment."""
    t = np.linspace(0.0, 1.0, 5)
    alone = RobotSpec.from_sequence("9").build()
    mixed = RobotSpec.from_sequence("11 9").build()
    q = np.zeros((5, 9))
    q[:, 6:] = 0.2 * np.sin(3 * t)[:, None]
    ref = evaluate(alone, t, q[:, 6:], 0 * q[:, 6:], 0 * q[:, 6:])
    got = evaluate(mixed, t, q, 0 * q, 0 * q)
    assert got["pin_force"].shape == (5, 7, 3) and got["pin_moment"].shape == (5, 7, 2)
    assert not np.any(got["pin_force"][:, 5:]) and not np.any(got["pin_moment"][:, :5])
    assert np.abs(got["pin_force"][:, :5]).max() > 0
    m_ref = ref["pin_moment"]
    assert np.abs(m_ref).max() > 0
    assert np.abs(got["pin_moment"][:, 5:] - m_ref).max() <= 1e-9 * np.abs(m_ref).max()
