"""Closed loops inside modules (LOOPS.md): passive joints from the closure equations, the
first- and second-order influence coefficients, and the cut (pin) forces.

Each loop is cut at a passive joint; `Φ(q_a, q_p) = 0` are the cut's closure equations in the
module's input frame I. Everything here is relative to I (loops never cross modules), so each
module solves its own passive joints from its own active ones.

Shapes: n samples; per module m passive coordinates (= closure equations) and k active ones.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from .errors import AssemblyError, ConditioningWarning, SingularityError
from .kinematics import chain_poses
from .model import FIXED, PRISMATIC, REVOLUTE, Model, ModuleInfo
from .structure import ModuleStructure

NEWTON_TOL = 1e-12          # closure residual [m, or rad for axis cuts], scaled by module size
NEWTON_MAX_ITER = 30
COND_WARN = 1e6             # passive-Jacobian condition number that warns
COND_FAIL = 1e10            # ... and that is treated as singular
MARCH_STEP = 0.05           # active motion [rad or m] between continuation anchors
_KIND = {"fixed": FIXED, "revolute": REVOLUTE, "prismatic": PRISMATIC}


@dataclass(frozen=True)
class _Chain:
    """A module's bodies as arrays, coordinates local to the module: actives then passives."""

    parent: np.ndarray
    kind: np.ndarray
    position: np.ndarray
    rotation: np.ndarray
    axis: np.ndarray
    offset: np.ndarray
    coord: np.ndarray           # (nb,) local coordinate, -1 fixed
    ancestors: tuple            # per body: bodies from itself to the root
    scale: float                # characteristic length [m]


def _chain(st: ModuleStructure) -> _Chain:
    cached = st.__dict__.get("_chain")
    if cached is not None:
        return cached
    order = st.active_joints + st.passive_joints
    coord = -np.ones(len(st.joints), dtype=int)
    coord[order] = np.arange(len(order))
    anc = []
    for b in range(len(st.bodies)):
        path, x = [], b
        while x >= 0:
            path.append(x)
            x = st.joints[x].parent
        anc.append(tuple(path))
    pts = [j.position for j in st.joints] + [c.point_a for c in st.cuts]
    scale = max(1e-3, float(max(np.linalg.norm(x) for x in pts)))
    ch = _Chain(np.array([j.parent for j in st.joints]), np.array([_KIND[j.kind] for j in st.joints]),
                np.array([j.position for j in st.joints]), np.array([j.rotation for j in st.joints]),
                np.array([j.axis for j in st.joints]), np.array([j.offset for j in st.joints]),
                coord, tuple(anc), scale)
    object.__setattr__(st, "_chain", ch)
    return ch


def _perp_basis(u):
    """Two unit vectors (n, 3) perpendicular to the unit vectors u (n, 3)."""
    ref = np.zeros_like(u)
    ref[np.arange(len(u)), np.argmin(np.abs(u), axis=1)] = 1.0
    e1 = np.cross(u, ref)
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    return e1, np.cross(u, e1)


@dataclass
class _Geometry:
    """Closure geometry at one set of samples: residual (n, m), Jacobian (n, m, n_coord),
    poses (n, nb, 3, 3), (n, nb, 3), and per cut the point (planar) or axis (axis cut) in I."""

    residual: np.ndarray
    jac: np.ndarray
    R: np.ndarray
    p: np.ndarray
    cut_points: list
    projectors: list


