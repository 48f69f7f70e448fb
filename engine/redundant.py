"""Redundant actuation: sharing the efforts among more actuators than degrees of freedom, the
internal-load null space, and single-actuator failures (docs/loops.md, "Redundant actuation").

A module may drive some passive joints too (`ModuleStructure.redundant`, e.g. leg 4 of the
four-legged shoulder). The robot's actuators are then its active joints (the trajectory's
coordinates) followed by those redundant joints. Their rates are qd_u = S qd with S (n_u, n_a)
the identity over the active joints and, for a redundant joint, its row of the loop's influence
coefficients G. Any efforts u with Sᵀ u = τ (τ the rigid-body efforts of the active joints by
virtual work) produce the motion; this module picks

    u = W⁻¹ S (Sᵀ W⁻¹ S)⁻¹ τ        the minimum W-norm efforts (W = diag(weights), default I),

and the null space N (n_u, r): unit columns with Sᵀ N = 0 (internal loads, which move nothing).
A failed actuator f either free-wheels (its effort is its friction, −(c sign v_f + b v_f)) or is
locked (it cannot move; its brake takes any effort): the others' efforts are u + N α with α
chosen to meet that condition at the least W-norm of the remaining actuators. The motion cannot
be carried where N has no component along f (free-wheeling), or where a locked actuator would
have to move; the result then names the first such time and the actuator positions there.

Shapes: N samples; n_a active joints; n_u = n_a + r actuators.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .dynamics import DEFAULT_CHUNK
from .errors import MBMAPError
from .evaluate import evaluate_chunks
from .model import Model

NULL_TOL = 1e-9          # |N_f| below this: actuator f is not redundant at that sample
LOCK_TOL = 1e-9          # [rad or m]: a locked actuator that moves more than this cannot hold


@dataclass
class ActuatorShare:
    """Efforts of all actuators along a trajectory. names (n_u,); effort, velocity, position
    (N, n_u); null (N, n_u, r); failed: the failed actuator's index or None; carried: False
    when the motion cannot be carried, `problem` then says where (time, actuator positions)
    and `carried_until` is the number of leading samples that can."""

    names: list
    effort: np.ndarray
    velocity: np.ndarray
    position: np.ndarray
    null: np.ndarray
    failed: int | None = None
    carried: bool = True
    problem: str = ""
    carried_until: int = 0


def remaining_figures(share: ActuatorShare, t) -> list:
    """[(actuator name, peak effort (signed), its time [s], RMS effort)] of every actuator but
    the failed one, over the samples t (N,)."""
    rows = []
    for j, name in enumerate(share.names):
        if j != share.failed:
            e = share.effort[:, j]
            k = int(np.argmax(np.abs(e)))
            rows.append((name, float(e[k]), float(t[k]), float(np.sqrt(np.mean(e * e)))))
    return rows


def actuators(model: Model) -> tuple[list, list]:
    """(names of all actuators, tree coordinates of the redundant ones)."""
    names, coords = list(model.active_names), []
    for info in model.modules:
        st = info.structure
        for k in st.redundant:
            coords.append(info.passive[st.passive_joints.index(k)])
            names.append(f"{info.name}/{st.joints[k].name}")
    return names, coords


def _velocity_map(model: Model, closure, n: int) -> np.ndarray:
    """S (n, n_u, n_a) for one chunk."""
    na = model.n_active
    rows = [np.broadcast_to(np.eye(na), (n, na, na))]
    for info in model.modules:
        st = info.structure
        if not st.redundant:
            continue
        mc = next(m for m in closure.modules if m.name == info.name)
        for k in st.redundant:
            p = st.passive_joints.index(k)
            row = np.zeros((n, 1, na))
            row[:, 0, list(info.active)] = mc.G[p].T
            rows.append(row)
    return np.concatenate(rows, axis=1)


def _trajectory_terms(model, t, q, qd, qdd, base, chunk):
    """τ (N, n_a) rigid-body efforts, S (N, n_u, n_a), actuator positions and rates (N, n_u)."""
    _, coords = actuators(model)
    columns = list(range(model.n_active)) + coords
    tau, S, pos, vel = [], [], [], []
    for sl, out, _, _ in evaluate_chunks(model, t, q, qd, qdd, base, chunk=chunk, velocities=False):
        tau.append(out["tau"])
        S.append(_velocity_map(model, out.get("closure"), sl.stop - sl.start))
        pos.append(out["q_tree"][:, columns])
        vel.append(out["qd_tree"][:, columns])
    return np.concatenate(tau), np.concatenate(S), np.concatenate(pos), np.concatenate(vel)


def minimum_norm(S, tau, weights=None):
    """u (N, n_u) = W⁻¹ S (Sᵀ W⁻¹ S)⁻¹ τ for S (N, n_u, n_a), τ (N, n_a)."""
    w_inv = 1.0 / (np.ones(S.shape[1]) if weights is None else np.asarray(weights, float))
    WS = S * w_inv[None, :, None]
    K = np.einsum("nua,nub->nab", S, WS)
    return np.einsum("nua,na->nu", WS, np.linalg.solve(K, tau[..., None])[..., 0])


def null_space(S, n_active: int):
    """Unit columns N (N, n_u, r) with Sᵀ N = 0: redundant actuator j against its G row."""
    r = S.shape[1] - n_active
    N = np.zeros((S.shape[0], S.shape[1], r))
    for j in range(r):
        N[:, :n_active, j] = -S[:, n_active + j]
        N[:, n_active + j, j] = 1.0
    return N / np.linalg.norm(N, axis=1, keepdims=True)


def share_efforts(model: Model, t, q, qd, qdd, base=None, *, weights=None, failed=None,
                  mode="free", friction=(0.0, 0.0), chunk=DEFAULT_CHUNK) -> ActuatorShare:
    """Actuator efforts along a trajectory t (N,), q, qd, qdd (N, n_a): minimum W-norm (weights
    (n_u,) > 0, default all 1), or with actuator `failed` (index or name) free-wheeling
    (mode "free", its friction = (Coulomb [N m or N], viscous [N m s or N s])) or locked
    (mode "locked")."""
    names, _ = actuators(model)
    if isinstance(failed, str):
        if failed not in names:
            raise MBMAPError(f"no actuator '{failed}' (actuators: {', '.join(names)})")
        failed = names.index(failed)
    terms = _trajectory_terms(model, t, q, qd, qdd, base, chunk)
    return _distribute(names, np.asarray(t, float), terms, weights, failed, mode, friction)


def single_failures(model: Model, t, q, qd, qdd, base=None, *, weights=None, mode="free",
                    friction=(0.0, 0.0), chunk=DEFAULT_CHUNK) -> list:
    """share_efforts with each actuator failed in turn (one trajectory evaluation for all)."""
    names, _ = actuators(model)
    terms = _trajectory_terms(model, t, q, qd, qdd, base, chunk)
    t = np.asarray(t, float)
    return [_distribute(names, t, terms, weights, f, mode, friction) for f in range(len(names))]


def _distribute(names, t, terms, weights, failed, mode, friction) -> ActuatorShare:
    if weights is not None and (len(weights) != len(names) or np.any(np.asarray(weights) <= 0)):
        raise MBMAPError(f"actuator weights: give {len(names)} positive numbers "
                         f"({', '.join(names)})")
    if mode not in ("free", "locked"):
        raise MBMAPError(f"failure mode '{mode}': expected 'free' or 'locked'")
    tau, S, pos, vel = terms
    n_active = tau.shape[1]
    u = minimum_norm(S, tau, weights)
    N = null_space(S, n_active)
    share = ActuatorShare(names, u, vel, pos, N, failed, carried_until=len(t))
    if failed is None:
        return share
    w = np.ones(len(names)) if weights is None else np.asarray(weights, float)
    Nf = N[:, failed]                                             # (N, r)
    if mode == "free":
        c, b = friction
        phi = -(c * np.sign(vel[:, failed]) + b * vel[:, failed])
        size = np.sum(Nf * Nf, axis=1)
        bad = size < NULL_TOL ** 2
        alpha = Nf * ((phi - u[:, failed]) / np.where(bad, 1.0, size))[:, None]
        why = "no other actuator can take over its load (it is not redundant there)"
    else:
        bad = np.abs(pos[:, failed] - pos[0, failed]) > LOCK_TOL
        keep = np.arange(len(names)) != failed
        A = N[:, keep] * np.sqrt(w[keep])[None, :, None]
        rhs = u[:, keep] * np.sqrt(w[keep])[None, :]
        alpha = -np.einsum("nur,nu->nr", np.linalg.pinv(A), rhs)
        why = "the locked actuator would have to move"
    share.effort = u + np.einsum("nur,nr->nu", N, alpha)
    if bad.any():
        i = int(np.argmax(bad))
        pose = ", ".join(f"{nm} = {x:.6g}" for nm, x in zip(names, pos[i]))
        share.carried, share.carried_until = False, i
        share.problem = (f"with actuator '{names[failed]}' failed ({mode}) the motion cannot be "
                         f"carried from t = {t[i]:.6g} s: {why} (pose: {pose})")
    return share
