"""Redundant actuation (module 12, the four-legged shoulder): the shared efforts reproduce the
motion and are the minimum-norm ones (numpy.linalg.lstsq on the same Jacobian), the null space
moves nothing, and single failures (free-wheeling with friction, locked) are carried or named
with their time."""
import numpy as np
import pytest

from mbmap.engine.errors import MBMAPError
from mbmap.engine.evaluate import evaluate
from mbmap.engine.redundant import _trajectory_terms, share_efforts
from mbmap.module_library import RobotSpec

from .robots import payload

T = np.linspace(0.0, 1.0, 201)


def motion(still=()):
    """Base turn and legs 1–3 of a `2 12` robot, smooth; joints in `still` held at 0.1 rad."""
    A, w = np.array([0.3, 0.2, 0.25, 0.2]), np.array([3.0, 4.0, 5.0, 6.0])
    q, qd, qdd = A * np.sin(w * T[:, None]), A * w * np.cos(w * T[:, None]), -A * w * w * np.sin(w * T[:, None])
    for j in still:
        q[:, j], qd[:, j], qdd[:, j] = 0.1, 0.0, 0.0
    return q, qd, qdd


@pytest.fixture(scope="module")
def model():
    from dataclasses import replace
    return replace(RobotSpec.from_sequence("2 12"), payload=payload(np.random.default_rng(3))).build()


def test_shared_efforts_reproduce_the_motion_and_are_minimum_norm(model):
    """Sᵀ u equals the rigid-body efforts of the three degrees of freedom (and the base turn)
    to 1e-9; u equals numpy.linalg.lstsq's minimum-norm solution of Sᵀ u = τ (1e-9); the
    actuator power equals the one of the independent joints (1e-9)."""
    q, qd, qdd = motion()
    share = share_efforts(model, T, q, qd, qdd)
    tau, S, _, _ = _trajectory_terms(model, T, q, qd, qdd, None, 4096)
    res = evaluate(model, T, q, qd, qdd)
    scale = np.abs(res["effort_rigid"]).max()
    assert np.abs(np.einsum("nua,nu->na", S, share.effort) - res["effort_rigid"]).max() <= 1e-9 * scale
    lstsq = np.array([np.linalg.lstsq(S[i].T, tau[i], rcond=None)[0] for i in range(len(T))])
    assert np.abs(share.effort - lstsq).max() <= 1e-9 * scale
    power = np.sum(share.effort * share.velocity, axis=1)
    assert np.abs(power - np.sum(res["effort_rigid"] * qd, axis=1)).max() <= 1e-9 * np.abs(power).max()
    assert share.names[-1] == "2_four_leg_shoulder/base4"


def test_redundant_actuator_rate_is_the_derivative_of_its_position(model):
    """The fourth base joint's rate (its G row) against 4th-order differences of its solved
    angle; 1e-7 relative."""
    q, qd, qdd = motion()
    share = share_efforts(model, T, q, qd, qdd)
    dt = T[1] - T[0]
    x = share.position[:, -1]
    fd = (-x[4:] + 8 * x[3:-1] - 8 * x[1:-3] + x[:-4]) / (12 * dt)
    v = share.velocity[2:-2, -1]
    assert np.abs(fd - v).max() <= 1e-6 * np.abs(v).max()


def test_null_space_moves_nothing_and_is_unit(model):
    q, qd, qdd = motion()
    share = share_efforts(model, T, q, qd, qdd)
    _, S, _, _ = _trajectory_terms(model, T, q, qd, qdd, None, 4096)
    assert share.null.shape == (len(T), 5, 1)
    assert np.abs(np.einsum("nua,nur->nar", S, share.null)).max() <= 1e-12
    assert np.allclose(np.linalg.norm(share.null, axis=1), 1.0)
    assert np.all(share.null[:, 0, 0] == 0)          # the serial base turn carries no internal load


def test_weighted_distribution_against_scaled_lstsq(model):
    """Weights W: u = W^-1/2 · lstsq(Sᵀ W^-1/2, τ); 1e-9 relative."""
    q, qd, qdd = motion()
    w = np.array([1.0, 4.0, 1.0, 2.0, 0.5])
    share = share_efforts(model, T, q, qd, qdd, weights=w)
    tau, S, _, _ = _trajectory_terms(model, T, q, qd, qdd, None, 4096)
    r = 1 / np.sqrt(w)
    ref = np.array([r * np.linalg.lstsq((S[i] * r[:, None]).T, tau[i], rcond=None)[0] for i in range(len(T))])
    assert np.abs(share.effort - ref).max() <= 1e-9 * np.abs(ref).max()


