"""Closure equations of a module's cuts in general 3-D form, from batched chain poses relative
to the module's input frame I: residual, Jacobian and the acceleration bias (docs/loops.md §1–3).

Shapes: n samples; m closure equations (two per planar or axis cut, three per point cut); n_coord module coordinates, actives
first, then passives.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .kinematics import chain_poses
from .model import FIXED, PRISMATIC, REVOLUTE
from .smallmat import block_lower_inverse, inverse
from .structure import ModuleStructure, cut_rows
from .vec3 import cross_last

_KIND = {"fixed": FIXED, "revolute": REVOLUTE, "prismatic": PRISMATIC}


@dataclass(frozen=True)
class Chain:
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


def chain(st: ModuleStructure) -> Chain:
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
    ch = Chain(np.array([j.parent for j in st.joints]), np.array([_KIND[j.kind] for j in st.joints]),
                np.array([j.position for j in st.joints]), np.array([j.rotation for j in st.joints]),
                np.array([j.axis for j in st.joints]), np.array([j.offset for j in st.joints]),
                coord, tuple(anc), scale)
    object.__setattr__(st, "_chain", ch)
    return ch


def perp_basis(u):
    """Two unit vectors (n, 3) perpendicular to the unit vectors u (n, 3)."""
    ref = np.zeros_like(u)
    ref[np.arange(len(u)), np.argmin(np.abs(u), axis=1)] = 1.0
    e1 = cross_last(u, ref)
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    return e1, cross_last(u, e1)


@dataclass
class Geometry:
    """Closure geometry at one set of samples: residual (n, m), Jacobian (n, m, n_coord),
    poses (n, nb, 3, 3), (n, nb, 3), and per cut the point (planar) or axis (axis cut) in I."""

    residual: np.ndarray
    jac: np.ndarray
    R: np.ndarray
    p: np.ndarray
    cut_points: list
    projectors: list


def geometry(st: ModuleStructure, ch: Chain, q: np.ndarray, projectors=None) -> Geometry:
    """Closure residual and Jacobian for local coordinates q (n, n_coord)."""
    n = q.shape[0]
    R, p = chain_poses(ch.parent, ch.kind, ch.position, ch.rotation, ch.axis, ch.offset,
                       ch.coord, q, np.eye(3), np.zeros(3))
    rows_of = cut_rows(st.cuts)
    m = sum(cut.rows for cut in st.cuts)
    res = np.empty((n, m))
    jac = np.zeros((n, m, q.shape[1]))
    pts, projs = [], []
    for c, cut in enumerate(st.cuts):
        rows = rows_of[c]
        side = {}
        for sign, body, local in ((1.0, cut.body_a, cut.point_a), (-1.0, cut.body_b, cut.point_b)):
            vec = R[:, body] @ local
            if cut.through_points:
                vec = vec + p[:, body]
            side[sign] = (body, vec)
        if cut.kind == "planar":
            E = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])            # rows: I's x and z
            E = np.broadcast_to(E, (n, 2, 3))
        elif cut.kind == "point":
            E = np.broadcast_to(np.eye(3), (n, 3, 3))                   # rows: I's x, y, z
        elif projectors is None:
            e1, e2 = perp_basis(side[-1.0][1])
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
                    d = cross_last(z, vec - p[:, j]) if cut.through_points else cross_last(z, vec)
                elif cut.through_points:
                    d = R[:, j] @ ch.axis[j]
                else:
                    continue
                jac[:, rows, k] += sign * np.einsum("nij,nj->ni", E, d)
    return Geometry(res, jac, R, p, pts, projs)


def bias(st: ModuleStructure, ch: Chain, geo: Geometry, qd: np.ndarray) -> np.ndarray:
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
            v[:, b] = v[:, par] + cross_last(wp, r)
            ac[:, b] = ac[:, par] + cross_last(al[:, par], r) + cross_last(wp, cross_last(wp, r))
        k = ch.coord[b]
        if k < 0:
            continue
        if ch.kind[b] == REVOLUTE:
            z = geo.R[:, b, :, 2]
            wz = z * qd[:, k, None]
            al[:, b] += cross_last(w[:, b], wz)
            w[:, b] += wz
        else:
            d = geo.R[:, b] @ ch.axis[b]
            vd = d * qd[:, k, None]
            ac[:, b] += 2.0 * cross_last(w[:, b], vd)
            v[:, b] += vd
    rows_of = cut_rows(st.cuts)
    out = np.empty((n, sum(cut.rows for cut in st.cuts)))
    for c, cut in enumerate(st.cuts):
        acc = {}
        for sign, body, local in ((1.0, cut.body_a, cut.point_a), (-1.0, cut.body_b, cut.point_b)):
            r = geo.R[:, body] @ local
            wb, ab = w[:, body], al[:, body]
            a = cross_last(ab, r) + cross_last(wb, cross_last(wb, r))
            if cut.through_points:
                a = a + ac[:, body]
            acc[sign] = a
        out[:, rows_of[c]] = np.einsum("nij,nj->ni", geo.projectors[c], acc[1.0] - acc[-1.0])
    return out


def passive_blocks(st: ModuleStructure, ch: Chain):
    """Loops that can be solved one after another: [(rows, passive columns)] with each cut's
    rows depending only on as many passive joints of its own and those of earlier cuts, or None.
    Column indices count passive coordinates (0 = first passive)."""
    k = len(st.active_joints)
    assigned, blocks = set(), []
    for cut, rows in zip(st.cuts, cut_rows(st.cuts)):
        deps = {int(ch.coord[j]) - k for body in (cut.body_a, cut.body_b)
                for j in ch.ancestors[body] if ch.coord[j] >= k}
        new = sorted(deps - assigned)
        if len(new) != cut.rows:
            return None
        assigned.update(new)
        blocks.append((list(range(rows.start, rows.stop)), new))
    return blocks if len(blocks) > 1 else None


class GeneralClosure:
    """The closure kernel for any module: cut residuals, Jacobian and bias from chain poses.
    Outputs are samples last: residual (m, n), Jacobian (m, n_coord, n), bias (m, n)."""

    def __init__(self, st: ModuleStructure):
        self.st, self.ch = st, chain(st)
        self.scale = self.ch.scale
        self._last = (None, None)
        self.blocks = passive_blocks(st, self.ch)

    def inverse(self, Jp):
        """(J_p⁻¹ (m, m, n), det (n,)), by blocks where the loops are solvable one by one."""
        if self.blocks is not None:
            return block_lower_inverse(Jp, self.blocks)
        return inverse(Jp)

    def evaluate(self, q):
        """(residual, Jacobian) at module coordinates q (n, n_coord)."""
        geo = geometry(self.st, self.ch, q)
        self._last = (q, geo)
        return np.ascontiguousarray(geo.residual.T), np.ascontiguousarray(geo.jac.transpose(1, 2, 0))

    def bias(self, q, qd):
        """J̇ qd (m, n) at q (n, n_coord), module rates qd (n, n_coord)."""
        geo = self._last[1] if self._last[0] is q else geometry(self.st, self.ch, q)
        return np.ascontiguousarray(bias(self.st, self.ch, geo, qd).T)

    def joint_trig(self, q):
        """Cosines and sines of the joint angles at q, when the kernel has them (None: not)."""
        return None

    def reaction_geometry(self, q) -> Geometry:
        return geometry(self.st, self.ch, q)
