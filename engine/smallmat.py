"""Batched inverses of small matrices, samples last: J (m, m, n) -> (J⁻¹ (m, m, n), det (n,)).
Closed forms for m ≤ 4 (adjugate over 2×2 minors), LAPACK beyond. A singular sample gets an
infinite inverse and det 0; callers check the condition number."""
from __future__ import annotations

import numpy as np


def inverse(J: np.ndarray):
    m, n = J.shape[0], J.shape[2]
    if m == 2:
        inv = np.empty((2, 2, n))
        return inv, _inverse2(J, inv)
    if m == 1:
        det = J[0, 0]
        adj = np.ones((1, 1, n))
    elif m == 4:
        adj, det = _adjugate4(J)
    else:
        Js = np.ascontiguousarray(J.transpose(2, 0, 1))
        det = np.linalg.det(Js)
        inv = np.full_like(Js, np.inf)
        ok = det != 0
        if ok.any():
            inv[ok] = np.linalg.inv(Js[ok])
        return np.ascontiguousarray(inv.transpose(1, 2, 0)), det
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = adj / det
    return inv, det


def _inverse2(J, out):
    """Inverse of the 2×2 J (2, 2, n) written into out (2, 2, n); returns det (n,)."""
    det = J[0, 0] * J[1, 1] - J[0, 1] * J[1, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        r = 1.0 / det
        np.multiply(J[1, 1], r, out=out[0, 0])
        np.multiply(J[0, 0], r, out=out[1, 1])
        np.negative(r, out=r)
        np.multiply(J[0, 1], r, out=out[0, 1])
        np.multiply(J[1, 0], r, out=out[1, 0])
    return det


def _block(rows, cols):
    """Index of the sub-matrix rows × cols of an (m, m, n) array: slices (a view) when both
    index lists are contiguous runs, else an open mesh."""
    def run(ix):
        return slice(ix[0], ix[-1] + 1) if list(ix) == list(range(ix[0], ix[-1] + 1)) else None
    r, c = run(rows), run(cols)
    return (r, c) if r is not None and c is not None else np.ix_(rows, cols)


def block_lower_inverse(J: np.ndarray, blocks) -> tuple:
    """Inverse (m, m, n) of J (m, m, n) whose rows and columns split into blocks (`blocks`: a
    list of (row indices, column indices), in order) with J[block i, block j] = 0 for j > i:
    X_ii = J_ii⁻¹, X_ij = −J_ii⁻¹ Σ_{j ≤ k < i} J_ik X_kj. Returns (inverse, det)."""
    X = np.zeros(J.shape)
    det = 1.0
    for i, (ri, ci) in enumerate(blocks):
        inv_ii, d = inverse(J[_block(ri, ci)])
        det = det * d
        X[_block(ci, ri)] = inv_ii
        for j in range(i):
            rj = blocks[j][0]
            acc = 0.0
            for k in range(j, i):
                ck = blocks[k][1]
                acc = acc + matmul(J[_block(ri, ck)], X[_block(ck, rj)])
            X[_block(ci, rj)] = -matmul(inv_ii, acc)
    return X, det


def _adjugate4(a):
    s0 = a[0, 0] * a[1, 1] - a[1, 0] * a[0, 1]
    s1 = a[0, 0] * a[1, 2] - a[1, 0] * a[0, 2]
    s2 = a[0, 0] * a[1, 3] - a[1, 0] * a[0, 3]
    s3 = a[0, 1] * a[1, 2] - a[1, 1] * a[0, 2]
    s4 = a[0, 1] * a[1, 3] - a[1, 1] * a[0, 3]
    s5 = a[0, 2] * a[1, 3] - a[1, 2] * a[0, 3]
    c5 = a[2, 2] * a[3, 3] - a[3, 2] * a[2, 3]
    c4 = a[2, 1] * a[3, 3] - a[3, 1] * a[2, 3]
    c3 = a[2, 1] * a[3, 2] - a[3, 1] * a[2, 2]
    c2 = a[2, 0] * a[3, 3] - a[3, 0] * a[2, 3]
    c1 = a[2, 0] * a[3, 2] - a[3, 0] * a[2, 2]
    c0 = a[2, 0] * a[3, 1] - a[3, 0] * a[2, 1]
    det = s0 * c5 - s1 * c4 + s2 * c3 + s3 * c2 - s4 * c1 + s5 * c0
    adj = np.empty_like(a)
    adj[0, 0] = a[1, 1] * c5 - a[1, 2] * c4 + a[1, 3] * c3
    adj[0, 1] = -a[0, 1] * c5 + a[0, 2] * c4 - a[0, 3] * c3
    adj[0, 2] = a[3, 1] * s5 - a[3, 2] * s4 + a[3, 3] * s3
    adj[0, 3] = -a[2, 1] * s5 + a[2, 2] * s4 - a[2, 3] * s3
    adj[1, 0] = -a[1, 0] * c5 + a[1, 2] * c2 - a[1, 3] * c1
    adj[1, 1] = a[0, 0] * c5 - a[0, 2] * c2 + a[0, 3] * c1
    adj[1, 2] = -a[3, 0] * s5 + a[3, 2] * s2 - a[3, 3] * s1
    adj[1, 3] = a[2, 0] * s5 - a[2, 2] * s2 + a[2, 3] * s1
    adj[2, 0] = a[1, 0] * c4 - a[1, 1] * c2 + a[1, 3] * c0
    adj[2, 1] = -a[0, 0] * c4 + a[0, 1] * c2 - a[0, 3] * c0
    adj[2, 2] = a[3, 0] * s4 - a[3, 1] * s2 + a[3, 3] * s0
    adj[2, 3] = -a[2, 0] * s4 + a[2, 1] * s2 - a[2, 3] * s0
    adj[3, 0] = -a[1, 0] * c3 + a[1, 1] * c1 - a[1, 2] * c0
    adj[3, 1] = a[0, 0] * c3 - a[0, 1] * c1 + a[0, 2] * c0
    adj[3, 2] = -a[3, 0] * s3 + a[3, 1] * s1 - a[3, 2] * s0
    adj[3, 3] = a[2, 0] * s3 - a[2, 1] * s1 + a[2, 2] * s0
    return adj, det


def matvec(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    """A (r, c, n) times x (c, n) -> (r, n)."""
    return np.einsum("rcn,cn->rn", A, x)


def matmul(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """A (r, k, n) times B (k, c, n) -> (r, c, n)."""
    return np.einsum("rkn,kcn->rcn", A, B)


def condition_1norm(J: np.ndarray, J_inv: np.ndarray) -> np.ndarray:
    """‖J‖₁ ‖J⁻¹‖₁ per sample (n,), inf where singular."""
    with np.errstate(invalid="ignore"):
        cond = np.abs(J).sum(axis=0).max(axis=0) * np.abs(J_inv).sum(axis=0).max(axis=0)
    return np.where(np.isfinite(cond), cond, np.inf)
