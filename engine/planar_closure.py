"""The closure kernel of planar modules: every moving joint revolute about an axis along ±y of
the input frame I. Points of the x–z plane are complex numbers w = x − i z, so that a rotation
by θ about +y multiplies by e^{iθ}; each body's pose is its origin and accumulated angle.

With Δ_b the angle body b has turned from the module's zero pose (Σ σ_j q_j over its path,
σ_j = ±1 the joint axis along ±y) and w(0) the zero-pose positions, a point p on body b is
    p = o_b + c_p e^{iΔ_b},   o_b = o_parent + ρ_b e^{iΔ_parent}
so ∂p/∂q_j = i σ_j (p − o_j) for the joints j on its path, and with zero joint accelerations
p̈ = −Σ (terms) Δ̇², each term a link vector of the path.
"""
from __future__ import annotations

import numpy as np

from .closure_geometry import GeneralClosure, chain
from .kinematics import chain_poses
from .model import REVOLUTE
from .structure import ModuleStructure

_Y = np.array([0.0, 1.0, 0.0])


def _w(p):
    """(…, 3) points in I -> complex x − i z."""
    return p[..., 0] - 1j * p[..., 2]


class PlanarClosure(GeneralClosure):
    """Same interface as GeneralClosure, arithmetic in the plane."""

    def __init__(self, st: ModuleStructure):
        super().__init__(st)
        ch = self.ch
        n_coord = int(ch.coord.max()) + 1 if len(ch.coord) else 0
        R, p = chain_poses(ch.parent, ch.kind, ch.position, ch.rotation, ch.axis, ch.offset,
                           ch.coord, np.zeros((1, n_coord)), np.eye(3), np.zeros(3))
        R, p = R[0], p[0]
        self.sigma = np.array([float(R[b, :, 2] @ _Y) for b in range(len(st.bodies))])
        o0 = _w(p)
        self.rho = np.array([o0[b] - (o0[par] if par >= 0 else 0.0)
                             for b, par in enumerate(ch.parent)])
        self.cuts = []
        for cut in st.cuts:
            ca = _w(R[cut.body_a] @ cut.point_a)
            cb = _w(R[cut.body_b] @ cut.point_b)
            self.cuts.append((cut.body_a, ca, cut.body_b, cb))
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
        ch = self.ch
        n = q.shape[0]
        delta, E, o = [], [], []
        for b, par in enumerate(ch.parent):
            d = delta[par] if par >= 0 else np.zeros(n)
            k = ch.coord[b]
            if k >= 0:
                d = d + self.sigma[b] * q[:, k]
            delta.append(d)
            E.append(np.exp(1j * d))
            o.append(o[par] + self.rho[b] * E[par] if par >= 0 else np.full(n, self.rho[b]))
        return E, o

    def evaluate(self, q):
        """(residual (m, n), Jacobian (m, n_coord, n)) at module coordinates q (n, n_coord)."""
        ch = self.ch
        n = q.shape[0]
        E, o = self._poses(q)
        self._last = (q, (E, o))
        m = 2 * len(self.cuts)
        res = np.empty((m, n))
        jac = np.zeros((m, q.shape[1], n))
        for c, (ba, ca, bb, cb) in enumerate(self.cuts):
            dw = 0.0
            for sign, body, local in ((1.0, ba, ca), (-1.0, bb, cb)):
                point = o[body] + local * E[body]
                dw = dw + sign * point
                for j in ch.ancestors[body]:
                    k = ch.coord[j]
                    if k >= 0:
                        col = (sign * self.sigma[j]) * (point - o[j])   # ∂w/∂q = i σ (p − o)
                        jac[2 * c, k] -= col.imag
                        jac[2 * c + 1, k] -= col.real
            res[2 * c], res[2 * c + 1] = dw.real, -dw.imag
        return res, jac

    def bias(self, q, qd):
        """J̇ qd (m, n): minus the sum of each path term times its body's squared rate."""
        ch = self.ch
        n = q.shape[0]
        E, o = self._last[1] if self._last[0] is q else self._poses(q)
        rates, rate = [], []                  # each body's angular rate, and its square
        for b, par in enumerate(ch.parent):
            r = rates[par] if par >= 0 else np.zeros(n)
            if ch.coord[b] >= 0:
                r = r + self.sigma[b] * qd[:, ch.coord[b]]
            rates.append(r)
            rate.append(r * r)
        out = np.empty((2 * len(self.cuts), n))
        for c, (ba, ca, bb, cb) in enumerate(self.cuts):
            dd = 0.0
            for sign, body, local in ((1.0, ba, ca), (-1.0, bb, cb)):
                acc = local * E[body] * rate[body]
                for j in ch.ancestors[body]:
                    par = ch.parent[j]
                    if par >= 0:
                        acc = acc + self.rho[j] * E[par] * rate[par]
                dd = dd - sign * acc
            out[2 * c], out[2 * c + 1] = dd.real, -dd.imag
        return out


def closure_kernel(st: ModuleStructure) -> GeneralClosure:
    """The fastest kernel that applies to the module (cached on the structure)."""
    kernel = st.__dict__.get("_kernel")
    if kernel is None:
        kernel = PlanarClosure(st) if PlanarClosure.applies(st) else GeneralClosure(st)
        object.__setattr__(st, "_kernel", kernel)
    return kernel
