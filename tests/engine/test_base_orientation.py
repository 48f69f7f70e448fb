"""A turning platform (sampled base orientation): gravity stays fixed in the world while the
base turns. Checked against an independent route, the same motion made by an extra revolute
module in front of the robot, its axis horizontal so that gravity turns in the robot's base."""
import numpy as np

from mbmap.engine.base_motion import BaseMotion, euler_xyz_batch
from mbmap.engine.evaluate import evaluate
from mbmap.engine.model import Placement
from mbmap.engine.rotations import euler_xyz, rot_x
from mbmap.module_library import ModuleSpec, RobotSpec

T = np.linspace(0.0, 1.0, 201)
TILT = np.radians(90.0)                  # the turning axis along the world's −y: horizontal


def _motion(k):
    """The turn q0 (N,) and the robot's k joint motions (N, k): smooth sines, rad."""
    w = np.arange(1, k + 2)
    q = 0.6 * np.sin(np.outer(T, w) * 2.1 + 0.3 * w)
    qd = 0.6 * 2.1 * w * np.cos(np.outer(T, w) * 2.1 + 0.3 * w)
    qdd = -0.6 * (2.1 * w) ** 2 * np.sin(np.outer(T, w) * 2.1 + 0.3 * w)
    return q, qd, qdd


def test_a_turning_platform_equals_an_extra_revolute_module():
    robot = (ModuleSpec("elbow_revolute"), ModuleSpec("wrist"))
    q, qd, qdd = _motion(4)
    # Route 1: a base revolute module (axis = its input z, turned horizontal by the base
    # placement) carries the robot; its output frame sits on the axis.
    turner = ModuleSpec("base_revolute")
    with_module = RobotSpec((turner, *robot), connections=((0, 0, 0),) * len(robot),
                            base=Placement(euler=(TILT, 0.0, 0.0))).build()
    ref = evaluate(with_module, T, q, qd, qdd)
    # Route 2: the robot alone on a platform turned by the same angle about the same axis.
    alone = RobotSpec(robot).build()
    axis = rot_x(TILT) @ [0.0, 0.0, 1.0]
    h_out = with_module.modules[0].structure.output.position      # on the axis
    base = BaseMotion(omega=np.outer(qd[:, 0], axis), omega_dot=np.outer(qdd[:, 0], axis),
                      accel=(0.0, 0.0, 0.0), velocity=(0.0, 0.0, 0.0),
                      orientation=np.column_stack([np.full(len(T), TILT), 0 * T, q[:, 0]]))
    assert np.allclose(h_out[:2], 0.0)
    got = evaluate(alone, T, q[:, 1:], qd[:, 1:], qdd[:, 1:], base)
    scale = np.abs(ref["effort"]).max()
    np.testing.assert_allclose(got["effort"], ref["effort"][:, 1:], rtol=0, atol=1e-10 * scale)
    # gravity really turns in the base: the level platform's efforts are far off
    level = evaluate(alone, T, q[:, 1:], qd[:, 1:], qdd[:, 1:],
                     BaseMotion(omega=base.omega, omega_dot=base.omega_dot))
    assert np.abs(level["effort"] - ref["effort"][:, 1:]).max() > 0.1 * scale


def test_power_balances_on_a_turning_platform():
    """d(KE)/dt = Σ effort·qd + base power + gravity power, with gravity turned per sample."""
    alone = RobotSpec((ModuleSpec("elbow_revolute"), ModuleSpec("wrist"))).build()
    dt = 1e-3
    t = np.arange(0.0, 0.5 + dt / 2, dt)
    ang = np.column_stack([0.4 * np.sin(3 * t), 0.3 * t, 0.2 * np.cos(2 * t)])
    R = euler_xyz_batch(ang)
    Rd = np.gradient(R, dt, axis=0)
    W = np.einsum("nij,nkj->nik", Rd, R)                 # Ṙ Rᵀ = [ω]×, in the world
    omega = np.column_stack([W[:, 2, 1], W[:, 0, 2], W[:, 1, 0]])
    base = BaseMotion(omega=omega, omega_dot=np.gradient(omega, dt, axis=0), orientation=ang)
    q = 0.3 * np.sin(np.outer(t, [1.0, 2.0, 3.0, 1.5]))
    qd = 0.3 * np.array([1.0, 2.0, 3.0, 1.5]) * np.cos(np.outer(t, [1.0, 2.0, 3.0, 1.5]))
    qdd = -0.3 * np.array([1.0, 4.0, 9.0, 2.25]) * np.sin(np.outer(t, [1.0, 2.0, 3.0, 1.5]))
    res = evaluate(alone, t, q, qd, qdd, base)
    ke = res["kinetic_energy"]
    dke = (-ke[4:] + 8 * ke[3:-1] - 8 * ke[1:-3] + ke[:-4]) / (12 * dt)
    power = (np.sum(res["effort"] * qd, axis=1) + res["base_power"] + res["gravity_power"])[2:-2]
    assert np.abs(dke - power)[5:-5].max() <= 1e-5 * np.abs(power).max()


def test_the_batched_euler_rotation_is_the_scalar_one():
    ang = np.random.default_rng(1).uniform(-3, 3, (5, 3))
    for a, R in zip(ang, euler_xyz_batch(ang)):
        np.testing.assert_allclose(R, euler_xyz(a), atol=1e-15)