def _geometry(st: ModuleStructure, ch: _Chain, q: np.ndarray, projectors=None) -> _Geometry:
    """Closure residual and Jacobian for local coordinates q (n, n_coord)."""
    n = q.shape[0]
    R, p = chain_poses(ch.parent, ch.kind, ch.position, ch.rotation, ch.axis, ch.offset,
                       ch.coord, q, np.eye(3), np.zeros(3))
    m = 2 * len(st.cuts)
    res = np.empty((n, m))
    jac = np.zeros((n, m, q.shape[1]))
    pts, projs = [], []
    for c, cut in enumerate(st.cuts):
        rows = slice(2 * c, 2 * c + 2)
        side = {}
        for sign, body, local in ((1.0, cut.body_a, cut.point_a), (-1.0, cut.body_b, cut.point_b)):
            vec = R[:, body] @ local
            if cut.kind == "planar":
                vec = vec + p[:, body]
            side[sign] = (body, vec)
        if cut.kind == "planar":
            E = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])            # rows: I's x and z
            E = np.broadcast_to(E, (n, 2, 3))
            pts.append(side[1.0][1])
        else:
            if projectors is None:
                e1, e2 = _perp_basis(side[-1.0][1])
                E = np.stack([e1, e2], axis=1)
            else:
                E = projectors[c]
            pts.append(side[1.0][1])
        projs.append(E)
        res[:, rows] = np.einsum("nij,nj->ni", E, side[1.0][1] - side[-1.0][1])
        for sign, (body, vec) in side.items():
            for j in ch.ancestors[body]:
                k = ch.coord[j]
                if k < 0:
                    continue
                if ch.kind[j] == REVOLUTE:
                    z = R[:, j, :, 2]
                    d = np.cross(z, vec - p[:, j]) if cut.kind == "planar" else np.cross(z, vec)
                elif cut.kind == "planar":
                    d = R[:, j] @ ch.axis[j]
                else:
                    continue
                jac[:, rows, k] += sign * np.einsum("nij,nj->ni", E, d)
    return _Geometry(res, jac, R, p, pts, projs)


def _bias(st: ModuleStructure, ch: _Chain, geo: _Geometry, qd: np.ndarray) -> np.ndarray:
    """J̇ qd (n, m): the closure's second derivative with zero joint accelerations — the
    relative classical acceleration of the two sides of each cut, frame I held still."""
    n, nb = qd.shape[0], len(st.bodies)
    w = np.zeros((n, nb, 3))
    v = np.zeros((n, nb, 3))
    al = np.zeros((n, nb, 3))
    ac = np.zeros((n, nb, 3))
    for b in range(nb):
        par = ch.parent[b]
        if par >= 0:
            r = geo.p[:, b] - geo.p[:, par]
            wp = w[:, par]
            w[:, b] = wp
            al[:, b] = al[:, par]
            v[:, b] = v[:, par] + np.cross(wp, r)
            ac[:, b] = ac[:, par] + np.cross(al[:, par], r) + np.cross(wp, np.cross(wp, r))
        k = ch.coord[b]
        if k < 0:
            continue
        if ch.kind[b] == REVOLUTE:
            z = geo.R[:, b, :, 2]
            wz = z * qd[:, k, None]
            al[:, b] += np.cross(w[:, b], wz)
            w[:, b] += wz
        else:
            d = geo.R[:, b] @ ch.axis[b]
            vd = d * qd[:, k, None]
            ac[:, b] += 2.0 * np.cross(w[:, b], vd)
            v[:, b] += vd
    m = 2 * len(st.cuts)
    out = np.empty((n, m))
    for c, cut in enumerate(st.cuts):
        acc = {}
        for sign, body, local in ((1.0, cut.body_a, cut.point_a), (-1.0, cut.body_b, cut.point_b)):
            r = geo.R[:, body] @ local
            wb, ab = w[:, body], al[:, body]
            a = np.cross(ab, r) + np.cross(wb, np.cross(wb, r))
            if cut.kind == "planar":
                a = a + ac[:, body]
            acc[sign] = a
        out[:, 2 * c:2 * c + 2] = np.einsum("nij,nj->ni", geo.projectors[c], acc[1.0] - acc[-1.0])
    return out


def _condition(Jp: np.ndarray) -> np.ndarray:
    """2-norm condition number of each (m, m) passive Jacobian, (n,)."""
    if Jp.shape[1] == 2:
        a, b, c, d = Jp[:, 0, 0], Jp[:, 0, 1], Jp[:, 1, 0], Jp[:, 1, 1]
        fro2 = a * a + b * b + c * c + d * d
        det = np.abs(a * d - b * c)
        disc = np.sqrt(np.maximum(fro2 * fro2 - 4 * det * det, 0.0))
        smax = np.sqrt(0.5 * (fro2 + disc))
        smin2 = 0.5 * (fro2 - disc)
        smin = np.where(det > 0, det / np.maximum(smax, 1e-300), np.sqrt(np.maximum(smin2, 0)))
    else:
        s = np.linalg.svd(Jp, compute_uv=False)
        smax, smin = s[:, 0], s[:, -1]
    with np.errstate(divide="ignore"):
        return np.where(smin > 0, smax / np.where(smin > 0, smin, 1.0), np.inf)


