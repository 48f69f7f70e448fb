"""The closure kernel of planar modules: every moving joint revolute about an axis along ±y of
the input frame I. Points of the x–z plane are complex numbers w = x − i z, so that a rotation
by θ about +y multiplies by e^{iθ}; each body's pose is its origin and accumulated rotation.

The reference pose has every joint angle (coordinate + offset) zero. With θ_j = q_j + offset_j
and σ_j = ±1 the joint axis along ±y, body b has turned by E_b = Π e^{iσ_j θ_j} over the joints
on its path, and with w(0) the reference positions a point p on body b is
    p = o_b + c_p E_b,   o_b = o_parent + ρ_b E_parent
so ∂p/∂q_j = i σ_j (p − o_j) for the joints j on its path, and with zero joint accelerations
p̈ = −Σ (link vector) Δ̇², Δ̇ the rate of the body the link vector turns with.

The cosines and sines of θ_j are the ones the tree passes need: `joint_trig` hands them on.
"""
from __future__ import annotations

import numpy as np

from .closure_geometry import GeneralClosure, chain
from .kinematics import chain_poses
from .model import REVOLUTE
from .structure import ModuleStructure
from .vec3 import cos_sin

_Y = np.array([0.0, 1.0, 0.0])


def _w(p):
    """(…, 3) points in I -> complex x − i z."""
    return p[..., 0] - 1j * p[..., 2]


