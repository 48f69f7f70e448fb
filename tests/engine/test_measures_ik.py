"""Kinematic measures and inverse kinematics: closed-form manipulability of a planar two-link
arm, workspace maps that respect closed-chain assembly, and IK round trips through forward
kinematics (serial and closed-chain arms)."""
import numpy as np
import pytest

from mbmap.engine.ik import inverse_kinematics
from mbmap.engine.measures import condition_number, manipulability, tool_kinematics, workspace_map
from mbmap.module_library import ModuleSpec, RobotSpec
from mbmap.module_library.catalog import puma560_from_dh, t3_776


def two_link():
    """Two elbows with parallel axes: a planar 2R arm of links 0.4 and 0.3 m."""
    return RobotSpec((ModuleSpec("elbow_revolute", {"h_j": 0.0, "L_out": 0.4}),
                      ModuleSpec("elbow_revolute", {"h_j": 0.0, "L_out": 0.3}))).build()


def test_planar_two_link_manipulability_closed_form():
    """For a 2R arm the in-plane manipulability is l1 l2 |sin q2| (Yoshikawa)."""
    model = two_link()
    q = np.column_stack([np.linspace(-1, 1, 9), np.linspace(0.2, 2.8, 9)])
    J = tool_kinematics(model, q)["jacobian"]
    w = manipulability(J, rows=[0, 2])          # x and z: the arm's plane
    assert np.allclose(w, 0.4 * 0.3 * np.abs(np.sin(q[:, 1])), rtol=1e-12)
    assert np.all(np.isfinite(condition_number(J, rows=[0, 2])))
    straight = tool_kinematics(model, np.zeros((1, 2)))["jacobian"]
    assert condition_number(straight, rows=[0, 2])[0] == np.inf


def test_workspace_map_marks_poses_that_do_not_assemble():
    """A five-bar whose rod is just long enough near home: far poses cannot close and are
    marked invalid; valid points all satisfy the reach bound of the arm."""
    model = RobotSpec((ModuleSpec("five_bar", {"q1_min": -3, "q1_max": 3, "q2_min": -3,
                                               "q2_max": 3, "s": 0.15}),)).build()
    ws = workspace_map(model, 2000, seed=1)
    assert 0 < ws["valid"].sum() < 2000
    reach = 0.5 + 0.5          # upper arm + forearm to the output
    d = np.linalg.norm(ws["points"][ws["valid"]] - np.array([0, 0, 0.2]), axis=1)
    assert d.max() <= reach + 1e-9
    assert np.all(ws["manipulability"][~ws["valid"]] == 0)


@pytest.mark.parametrize("make", [puma560_from_dh, t3_776], ids=["puma560", "t3_776"])
def test_ik_round_trip(make):
    """Random reachable poses (forward kinematics of random joint positions): IK from a
    perturbed start reaches them to 1e-9 m and 1e-9 rad."""
    model = make().build()
    rng = np.random.default_rng(0)
    lo, hi = model.coord_lower[:6], model.coord_upper[:6]
    q_true = rng.uniform(0.5 * lo, 0.5 * hi, (12, 6))
    target = tool_kinematics(model, q_true)
    res = inverse_kinematics(model, target["position"], target["rotation"],
                             q_true + rng.normal(scale=0.05, size=q_true.shape))
    assert res.converged.all()
    check = tool_kinematics(model, res.q)
    assert np.abs(check["position"] - target["position"]).max() <= 1e-9
    assert np.abs(check["rotation"] - target["rotation"]).max() <= 1e-9


def test_ik_position_only_respects_limits():
    model = two_link()
    target = np.array([[0.3, 0.0, 0.45]])
    res = inverse_kinematics(model, target, q0=np.array([0.3, 0.5]))
    assert res.converged.all()
    assert np.all(res.q >= model.coord_lower[:2]) and np.all(res.q <= model.coord_upper[:2])
    assert np.abs(tool_kinematics(model, res.q)["position"] - target).max() <= 1e-9


def test_reach_of_a_chain_that_stands_straight_at_home():
    """A base revolute and two elbows stand in one straight line at zero angles, the farthest
    the tool can be from the base origin (triangle inequality): the sampled reach stays below
    that distance and closes in on it as samples grow."""
    from mbmap.engine.measures import reach
    model = RobotSpec.from_sequence("2 3 3").build()
    straight = np.linalg.norm(tool_kinematics(model, np.zeros((1, 3)))["position"][0]
                              - model.base_position)
    estimates = [reach(model, n) for n in (100, 3000, 100000)]
    assert all(r <= straight * (1 + 1e-12) for r in estimates)
    assert estimates == sorted(estimates) and estimates[-1] >= straight * (1 - 1e-4)
