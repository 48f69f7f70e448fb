"""Dynamics seen by the actuators: M(q) qdd + h(q, qd) = tau, closed loops included.

Each column of M comes from one inverse-dynamics evaluation with a unit active acceleration,
zero velocity and no gravity; the loop machinery turns active accelerations into passive ones
(qdd_p = G qdd_a at zero velocity), so M is G_fullᵀ M_tree G_full without forming either.
"""
from __future__ import annotations

import numpy as np

from .base_motion import BaseMotion, resolve_base
from .dynamics import DEFAULT_CHUNK, check_motion, inverse_dynamics
from .model import Model


def mass_matrix(model: Model, q, *, chunk: int = DEFAULT_CHUNK) -> np.ndarray:
    """Actuator-space mass matrix (N, n_a, n_a) [kg m² / kg] at active positions q (N, n_a)."""
    q, _, _ = check_motion(model, q, q, q)
    n, k = q.shape
    Q = np.repeat(q, k, axis=0)                       # sample-major: (n*k, k)
    QDD = np.tile(np.eye(k), (n, 1))
    tau = inverse_dynamics(model, Q, np.zeros_like(Q), QDD, gravity=False, external=False,
                           chunk=chunk * k)
    return tau.reshape(n, k, k).transpose(0, 2, 1)    # column j from unit acceleration j


def bias_forces(model: Model, q, qd, base: BaseMotion | None = None, *,
                chunk: int = DEFAULT_CHUNK) -> np.ndarray:
    """h(q, qd) (N, n_a): Coriolis, centrifugal, gravity, base-motion and tool-wrench terms
    (base None: the model's own base motion)."""
    base = resolve_base(model, base)
    return inverse_dynamics(model, q, qd, np.zeros_like(np.asarray(q, dtype=float)), base,
                            chunk=chunk)


def coriolis_forces(model: Model, q, qd, *, chunk: int = DEFAULT_CHUNK) -> np.ndarray:
    """Coriolis and centrifugal efforts (N, n_a): h(q, qd) without gravity, base motion or
    tool wrench."""
    q = np.asarray(q, dtype=float)
    return inverse_dynamics(model, q, qd, np.zeros_like(q), chunk=chunk, gravity=False,
                            external=False)


def gravity_forces(model: Model, q, *, chunk: int = DEFAULT_CHUNK) -> np.ndarray:
    """Gravity efforts (N, n_a) at rest, without the tool wrench."""
    z = np.zeros_like(np.asarray(q, dtype=float))
    return inverse_dynamics(model, q, z, z, chunk=chunk, external=False)


def forward_acceleration(model: Model, q, qd, tau, base: BaseMotion | None = None) -> np.ndarray:
    """Active accelerations (N, n_a) under active efforts tau (N, n_a): M⁻¹ (tau − h)."""
    base = resolve_base(model, base)
    M = mass_matrix(model, q)
    h = bias_forces(model, q, qd, base)
    return np.linalg.solve(M, (np.asarray(tau, float) - h)[:, :, None])[:, :, 0]


def tree_mass_matrix(model: Model, q_tree) -> np.ndarray:
    """Mass matrix of the open tree (N, n_tree, n_tree) at tree coordinates q_tree
    (N, n_tree), passive joints as if free (loops cut)."""
    from .tree import backward, forward
    q_tree = np.ascontiguousarray(q_tree, dtype=float).reshape(-1, model.n_tree)
    n, k = q_tree.shape
    Q = np.repeat(q_tree, k, axis=0).T                        # (k, n·k): sample-major
    QDD = np.tile(np.eye(k), (n, 1)).T
    a0 = np.zeros((3, n * k))
    motion = forward(model, Q, np.zeros_like(Q), QDD, None, None, a0)
    tau = backward(model, motion, n * k, external=False, interfaces=False).tau
    return tau.T.reshape(n, k, k).transpose(0, 2, 1)