def _at(times, i) -> str:
    return f"t = {times[i]:.6g} s" if times is not None else f"sample {i}"


@dataclass
class ModuleClosure:
    """One module's loop solution over n samples. active/passive: tree coordinates;
    q_p, qd_p, qdd_p (m, n); G (m, k, n): qd_p = G qd_a; Jp (n, m, m); residual (n,) max |Φ|;
    condition (n,); geometry at the solution; lam (n, m) the cut forces once known."""

    module: int
    name: str
    active: tuple
    passive: tuple
    q_p: np.ndarray
    qd_p: np.ndarray
    qdd_p: np.ndarray
    G: np.ndarray
    Jp: np.ndarray
    residual: np.ndarray
    condition: np.ndarray
    iterations: int
    geometry: _Geometry
    lam: np.ndarray | None = None


@dataclass
class Closure:
    """All modules' loop solutions; q_p, qd_p, qdd_p (n_passive, n) in tree order."""

    modules: list
    q_p: np.ndarray
    qd_p: np.ndarray
    qdd_p: np.ndarray
    last: dict = field(default_factory=dict)   # module index -> last sample's q_p (warm start)


def _newton(st, ch, info, qa, qp, times, index=None):
    """Newton on the closure for all samples at once; qa (n, k), qp (n, m) initial guesses."""
    tol = NEWTON_TOL * ch.scale
    k = qa.shape[1]
    for it in range(NEWTON_MAX_ITER + 1):
        geo = _geometry(st, ch, np.concatenate([qa, qp], axis=1))
        err = np.abs(geo.residual).max(axis=1)
        if not np.all(np.isfinite(err)):
            break
        if np.all(err <= tol):
            return qp, geo, it
        if it == NEWTON_MAX_ITER:
            break
        Jp = geo.jac[:, :, k:]
        todo = err > tol
        try:
            step = np.linalg.solve(Jp[todo], geo.residual[todo][:, :, None])[:, :, 0]
        except np.linalg.LinAlgError:
            det = np.abs(np.linalg.det(Jp[todo]))
            bad = np.nonzero(todo)[0][int(np.argmin(det))]
            raise SingularityError(f"module '{info.name}': the loop's passive-joint Jacobian is "
                                   f"singular at {_at(times, _idx(index, bad))}") from None
        limit = 0.5  # rad (or m) per iteration: keeps Newton on its branch
        scale = np.maximum(1.0, np.abs(step).max(axis=1, keepdims=True) / limit)
        qp = qp.copy()
        qp[todo] -= step / scale
    bad = np.nonzero(~(np.abs(geo.residual).max(axis=1) <= tol))[0]
    first = int(bad[0])
    raise AssemblyError(
        f"module '{info.name}': the loop cannot close at {_at(times, _idx(index, first))} "
        f"(closure residual {np.abs(geo.residual[first]).max():.3g} after "
        f"{NEWTON_MAX_ITER} Newton iterations): links too short or the motion leaves the "
        f"mechanism's range ({len(bad)} sample(s) affected)")


def _idx(index, i):
    return i if index is None else int(index[i])


