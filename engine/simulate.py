"""Forward dynamics: integrate the robot under given actuator efforts with scipy's ODE
integrators. The state is the active joints' (q, qd); closed loops' passive joints are solved
from the closure at every evaluation, so they stay on the constraint manifold by construction
(the reported closure residual shows it). Actuator rotor inertia and viscous friction enter;
Coulomb friction enters smoothed, tanh(qd / 1e-3 rad/s), so the integrator sees a continuous
right-hand side.

Efforts: None (free motion), a constant (n_a,), samples (t (M,), effort (M, n_a)) linearly
interpolated, or a callable effort(t, q, qd) -> (n_a,) — e.g. `pd_controller` or
`computed_torque_controller` tracking a trajectory.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from . import loops
from .actuator_space import bias_forces, mass_matrix
from .base_motion import BaseMotion, resolve_base
from .dynamics import evaluate_chunk
from .errors import MBMAPError
from .model import Model

COULOMB_SMOOTHING = 1e-3   # rad/s (or m/s)


class ActiveDynamics:
    """M(q) and h(q, qd) of the active joints, one state at a time, actuators included; keeps
    the last loop solution to warm-start the next evaluation."""

    def __init__(self, model: Model, base: BaseMotion | None = None):
        self.model, self.base = model, resolve_base(model, base)
        acts = model.actuators
        G = np.array([a.gear_ratio for a in acts])
        self.rotor = G * G * np.array([a.rotor_inertia for a in acts])
        self.viscous = G * G * np.array([a.viscous for a in acts])
        self.c_pos = np.abs(G) * np.array([a.coulomb for a in acts])
        self.c_neg = np.abs(G) * np.array([a.coulomb if a.coulomb_negative is None
                                           else a.coulomb_negative for a in acts])
        self.warm = None
        self.last_residual = 0.0

    def terms(self, q, qd):
        """(M (k, k), h (k,)) at one state: M qdd + h = effort. One batched evaluation of k + 2
        samples at q: unit accelerations (giving M e_j + g), the actual rates (h), and rest (g)."""
        k = self.model.n_active
        Q = np.repeat(q[None], k + 2, axis=0)
        QD = np.zeros((k + 2, k))
        QD[k] = qd
        QDD = np.zeros((k + 2, k))
        QDD[:k] = np.eye(k)
        out = evaluate_chunk(self.model, Q, QD, QDD, self.base, reactions=False, warm=self.warm)
        closure = out.get("closure")
        if closure is not None:
            self.warm = closure.last
            self.last_residual = float(max(mc.residual.max() for mc in closure.modules))
        tau = out["tau"]
        M = (tau[:k] - tau[k + 1]).T + np.diag(self.rotor)
        return M, tau[k] + self.friction(qd)

    def friction(self, qd):
        """Joint-side friction efforts, same shape as qd."""
        s = np.tanh(qd / COULOMB_SMOOTHING)
        return self.viscous * qd + np.where(s > 0, self.c_pos, self.c_neg) * s

    def rest_efforts(self, q):
        """What holds the robot still at q (k,): gravity, base motion and tool wrench."""
        tau = evaluate_chunk(self.model, q[None], np.zeros((1, len(q))), np.zeros((1, len(q))),
                             self.base, reactions=False, warm=self.warm)["tau"]
        return tau[0]

    def batch_terms(self, q, qd):
        """(M (N, k, k), h (N, k)) at N states at once (rows of q, qd)."""
        M = mass_matrix(self.model, q) + np.diag(self.rotor)
        return M, bias_forces(self.model, q, qd, self.base) + self.friction(qd)


class Controller:
    """An effort law effort(t, q, qd) -> (k,) for one state, with `batch(t (N,), q, qd (N, k))
    -> (N, k)` giving the same efforts at many states at once (what simulate records at the
    output samples)."""

    def __init__(self, one, many):
        self.one, self.batch = one, many

    def __call__(self, t, q, qd):
        return self.one(t, q, qd)


def _references(reference, t):
    """(q, qd, qdd) (N, k) of reference(t_i) at every sample time t (N,)."""
    parts = [reference(ti) for ti in t]
    return tuple(np.array([p[j] for p in parts]) for j in range(3))


def pd_controller(reference, kp, kd, *, gravity_compensation=None):
    """effort = kp (q_ref − q) + kd (qd_ref − qd) [+ gravity(q)]; reference(t) -> (q, qd, qdd).
    gravity_compensation: None, a function of q (k,), or an ActiveDynamics (its rest efforts,
    evaluated in one batch at the output samples)."""
    kp, kd = np.asarray(kp, float), np.asarray(kd, float)
    dyn = gravity_compensation if isinstance(gravity_compensation, ActiveDynamics) else None
    hold = dyn.rest_efforts if dyn is not None else gravity_compensation

    def one(t, q, qd):
        qr, qdr, _ = reference(t)
        tau = kp * (qr - q) + kd * (qdr - qd)
        return tau if hold is None else tau + hold(q)

    def many(t, q, qd):
        qr, qdr, _ = _references(reference, t)
        tau = kp * (qr - q) + kd * (qdr - qd)
        if dyn is not None:
            tau = tau + bias_forces(dyn.model, q, np.zeros_like(q), dyn.base)
        elif hold is not None:
            tau = tau + np.array([hold(x) for x in q])
        return tau
    return Controller(one, many)


def computed_torque_controller(dynamics: ActiveDynamics, reference, kp, kd):
    """effort = M (qdd_ref + kp e + kd ė) + h, e = q_ref − q: exact linearisation."""
    kp, kd = np.asarray(kp, float), np.asarray(kd, float)

    def one(t, q, qd):
        qr, qdr, qddr = reference(t)
        M, h = dynamics.terms(q, qd)
        return M @ (qddr + kp * (qr - q) + kd * (qdr - qd)) + h

    def many(t, q, qd):
        qr, qdr, qddr = _references(reference, t)
        M, h = dynamics.batch_terms(q, qd)
        v = qddr + kp * (qr - q) + kd * (qdr - qd)
        return (M @ v[:, :, None])[:, :, 0] + h
    return Controller(one, many)


def trajectory_reference(t, q, qd, qdd):
    """A reference(t) -> (q, qd, qdd) interpolating a sampled trajectory linearly."""
    t = np.asarray(t, float)

    def reference(time):
        return tuple(np.array([np.interp(time, t, x[:, j]) for j in range(x.shape[1])])
                     for x in (q, qd, qdd))
    return reference


@dataclass
class Simulation:
    """t (M,); q, qd, qdd, effort (M, n_a); closure_residual (M,) [m]."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    effort: np.ndarray
    closure_residual: np.ndarray
    n_evaluations: int


