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

import warnings
from dataclasses import dataclass

import numpy as np
from scipy.integrate import DOP853, LSODA, RK23, RK45, BDF, Radau

from . import loops
from .actuator_space import bias_forces, mass_matrix
from .base_motion import BaseMotion, resolve_base
from .dynamics import evaluate_chunk
from .errors import AssemblyError, ConditioningWarning, MBMAPError
from .model import Model

COULOMB_SMOOTHING = 1e-3   # rad/s (or m/s)
SINGULAR_STOP = 1e6        # passive-Jacobian condition number at which a simulation stops
METHODS = {"RK45": RK45, "RK23": RK23, "DOP853": DOP853, "Radau": Radau, "BDF": BDF,
           "LSODA": LSODA}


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
        self.last_condition = (1.0, "")      # (largest passive-Jacobian condition, module)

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
            worst = max(closure.modules, key=lambda mc: mc.condition.max())
            self.last_condition = (float(worst.condition.max()), worst.name)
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
    """t (M,) [s]; q, qd, qdd, effort (M, n_a); closure_residual (M,) [m]. `stop_reason` is
    "" when the whole duration was simulated, else the event that ended it, with its time in
    seconds; t[-1] is then the time of the event."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    effort: np.ndarray
    closure_residual: np.ndarray
    n_evaluations: int
    stop_reason: str = ""

    @property
    def simulated(self) -> float:
        """The simulated time [s]."""
        return float(self.t[-1])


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


def _limit_crossing(dense, t_old, t_new, value, j, limit) -> float:
    """The time in [t_old, t_new] where joint j's position, dense(t)[j], reaches `limit`
    (it is inside at t_old and beyond at t_new)."""
    inside = np.sign(value(dense(t_old)[j], limit))
    lo, hi = t_old, t_new
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if np.sign(value(dense(mid)[j], limit)) == inside:
            lo = mid
        else:
            hi = mid
    return hi


def _limit_event(model, dense, t_old, t_new, x_new):
    """(time, reason) of the first active joint to pass a position limit during the step,
    or None."""
    k = model.n_active
    q = x_new[:k]
    hits = []
    for j in range(k):
        for limit, beyond, side in ((model.coord_upper[j], q[j] > model.coord_upper[j], "upper"),
                                    (model.coord_lower[j], q[j] < model.coord_lower[j], "lower")):
            if beyond:
                t_hit = _limit_crossing(dense, t_old, t_new, lambda a, b: a - b, j, limit)
                hits.append((t_hit, f"joint '{model.active_names[j]}' reached its {side} limit "
                                    f"{limit:.6g} at t = {t_hit:.6g} s"))
    return min(hits) if hits else None


def simulate(model: Model, duration: float, q0, qd0=None, *, effort=None,
             base: BaseMotion | None = None, rate: float = 1000.0, method: str = "RK45",
             rtol: float = 1e-8, atol: float = 1e-10, max_step: float = np.inf,
             progress=None) -> Simulation:
    """Integrate from (q0, qd0) (n_a,) for `duration` [s]; output sampled at `rate` [Hz].

    Stops early at an event, keeping the motion up to it: an active joint reaching a position
    limit (located within the step), or a closed loop reaching a near-singular pose (passive-
    Jacobian condition number above SINGULAR_STOP, or a loop that cannot close); the
    Simulation's `stop_reason` names the event, the module or joint and the time [s]. A loop
    passing close to a singular pose warns once per run (ConditioningWarning, with the time).
    progress(t, duration) [s] is called after every integrator step."""
    k = model.n_active
    base = resolve_base(model, base)
    if base is not None and any(np.ndim(getattr(base, f)) > 1 for f in ("omega", "omega_dot", "accel", "velocity")):
        raise MBMAPError("forward dynamics takes a constant base motion (sampled base motion "
                         "is for inverse dynamics along a trajectory)")
    q0 = np.asarray(q0, float).reshape(k)
    qd0 = np.zeros(k) if qd0 is None else np.asarray(qd0, float).reshape(k)
    if not (np.isfinite(duration) and duration > 0):
        raise MBMAPError(f"simulation duration must be > 0, got {duration}")
    if method not in METHODS:
        raise MBMAPError(f"unknown integration method {method!r} (known: {', '.join(METHODS)})")
    dyn = ActiveDynamics(model, base)
    tau_of, tau_batch = _effort_function(model, effort)
    count = [0]
    near = []           # (t, condition, module) of the first near-singular evaluation

    def rhs(t, x):
        q, qd = x[:k], x[k:]
        M, h = dyn.terms(q, qd)
        count[0] += 1
        if not near and dyn.last_condition[0] > loops.COND_WARN:
            near.append((t, *dyn.last_condition))
        return np.concatenate([qd, np.linalg.solve(M, tau_of(t, q, qd) - h)])

    t_grid = np.linspace(0.0, duration, int(round(duration * rate)) + 1)
    ts, xs = [0.0], [np.concatenate([q0, qd0])]
    reason = ""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConditioningWarning)     # reported once, below
        solver = METHODS[method](rhs, 0.0, xs[0], duration, rtol=rtol, atol=atol,
                                 max_step=max_step)
        while solver.status == "running":
            t_old, x_old = solver.t, solver.y.copy()
            dyn.last_condition = (1.0, "")
            try:
                message = solver.step()
            except AssemblyError as exc:          # a loop that cannot close, or singular
                reason = f"stopped at t = {t_old:.6g} s: {exc}"
                break
            if solver.status == "failed":
                raise MBMAPError(f"forward dynamics stopped at t = {solver.t:.6g} s: {message}")
            dense = solver.dense_output()
            t_end = solver.t
            hit = _limit_event(model, dense, t_old, solver.t, solver.y)
            cond, module = dyn.last_condition
            if hit is not None:
                t_end, reason = hit
            elif cond > SINGULAR_STOP:
                t_end = t_old
                reason = (f"module '{module}' reached a near-singular pose (passive-Jacobian "
                          f"condition number {cond:.4g} > {SINGULAR_STOP:.0e}) after "
                          f"t = {t_old:.6g} s")
                near = []                        # the reason says it; no warning besides
            inside = t_grid[(t_grid > ts[-1]) & (t_grid <= t_end)]
            ts += list(inside)
            xs += [dense(ti) for ti in inside]
            if reason:
                break
            if progress is not None:
                progress(solver.t, duration)
    if reason:
        if t_end - ts[-1] > 1e-9 * duration:      # the event's own time as the last sample
            ts.append(t_end)
            xs.append(x_old if t_end == t_old else dense(t_end))
    elif progress is not None:
        progress(duration, duration)
    if near:
        t_near, cond, module = near[0]
        warnings.warn(f"module '{module}': close to a singular pose during the simulation "
                      f"(condition number {cond:.3g} at t = {t_near:.6g} s); results there "
                      "are sensitive", ConditioningWarning, stacklevel=2)
    t_out = np.array(ts)
    x = np.array(xs)
    q, qd = np.ascontiguousarray(x[:, :k]), np.ascontiguousarray(x[:, k:])
    eff = tau_batch(t_out, q, qd)
    M, h = dyn.batch_terms(q, qd)
    qdd = np.linalg.solve(M, (eff - h)[:, :, None])[:, :, 0]
    res = np.zeros(len(t_out))
    if model.has_loops:
        closure = loops.solve_all(model, q.T, qd.T, qdd.T, times=t_out, strict=False)
        res = np.max([mc.residual for mc in closure.modules], axis=0)
    return Simulation(t_out, q, qd, qdd, eff, res, count[0], reason)
