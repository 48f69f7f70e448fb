"""Forward dynamics: energy conservation in free motion, inverse-then-forward consistency,
controllers whose tracking error shrinks with gain; closed chains stay closed."""
from dataclasses import replace

import numpy as np
import pytest

from mbmap.engine.evaluate import evaluate
from mbmap.engine.errors import MBMAPError
from mbmap.engine.simulate import (ActiveDynamics, computed_torque_controller, pd_controller,
                             simulate, trajectory_reference)

from .robots import robot


def energy(model, sim):
    res = evaluate(model, sim.t, sim.q, sim.qd, sim.qdd)
    return res["kinetic_energy"] + res["potential_energy"]


@pytest.mark.parametrize("gravity", [(0, 0, 0), (0, 0, -9.81)], ids=["no-gravity", "gravity"])
@pytest.mark.parametrize("name", ["elbow_revolute", "wrist", "five_bar", "seven_bar", "spherical_parallel"])
def test_free_motion_conserves_energy(name, gravity):
    """No efforts, no friction: kinetic + potential energy constant to 1e-6 of the kinetic
    energy's swing scale (rtol 1e-10 integration)."""
    model = replace(robot(name), gravity=gravity).build()
    k = model.n_active
    qd0 = 0.8 * np.cos(np.arange(k) + 1.0)
    sim = simulate(model, 0.2, np.zeros(k), qd0, rate=200, method="DOP853", rtol=1e-10, atol=1e-12)
    E = energy(model, sim)
    ke0 = evaluate(model, sim.t[:1], sim.q[:1], sim.qd[:1], sim.qdd[:1])["kinetic_energy"][0]
    assert np.abs(E - E[0]).max() <= 1e-6 * max(ke0, 1e-3)
    assert sim.closure_residual.max() <= 1e-10


def test_inverse_then_forward_returns_the_commanded_motion():
    """Efforts from inverse dynamics along a trajectory, fed to forward dynamics, reproduce the
    trajectory (positions to 1e-6 rad over 0.2 s)."""
    model = robot("t3_776").build()
    t = np.linspace(0, 0.2, 201)
    k = model.n_active
    A, w = 0.2 * np.ones(k), 2 * np.pi * (1 + 0.2 * np.arange(k))
    q = A * np.sin(w * t[:, None])
    qd = A * w * np.cos(w * t[:, None])
    qdd = -A * w * w * np.sin(w * t[:, None])
    tau = evaluate(model, t, q, qd, qdd)["effort"]
    dyn = ActiveDynamics(model)

    def ref(time):          # the analytic trajectory
        return A * np.sin(w * time), A * w * np.cos(w * time), -A * w * w * np.sin(w * time)
    ctrl = computed_torque_controller(dyn, ref, np.zeros(k), np.zeros(k))  # pure feedforward
    sim = simulate(model, 0.2, q[0], qd[0], effort=ctrl, rate=1000, method="DOP853",
                   rtol=1e-10, atol=1e-12)
    assert np.abs(sim.q - q).max() <= 1e-6
    assert np.abs(sim.effort - tau).max() <= 1e-5 * np.abs(tau).max()


def test_sampled_efforts_match_inverse_dynamics():
    model = robot("elbow_revolute").build()
    t = np.linspace(0, 0.4, 4001)
    q = 0.3 * np.sin(5 * t)[:, None] * np.ones(2)
    qd = 1.5 * np.cos(5 * t)[:, None] * np.ones(2)
    qdd = -7.5 * np.sin(5 * t)[:, None] * np.ones(2)
    tau = evaluate(model, t, q, qd, qdd)["effort"]
    sim = simulate(model, 0.4, q[0], qd[0], effort=(t, tau), rate=100, rtol=1e-10, atol=1e-12)
    assert np.abs(sim.q - q[::100]).max() <= 1e-5      # linear interpolation of the efforts


@pytest.mark.parametrize("controller", ["pd", "computed_torque"])
def test_tracking_error_shrinks_with_gain(controller):
    """Starting 0.05 rad off a trajectory, the error after 0.5 s is far smaller with the
    higher gain (bandwidth 5 vs 20 rad/s)."""
    model = robot("seven_bar").build()
    k = model.n_active
    t = np.linspace(0, 0.5, 501)
    q = 0.2 * np.sin(2 * np.pi * t)[:, None] * np.ones(k)
    qd = 0.4 * np.pi * np.cos(2 * np.pi * t)[:, None] * np.ones(k)
    qdd = -0.8 * np.pi ** 2 * np.sin(2 * np.pi * t)[:, None] * np.ones(k)
    ref = trajectory_reference(t, q, qd, qdd)
    dyn = ActiveDynamics(model)
    errors = []
    inertia = np.diag(dyn.terms(q[0], qd[0])[0])
    for bandwidth in (5.0, 20.0):
        kp, kd = bandwidth ** 2 * np.ones(k), 2 * bandwidth * np.ones(k)
        if controller == "pd":     # gains scaled by each joint's inertia at the start
            ctrl = pd_controller(ref, kp * inertia, kd * inertia,
                                 gravity_compensation=lambda q: dyn.terms(q, 0 * q)[1])
        else:
            ctrl = computed_torque_controller(dyn, ref, kp, kd)
        sim = simulate(model, 0.5, q[0] + 0.05, qd[0], effort=ctrl, rate=100, rtol=1e-6, atol=1e-8)
        errors.append(np.abs(sim.q[-10:] - q[::10][-10:]).max())
    assert errors[1] < 0.3 * errors[0]


def test_bad_simulation_inputs():
    model = robot("elbow_revolute").build()
    with pytest.raises(MBMAPError, match="duration"):
        simulate(model, -1.0, np.zeros(2))
    with pytest.raises(MBMAPError, match="constant effort: expected 2"):
        simulate(model, 0.1, np.zeros(2), effort=np.zeros(3))


def test_controllers_batched_efforts_equal_their_per_state_efforts():
    """What simulate records at the output samples (one batch) is what the integrator saw
    (one state at a time), for both controllers, on a closed chain with a moving base."""
    from mbmap.engine.base_motion import BaseMotion
    model = robot("seven_bar").build()
    k = model.n_active
    base = BaseMotion(omega=(0.0, 0.0, 0.3), accel=(0.2, 0.0, 0.0))
    dyn = ActiveDynamics(model, base)
    t = np.linspace(0, 0.5, 51)
    q = 0.2 * np.sin(2 * np.pi * t)[:, None] * np.ones(k)
    qd = 0.4 * np.pi * np.cos(2 * np.pi * t)[:, None] * np.ones(k)
    qdd = -0.8 * np.pi ** 2 * np.sin(2 * np.pi * t)[:, None] * np.ones(k)
    ref = trajectory_reference(t, q, qd, qdd)
    states_q, states_qd = q + 0.01, qd - 0.02
    for ctrl in (computed_torque_controller(dyn, ref, 4.0 * np.ones(k), 3.0 * np.ones(k)),
                 pd_controller(ref, 4.0 * np.ones(k), 3.0 * np.ones(k), gravity_compensation=dyn),
                 pd_controller(ref, 4.0 * np.ones(k), 3.0 * np.ones(k),
                               gravity_compensation=lambda x: dyn.terms(x, 0 * x)[1])):
        one = np.array([ctrl(*s) for s in zip(t, states_q, states_qd)])
        np.testing.assert_allclose(ctrl.batch(t, states_q, states_qd), one, rtol=1e-10,
                                   atol=1e-10 * np.abs(one).max())
