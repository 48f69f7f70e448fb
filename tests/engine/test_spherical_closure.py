"""The spherical closure kernel (axis cuts, revolute joints) against the general kernel, its
oracle: residual, Jacobian and bias on random poses, and whole trajectories' results."""
import dataclasses

import numpy as np
import pytest

from mbmap.engine import trajectory as tr
from mbmap.engine.closure_geometry import GeneralClosure
from mbmap.engine.evaluate import evaluate
from mbmap.engine.planar_closure import PlanarClosure, closure_kernel
from mbmap.engine.spherical_closure import SphericalClosure
from mbmap.module_library import ModuleSpec, RobotSpec

GEOMETRIES = {
    "agile eye": {},
    "other branches": {"branch_2": -1.0, "branch_3": -1.0},
    "inclined axes": {"beta": np.radians(40.0), "gamma": np.radians(65.0),
                      "alpha1": np.radians(70.0), "alpha2": np.radians(100.0)},
    "asymmetric legs": {"own_legs": 1.0, "alpha1": np.radians(80.0), "alpha1_2": np.radians(70.0),
                        "alpha2_2": np.radians(110.0), "alpha2_3": np.radians(105.0),
                        "proximal_2_mass": 3.0, "distal_3_mass": 0.25},
}


def _model(params, sequence=None):
    spec = RobotSpec.from_sequence(sequence) if sequence else RobotSpec(
        (ModuleSpec("spherical_parallel", params),))
    return spec.build()


def _spherical(model):
    return next(m.structure for m in model.modules if m.structure.has_loops)


def test_kernel_chosen_by_structure():
    st = _spherical(_model({}))
    assert isinstance(closure_kernel(st), SphericalClosure)
    # a module of the same structure under another name (a plugin) gets it too
    plugin = dataclasses.replace(st, name="my_shoulder")
    assert isinstance(closure_kernel(plugin), SphericalClosure)
    for seq in ("6", "7", "8"):     # planar loops keep theirs
        planar = _spherical(_model(None, seq))
        assert isinstance(closure_kernel(planar), PlanarClosure)
        assert not SphericalClosure.applies(planar)


@pytest.mark.parametrize("name", sorted(GEOMETRIES))
def test_residual_jacobian_bias_equal_the_general_kernel(name):
    st = _spherical(_model(GEOMETRIES[name]))
    fast, oracle = SphericalClosure(st), GeneralClosure(st)
    rng = np.random.default_rng(7)
    q = rng.uniform(-np.pi, np.pi, (200, 7))
    qd = rng.normal(0.0, 3.0, (200, 7))
    res, jac = fast.evaluate(q)
    res_o, jac_o = oracle.evaluate(q)
    np.testing.assert_allclose(res, res_o, rtol=0, atol=1e-12)
    np.testing.assert_allclose(jac, jac_o, rtol=0, atol=1e-12)
    np.testing.assert_allclose(fast.bias(q, qd), oracle.bias(q, qd), rtol=0, atol=1e-12)
    # bias without a cached evaluate at the same q
    np.testing.assert_allclose(SphericalClosure(st).bias(q.copy(), qd), oracle.bias(q, qd),
                               rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", ["agile eye", "asymmetric legs"])
def test_trajectory_results_equal_the_general_kernel(name):
    model = _model(GEOMETRIES[name])
    t = tr.sinusoid(q0=np.full(3, 0.3), amplitude=0.25, frequency=1.0, duration=1.0,
                    n_samples=201, phase=np.linspace(0.0, 1.0, 3))
    st = _spherical(model)
    assert isinstance(closure_kernel(st), SphericalClosure)
    fast = evaluate(model, t.t, t.q, t.qd, t.qdd).arrays
    object.__setattr__(st, "_kernel", GeneralClosure(st))
    try:
        oracle = evaluate(model, t.t, t.q, t.qd, t.qdd).arrays
    finally:
        object.__setattr__(st, "_kernel", None)
    for key in ("effort", "q_passive", "qdd_passive", "pin_moment", "joint_force", "joint_moment"):
        np.testing.assert_allclose(fast[key], oracle[key], rtol=0, atol=1e-10, err_msg=key)
