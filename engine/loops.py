"""Closed loops inside modules (docs/loops.md): passive joints from the closure equations, the
first- and second-order influence coefficients, and the cut (pin) forces.

Each loop is cut at a passive joint; `Φ(q_a, q_p) = 0` are the cut's closure equations in the
module's input frame I. Everything here is relative to I (loops never cross modules), so each
module solves its own passive joints from its own active ones. The closure kernels
(engine.planar_closure, engine.closure_geometry) evaluate Φ, its Jacobian and its bias.

Shapes: n samples; per module m passive coordinates (= closure equations) and k active ones.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from .errors import AssemblyError, ConditioningWarning, MBMAPError, SingularityError
from .model import REVOLUTE, Model, ModuleInfo
from .planar_closure import closure_kernel
from .structure import cut_force_width, cut_rows
from .smallmat import condition_1norm, matmul, matvec

NEWTON_TOL = 1e-12          # closure residual [m, or rad for axis cuts], scaled by module size
NEWTON_MAX_ITER = 30
NEWTON_STEP_LIMIT = 0.5     # largest passive change per iteration [rad or m]: stays on branch
COND_WARN = 1e6             # passive-Jacobian condition number (1-norm) that warns
COND_FAIL = 1e10            # ... and that is treated as singular
MARCH_STEP = 0.05           # active motion [rad or m] between continuation anchors


def _at(times, i) -> str:
    return f"t = {times[i]:.6g} s" if times is not None else f"sample {i}"


def _time(times, i) -> float | None:
    return float(times[i]) if times is not None else None


def _axis_rows(structure) -> np.ndarray:
    """(m,) bool: the closure rows of axis cuts (angles [rad]); the other rows are lengths [m]."""
    return np.repeat([c.kind == "axis" for c in structure.cuts],
                     [c.rows for c in structure.cuts]).astype(bool)


def _idx(index, i):
    return i if index is None else int(index[i])


@dataclass
class ModuleClosure:
    """One module's loop solution over n samples. active/passive: tree coordinates;
    q_p, qd_p, qdd_p (m, n); G (m, k, n): qd_p = G qd_a; Jp_inv (m, m, n) the inverse passive
    Jacobian; residual (n,) max |Φ|; condition (n,) 1-norm condition number of J_p; q (n, k+m)
    the module coordinates at the solution; lam (n, m) the cut forces once known; trig
    (cos, sin) (k+m, n) of the module's joint angles (coordinate + offset) at the solution,
    None if the kernel does not give them."""

    module: int
    name: str
    active: tuple
    passive: tuple
    q_p: np.ndarray
    qd_p: np.ndarray
    qdd_p: np.ndarray
    G: np.ndarray
    Jp_inv: np.ndarray
    residual: np.ndarray
    condition: np.ndarray
    iterations: int
    q: np.ndarray
    lam: np.ndarray | None = None
    valid: np.ndarray | None = None   # (n,) bool: the sample closed and is not singular
    trig: tuple | None = None
    residual_point: np.ndarray | None = None  # (n,) max |Φ| of the planar and point cuts [m]
    residual_axis: np.ndarray | None = None   # (n,) max |Φ| of the axis cuts [rad]


@dataclass
class Closure:
    """All modules' loop solutions; q_p, qd_p, qdd_p (n_passive, n) in tree order."""

    modules: list
    q_p: np.ndarray
    qd_p: np.ndarray
    qdd_p: np.ndarray
    last: dict = field(default_factory=dict)   # module index -> last sample's q_p (warm start)
    valid: np.ndarray | None = None            # (n,) bool: every module closed there
    trig: dict = field(default_factory=dict)   # tree coordinate -> (cos, sin) (n,) of q + offset


