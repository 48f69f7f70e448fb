"""A plain, loop-over-samples recursive Newton–Euler (Craig's textbook form, 3-vectors and
3×3 matrices, one sample at a time): the oracle the batched engine is checked against.
It reads only the model's per-body arrays and shares no code with engine.tree."""
import numpy as np

from mbmap.engine.model import PRISMATIC, REVOLUTE


def _rz(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rnea_one(model, q, qd, qdd, w0, wd0, a0_minus_g, f_tool=None, n_tool=None):
    """Tree-coordinate efforts (n_tree,) for one sample; base motion in the base frame."""
    nb = model.n_bodies
    R, r = [None] * nb, [None] * nb
    w, wd, a = [None] * nb, [None] * nb, [None] * nb
    for b in range(nb):
        p = model.parent[b]
        wp, wdp, ap = (w0, wd0, a0_minus_g) if p < 0 else (w[p], wd[p], a[p])
        Rb = model.rotation[b].copy()
        rb = model.position[b].copy()
        i = model.coord[b]
        z = np.array([0.0, 0.0, 1.0])
        if model.kind[b] == REVOLUTE:
            Rb = Rb @ _rz(q[i] + model.offset[b])
        elif model.kind[b] == PRISMATIC:
            rb = rb + model.rotation[b] @ model.axis[b] * (q[i] + model.offset[b])
        R[b], r[b] = Rb, rb
        wb = Rb.T @ wp
        wdb = Rb.T @ wdp
        ab = Rb.T @ (ap + np.cross(wdp, rb) + np.cross(wp, np.cross(wp, rb)))
        if model.kind[b] == REVOLUTE:
            wdb = wdb + np.cross(wb, qd[i] * z) + qdd[i] * z
            wb = wb + qd[i] * z
        elif model.kind[b] == PRISMATIC:
            d = model.axis[b]
            ab = ab + 2.0 * np.cross(wb, qd[i] * d) + qdd[i] * d
        w[b], wd[b], a[b] = wb, wdb, ab
    f = [np.zeros(3) for _ in range(nb)]
    n = [np.zeros(3) for _ in range(nb)]
    tau = np.zeros(model.n_tree)
    for b in range(nb - 1, -1, -1):
        m, c, I = model.mass[b], model.com[b], model.inertia[b]
        ac = a[b] + np.cross(wd[b], c) + np.cross(w[b], np.cross(w[b], c))
        F = m * ac
        N = I @ wd[b] + np.cross(w[b], I @ w[b])
        f[b] = f[b] + F
        n[b] = n[b] + N + np.cross(c, F)
        if b == model.tool_body and f_tool is not None:
            fr = model.tool_rotation @ f_tool
            f[b] -= fr
            n[b] -= model.tool_rotation @ n_tool + np.cross(model.tool_position, fr)
        i = model.coord[b]
        if model.kind[b] == REVOLUTE:
            tau[i] = n[b][2]
        elif model.kind[b] == PRISMATIC:
            tau[i] = model.axis[b] @ f[b]
        p = model.parent[b]
        if p >= 0:
            fp = R[b] @ f[b]
            f[p] = f[p] + fp
            n[p] = n[p] + R[b] @ n[b] + np.cross(r[b], fp)
    return tau
