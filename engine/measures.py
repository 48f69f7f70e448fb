"""Kinematic measures: tool pose and Jacobian at active positions, manipulability, condition
number, and a reach (workspace) map sampled over the joint ranges. Closed-chain assembly
limits are respected: poses where a loop cannot close are marked invalid, not dropped silently.
"""
from __future__ import annotations

import numpy as np

from .dynamics import DEFAULT_CHUNK, evaluate_chunk
from .errors import MBMAPError
from .kinematics import active_jacobian, body_poses, tool_pose, tree_jacobian
from .model import PRISMATIC, Model

TRANSLATION, ROTATION, FULL = slice(0, 3), slice(3, 6), slice(0, 6)


def tool_kinematics(model: Model, q, *, strict: bool = True, chunk: int = DEFAULT_CHUNK) -> dict:
    """At active positions q (N, n_a): tool `position` (N, 3) [m] and `rotation` (N, 3, 3) in W,
    the `jacobian` (N, 6, n_a) (linear rows first) and `valid` (N,) — False where a loop cannot
    close (only with strict=False; strict raises naming the module and sample)."""
    q = np.ascontiguousarray(q, dtype=float).reshape(-1, model.n_active)
    n = len(q)
    out = {"position": np.empty((n, 3)), "rotation": np.empty((n, 3, 3)),
           "jacobian": np.empty((n, 6, model.n_active)), "valid": np.ones(n, dtype=bool)}
    zero = np.zeros_like(q)
    for start in range(0, n, chunk):
        sl = slice(start, min(start + chunk, n))
        ev = evaluate_chunk(model, q[sl], zero[sl], zero[sl], None, reactions=False, strict=strict)
        R, p = body_poses(model, ev["q_tree"])
        out["rotation"][sl], out["position"][sl] = tool_pose(model, R, p)
        out["jacobian"][sl] = active_jacobian(model, tree_jacobian(model, R, p), ev.get("closure"))
        out["valid"][sl] = ev["valid"]
    return out


def manipulability(J, rows=TRANSLATION) -> np.ndarray:
    """Yoshikawa's measure sqrt(det(J_r J_rᵀ)) of the chosen rows (N,); with fewer joints than
    rows, sqrt(det(J_rᵀ J_r)) (the volume the joints span)."""
    Jr = np.asarray(J)[:, rows]
    A = Jr @ Jr.transpose(0, 2, 1) if Jr.shape[2] >= Jr.shape[1] else Jr.transpose(0, 2, 1) @ Jr
    return np.sqrt(np.maximum(np.linalg.det(A), 0.0))


def condition_number(J, rows=TRANSLATION) -> np.ndarray:
    """σ_max / σ_min of the chosen rows (N,); inf where the rows lose rank."""
    s = np.linalg.svd(np.asarray(J)[:, rows], compute_uv=False)
    with np.errstate(divide="ignore"):
        return np.where(s[:, -1] > 1e-12 * s[:, 0], s[:, 0] / np.where(s[:, -1] > 0, s[:, -1], 1), np.inf)


def joint_ranges(model: Model, default_span=np.pi):
    """(lower, upper) (n_a,) of the active joints; infinite limits become ±span/2 (rad or m·0.2)."""
    k = model.n_active
    lo, hi = model.coord_lower[:k].copy(), model.coord_upper[:k].copy()
    for j, b in enumerate(model.coord_body[:k]):
        span = 0.2 * default_span if model.kind[b] == PRISMATIC else default_span
        lo[j] = lo[j] if np.isfinite(lo[j]) else -span / 2
        hi[j] = hi[j] if np.isfinite(hi[j]) else span / 2
    return lo, hi


def workspace_map(model: Model, n_samples: int = 20000, *, seed: int = 0, rows=TRANSLATION,
                  joints=None) -> dict:
    """Reach map: `n_samples` active positions drawn uniformly over the joint ranges (joints not
    in `joints`, a list of indices, held at the middle of their range). Returns q (M, n_a),
    points (M, 3) [m], manipulability (M,), condition (M,) and valid (M,): the poses where every
    loop closes (the others' points are meaningless and their measures 0 / inf)."""
    if n_samples < 1:
        raise MBMAPError(f"workspace map: n_samples must be at least 1, got {n_samples}")
    lo, hi = joint_ranges(model)
    rng = np.random.default_rng(seed)
    q = np.tile(0.5 * (lo + hi), (n_samples, 1))
    free = range(model.n_active) if joints is None else list(joints)
    for j in free:
        q[:, j] = rng.uniform(lo[j], hi[j], n_samples)
    kin = tool_kinematics(model, q, strict=False)
    valid = kin["valid"]
    m = np.where(valid, manipulability(kin["jacobian"], rows), 0.0)
    c = np.where(valid, condition_number(kin["jacobian"], rows), np.inf)
    return {"q": q, "points": kin["position"], "manipulability": m, "condition": c, "valid": valid}


def reach(model: Model, n_samples: int = 500, *, seed: int = 0) -> float:
    """Farthest tool point from the base origin [m] over `n_samples` active positions drawn
    uniformly over the joint ranges (poses where a loop cannot close are left out; 0.0 when
    none closes). A sampled estimate from below: more samples, a tighter figure."""
    if n_samples < 1:
        raise MBMAPError(f"reach: n_samples must be at least 1, got {n_samples}")
    lo, hi = joint_ranges(model)
    q = np.random.default_rng(seed).uniform(lo, hi, (n_samples, model.n_active))
    zero = np.zeros_like(q)
    farthest = 0.0
    for start in range(0, n_samples, DEFAULT_CHUNK):
        sl = slice(start, start + DEFAULT_CHUNK)
        ev = evaluate_chunk(model, q[sl], zero[sl], zero[sl], None, reactions=False, strict=False)
        _, p = tool_pose(model, *body_poses(model, ev["q_tree"]))
        d = np.linalg.norm(p[ev["valid"]] - model.base_position, axis=1)
        farthest = max(farthest, float(d.max(initial=0.0)))
    return farthest
