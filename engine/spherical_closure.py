"""The closure kernel of modules closed by axis cuts only, every moving joint revolute (the 3-RRR
spherical shoulder and any module of the same structure): the closure constrains orientations
alone, so joint positions play no part and everything follows from unit vectors (the joint axes
and each cut's two axes, docs/loops.md §1–3).

A body's rotation in the input frame I is multilinear in the cosines and sines of the joint
angles θ_j = q_j + offset_j on its path: each revolute joint turns by Rz(θ) = T₀ + T₁ cos θ +
T₂ sin θ. So every vector fixed in body b is a constant matrix (3, M_b) times the products
(1, cos θ_j, sin θ_j) ⊗ … over the M_b = 3^(joints on b's path) combinations — one matrix
product per body instead of a chain of rotations. With u_a, u_b a cut's two axes and e₁, e₂ ⊥ u_b
the general kernel's basis (closure_geometry.perp_basis):

    Φ = (e₁·u_a, e₂·u_a),    ∂Φ/∂q_j = (z_j·(u_a×e₁), z_j·(u_a×e₂)) on side a,
                                        (−z_j·e₂, z_j·e₁) on side b,

and the bias is E·(ü_a − ü_b) with ü = α×u + ω×(ω×u) from the bodies' angular rates.
Shapes samples last: n samples, vectors (3, n).
"""
from __future__ import annotations

import numpy as np

from .closure_geometry import GeneralClosure, chain
from .model import FIXED, REVOLUTE
from .structure import ModuleStructure
from .vec3 import cos_sin, cross

MAX_PATH = 4        # revolute joints on a body's path (3⁴ = 81 products); beyond: the general kernel
# Rz(θ) = T[0] + T[1] cos θ + T[2] sin θ
_T = np.array([np.diag([0.0, 0.0, 1.0]), np.diag([1.0, 1.0, 0.0]),
               [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0]]])
_EZ = np.array([0.0, 0.0, 1.0])


def _dots(Z, x):
    """z_j · x (J, n) for axes Z (J, 3, n) and one vector x (3, n)."""
    return np.einsum("jin,in->jn", Z, x)