def _newton(kernel, info, qa, qp, times, index=None, strict=True):
    """Newton on the closure for all samples at once from guesses qp (n, m); qa (n, k).
    Returns the module coordinates (n, k + m) at the solution, the residual (m, n) and
    Jacobian (m, k + m, n) there, the iterations, and a mask (n,) of the samples that closed.
    strict: raise for a sample that cannot close (else it is only left out of the mask)."""
    tol = NEWTON_TOL * kernel.scale
    k = qa.shape[1]
    failed = np.zeros(qa.shape[0], dtype=bool)
    for it in range(NEWTON_MAX_ITER + 1):
        q = np.concatenate([qa, qp], axis=1)
        res, jac = kernel.evaluate(q)
        err = np.abs(res).max(axis=0)
        todo = ~(err <= tol) & ~failed
        if not todo.any() or it == NEWTON_MAX_ITER:
            break
        inv, det = kernel.inverse(jac[:, k:][:, :, todo])
        singular = ~np.all(np.isfinite(inv), axis=(0, 1))
        if singular.any():
            failed[np.nonzero(todo)[0][singular]] = True
            todo = ~(err <= tol) & ~failed
            inv = inv[:, :, ~singular]
        step = np.nan_to_num(matvec(inv, res[:, todo]).T)
        shrink = np.maximum(1.0, np.abs(step).max(axis=1, keepdims=True) / NEWTON_STEP_LIMIT)
        qp = qp.copy()
        qp[todo] -= step / shrink
    closed = (err <= tol) & ~failed
    if strict and not closed.all():
        first = int(np.nonzero(~closed)[0][0])
        at, t = _at(times, _idx(index, first)), _time(times, _idx(index, first))
        if err[first] <= 1e-6 * kernel.scale:      # closed, but Newton met a singular Jacobian
            raise SingularityError(f"module '{info.name}': the loop's passive-joint Jacobian is "
                                   f"singular at {at}", quantity="singular pose", time=t)
        row = int(np.argmax(np.abs(res[:, first])))
        unit = "rad" if _axis_rows(info.structure)[row] else "m"
        raise AssemblyError(
            f"module '{info.name}': the loop cannot close at {at} "
            f"(closure residual {err[first]:.3g} {unit} after {it} Newton iterations): links too "
            f"short or the motion leaves the mechanism's range ({int((~closed).sum())} sample(s) "
            "affected)", quantity="closure residual", value=float(err[first]), unit=unit, time=t)
    return q, res, jac, it, closed


def _predict(kernel, qa_from, qp_from, qa_to):
    """First-order prediction of passive positions (n, m) at qa_to from a solved pose."""
    k = qa_from.shape[1]
    _, jac = kernel.evaluate(np.concatenate([qa_from, qp_from], axis=1))
    inv, _ = kernel.inverse(jac[:, k:])
    return qp_from - matvec(matmul(inv, jac[:, :k]), (qa_to - qa_from).T).T


def _from_home(kernel, info, qa_home, qp_home, qa0, times, max_step=MARCH_STEP):
    """Passive positions (1, m) at active positions qa0 (k,), followed from the home pose in
    steps of at most `max_step` of the actives, so that Newton stays on the home branch."""
    steps = max(1, int(np.ceil(np.abs(qa0 - qa_home).max() / max_step)))
    qa_prev, qp_prev = qa_home[None], qp_home[None]
    iters = 0
    for s in range(1, steps + 1):
        qa_s = (qa_home + (qa0 - qa_home) * s / steps)[None]
        guess = _predict(kernel, qa_prev, qp_prev, qa_s)
        q_s, _, _, it, _ = _newton(kernel, info, qa_s, guess, times, np.array([0]))
        qa_prev, qp_prev = qa_s, q_s[:, qa_s.shape[1]:]
        iters = max(iters, it)
    return qp_prev, iters


def _continuation(kernel, info, qa, times, warm):
    """Passive positions for modules without a closed-form assembly guess. Sample 0 comes from
    the previous chunk's last sample, or along a path from the module's home pose. Then anchor
    samples spaced by at most MARCH_STEP of active motion are solved in order, each predicted
    from the one before; last, every sample at once, predicted from its preceding anchor."""
    st = info.structure
    n, k = qa.shape
    m = len(st.passive_joints)
    if warm is not None:
        q0, _, _, iters, _ = _newton(kernel, info, qa[:1], np.asarray(warm, float).reshape(1, m),
                                  times, np.array([0]))
        qp0 = q0[:, k:]
    else:
        qa_home, qp_home = (np.zeros(k), np.zeros(m)) if st.home is None else st.home
        qp0, iters = _from_home(kernel, info, np.asarray(qa_home, float),
                                np.asarray(qp_home, float), qa[0], times)
    travel = np.concatenate([[0.0], np.cumsum(np.abs(np.diff(qa, axis=0)).max(axis=1))])
    marks = np.arange(0.0, travel[-1], MARCH_STEP)
    anchors = np.unique(np.concatenate([[0], np.searchsorted(travel, marks, side="right") - 1]))
    qp_anchor = np.empty((len(anchors), m))
    qp_anchor[0] = qp0[0]
    for j in range(1, len(anchors)):
        a, b = anchors[j - 1], anchors[j]
        guess = _predict(kernel, qa[a:a + 1], qp_anchor[j - 1:j], qa[b:b + 1])
        q_b, _, _, it, _ = _newton(kernel, info, qa[b:b + 1], guess, times, np.array([b]))
        qp_anchor[j:j + 1] = q_b[:, k:]
        iters = max(iters, it)
    owner = np.searchsorted(anchors, np.arange(n), side="right") - 1
    guess = _predict(kernel, qa[anchors[owner]], qp_anchor[owner], qa)
    return guess, iters


