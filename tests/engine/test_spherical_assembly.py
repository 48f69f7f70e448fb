"""The spherical shoulder's batched closure: the same assembly mode as following the path
sample by sample from home, for any leg geometry and both elbow branches, in a handful of
closure evaluations whatever the trajectory's length."""
import dataclasses

import numpy as np
import pytest

from mbmap.engine import loops
from mbmap.engine.planar_closure import closure_kernel
from mbmap.module_library import ModuleSpec, RobotSpec

GEOMETRIES = [
    {},
    {"branch_1": -1.0, "branch_2": -1.0, "branch_3": -1.0},
    {"branch_2": -1.0},
    {"beta": np.radians(40.0), "gamma": np.radians(65.0), "alpha1": np.radians(75.0),
     "alpha2": np.radians(100.0)},
    {"beta": np.radians(50.0), "gamma": np.radians(45.0), "alpha1": np.radians(80.0),
     "alpha2": np.radians(85.0), "branch_3": -1.0},
    {"own_legs": 1.0, "alpha1_2": np.radians(80.0), "alpha2_2": np.radians(100.0),
     "alpha1_3": np.radians(97.0), "alpha2_3": np.radians(85.0)},
]


def _path_following(model, qa):
    """Passive angles (n, 4) from the sample-by-sample continuation (no assembly guess)."""
    info = model.modules[0]
    st = dataclasses.replace(info.structure, assembly_guess=None)
    kernel = closure_kernel(st)
    info = dataclasses.replace(info, structure=st)
    guess, _ = loops._continuation(kernel, info, qa, None, None)
    q, *_ = loops._newton(kernel, info, qa, guess, None)
    return q[:, 3:]


def _random_smooth(rng, n, centre_spread=0.45, amplitude=0.35):
    t = np.linspace(0.0, 1.0, n)[:, None]
    centre = rng.uniform(-centre_spread, centre_spread, 3)
    w, ph = rng.uniform(1.0, 6.0, (2, 3)), rng.uniform(0, 2 * np.pi, (2, 3))
    a = rng.uniform(0.3, 1.0, (2, 3)) * amplitude / 2
    return centre + sum(a[i] * np.sin(w[i] * 2 * np.pi * t + ph[i]) for i in range(2))


@pytest.mark.parametrize("case", range(len(GEOMETRIES)))
def test_batched_assembly_matches_path_following(case):
    model = RobotSpec((ModuleSpec("spherical_parallel", GEOMETRIES[case]),)).build()
    rng = np.random.default_rng(20 + case)
    for _ in range(3):
        qa = _random_smooth(rng, 60)
        reference = _path_following(model, qa)
        closure = loops.solve_all(model, qa.T, np.zeros((3, 60)), np.zeros((3, 60)))
        np.testing.assert_allclose(closure.q_p.T, reference, rtol=0, atol=1e-10)
        assert closure.modules[0].iterations == 0          # the batched start is already closed
        guess = model.modules[0].structure.assembly_guess(qa)
        np.testing.assert_allclose(guess, reference, rtol=0, atol=1e-10)


def test_closure_cost_does_not_grow_with_the_samples(monkeypatch):
    """The start is batched: the general closure is evaluated a fixed number of times (the
    path-following start evaluated it about twice per 0.05 rad of motion, one sample at a time)."""
    model = RobotSpec.from_sequence("9").build()
    kernel = closure_kernel(model.modules[0].structure)
    calls = []
    evaluate = kernel.evaluate
    monkeypatch.setattr(kernel, "evaluate", lambda q: calls.append(len(q)) or evaluate(q))
    t = np.linspace(0.0, 1.0, 500)
    qa = 0.3 + 0.25 * np.sin(2 * np.pi * np.outer([1.0, 1.3, 0.7], t) + np.array([[0.0], [1.0], [2.0]]))
    loops.solve_all(model, qa, np.zeros_like(qa), np.zeros_like(qa))
    assert calls == [500]


def test_the_platform_orientation_satisfies_every_legs_closure():
    """The batched orientation, checked against the tree's own kinematics: the platform's axes
    through the two cut legs coincide with their distal links' axes."""
    model = RobotSpec.from_sequence("9").build()
    st = model.modules[0].structure
    qa = _random_smooth(np.random.default_rng(3), 40)
    q = np.concatenate([qa, st.assembly_guess(qa)], axis=1)
    res, _ = closure_kernel(st).evaluate(q)
    assert np.abs(res).max() < 1e-13
