"""Inverse dynamics of a whole trajectory: efforts, interface loads and pin forces, batched.

Inputs are the active joints' motion, arrays (N, n_active). Closed-chain modules first solve
their passive joints (engine.loops); the tree passes (engine.tree) then run on all tree
coordinates, and virtual work projects tree efforts onto the actuators. Samples are processed
in chunks so that memory stays flat for long trajectories.
"""
from __future__ import annotations

import numpy as np

from . import loops
from .base_motion import BaseMotion, resolve_base
from .errors import MBMAPError
from .model import Model
from .reduced import effort_model
from .tree import backward, forward

DEFAULT_CHUNK = 2048


def check_motion(model: Model, q, qd, qdd):
    """Contiguous float64 (N, n_active) arrays; raises naming the array and the first bad sample."""
    out = []
    for name, arr in (("q", q), ("qd", qd), ("qdd", qdd)):
        a = np.ascontiguousarray(arr, dtype=float)
        if a.ndim == 1 and model.n_active == 1:
            a = a[:, None]
        if a.ndim != 2 or a.shape[1] != model.n_active:
            raise MBMAPError(f"{name}: expected shape (N, {model.n_active}) for the robot's "
                             f"{model.n_active} active joints, got {a.shape}")
        if not np.isfinite(a).all():
            bad = ~np.all(np.isfinite(a), axis=1)
            raise MBMAPError(f"{name}: not finite at sample {int(np.nonzero(bad)[0][0])}")
        out.append(a)
    if not out[0].shape == out[1].shape == out[2].shape:
        raise MBMAPError(f"q, qd, qdd have different lengths: {out[0].shape[0]}, "
                         f"{out[1].shape[0]}, {out[2].shape[0]}")
    return out


def base_frame_motion(model: Model, base: BaseMotion | None, n: int, *, velocities=False,
                      gravity=True):
    """Base-frame ω, ω̇, a − g (and v) as (3, n) arrays in the first module's input frame: the
    world-frame vectors turned by the base placement, and per sample by the platform's
    orientation when the base motion has one (BaseMotion.orientation)."""
    g = model.gravity if gravity else np.zeros(3)
    R_platform = None if base is None else base.platform_rotation(n)
    if R_platform is None:
        RT = model.base_rotation.T
        to_base = lambda x: RT @ x.T  # noqa: E731    x (n, 3) in W -> (3, n)
    else:
        RT_n = np.swapaxes(R_platform @ model.base_rotation, 1, 2)
        to_base = lambda x: np.einsum("nij,nj->in", RT_n, np.broadcast_to(x, (n, 3)))  # noqa: E731
    if base is None or base.is_fixed:
        a0 = to_base(np.broadcast_to(-g, (n, 3)))
        if not velocities:     # a base that does not turn: the passes skip its terms
            return None, None, a0, None
        zero = np.zeros((3, n))
        return zero, zero, a0, zero
    w, wd, acc, vel = base.sampled(n)
    v0 = to_base(vel) if velocities else None
    return to_base(w), to_base(wd), to_base(acc - g), v0


def actuator_efforts(model: Model, tau_rigid, qd, qdd):
    """(joint-side, motor-side) efforts (N, n_active) from rigid-body efforts and the actuators
    (engine.model.Actuator gives the model)."""
    return drive_efforts(model.actuators, tau_rigid, qd, qdd)


def drive_efforts(actuators, tau_rigid, qd, qdd):
    """(joint-side, motor-side) efforts (N, k) of k actuators (engine.model.Actuator), column c
    driven by actuators[c] with rigid-body effort tau_rigid[:, c] and joint motion qd, qdd
    (N, k): the actuator model of `actuator_efforts`, for any set of columns (e.g. candidate
    drives of one joint side by side)."""
    acts = tuple(actuators)
    G = np.array([a.gear_ratio for a in acts])
    Jm = np.array([a.rotor_inertia for a in acts])
    B = np.array([a.viscous for a in acts])
    tc_pos = np.array([a.coulomb for a in acts])
    tc_neg = np.array([a.coulomb if a.coulomb_negative is None else a.coulomb_negative for a in acts])
    coulomb = np.abs(G) * (tc_pos * (qd > 0) - tc_neg * (qd < 0))
    joint = tau_rigid + G * G * (Jm * qdd + B * qd) + coulomb
    return joint, joint / G