def _unwrap_passive(model: Model, info: ModuleInfo, qp, warm) -> None:
    """Make the revolute passive angles qp (n, m) continuous along the samples, in place:
    unwrapped from the first sample, or from the previous chunk's last sample `warm` (m,).
    A turn of 2π leaves every pose, and so every load, as it was."""
    rev = np.array([model.kind[model.coord_body[c]] == REVOLUTE for c in info.passive])
    if not rev.any():
        return
    start = qp[:1, rev] if warm is None else np.asarray(warm, float).reshape(1, -1)[:, rev]
    qp[:, rev] = np.unwrap(np.concatenate([start, qp[:, rev]]), axis=0)[1:]


def solve_module(model: Model, index: int, qa, qda, qdda, *, times=None, warm=None,
                 strict=True) -> ModuleClosure:
    """Solve one closed-chain module; qa, qda, qdda (k, n) its active motion. strict=False
    flags samples that cannot close or are singular in `valid` instead of raising (their
    values are then meaningless)."""
    info: ModuleInfo = model.modules[index]
    st = info.structure
    kernel = closure_kernel(st)
    qa_n = np.ascontiguousarray(qa.T)
    n, k = qa_n.shape
    try:
        if st.assembly_guess is not None:
            guess, iters = np.asarray(st.assembly_guess(qa_n), dtype=float).reshape(n, -1), 0
        else:
            guess, iters = _continuation(kernel, info, qa_n, times, warm)
        q_mod, res, jac, it, closed = _newton(kernel, info, qa_n, guess, times, strict=strict)
    except MBMAPError as exc:
        raise exc.add_facts(module=index)
    _unwrap_passive(model, info, q_mod[:, k:], warm)
    qp = q_mod[:, k:]
    Jp = jac[:, k:]
    Jp_inv, _ = kernel.inverse(Jp)
    cond = condition_1norm(Jp, Jp_inv)
    valid = closed & (cond < COND_FAIL)
    if not strict:
        Jp_inv[:, :, ~valid] = 0.0
    elif not np.all(cond < COND_FAIL):
        i = int(np.nonzero(~(cond < COND_FAIL))[0][0])
        raise SingularityError(f"module '{info.name}': the mechanism is at a singular pose at "
                               f"{_at(times, i)} (passive-Jacobian condition number {cond[i]:.3g})",
                               module=index, quantity="condition number", value=float(cond[i]),
                               limit=COND_FAIL, unit="", time=_time(times, i))
    if strict and np.any(cond > COND_WARN):
        i = int(np.argmax(cond))
        warnings.warn(ConditioningWarning(
            f"module '{info.name}': close to a singular pose, condition number {cond[i]:.3g} at "
            f"{_at(times, i)}", module=index, quantity="condition number", value=float(cond[i]),
            limit=COND_WARN, unit="", time=_time(times, i)), stacklevel=4)
    G = np.negative(matmul(Jp_inv, jac[:, :k]))                     # (m, k, n)
    qd_p = matvec(G, qda)
    bias = kernel.bias(q_mod, np.concatenate([qda, qd_p]).T)
    qdd_p = matvec(G, qdda)
    qdd_p -= matvec(Jp_inv, bias)
    axis_rows = _axis_rows(st)
    err = np.abs(res)
    return ModuleClosure(index, info.name, info.active, info.passive, qp.T.copy(), qd_p, qdd_p,
                         G, Jp_inv, err.max(axis=0), cond, max(iters, it), q_mod,
                         valid=valid, trig=kernel.joint_trig(q_mod),
                         residual_point=err[~axis_rows].max(axis=0, initial=0.0),
                         residual_axis=err[axis_rows].max(axis=0, initial=0.0))


def solve_all(model: Model, qa, qda, qdda, *, times=None, warm=None, strict=True) -> Closure:
    """Every closed-chain module; qa, qda, qdda (n_active, n). warm: {module: q_p (m,)}.
    strict=False: see solve_module; `Closure.valid` marks the samples where all closed."""
    n = qa.shape[1]
    q_p = np.zeros((model.n_passive, n))
    qd_p = np.zeros_like(q_p)
    qdd_p = np.zeros_like(q_p)
    mods, last, trig = [], {}, {}
    for index, info in enumerate(model.modules):
        if not info.structure.has_loops:
            continue
        a = list(info.active)
        mc = solve_module(model, index, qa[a], qda[a], qdda[a], times=times,
                          warm=(warm or {}).get(index), strict=strict)
        rows = [i - model.n_active for i in info.passive]
        q_p[rows], qd_p[rows], qdd_p[rows] = mc.q_p, mc.qd_p, mc.qdd_p
        mods.append(mc)
        last[index] = mc.q_p[:, -1].copy()
        if mc.trig is not None:
            for j, coord in enumerate(info.active + info.passive):
                trig[coord] = mc.trig[0][j], mc.trig[1][j]
    valid = np.ones(n, dtype=bool)
    for mc in mods:
        valid &= mc.valid
    return Closure(mods, q_p, qd_p, qdd_p, last, valid, trig)