def _solve_positions(st, ch, info, qa, times, warm):
    """Passive positions (n, m) for active positions qa (n, k)."""
    n = qa.shape[0]
    m = len(st.passive_joints)
    if st.assembly_guess is not None:
        guess = np.asarray(st.assembly_guess(qa), dtype=float).reshape(n, m)
        return _newton(st, ch, info, qa, guess, times)
    # Continuation: sample 0 from the previous chunk's last sample, or along a path from the
    # module's home pose. Then anchor samples spaced by at most MARCH_STEP of active motion are
    # solved in order, each predicted from the one before with the first-order influence
    # coefficients; last, every other sample at once, predicted from its preceding anchor.
    k = qa.shape[1]
    if warm is not None:
        qp0, _, iters = _newton(st, ch, info, qa[:1], np.asarray(warm, float).reshape(1, m),
                                times, np.array([0]))
    else:
        qa_home, qp_home = (np.zeros(k), np.zeros(m)) if st.home is None else st.home
        qp0, _, iters = _from_home(st, ch, info, np.asarray(qa_home, float),
                                   np.asarray(qp_home, float), qa[0], times)
    travel = np.concatenate([[0.0], np.cumsum(np.abs(np.diff(qa, axis=0)).max(axis=1))])
    marks = np.arange(0.0, travel[-1], MARCH_STEP)
    anchors = np.unique(np.concatenate([[0], np.searchsorted(travel, marks, side="right") - 1]))
    qp_anchor = np.empty((len(anchors), m))
    qp_anchor[0] = qp0[0]
    for j in range(1, len(anchors)):
        a, b = anchors[j - 1], anchors[j]
        guess = _predict(st, ch, qa[a:a + 1], qp_anchor[j - 1:j], qa[b:b + 1])
        qp_anchor[j:j + 1], _, it = _newton(st, ch, info, qa[b:b + 1], guess, times, np.array([b]))
        iters = max(iters, it)
    owner = np.searchsorted(anchors, np.arange(n), side="right") - 1
    src = anchors[owner]
    guess = _predict(st, ch, qa[src], qp_anchor[owner], qa)
    qp, geo, it = _newton(st, ch, info, qa, guess, times)
    return qp, geo, max(iters, it)


def _predict(st, ch, qa_from, qp_from, qa_to):
    """First-order prediction of passive positions (n, m) at qa_to from a solved pose."""
    k = qa_from.shape[1]
    geo = _geometry(st, ch, np.concatenate([qa_from, qp_from], axis=1))
    G = -np.linalg.solve(geo.jac[:, :, k:], geo.jac[:, :, :k])
    return qp_from + np.einsum("nij,nj->ni", G, qa_to - qa_from)


def _from_home(st, ch, info, qa_home, qp_home, qa0, times, max_step=0.05):
    """Passive positions at active positions qa0 (k,), followed from the home pose in steps of
    at most `max_step` (rad or m) of the actives, so that Newton stays on the home branch."""
    steps = max(1, int(np.ceil(np.abs(qa0 - qa_home).max() / max_step)))
    qa_prev, qp_prev = qa_home[None], qp_home[None]
    iters = 0
    for s in range(1, steps + 1):
        qa_s = (qa_home + (qa0 - qa_home) * s / steps)[None]
        guess = _predict(st, ch, qa_prev, qp_prev, qa_s)
        qp_prev, geo, it = _newton(st, ch, info, qa_s, guess, times, np.array([0]))
        qa_prev = qa_s
        iters = max(iters, it)
    return qp_prev, geo, iters


def solve_module(model: Model, index: int, qa, qda, qdda, *, times=None, warm=None) -> ModuleClosure:
    """Solve one closed-chain module; qa, qda, qdda (k, n) its active motion."""
    info: ModuleInfo = model.modules[index]
    st = info.structure
    ch = _chain(st)
    k = len(info.active)
    qa_n = np.ascontiguousarray(qa.T)
    qp, geo, iters = _solve_positions(st, ch, info, qa_n, times, warm)
    Jp, Ja = geo.jac[:, :, k:], geo.jac[:, :, :k]
    cond = _condition(Jp)
    if np.any(~(cond < COND_FAIL)):
        i = int(np.nonzero(~(cond < COND_FAIL))[0][0])
        raise SingularityError(f"module '{info.name}': the mechanism is at a singular pose at "
                               f"{_at(times, i)} (passive-Jacobian condition number {cond[i]:.3g})")
    if np.any(cond > COND_WARN):
        i = int(np.argmax(cond))
        warnings.warn(f"module '{info.name}': close to a singular pose, condition number "
                      f"{cond[i]:.3g} at {_at(times, i)}", ConditioningWarning, stacklevel=4)
    G = -np.linalg.solve(Jp, Ja)                                   # (n, m, k)
    qd_p = np.einsum("nik,kn->in", G, qda)
    qd_full = np.concatenate([qda.T, qd_p.T], axis=1)
    bias = _bias(st, ch, geo, qd_full)
    qdd_p = np.einsum("nik,kn->in", G, qdda) - np.linalg.solve(Jp, bias[:, :, None])[:, :, 0].T
    return ModuleClosure(index, info.name, info.active, info.passive, qp.T.copy(), qd_p, qdd_p,
                         G.transpose(1, 2, 0), Jp, np.abs(geo.residual).max(axis=1), cond,
                         iters, geo)


