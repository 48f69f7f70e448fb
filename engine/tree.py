"""The modular recursive Newton–Euler passes over the open tree, batched over samples.

Forward (seed eq. 9–14, 18–23): angular velocity, angular acceleration and classical linear
acceleration of every body frame from the base outward, then each body's inertial force and
moment. Inverse (eq. 15–17, 24): forces and moments back to the base and the joint efforts.
Everything is in body (joint) frame coordinates, batched as (3, n) per body.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .model import PRISMATIC, REVOLUTE, Model
from .vec3 import cross, neg_skew, rotz, rotz_t


@dataclass(frozen=True)
class _Plan:
    """Per-body constants derived once from a model."""

    R0: np.ndarray       # (nb, 3, 3)
    R0T: np.ndarray      # (nb, 3, 3)
    SP: np.ndarray       # (nb, 3, 3): SP[b] @ w == w × position[b]
    SC: np.ndarray       # (nb, 3, 3): SC[b] @ w == w × com[b]
    R0d: np.ndarray      # (nb, 3): prismatic direction in the parent frame
    input_RT: tuple      # per module: I rotation transposed
    input_SP: tuple      # per module: SP of the input frame position
    root_module: dict    # root body -> module index
    plain_rotation: np.ndarray   # (nb,) bool: the joint placement's rotation is the identity
    at_origin: np.ndarray        # (nb,) bool: the joint sits at its parent's origin
    massive: np.ndarray          # (nb,) bool: the body has mass or inertia
    com_at_origin: np.ndarray    # (nb,) bool
    diagonal_inertia: np.ndarray  # (nb,) bool
    last_child: np.ndarray       # (nb,) int: the last child that needs motion, -1 for none


def plan(model: Model) -> _Plan:
    cached = model.__dict__.get("_plan")
    if cached is not None:
        return cached
    last_child = -np.ones(model.n_bodies, dtype=int)
    for b, par in enumerate(model.parent):
        if par >= 0 and model.needs_motion[b]:
            last_child[par] = b
    root_module = {}
    for m, info in enumerate(model.modules):
        for b in info.root_bodies:
            root_module[b] = m
    p = _Plan(
        R0=model.rotation, R0T=np.ascontiguousarray(model.rotation.transpose(0, 2, 1)),
        SP=np.array([neg_skew(x) for x in model.position]).reshape(-1, 3, 3),
        SC=np.array([neg_skew(x) for x in model.com]).reshape(-1, 3, 3),
        R0d=np.einsum("bij,bj->bi", model.rotation, model.axis),
        input_RT=tuple(np.ascontiguousarray(i.input_rotation.T) for i in model.modules),
        input_SP=tuple(neg_skew(i.input_position) for i in model.modules),
        root_module=root_module,
        plain_rotation=np.array([np.array_equal(R, np.eye(3)) for R in model.rotation], dtype=bool),
        at_origin=np.array([not np.any(x) for x in model.position], dtype=bool),
        massive=(model.mass > 0) | np.any(model.inertia != 0, axis=(1, 2)),
        com_at_origin=~np.any(model.com != 0, axis=1),
        diagonal_inertia=np.array([np.abs(I - np.diag(np.diag(I))).max() <= 1e-15 * np.abs(I).max()
                                   for I in model.inertia], dtype=bool),
        last_child=last_child)
    object.__setattr__(model, "_plan", p)
    return p


@dataclass
class TreeMotion:
    """Per-body motion from the forward pass, lists indexed by body (None where not computed).
    w, wd, a: angular velocity, angular acceleration, classical acceleration of the frame origin
    (gravity included as a base acceleration), each (3, n) in the body frame. v: velocity of the
    origin (3, n) when asked for. cs: (cos, sin) of revolute angles; r: prismatic joint origins
    (3, n) in the parent frame. f, n: inertial force and moment about the origin (3, n), body
    frame, when the forward pass computed them (None otherwise; backward accumulates into
    them)."""

    w: list
    wd: list
    a: list
    v: list
    cs: list
    r: list
    f: list | None = None
    n: list | None = None


def forward(model: Model, q, qd, qdd, w0, wd0, a0, v0=None, *, every_body=False,
            trig=None, wrenches=False) -> TreeMotion:
    """Forward pass. q, qd, qdd: (n_tree, n) tree coordinates. w0, wd0, a0, v0: base-frame
    motion (3, n) in the base frame (a0 classical, minus gravity; w0, wd0 None for a base that
    does not turn); v0 None skips velocities. every_body=False skips bodies whose motion cannot
    affect efforts (massless leaves). trig: {tree coordinate: (cos, sin) (n,) of q + offset}
    already computed (by the loop solution), so as not to compute them twice.
    wrenches=True (with every_body=False, for the effort-only passes): each body's inertial
    wrench is computed as soon as its motion is known, and the motion of bodies whose children
    are done is let go (w, wd, a None): the working set stays small and in cache."""
    pl = plan(model)
    nb = model.n_bodies
    n = a0.shape[1]
    W, WD, A, V, CS, RR, F, N = ([None] * nb for _ in range(8))
    want_v = v0 is not None
    for b in range(nb):
        if not (every_body or model.needs_motion[b]):
            continue
        p = model.parent[b]
        if p < 0:
            wp, wdp, ap, vp = w0, wd0, a0, v0
        else:
            wp, wdp, ap, vp = W[p], WD[p], A[p], V[p]
        kind = model.kind[b]
        turning = wp is not None
        if kind == PRISMATIC:
            r = model.position[b][:, None] + pl.R0d[b][:, None] * (q[model.coord[b]] + model.offset[b])
            RR[b] = r
            if turning:
                u = cross(wp, r)
                acc = ap + cross(wdp, r) + cross(wp, u)
            else:
                u, acc = None, ap
        elif pl.at_origin[b] or not turning:
            u, acc = None, ap
        else:
            u = pl.SP[b] @ wp
            acc = ap + pl.SP[b] @ wdp
            acc += cross(wp, u)
        if pl.plain_rotation[b]:
            wl, wdl, al = wp, wdp, acc
        else:
            R0T = pl.R0T[b]
            wl = R0T @ wp if turning else None
            wdl = R0T @ wdp if turning else None
            al = R0T @ acc
        if want_v:
            vl = vp if u is None else vp + u
            if not pl.plain_rotation[b]:
                vl = pl.R0T[b] @ vl
        if kind == REVOLUTE:
            i = model.coord[b]
            cs = trig.get(i) if trig is not None else None
            if cs is None:
                ang = q[i] + model.offset[b]
                cs = np.cos(ang), np.sin(ang)
            CS[b] = c, s = cs
            al = rotz_t(c, s, al)
            rate = qd[i]
            if turning:
                wl = rotz_t(c, s, wl)
                wdl = rotz_t(c, s, wdl)
                wdl[0] += wl[1] * rate
                wdl[1] -= wl[0] * rate
            else:
                wl, wdl = np.zeros((3, n)), np.zeros((3, n))
            wdl[2] += qdd[i]
            wl[2] += rate
            if want_v:
                vl = rotz_t(c, s, vl)
        elif kind == PRISMATIC:
            i = model.coord[b]
            d = model.axis[b][:, None]
            rate = qd[i]
            al = al + d * qdd[i]
            if turning:
                al += 2.0 * cross(wl, d * rate)
            if want_v:
                vl = vl + d * rate
        W[b], WD[b], A[b] = wl, wdl, al
        if want_v:
            V[b] = vl
        if wrenches:
            if pl.massive[b]:
                F[b], N[b] = inertial_wrench(model, b, wl, wdl, al)
            if not every_body:
                for x in (b, p):      # let go of motion no body still needs
                    if x >= 0 and pl.last_child[x] in (-1, b):
                        W[x] = WD[x] = A[x] = None
    if wrenches:
        return TreeMotion(W, WD, A, V, CS, RR, F, N)
    return TreeMotion(W, WD, A, V, CS, RR)


@dataclass
class TreeLoads:
    """Inverse-pass output. tau: (n_tree, n) joint efforts [N m or N]. f, n: per body the force
    and moment (3, n) exerted on the body by its parent at the joint origin, joint frame (None
    for bodies skipped). f_in, n_in: (n_mod, 3, n) the wrench each module receives at its input
    frame I from what it is mounted on, in frame I (moment about I's origin)."""

    tau: np.ndarray
    f: list
    n: list
    f_in: np.ndarray
    n_in: np.ndarray


def inertial_wrench(model: Model, b: int, w, wd, a):
    """Inertial force F = m a_c and moment about the body origin N + c × F (3, n), body frame."""
    pl = plan(model)
    m = model.mass[b]
    if w is None:       # a body that does not turn
        F = m * a
        return F, -pl.SC[b] @ F
    I = model.inertia[b]
    if pl.com_at_origin[b]:
        F = m * a
    else:
        ac = a + pl.SC[b] @ wd
        ac += cross(w, pl.SC[b] @ w)
        F = m * ac
    if pl.diagonal_inertia[b]:      # Euler's equations: (ω × Iω)_x = (Iz − Iy) ω_y ω_z, ...
        ix, iy, iz = np.diag(I)
        N = np.empty_like(wd)
        N[0] = ix * wd[0] + (iz - iy) * (w[1] * w[2])
        N[1] = iy * wd[1] + (ix - iz) * (w[2] * w[0])
        N[2] = iz * wd[2] + (iy - ix) * (w[0] * w[1])
    else:
        N = I @ wd
        N += cross(w, I @ w)
    if not pl.com_at_origin[b]:
        N -= pl.SC[b] @ F
    return F, N


def backward(model: Model, motion: TreeMotion, n: int, *, external=True,
             interfaces=True) -> TreeLoads:
    """Inverse pass from the tips back to the base (seed eq. 15–17, 24). interfaces=False
    skips the module input wrenches (f_in, n_in are then zeros)."""
    pl = plan(model)
    nb = model.n_bodies
    if motion.f is not None:
        f_acc, n_acc = list(motion.f), list(motion.n)
    else:
        f_acc, n_acc = [None] * nb, [None] * nb
        for b in range(nb):
            if motion.a[b] is not None and pl.massive[b]:
                f_acc[b], n_acc[b] = inertial_wrench(model, b, motion.w[b], motion.wd[b], motion.a[b])
    tb = model.tool_body
    fe, ne = model.tool_force, model.tool_moment
    if external and (np.any(fe) or np.any(ne)):
        fr = model.tool_rotation @ fe
        nr = model.tool_rotation @ ne + np.cross(model.tool_position, fr)
        f_acc[tb] = (f_acc[tb] if f_acc[tb] is not None else np.zeros((3, n))) - fr[:, None]
        n_acc[tb] = (n_acc[tb] if n_acc[tb] is not None else np.zeros((3, n))) - nr[:, None]
    tau = np.zeros((model.n_tree, n))
    n_mod = len(model.modules)
    f_in = np.zeros((n_mod, 3, n))
    n_in = np.zeros((n_mod, 3, n))
    for b in range(nb - 1, -1, -1):
        fb, nbm = f_acc[b], n_acc[b]
        if fb is None:
            continue
        kind = model.kind[b]
        i = model.coord[b]
        if kind == REVOLUTE:
            tau[i] = nbm[2]
            c, s = motion.cs[b]
            fb, nbm = rotz(c, s, fb), rotz(c, s, nbm)
        elif kind == PRISMATIC:
            tau[i] = model.axis[b] @ fb
        if pl.plain_rotation[b]:
            fp, npar = fb, nbm
        else:
            fp, npar = model.rotation[b] @ fb, model.rotation[b] @ nbm
        if kind == PRISMATIC:
            npar = npar + cross(motion.r[b], fp)
        elif not pl.at_origin[b]:
            npar = npar - pl.SP[b] @ fp
        p = model.parent[b]
        m = pl.root_module.get(b) if interfaces else None
        if m is not None:
            # into the module's input frame: f_I = Rᵀ f, n_I = Rᵀ (n - p_I × f)
            f_in[m] += pl.input_RT[m] @ fp
            n_in[m] += pl.input_RT[m] @ (npar + pl.input_SP[m] @ fp)
        if p >= 0:
            if f_acc[p] is None:   # the parent's accumulators must not alias this body's loads
                f_acc[p] = fp.copy() if fp is f_acc[b] else fp
                n_acc[p] = npar.copy() if npar is n_acc[b] else npar
            else:
                f_acc[p] += fp
                n_acc[p] += npar
    return TreeLoads(tau, f_acc, n_acc, f_in, n_in)
