"""Every library module (in a small chain) and the T3-776, along random smooth trajectories
with random base motion and payload: power balance, linearity in the accelerations, the static
Jacobian relation, the velocity Jacobian, and the batched tree passes against the oracle."""
from dataclasses import replace

import zlib

import numpy as np
import pytest

from mbmap.engine.actuator_space import bias_forces, mass_matrix
from mbmap.engine.base_motion import BaseMotion
from mbmap.engine.dynamics import base_frame_motion, evaluate_chunk, inverse_dynamics
from mbmap.engine.evaluate import evaluate

from .oracle import rnea_one
from .robots import ALL, base_motion, payload, robot, smooth_motion

DT = 1e-3
T = np.arange(0.0, 1.0 + DT / 2, DT)


def ddt(x):
    """Fourth-order central difference of samples at DT (drops two samples at each end)."""
    return (-x[4:] + 8 * x[3:-1] - 8 * x[1:-3] + x[:-4]) / (12 * DT)


@pytest.mark.parametrize("gravity_on", [True, False], ids=["gravity", "no-gravity"])
@pytest.mark.parametrize("name", ALL)
def test_power_balance(name, gravity_on):
    """d(KE)/dt = Σ effort·qd + base power + tool-wrench power + gravity power, by fourth-order
    central differences at 1 ms; tolerance 1e-7 of the largest power term (the difference
    formula's own error is below 1e-9 of it)."""
    rng = np.random.default_rng(zlib.crc32(f"{name}{gravity_on}".encode()))
    spec = replace(robot(name), payload=payload(rng),
                   gravity=(0, 0, -9.81) if gravity_on else (0, 0, 0))
    model = spec.build()
    q, qd, qdd = smooth_motion(model, T, rng)
    base = base_motion(T, rng, vertical_spin_only=gravity_on)
    res = evaluate(model, T, q, qd, qdd, base)
    dke = ddt(res["kinetic_energy"])
    terms = [np.sum(res["effort"] * qd, axis=1), res["base_power"], res["tool_power"],
             res["gravity_power"]]
    power = sum(terms)[2:-2]
    scale = max(np.abs(x).max() for x in terms)
    assert np.abs(dke - power).max() <= 1e-7 * scale
    if gravity_on:  # potential energy with a still base: d(PE)/dt = -gravity power
        res0 = evaluate(model, T, q, qd, qdd)
        dpe = ddt(res0["potential_energy"])
        assert np.abs(dpe + res0["gravity_power"][2:-2]).max() <= 1e-7 * max(1.0, np.abs(dpe).max())
    assert res["closure_residual"].max() <= 1e-10


@pytest.mark.parametrize("name", ALL)
def test_linear_in_accelerations(name):
    """effort(q, qd, qdd) = M(q) qdd + h(q, qd), M from unit accelerations; 1e-9 relative."""
    rng = np.random.default_rng(1)
    model = replace(robot(name), payload=payload(rng)).build()
    t = np.linspace(0, 1, 40)
    q, qd, _ = smooth_motion(model, t, rng)
    qdd = rng.normal(size=q.shape) * 3
    base = base_motion(t, rng)
    tau = inverse_dynamics(model, q, qd, qdd, base)
    M = mass_matrix(model, q)
    h = bias_forces(model, q, qd, base)
    pred = np.einsum("nij,nj->ni", M, qdd) + h
    assert np.abs(tau - pred).max() <= 1e-9 * np.abs(tau).max()
    assert np.abs(M - M.transpose(0, 2, 1)).max() <= 1e-9 * np.abs(M).max()
    assert np.all(np.linalg.eigvalsh(M)[:, 0] > 0)