class SphericalClosure(GeneralClosure):
    """Same interface as GeneralClosure, arithmetic on unit vectors."""

    def __init__(self, st: ModuleStructure):
        super().__init__(st)
        ch = self.ch
        self.n_coord = int(ch.coord.max()) + 1
        moving = ch.coord >= 0
        self.coord_offset = np.zeros(self.n_coord)
        self.coord_offset[ch.coord[moving]] = ch.offset[moving]
        coeff = []                  # per body: R_b = coeff (3, 3, M_b) · products (M_b, n)
        for b, par in enumerate(ch.parent):
            C = ch.rotation[b][:, :, None] if par < 0 else np.einsum("ijm,jk->ikm", coeff[par],
                                                                     ch.rotation[b])
            if ch.kind[b] == REVOLUTE:
                C = np.einsum("ikm,tkl->ilmt", C, _T).reshape(3, 3, -1)
            coeff.append(C)
        # the moving joints on each cut's two paths, and the vectors each body must give
        self.cuts, wanted = [], {}

        def want(body, vec):
            rows = wanted.setdefault(body, [])
            rows.append(np.einsum("ijm,j->im", coeff[body], vec))
            return body, len(rows) - 1

        for cut in st.cuts:
            sides = []
            for body, local in ((cut.body_a, cut.point_a), (cut.body_b, cut.point_b)):
                joints = [j for j in reversed(ch.ancestors[body]) if ch.coord[j] >= 0]
                sides.append((want(body, np.asarray(local, float)),
                              [want(j, _EZ) for j in joints], ch.coord[joints], joints))
            self.cuts.append(sides)
        self.bodies = sorted(set(wanted) | {a for b in wanted for a in ch.ancestors[b]})
        self.rows = {b: np.concatenate(wanted[b]) for b in wanted}      # (3 r, M_b)

    @staticmethod
    def applies(st: ModuleStructure) -> bool:
        if not st.cuts or any(c.kind != "axis" for c in st.cuts):
            return False
        ch = chain(st)
        if any(k not in (FIXED, REVOLUTE) for k in ch.kind):
            return False
        if any(par >= b for b, par in enumerate(ch.parent)):
            return False
        paths = [sum(ch.kind[j] == REVOLUTE for j in ch.ancestors[b])
                 for cut in st.cuts for b in (cut.body_a, cut.body_b)]
        return min(paths) >= 1 and all(
            sum(ch.kind[j] == REVOLUTE for j in path) <= MAX_PATH for path in ch.ancestors)

    def _vectors(self, q):
        """Per cut and side: the cut axis u (3, n) and the axes Z (J, 3, n) of the moving
        joints on its path, root first, in I; at module coordinates q (n, n_coord)."""
        ch = self.ch
        n = q.shape[0]
        c, s = cos_sin(q.T + self.coord_offset[:, None])
        prod = {}
        for b in self.bodies:
            par = ch.parent[b]
            P = prod[par] if par >= 0 else np.ones((1, n))
            k = ch.coord[b]
            if k >= 0:
                P = np.stack([P, P * c[k], P * s[k]], axis=1).reshape(-1, n)
            prod[b] = P
        vec = {b: (rows @ prod[b]).reshape(-1, 3, n) for b, rows in self.rows.items()}
        return [[(vec[u[0]][u[1]], np.stack([vec[b][i] for b, i in axes]), coords)
                 for u, axes, coords, _ in sides] for sides in self.cuts]

    def _basis(self, q):
        """Per cut: (u_a, Z_a, coords_a, u_b, Z_b, coords_b, e1, e2), all (3, n) or (J, 3, n)."""
        out = []
        for (ua, Za, ka), (ub, Zb, kb) in self._vectors(q):
            n = ub.shape[1]
            ref = np.zeros_like(ub)
            ref[np.argmin(np.abs(ub), axis=0), np.arange(n)] = 1.0
            e1 = cross(ub, ref)
            e1 /= np.sqrt(np.einsum("in,in->n", e1, e1))
            out.append((ua, Za, ka, ub, Zb, kb, e1, cross(ub, e1)))
        return out

    def evaluate(self, q):
        """(residual (m, n), Jacobian (m, n_coord, n)) at module coordinates q (n, n_coord)."""
        n = q.shape[0]
        cuts = self._basis(q)
        self._last = (q, cuts)
        m = 2 * len(cuts)
        res = np.empty((m, n))
        jac = np.zeros((m, q.shape[1], n))
        for c, (ua, Za, ka, ub, Zb, kb, e1, e2) in enumerate(cuts):
            res[2 * c] = np.einsum("in,in->n", e1, ua)
            res[2 * c + 1] = np.einsum("in,in->n", e2, ua)
            jac[2 * c, ka] += _dots(Za, cross(ua, e1))
            jac[2 * c + 1, ka] += _dots(Za, cross(ua, e2))
            jac[2 * c, kb] -= _dots(Zb, e2)
            jac[2 * c + 1, kb] += _dots(Zb, e1)
        return res, jac

    def bias(self, q, qd):
        """J̇ qd (m, n) at q, rates qd (n, n_coord): each cut's relative axis acceleration with
        zero joint accelerations, α×u + ω×(ω×u) per side, in the residual's basis."""
        cuts = self._last[1] if self._last[0] is q else self._basis(q)
        qd_t = qd.T
        out = np.empty((2 * len(cuts), q.shape[0]))
        for c, (ua, Za, ka, ub, Zb, kb, e1, e2) in enumerate(cuts):
            acc = []
            for u, Z, k in ((ua, Za, ka), (ub, Zb, kb)):
                wz = Z * qd_t[k][:, None]                  # (J, 3, n): each joint's rate
                w = np.cumsum(wz, axis=0)                  # body rates along the path
                al = sum(cross(w[j - 1], wz[j]) for j in range(1, len(k)))
                wb = w[-1]                                 # ω×(ω×u) = ω (ω·u) − u |ω|²
                a = wb * np.einsum("in,in->n", wb, u) - u * np.einsum("in,in->n", wb, wb)
                acc.append(a + cross(al, u) if len(k) > 1 else a)
            d = acc[0] - acc[1]
            out[2 * c] = np.einsum("in,in->n", e1, d)
            out[2 * c + 1] = np.einsum("in,in->n", e2, d)
        return out
