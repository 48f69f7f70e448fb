"""Passive angles are continuous along a trajectory (unwrapped from the first sample), in every
closed-chain module, across chunk boundaries too."""
import numpy as np
import pytest

from mbmap.engine import trajectory as tr
from mbmap.engine.evaluate import evaluate
from mbmap.module_library import ModuleSpec, RobotSpec, all_types, lookup
from mbmap.projects.trajectory_spec import default_trajectory_spec

# a four-bar whose output link's passive angle passes through ±π during the swing
CROSSING = RobotSpec((ModuleSpec("base_revolute"),
                      ModuleSpec("parallel_elbow", {"phi0": np.pi, "beta3": 0.3,
                                                    "q_min": -3.0, "q_max": 3.0})))


def _swing(model, n=401):
    return tr.sinusoid(q0=[0.0, -1.0], amplitude=[0.1, 0.6], frequency=0.5, duration=2.0,
                       n_samples=n)


@pytest.mark.parametrize("chunk", [1000, 37])
def test_angle_through_pi_is_continuous(chunk):
    model = CROSSING.build()
    t = _swing(model)
    res = evaluate(model, t.t, t.q, t.qd, t.qdd, chunk=chunk)
    q_p = res["q_passive"]
    assert np.abs(np.diff(q_p, axis=0)).max() < 0.01          # steps of the smooth swing
    assert q_p[:, 1].max() > np.pi                              # it did pass through π
    assert np.all(np.abs(q_p[0]) <= np.pi)                      # first sample in (-π, π]
    # a turn of 2π changes no pose: tool positions match the sample-by-sample solution
    i = int(np.argmax(q_p[:, 1]))
    one = evaluate(model, t.t[i:i + 1], t.q[i:i + 1], t.qd[i:i + 1], t.qdd[i:i + 1])
    turns = (q_p[i] - one["q_passive"][0]) / (2 * np.pi)
    assert np.allclose(turns, np.round(turns), atol=1e-12) and np.round(turns).any()
    assert np.abs(res["effort"][i] - one["effort"][0]).max() <= 1e-9


CLOSED = [name for name in all_types() if lookup(name).build().has_loops]


@pytest.mark.parametrize("name", CLOSED)
def test_every_closed_module_continuous(name):
    model = RobotSpec((ModuleSpec(name),)).build()
    t = default_trajectory_spec(model, rate=200.0).generate(model)
    q_p = evaluate(model, t.t, t.q, t.qd, t.qdd, chunk=64)["q_passive"]
    assert np.abs(np.diff(q_p, axis=0)).max() < 0.5