class PlanarClosure(GeneralClosure):
    """Same interface as GeneralClosure, arithmetic in the plane."""

    def __init__(self, st: ModuleStructure):
        super().__init__(st)
        ch = self.ch
        nb = len(st.bodies)
        n_coord = int(ch.coord.max()) + 1
        moving = ch.coord >= 0
        q_ref = np.zeros((1, n_coord))
        q_ref[0, ch.coord[moving]] = -ch.offset[moving]
        R, p = chain_poses(ch.parent, ch.kind, ch.position, ch.rotation, ch.axis, ch.offset,
                           ch.coord, q_ref, np.eye(3), np.zeros(3))
        R, p = R[0], p[0]
        self.sigma = np.array([float(R[b, :, 2] @ _Y) for b in range(nb)])
        self.coord_offset = np.zeros(n_coord)          # θ = q + offset, per coordinate
        self.coord_sigma = np.zeros(n_coord)
        self.coord_offset[ch.coord[moving]] = ch.offset[moving]
        self.coord_sigma[ch.coord[moving]] = self.sigma[moving]
        o0 = _w(p)
        self.rho = np.array([o0[b] - (o0[par] if par >= 0 else 0.0)
                             for b, par in enumerate(ch.parent)])
        # per cut: (body a, point a, body b, point b, Jacobian terms); a term (row-local
        # coordinate k, body j, side) says ∂(p_a − p_b)/∂q_k = iσ_j X with X = p_a − o_j
        # (side "a"), o_j − p_b ("b") or p_a − p_b (j on both paths: "ab")
        self.cuts = []
        for cut in st.cuts:
            ca = complex(_w(R[cut.body_a] @ cut.point_a))
            cb = complex(_w(R[cut.body_b] @ cut.point_b))
            path_a, path_b = ch.ancestors[cut.body_a], ch.ancestors[cut.body_b]
            terms = []
            for j in sorted(set(path_a) | set(path_b)):
                if ch.coord[j] >= 0:
                    side = "ab" if j in path_a and j in path_b else ("a" if j in path_a else "b")
                    terms.append((int(ch.coord[j]), j, side))
            self.cuts.append((cut.body_a, ca, cut.body_b, cb, tuple(terms)))
        self.n_coord = n_coord

    @staticmethod
    def applies(st: ModuleStructure) -> bool:
        if not st.cuts or any(c.kind != "planar" for c in st.cuts):
            return False
        ch = chain(st)
        if any(k not in (0, REVOLUTE) for k in ch.kind):
            return False
        n_coord = int(ch.coord.max()) + 1
        R, _ = chain_poses(ch.parent, ch.kind, ch.position, ch.rotation, ch.axis, ch.offset,
                           ch.coord, np.zeros((1, n_coord)), np.eye(3), np.zeros(3))
        return all(abs(abs(R[0, b, :, 2] @ _Y) - 1.0) < 1e-12
                   for b in range(len(st.bodies)) if ch.kind[b] == REVOLUTE)

    def _poses(self, q):
        """Joint cosines and sines c, s (n_coord, n) of θ = q + offset, and per body its
        rotation E, origin o and link vector ρ E_parent from its parent's origin (complex
        (n,), or constants)."""
        ch = self.ch
        c, s = cos_sin(q.T + self.coord_offset[:, None])
        turn = np.empty(c.shape, dtype=complex)         # e^{iσθ} per coordinate
        turn.real = c
        np.multiply(s, self.coord_sigma[:, None], out=turn.imag)
        E, o, link = [], [], []
        for b, par in enumerate(ch.parent):
            k = ch.coord[b]
            if par < 0:
                E.append(turn[k] if k >= 0 else 1.0)
                link.append(self.rho[b])
                o.append(self.rho[b])
            else:
                E.append(E[par] * turn[k] if k >= 0 else E[par])
                link.append(self.rho[b] * E[par])
                o.append(o[par] + link[b])
        return c, s, E, o, link

    def _cached(self, q):
        return self._last[1] if self._last[0] is q else self._poses(q)

    def evaluate(self, q):
        """(residual (m, n), Jacobian (m, n_coord, n)) at module coordinates q (n, n_coord)."""
        n = q.shape[0]
        poses = self._poses(q)
        self._last = (q, poses)
        _, _, E, o, _ = poses
        m = 2 * len(self.cuts)
        res = np.empty((m, n))
        jac = np.zeros((m, q.shape[1], n))
        for c, (ba, ca, bb, cb, terms) in enumerate(self.cuts):
            pa = o[ba] + ca * E[ba]
            pb = o[bb] + cb * E[bb]
            dw = pa - pb
            res[2 * c] = dw.real
            np.negative(dw.imag, out=res[2 * c + 1])
            for k, j, side in terms:
                x = dw if side == "ab" else (pa - o[j] if side == "a" else o[j] - pb)
                # rows (x, z) of iσ x in w = x − i z: (−σ Im x, −σ Re x)
                np.multiply(x.imag, -self.sigma[j], out=jac[2 * c, k])
                np.multiply(x.real, -self.sigma[j], out=jac[2 * c + 1, k])
        return res, jac

    def joint_trig(self, q):
        """(cos θ, sin θ) (n_coord, n) of the joint angles θ = q + offset at q (n, n_coord)."""
        c, s, _, _, _ = self._cached(q)
        return c, s

    def bias(self, q, qd):
        """J̇ qd (m, n) at q, rates qd (n, n_coord): the cut points' relative acceleration with
        zero joint accelerations, each link vector times minus the squared rate of the body it
        turns with."""
        ch = self.ch
        _, _, E, _, link = self._cached(q)
        qd_t = qd.T
        rate = []                   # per body: angular rate (n,), 0.0 for one that cannot turn
        for b, par in enumerate(ch.parent):
            r = rate[par] if par >= 0 else 0.0
            if ch.coord[b] >= 0:
                r = r + self.sigma[b] * qd_t[ch.coord[b]]
            rate.append(r)
        sq = [r * r for r in rate]
        acc = []                    # per body: acceleration of its origin
        for b, par in enumerate(ch.parent):
            acc.append(acc[par] - link[b] * sq[par] if par >= 0 else 0.0)
        out = np.empty((2 * len(self.cuts), q.shape[0]))
        for c, (ba, ca, bb, cb, _) in enumerate(self.cuts):
            dd = acc[ba] - acc[bb] - (ca * E[ba]) * sq[ba] + (cb * E[bb]) * sq[bb]
            out[2 * c], out[2 * c + 1] = dd.real, -dd.imag
        return out


def closure_kernel(st: ModuleStructure) -> GeneralClosure:
    """The fastest kernel that applies to the module, decided by its structure (cached on the
    structure): planar, spherical (axis cuts only) or general."""
    from .spherical_closure import SphericalClosure

    kernel = st.__dict__.get("_kernel")
    if kernel is None:
        kind = next((k for k in (PlanarClosure, SphericalClosure) if k.applies(st)), GeneralClosure)
        kernel = kind(st)
        object.__setattr__(st, "_kernel", kernel)
    return kernel
