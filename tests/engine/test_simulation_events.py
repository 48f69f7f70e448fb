"""Forward dynamics ends with an answer: it stops at a loop's near-singular pose or a joint
limit, keeps what was simulated with the reason and the time in seconds, warns at most once,
and reports progress."""
import warnings

import numpy as np
import pytest

from mbmap.engine.errors import ConditioningWarning
from mbmap.engine.simulate import SINGULAR_STOP, simulate
from mbmap.module_library import RobotSpec
from mbmap.projects.trajectory_spec import default_trajectory_spec


def _falling(sequence):
    model = RobotSpec.from_sequence(sequence).build()
    q0 = default_trajectory_spec(model).generate(model).q[0]
    return model, q0


def test_free_fall_into_a_singular_pose_stops_there():
    """The default `2 8 5` arm falling from its default pose drives the seven-bar to a
    near-singular pose: the run stops there (it used to crawl for minutes and fail)."""
    model, q0 = _falling("2 8 5")
    seen = []
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sim = simulate(model, 1.0, q0, rate=500, rtol=1e-7, atol=1e-9,
                       progress=lambda t, d: seen.append((t, d)))
    assert "module '2_seven_bar' reached a near-singular pose" in sim.stop_reason
    assert f"t = {sim.simulated:.6g} s" in sim.stop_reason
    assert 0.1 < sim.simulated < 1.0 and sim.t[-1] == sim.simulated
    assert len(sim.t) == len(sim.q) == len(sim.effort) and np.all(np.diff(sim.t) > 0)
    assert len([w for w in caught if issubclass(w.category, ConditioningWarning)]) <= 1
    assert sim.n_evaluations < 2000
    ts = [t for t, _ in seen]
    assert ts == sorted(ts) and ts[-1] <= sim.simulated and {d for _, d in seen} == {1.0}
    # the stop is where the loop's condition number passes the threshold, not before
    from mbmap.engine.loops import solve_all
    z = np.zeros_like(sim.q)
    cond = np.max([mc.condition for mc in solve_all(model, sim.q.T, z.T, z.T).modules], axis=0)
    assert cond[:-1].max() < SINGULAR_STOP and cond[-1] > 0.5 * SINGULAR_STOP


def test_joint_limit_stops_at_the_limit():
    """A single elbow falls under gravity through its upper limit: the run stops at the
    crossing, located to 1e-9 rad, the reason naming the joint, the limit and the time."""
    spec = RobotSpec.from_sequence("3").with_param(0, "q_max", 0.5)
    model = spec.build()
    sim = simulate(model, 2.0, np.array([0.2]), rate=200)
    assert "joint '1_elbow_revolute/pitch' reached its upper limit 0.5" in sim.stop_reason
    assert f"t = {sim.simulated:.6g} s" in sim.stop_reason
    assert abs(sim.q[-1, 0] - 0.5) <= 1e-9 and np.all(sim.q[:-1, 0] < 0.5)


def test_a_run_without_events_simulates_the_whole_duration():
    model = RobotSpec.from_sequence("3").build()
    done = []
    sim = simulate(model, 0.2, np.array([0.1]), rate=100, progress=lambda t, d: done.append(t))
    assert sim.stop_reason == "" and sim.simulated == pytest.approx(0.2) and len(sim.t) == 21
    assert done[-1] == 0.2