@pytest.mark.parametrize("name", ALL)
def test_static_wrench_through_jacobian(name):
    """Without gravity and motion, holding a tool wrench w (applied to the tool, world frame)
    takes effort = -Jᵀ w; 1e-9 relative."""
    rng = np.random.default_rng(2)
    base_spec = replace(robot(name), gravity=(0, 0, 0))
    t = np.linspace(0, 1, 6)
    q, _, _ = smooth_motion(base_spec.build(), t, rng)
    zero = np.zeros_like(q)
    res = evaluate(base_spec.build(), t, q, zero, zero, jacobian=True)
    for k in range(len(t)):
        f, n = rng.normal(size=3) * 10, rng.normal(size=3)
        R = res["tool_rotation"][k]
        model = replace(base_spec, payload=replace(base_spec.payload, force=tuple(R.T @ f),
                                                   moment=tuple(R.T @ n))).build()
        tau = inverse_dynamics(model, q[k:k + 1], zero[:1], zero[:1])[0]
        expected = -res["jacobian"][k].T @ np.concatenate([f, n])
        assert np.abs(tau - expected).max() <= 1e-9 * max(1.0, np.abs(expected).max())


@pytest.mark.parametrize("name", ALL)
def test_velocity_jacobian(name):
    """Tool point velocity = J qd, against central differences of the tool position (1 ms)."""
    rng = np.random.default_rng(3)
    model = robot(name).build()
    q, qd, qdd = smooth_motion(model, T[:200], rng)
    res = evaluate(model, T[:200], q, qd, qdd, jacobian=True)
    v_fd = ddt(res["tool_position"])
    v_j = np.einsum("nij,nj->ni", res["jacobian"][:, :3], qd)[2:-2]
    assert np.abs(v_fd - v_j).max() <= 1e-8 * max(1.0, np.abs(v_j).max())


@pytest.mark.parametrize("name", ALL)
def test_batched_tree_against_oracle(name):
    """The batched tree passes against the loop-over-samples oracle, all tree coordinates
    (passive ones included, with the loop solution as their motion); 1e-12 relative."""
    rng = np.random.default_rng(4)
    model = replace(robot(name), payload=payload(rng)).build()
    t = np.linspace(0, 1, 25)
    q, qd, qdd = smooth_motion(model, t, rng)
    base = base_motion(t, rng, vertical_spin_only=False)
    out = evaluate_chunk(model, q, qd, qdd, base, reactions=False)
    w0, wd0, a0, _ = base_frame_motion(model, base, len(t))
    for k in range(len(t)):
        expected = rnea_one(model, out["q_tree"][k], out["qd_tree"][k], out["qdd_tree"][k],
                            w0[:, k], wd0[:, k], a0[:, k], model.tool_force, model.tool_moment)
        got = out["tau_tree"][k]
        assert np.abs(got - expected).max() <= 1e-12 * max(1.0, np.abs(expected).max())


def test_still_base_equals_no_base():
    model = robot("seven_bar").build()
    rng = np.random.default_rng(5)
    q, qd, qdd = smooth_motion(model, T[:50], rng)
    assert np.array_equal(inverse_dynamics(model, q, qd, qdd, BaseMotion()),
                          inverse_dynamics(model, q, qd, qdd))


@pytest.mark.parametrize("name", ["wrist", "seven_bar", "spherical_parallel"])
def test_bias_splits_into_coriolis_and_gravity(name):
    """h(q, qd) = Coriolis/centrifugal(q, qd) + gravity(q) on a still base without a tool
    wrench, and the Coriolis part is quadratic in the rates; 1e-9 relative."""
    from mbmap.engine.actuator_space import coriolis_forces, gravity_forces
    rng = np.random.default_rng(8)
    model = robot(name).build()
    t = np.linspace(0, 1, 20)
    q, qd, _ = smooth_motion(model, t, rng)
    h = bias_forces(model, q, qd)
    c, g = coriolis_forces(model, q, qd), gravity_forces(model, q)
    assert np.abs(h - c - g).max() <= 1e-9 * np.abs(h).max()
    assert np.allclose(coriolis_forces(model, q, 2 * qd), 4 * c, rtol=1e-9, atol=1e-12)