def _effort_function(model, effort):
    """(per-state function, batched function of (t (M,), q, qd (M, k)) -> (M, k))."""
    k = model.n_active
    if effort is None:
        return (lambda t, q, qd: np.zeros(k)), (lambda t, q, qd: np.zeros_like(q))
    if isinstance(effort, Controller):
        return effort, effort.batch
    if callable(effort):    # any other effort law: called once per output sample afterwards
        return effort, (lambda t, q, qd: np.array([effort(*a) for a in zip(t, q, qd)]))
    if isinstance(effort, tuple) and len(effort) == 2:
        ts, es = np.asarray(effort[0], float), np.asarray(effort[1], float)
        if es.shape != (len(ts), k):
            raise MBMAPError(f"sampled efforts: expected shape ({len(ts)}, {k}), got {es.shape}")

        def batch(t, q, qd):
            return np.stack([np.interp(t, ts, es[:, j]) for j in range(k)], axis=-1)
        return (lambda t, q, qd: batch(np.asarray(t), q, qd)), batch
    const = np.asarray(effort, float)
    if const.shape != (k,):
        raise MBMAPError(f"constant effort: expected {k} values, got shape {const.shape}")
    return (lambda t, q, qd: const), (lambda t, q, qd: np.broadcast_to(const, q.shape).copy())


def simulate(model: Model, duration: float, q0, qd0=None, *, effort=None,
             base: BaseMotion | None = None, rate: float = 1000.0, method: str = "RK45",
             rtol: float = 1e-8, atol: float = 1e-10, max_step: float = np.inf) -> Simulation:
    """Integrate from (q0, qd0) (n_a,) for `duration` [s]; output sampled at `rate` [Hz]."""
    k = model.n_active
    base = resolve_base(model, base)
    if base is not None and any(np.ndim(getattr(base, f)) > 1 for f in ("omega", "omega_dot", "accel", "velocity")):
        raise MBMAPError("forward dynamics takes a constant base motion (sampled base motion "
                         "is for inverse dynamics along a trajectory)")
    q0 = np.asarray(q0, float).reshape(k)
    qd0 = np.zeros(k) if qd0 is None else np.asarray(qd0, float).reshape(k)
    if not (np.isfinite(duration) and duration > 0):
        raise MBMAPError(f"simulation duration must be > 0, got {duration}")
    dyn = ActiveDynamics(model, base)
    tau_of, tau_batch = _effort_function(model, effort)
    count = [0]

    def rhs(t, x):
        q, qd = x[:k], x[k:]
        M, h = dyn.terms(q, qd)
        count[0] += 1
        return np.concatenate([qd, np.linalg.solve(M, tau_of(t, q, qd) - h)])

    t_out = np.linspace(0.0, duration, int(round(duration * rate)) + 1)
    sol = solve_ivp(rhs, (0.0, duration), np.concatenate([q0, qd0]), method=method,
                    t_eval=t_out, rtol=rtol, atol=atol, max_step=max_step)
    if not sol.success:
        raise MBMAPError(f"forward dynamics stopped at t = {sol.t[-1]:.6g} s: {sol.message}")
    q, qd = np.ascontiguousarray(sol.y[:k].T), np.ascontiguousarray(sol.y[k:].T)
    eff = tau_batch(t_out, q, qd)
    M, h = dyn.batch_terms(q, qd)
    qdd = np.linalg.solve(M, (eff - h)[:, :, None])[:, :, 0]
    res = np.zeros(len(t_out))
    if model.has_loops:
        closure = loops.solve_all(model, q.T, qd.T, qdd.T, times=t_out)
        res = np.max([mc.residual for mc in closure.modules], axis=0)
    return Simulation(t_out, q, qd, qdd, eff, res, count[0])