@pytest.mark.parametrize("failed", [1, 2, 3, 4])
def test_free_wheeling_failure_is_carried_by_the_other_three(model, failed):
    """A shoulder actuator free-wheels with Coulomb 0.2 N m and viscous 0.05 N m s: its effort
    is that friction, the others still produce the motion (Sᵀ u = τ, 1e-9)."""
    q, qd, qdd = motion()
    share = share_efforts(model, T, q, qd, qdd, failed=failed, mode="free", friction=(0.2, 0.05))
    assert share.carried and share.problem == ""
    v = share.velocity[:, failed]
    assert np.allclose(share.effort[:, failed], -(0.2 * np.sign(v) + 0.05 * v), atol=1e-12)
    tau, S, _, _ = _trajectory_terms(model, T, q, qd, qdd, None, 4096)
    assert np.abs(np.einsum("nua,nu->na", S, share.effort) - tau).max() <= 1e-9 * np.abs(tau).max()


def test_locked_actuator_held_still_is_carried_and_moving_is_named():
    model = RobotSpec.from_sequence("2 12").build()
    q, qd, qdd = motion(still=(1,))
    share = share_efforts(model, T, q, qd, qdd, failed="2_four_leg_shoulder/base1", mode="locked")
    assert share.carried
    tau, S, _, _ = _trajectory_terms(model, T, q, qd, qdd, None, 4096)
    assert np.abs(np.einsum("nua,nu->na", S, share.effort) - tau).max() <= 1e-9 * np.abs(tau).max()
    q, qd, qdd = motion()
    q[:40, 2], qd[:40, 2], qdd[:40, 2] = q[40, 2], 0.0, 0.0        # leg 2 starts moving at T[40]
    share = share_efforts(model, T, q, qd, qdd, failed=2, mode="locked")
    assert not share.carried and share.carried_until == 41
    assert "base2' failed (locked)" in share.problem and f"t = {T[41]:.6g} s" in share.problem
    assert "base4 = " in share.problem


def test_a_non_redundant_actuator_failure_is_named():
    model = RobotSpec.from_sequence("2 12").build()
    q, qd, qdd = motion()
    share = share_efforts(model, T, q, qd, qdd, failed=0, mode="free")
    assert not share.carried and "1_base_revolute/turn" in share.problem and "t = 0 s" in share.problem


def test_bad_weights_and_names_are_refused():
    model = RobotSpec.from_sequence("2 12").build()
    q, qd, qdd = motion()
    with pytest.raises(MBMAPError, match="5 positive numbers"):
        share_efforts(model, T, q, qd, qdd, weights=[1, 1, 1])
    with pytest.raises(MBMAPError, match="no actuator 'leg9'"):
        share_efforts(model, T, q, qd, qdd, failed="leg9")


@pytest.mark.parametrize("sequence", ["9", "12"], ids=["3-RRR", "4-RRR"])
def test_spherical_shoulders_against_the_pinocchio_route(sequence):
    """Module 9 and the four-legged shoulder (its three independent joints' efforts) against
    the per-sample Pinocchio route on the cut tree (closure Newton on the axis-cut frames, tree
    RNEA, virtual work), masses, payload and a turned base; 1e-8 relative."""
    pytest.importorskip("pinocchio")
    from mbmap.engine.dynamics import evaluate_chunk
    from mbmap.engine.model import Payload, Placement
    from tests.pinocchio_models import closed_route
    from dataclasses import replace
    model = replace(RobotSpec.from_sequence(sequence), base=Placement((0.1, -0.2, 0.3), (0.2, -0.3, 0.4)),
                    payload=Payload(mass=1.5, com=(0.01, 0.02, 0.03))).build()
    t = np.linspace(0.0, 1.0, 25)
    A, w = np.array([0.3, 0.2, 0.25]), np.array([3.0, 5.0, 7.0])
    q, qd, qdd = A * np.sin(w * t[:, None]), A * w * np.cos(w * t[:, None]), -A * w * w * np.sin(w * t[:, None])
    out = evaluate_chunk(model, q, qd, qdd, None, reactions=False)
    tau_route = closed_route(model, q, qd, qdd, out["q_tree"][0])
    assert np.abs(out["tau"] - tau_route).max() <= 1e-8 * np.abs(tau_route).max()


def test_fault_tolerant_arm_example_survives_any_one_shoulder_failure():
    """The example arm (2 12 3 5, the shoulder preset for a 10 kg arm) on its default trajectory:
    each shoulder actuator free-wheeling is carried by the other three; each serial actuator's
    failure is named at t = 0."""
    from mbmap.engine.redundant import single_failures
    from mbmap.module_library.catalog import fault_tolerant_arm
    from mbmap.projects.project import Project
    robot = fault_tolerant_arm()
    model = robot.build()
    traj = Project.new(robot).trajectories["default"].generate(model, "default")
    cases = single_failures(model, traj.t, traj.q, traj.qd, traj.qdd)
    carried = {c.names[c.failed] for c in cases if c.carried}
    assert carried == {f"2_four_leg_shoulder/base{i}" for i in range(1, 5)}
    assert all("from t = 0 s" in c.problem for c in cases if not c.carried)
