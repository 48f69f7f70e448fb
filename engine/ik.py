"""Inverse kinematics: damped least squares on the tool Jacobian (closed loops folded in),
batched over N target poses at once. Joint limits are respected (steps are clipped to them);
a step that would take a closed loop out of assembly is halved until it closes."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from .errors import MBMAPError
from .measures import joint_ranges, tool_kinematics
from .model import Model


@dataclass
class IKResult:
    """q (N, n_a); converged (N,); position_error (N,) [m]; orientation_error (N,) [rad]."""

    q: np.ndarray
    converged: np.ndarray
    position_error: np.ndarray
    orientation_error: np.ndarray
    iterations: int


def _errors(kin, p_target, R_target):
    e_p = p_target - kin["position"]
    if R_target is None:
        return e_p, None
    e_r = Rotation.from_matrix(R_target @ kin["rotation"].transpose(0, 2, 1)).as_rotvec()
    return e_p, e_r


def inverse_kinematics(model: Model, position, rotation=None, q0=None, *, damping=1e-3,
                       tol=1e-10, max_iter=200, step_limit=0.3, length_scale=0.5) -> IKResult:
    """Active positions reaching tool `position` (N, 3) [m] and, if given, `rotation`
    (N, 3, 3) in W. q0: start (n_a,) or (N, n_a), default mid-range. Orientation errors are
    weighted by `length_scale` [m/rad] against position errors."""
    p_t = np.asarray(position, float).reshape(-1, 3)
    n, k = len(p_t), model.n_active
    R_t = None if rotation is None else np.asarray(rotation, float).reshape(n, 3, 3)
    lo, hi = joint_ranges(model)
    q = np.broadcast_to(0.5 * (lo + hi) if q0 is None else np.asarray(q0, float), (n, k)).copy()
    kin = tool_kinematics(model, q, strict=False)
    if not kin["valid"].all():
        raise MBMAPError(f"inverse kinematics: the start pose does not assemble for "
                         f"{int((~kin['valid']).sum())} target(s)")
    it = 0
    for it in range(1, max_iter + 1):
        e_p, e_r = _errors(kin, p_t, R_t)
        J = kin["jacobian"][:, :3] if R_t is None else np.concatenate(
            [kin["jacobian"][:, :3], length_scale * kin["jacobian"][:, 3:]], axis=1)
        e = e_p if R_t is None else np.concatenate([e_p, length_scale * e_r], axis=1)
        done = np.abs(e).max(axis=1) <= tol
        if done.all():
            break
        A = J.transpose(0, 2, 1) @ J + damping ** 2 * np.eye(k)
        dq = np.linalg.solve(A, (J.transpose(0, 2, 1) @ e[:, :, None]))[:, :, 0]
        dq[done] = 0.0
        dq /= np.maximum(1.0, np.abs(dq).max(axis=1, keepdims=True) / step_limit)
        for _ in range(8):                      # halve steps that break a loop's assembly
            trial = np.clip(q + dq, lo, hi)
            kin_t = tool_kinematics(model, trial, strict=False)
            bad = ~kin_t["valid"]
            if not bad.any():
                break
            dq[bad] *= 0.5
        for key in ("position", "rotation", "jacobian", "valid"):   # keep the old pose there
            kin_t[key][bad] = kin[key][bad]
        trial[bad] = q[bad]
        q, kin = trial, kin_t
    e_p, e_r = _errors(kin, p_t, R_t)
    pe = np.linalg.norm(e_p, axis=1)
    oe = np.zeros(n) if e_r is None else np.linalg.norm(e_r, axis=1)
    conv = (pe <= tol * 10) & (oe <= tol * 10 / length_scale)
    return IKResult(q, conv, pe, oe, it)
