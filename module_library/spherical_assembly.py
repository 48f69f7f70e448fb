"""Batched assembly of a three-legged spherical parallel mechanism (module 9, 3-RRR).

Every axis passes through the centre, so the mechanism is described by unit vectors alone. Leg
i's actuated angle fixes its elbow axis w_i in the input frame I; the platform orientation R
(output frame O in I) must put each platform axis v_i = R p_i (p_i fixed in O) at the distal
arc angle from w_i:

    F_i(R) = w_i · (R p_i) − cos alpha2 = 0,    i = 1, 2, 3.

Three equations in the three unknowns of R: Newton with the rotation increment δ (R ← exp(δ×) R)
has the Jacobian rows (v_i × w_i)ᵀ. All samples are solved at once, each followed from the home
pose (actives zero, R = I) along the straight line to its own actives in steps of at most
`max_step` of active motion: the same assembly mode the home pose is in, as a path-following
solver keeps. The passive joint angles then follow in closed form from R (each leg's inverse
kinematics), unwrapped about their home values.

Shapes: n samples; legs L = 3.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

TOL = 1e-14                 # |F| at convergence (dimensionless: cosines)
MAX_ITER = 12               # Newton iterations after the last path step
STEP_LIMIT = 0.5            # largest rotation increment per iteration [rad]


def _about_z(v):
    """Angle of a joint about its z taking the arc's far end to v (…, 3) in the joint's frame
    before its rotation: v = Rz(φ)·(0, −sin a, cos a) (as spherical._angle_about_z)."""
    return np.arctan2(v[..., 0], -v[..., 1])


def _wrap_near(angle, ref):
    """angle (n, …) shifted by a multiple of 2π to within π of ref (…)."""
    return ref + (angle - ref + np.pi) % (2.0 * np.pi) - np.pi


def _rodrigues(d):
    """exp(d×) (n, 3, 3) for rotation vectors d (n, 3)."""
    th = np.sqrt(np.einsum("ni,ni->n", d, d))
    small = th < 1e-8
    safe = np.where(small, 1.0, th)
    a = np.where(small, 1.0 - th ** 2 / 6.0, np.sin(th) / safe)
    b = np.where(small, 0.5 - th ** 2 / 24.0, (1.0 - np.cos(th)) / safe ** 2)
    K = np.zeros((len(d), 3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -d[:, 2], d[:, 1], -d[:, 0]
    K[:, 1, 0], K[:, 2, 0], K[:, 2, 1] = d[:, 2], -d[:, 1], d[:, 0]
    return np.eye(3) + a[:, None, None] * K + b[:, None, None] * (K @ K)


def _solve3(J, F):
    """J⁻¹ F for rows J (n, 3, 3), F (n, 3), by the rows' cross products; a step limited to
    STEP_LIMIT rad, zero where J is singular (that sample then fails the closure check that
    follows, which names it)."""
    r0, r1, r2 = J[:, 0], J[:, 1], J[:, 2]
    c12 = np.cross(r1, r2)
    det = np.einsum("ni,ni->n", r0, c12)
    x = F[:, :1] * c12 + F[:, 1:2] * np.cross(r2, r0) + F[:, 2:] * np.cross(r0, r1)
    with np.errstate(divide="ignore", invalid="ignore"):
        x = np.nan_to_num(x / det[:, None], nan=0.0, posinf=0.0, neginf=0.0)
    big = np.abs(x).max(axis=1, keepdims=True)
    return x / np.maximum(1.0, big / STEP_LIMIT)


@dataclass(frozen=True)
class SphericalLegs:
    """The geometry of the three legs. R_base (3, 3, 3): leg i's base-joint frame in I (its z
    the actuated axis u_i) before the joint turns; theta (3,) the actuated joints' offsets [rad];
    p (3, 3) the platform axes in O; R_plat1 (3, 3) leg 1's platform-joint frame (the platform
    body frame) in O; alpha1, alpha2 the arc angles [rad]; home_passive (4,) the passive angles
    at home (elbow 1, platform 1, elbow 2, elbow 3) [rad]."""

    R_base: np.ndarray
    theta: np.ndarray
    p: np.ndarray
    R_plat1: np.ndarray
    alpha1: float
    alpha2: float
    home_passive: np.ndarray

    def elbow_frames(self, qa):
        """Each leg's elbow-joint frame before the elbow turns, in I (n, 3, 3, 3); its z is the
        elbow axis w_i. qa (n, 3) the actuated coordinates [rad]."""
        ang = qa + self.theta
        c, s = np.cos(ang), np.sin(ang)
        ca, sa = np.cos(self.alpha1), np.sin(self.alpha1)
        Rz = np.zeros(qa.shape + (3, 3))
        Rz[..., 0, 0], Rz[..., 0, 1], Rz[..., 1, 0], Rz[..., 1, 1] = c, -s, s, c
        Rz[..., 2, 2] = 1.0
        Rx = np.array([[1.0, 0.0, 0.0], [0.0, ca, -sa], [0.0, sa, ca]])
        return self.R_base @ Rz @ Rx

    def platform_orientation(self, qa, max_step):
        """R (n, 3, 3): O in I for actuated coordinates qa (n, 3), followed from home."""
        n = qa.shape[0]
        cos2 = np.cos(self.alpha2)
        steps = max(1, int(np.ceil(np.abs(qa).max(initial=0.0) / max_step)))
        R = np.broadcast_to(np.eye(3), (n, 3, 3)).copy()
        err = np.full(n, np.inf)
        for it in range(steps + MAX_ITER):
            if it >= steps and err.max() <= TOL:
                break
            w = self.elbow_frames(qa * min(1.0, (it + 1) / steps))[..., :, 2]   # (n, 3, 3)
            v = np.einsum("nij,lj->nli", R, self.p)
            F = np.einsum("nli,nli->nl", w, v) - cos2
            err = np.abs(F).max(axis=1)
            R = _rodrigues(-_solve3(np.cross(v, w), F)) @ R
        return R

    def passive_angles(self, qa, R):
        """Passive coordinates (n, 4) — elbow 1, platform 1, elbow 2, elbow 3 — for actuated
        coordinates qa (n, 3) and platform orientation R (n, 3, 3)."""
        E = self.elbow_frames(qa)                                          # (n, 3, 3, 3)
        v = np.einsum("nij,lj->nli", R, self.p)
        elbow = _about_z(np.einsum("nlji,nlj->nli", E, v))                 # (n, 3)
        ca, sa = np.cos(self.alpha2), np.sin(self.alpha2)
        Rx = np.array([[1.0, 0.0, 0.0], [0.0, ca, -sa], [0.0, sa, ca]])
        c, s = np.cos(elbow[:, 0]), np.sin(elbow[:, 0])
        Rz = np.zeros((len(qa), 3, 3))
        Rz[:, 0, 0], Rz[:, 0, 1], Rz[:, 1, 0], Rz[:, 1, 1], Rz[:, 2, 2] = c, -s, s, c, 1.0
        M = np.swapaxes(E[:, 0] @ Rz @ Rx, 1, 2) @ R @ self.R_plat1         # Rz(platform 1)
        plat = np.arctan2(M[:, 1, 0], M[:, 0, 0])
        out = np.stack([elbow[:, 0], plat, elbow[:, 1], elbow[:, 2]], axis=1)
        return _wrap_near(out, self.home_passive)

    def assemble(self, qa, max_step=0.05):
        """Passive coordinates (n, 4) in the home pose's assembly mode; qa (n, 3) [rad]."""
        qa = np.asarray(qa, dtype=float).reshape(-1, 3)
        return self.passive_angles(qa, self.platform_orientation(qa, max_step))
