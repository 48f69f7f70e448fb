"""Closed loops inside modules: placeholder until the loop machinery lands."""
from __future__ import annotations

import numpy as np


def solve_all(model, qa, qda, qdda, *, times=None, warm=None):
    raise NotImplementedError


def joint_reactions(model, loads, motion, closure):
    """Joint reactions (n, nb, 3): force and moment on each body from its parent, joint frame."""
    nb = model.n_bodies
    n = loads.tau.shape[1]
    f = np.zeros((nb, 3, n))
    m = np.zeros((nb, 3, n))
    for b in range(nb):
        if loads.f[b] is not None:
            f[b] = loads.f[b]
            m[b] = loads.n[b]
    return {"joint_force": f.transpose(2, 0, 1), "joint_moment": m.transpose(2, 0, 1)}