def inverse_dynamics(model: Model, q, qd, qdd, base: BaseMotion | None = None, *,
                     chunk: int = DEFAULT_CHUNK, times=None, gravity=True,
                     external=True) -> np.ndarray:
    """Rigid-body active-joint efforts (N, n_active) [N m / N] for the motion q, qd, qdd
    (N, n_active). `times` (N,) [s] only names samples in error messages. gravity=False and
    external=False leave out gravity and the constant tool wrench. base: None uses the
    model's own base motion (engine.base_motion.resolve_base)."""
    base = resolve_base(model, base)
    q, qd, qdd = check_motion(model, q, qd, qdd)
    n_total = q.shape[0]
    tau = np.empty((n_total, model.n_active))
    warm = None
    for start in range(0, n_total, chunk):
        stop = min(start + chunk, n_total)
        sl = slice(start, stop)
        b = base.slice(start, stop, n_total) if base is not None else None
        out = evaluate_chunk(model, q[sl], qd[sl], qdd[sl], b,
                             times=None if times is None else times[sl], reactions=False,
                             gravity=gravity, external=external, warm=warm)
        tau[sl] = out["tau"]
        warm = out["closure"].last if "closure" in out else None
    return tau


def evaluate_chunk(model: Model, q, qd, qdd, base: BaseMotion | None, *, times=None,
                   reactions=True, velocities=False, warm=None, gravity=True,
                   external=True, strict=True) -> dict:
    """One chunk (n samples). Returns a dict of arrays, samples first:
    tau (n, n_active) rigid-body active efforts; tau_tree (n, n_tree); q_tree/qd_tree/qdd_tree
    (n, n_tree); f_in, n_in (n, n_mod, 3) module input wrenches in each input frame; `valid`
    (n,) the samples whose loops closed (all of them unless strict=False); with
    `reactions`, joint_force/joint_moment (n, nb, 3) on each body from its parent (joint frame,
    cut forces included) and the loop quantities of engine.loops; `motion` the tree motion."""
    n = q.shape[0]
    qa, qda, qdda = q.T, qd.T, qdd.T
    closure = (loops.solve_all(model, qa, qda, qdda, times=times, warm=warm, strict=strict)
               if model.has_loops else None)
    if closure is None:
        qt, qdt, qddt = qa, qda, qdda
    else:
        qt = np.concatenate([qa, closure.q_p])
        qdt = np.concatenate([qda, closure.qd_p])
        qddt = np.concatenate([qdda, closure.qdd_p])
    w0, wd0, a0, v0 = base_frame_motion(model, base, n, velocities=velocities, gravity=gravity)
    full = reactions or velocities
    tree_model = model if full else effort_model(model)
    motion = forward(tree_model, qt, qdt, qddt, w0, wd0, a0, v0, every_body=full,
                     trig=closure.trig if closure is not None else None, wrenches=not full)
    loads = backward(tree_model, motion, n, external=external, interfaces=full)
    tau_tree = loads.tau
    out = {"q_tree": qt.T, "qd_tree": qdt.T, "qdd_tree": qddt.T, "motion": motion,
           "base_omega": w0, "base_velocity": v0,
           "valid": closure.valid if closure is not None else np.ones(n, dtype=bool),
           "f_in": loads.f_in.transpose(2, 0, 1), "n_in": loads.n_in.transpose(2, 0, 1),
           "tau_tree": tau_tree.T}
    if closure is None:
        out["tau"] = tau_tree.T
        if reactions:
            out.update(loops.joint_reactions(model, loads, motion, None))
        return out
    tau_a = tau_tree[: model.n_active].copy()
    for proj in closure.modules:
        tau_a[list(proj.active)] += np.einsum("pan,pn->an", proj.G, tau_tree[list(proj.passive)])
    out["tau"] = tau_a.T
    out["closure"] = closure
    if reactions:
        out.update(loops.joint_reactions(model, loads, motion, closure))
    return out