def cut_loads(closure: Closure, tau_tree: np.ndarray) -> None:
    """λ = J_p⁻ᵀ τ_tree,p for each module (stored on the module closure, (n, m))."""
    for mc in closure.modules:
        mc.lam = np.einsum("jin,jn->ni", mc.Jp_inv, tau_tree[list(mc.passive)])


def _cut_frame(point_a) -> np.ndarray:
    """The cut joint's frame of an axis cut in its side-a body frame (3, 3): the body frame
    turned by the smallest rotation taking z onto the cut axis `point_a` (unit)."""
    z = np.array([0.0, 0.0, 1.0])
    u = np.asarray(point_a, float) / np.linalg.norm(point_a)
    k = np.cross(z, u)
    s, c = np.linalg.norm(k), float(z @ u)
    if s < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]]) / s
    return np.eye(3) + s * K + (1.0 - c) * K @ K


def joint_reactions(model: Model, loads, motion, closure) -> dict:
    """Force and moment (n, nb, 3) on each body from its parent at the joint origin, in the
    joint frame, with the cut forces of closed loops applied (true pin loads); the cut forces
    `pin_force` (n, cuts, w) [N] on side a from side b in the module input frame, w =
    cut_force_width: (x, z) when no cut of the model is a point cut, else (x, y, z) with planar
    cuts (x, 0, z) (zero for axis cuts, which close orientation only); and the cut moments
    `pin_moment` (n, cuts, 2) [N m] on side a from side b, (x, y) in the cut joint's frame (z
    along the axis: see _cut_frame; zero for planar and point cuts)."""
    nb = model.n_bodies
    n = loads.tau.shape[1]
    f = np.zeros((n, nb, 3))
    m = np.zeros((n, nb, 3))
    for b in range(nb):
        if loads.f[b] is not None:
            f[:, b] = loads.f[b].T
            m[:, b] = loads.n[b].T
    width = cut_force_width(info.structure for info in model.modules)
    out = {"joint_force": f, "joint_moment": m, "pin_force": np.zeros((n, 0, width)),
           "pin_moment": np.zeros((n, 0, 2))}
    if closure is None:
        return out
    cut_loads(closure, loads.tau)
    forces, moments = [], []
    for mc in closure.modules:
        info = model.modules[mc.module]
        st = info.structure
        kernel = closure_kernel(st)
        geo = kernel.reaction_geometry(mc.q)
        for c, (cut, rows) in enumerate(zip(st.cuts, cut_rows(st.cuts))):
            lam_I = np.einsum("nij,ni->nj", geo.projectors[c], mc.lam[:, rows])
            if cut.kind == "planar":
                force = lam_I[:, [0, 2]]
                forces.append(force if width == 2 else np.insert(force, 1, 0.0, axis=1))
                moments.append(np.zeros((n, 2)))
            elif cut.kind == "point":
                forces.append(lam_I)
                moments.append(np.zeros((n, 2)))
            else:       # the moment on side a, turned into the cut joint's frame
                R_cut = geo.R[:, cut.body_a] @ _cut_frame(cut.point_a)
                moment_I = np.cross(geo.R[:, cut.body_a] @ cut.point_a, lam_I)
                forces.append(np.zeros((n, width)))
                moments.append(np.einsum("nji,nj->ni", R_cut, moment_I)[:, :2])
            for sign, body, local in ((1.0, cut.body_a, cut.point_a), (-1.0, cut.body_b, cut.point_b)):
                for j in kernel.ch.ancestors[body]:
                    if cut.through_points:
                        df = -sign * lam_I
                        dn = -sign * np.cross(geo.cut_points[c] - geo.p[:, j], lam_I)
                    else:   # a constraint moment across the axis
                        df = np.zeros_like(lam_I)
                        dn = -sign * np.cross(geo.R[:, body] @ local, lam_I)
                    RT = geo.R[:, j].transpose(0, 2, 1)
                    g = info.bodies[j]
                    f[:, g] += np.einsum("nij,nj->ni", RT, df)
                    m[:, g] += np.einsum("nij,nj->ni", RT, dn)
    out["pin_force"] = np.stack(forces, axis=1)
    out["pin_moment"] = np.stack(moments, axis=1)
    return out