def solve_all(model: Model, qa, qda, qdda, *, times=None, warm=None) -> Closure:
    """Every closed-chain module; qa, qda, qdda (n_active, n). warm: {module: q_p (m,)}."""
    n = qa.shape[1]
    q_p = np.zeros((model.n_passive, n))
    qd_p = np.zeros_like(q_p)
    qdd_p = np.zeros_like(q_p)
    mods, last = [], {}
    for index, info in enumerate(model.modules):
        if not info.structure.has_loops:
            continue
        a = list(info.active)
        mc = solve_module(model, index, qa[a], qda[a], qdda[a], times=times,
                          warm=(warm or {}).get(index))
        rows = [i - model.n_active for i in info.passive]
        q_p[rows], qd_p[rows], qdd_p[rows] = mc.q_p, mc.qd_p, mc.qdd_p
        mods.append(mc)
        last[index] = mc.q_p[:, -1].copy()
    return Closure(mods, q_p, qd_p, qdd_p, last)


def cut_loads(model: Model, closure: Closure, tau_tree: np.ndarray) -> None:
    """λ = J_p⁻ᵀ τ_tree,p for each module (stored on the module closure, (n, m))."""
    for mc in closure.modules:
        tp = tau_tree[list(mc.passive)].T                          # (n, m)
        mc.lam = np.linalg.solve(mc.Jp.transpose(0, 2, 1), tp[:, :, None])[:, :, 0]


def joint_reactions(model: Model, loads, motion, closure) -> dict:
    """Force and moment (n, nb, 3) on each body from its parent at the joint origin, in the
    joint frame, with the cut forces of closed loops applied (true pin loads)."""
    nb = model.n_bodies
    n = loads.tau.shape[1]
    f = np.zeros((n, nb, 3))
    m = np.zeros((n, nb, 3))
    for b in range(nb):
        if loads.f[b] is not None:
            f[:, b] = loads.f[b].T
            m[:, b] = loads.n[b].T
    out = {"joint_force": f, "joint_moment": m}
    if closure is None:
        return out
    cut_loads(model, closure, loads.tau)
    for mc in closure.modules:
        info = model.modules[mc.module]
        st = info.structure
        ch = _chain(st)
        geo = mc.geometry
        for c, cut in enumerate(st.cuts):
            lam_I = np.einsum("nij,ni->nj", geo.projectors[c], mc.lam[:, 2 * c:2 * c + 2])
            for sign, body in ((1.0, cut.body_a), (-1.0, cut.body_b)):
                for j in ch.ancestors[body]:
                    RT = geo.R[:, j].transpose(0, 2, 1)
                    if cut.kind == "planar":
                        df = -sign * lam_I
                        dn = -sign * np.cross(geo.cut_points[c] - geo.p[:, j], lam_I)
                    else:
                        u = geo.R[:, body] @ (cut.point_a if sign > 0 else cut.point_b)
                        df = np.zeros_like(lam_I)
                        dn = -sign * np.cross(u, lam_I)
                    g = info.bodies[j]
                    f[:, g] += np.einsum("nij,nj->ni", RT, df)
                    m[:, g] += np.einsum("nij,nj->ni", RT, dn)
    out["pin_force"] = np.concatenate([mc.lam for mc in closure.modules], axis=1) if closure.modules else np.zeros((n, 0))
    return out
