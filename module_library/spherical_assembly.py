"""Batched assembly of a three-legged spherical parallel mechanism (module 9, 3-RRR).

Every axis passes through the centre, so the mechanism is described by unit vectors alone. Leg
i's actuated angle fixes its elbow axis w_i in the input frame I; the platform orientation R
(output frame O in I) must put each platform axis v_i = R p_i (p_i fixed in O) at the distal
arc angle from w_i:

    F_i(R) = w_i · (R p_i) − cos alpha2 = 0,    i = 1, 2, 3.

Three equations in the three unknowns of R: Newton with the rotation increment δ (R ← exp(δ×) R)
has the Jacobian rows (v_i × w_i)ᵀ. Anchor samples, spaced by at most `max_step` of active
motion along the trajectory, are followed from the home pose (actives zero, R = I) along the
straight line to their actives in steps of at most `max_step`, all anchors at once; every sample
then starts from its preceding anchor, all samples at once. That keeps the home pose's assembly
mode, as following the trajectory sample by sample does (the same passive angles within 1e-10,
tests/engine/test_spherical_assembly.py), with a fixed number of array operations instead of a
loop over anchors. The passive joint angles then follow in closed form from R (each leg's
inverse kinematics), unwrapped about their home values.

Shapes: n samples; legs L = 3.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from mbmap.engine.vec3 import cross_last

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


def _turn(d, R):
    """exp(d×) R (n, 3, 3) for rotation vectors d (n, 3)."""
    return Rotation.from_rotvec(d).as_matrix() @ R


def _solve3(J, F):
    """J⁻¹ F for J (n, 3, 3), F (n, 3); a step limited to STEP_LIMIT rad, zero where J is
    singular (that sample then fails the closure check that follows, which names it)."""
    try:
        x = np.linalg.solve(J, F[..., None])[..., 0]
    except np.linalg.LinAlgError:            # some J exactly singular: by the adjugate
        adj = cross_last(J[:, [1, 2, 0]], J[:, [2, 0, 1]])      # rows r1×r2, r2×r0, r0×r1
        det = np.einsum("ni,ni->n", J[:, 0], adj[:, 0])
        ok = np.abs(det) > 1e-300
        x = np.einsum("nl,nli->ni", F, adj) / np.where(ok, det, 1.0)[:, None]
    x = np.where(np.isfinite(x).all(axis=1, keepdims=True), x, 0.0)
    big = np.abs(x).max(axis=1, keepdims=True)
    return x / np.maximum(1.0, big / STEP_LIMIT)


@dataclass(frozen=True)
class SphericalLegs:
    """The geometry of the three legs. R_base (3, 3, 3): leg i's base-joint frame in I (its z
    the actuated axis u_i) before the joint turns; theta (3,) the actuated joints' offsets [rad];
    p (3, 3) the platform axes in O; R_plat1 (3, 3) leg 1's platform-joint frame (the platform
    body frame) in O; alpha1, alpha2 (3,) each leg's arc angles [rad]; home_passive (4,) the passive angles
    at home (elbow 1, platform 1, elbow 2, elbow 3) [rad]."""

    R_base: np.ndarray
    theta: np.ndarray
    p: np.ndarray
    R_plat1: np.ndarray
    alpha1: np.ndarray
    alpha2: np.ndarray
    home_passive: np.ndarray

    def in_elbow_frames(self, qa, x, legs):
        """Vectors x (n, L, 3) in I, each in its leg's elbow-joint frame before the elbow turns
        (n, L, 3); legs (L,) the leg of each vector, qa (n, 3) the actuated coordinates [rad].
        The frame is R_base Rz(q + theta) Rx(alpha1)."""
        x = np.einsum("lji,nlj->nli", self.R_base[legs], x)
        ang = qa[:, legs] + self.theta[legs]
        c, s = np.cos(ang), np.sin(ang)
        y = c * x[..., 1] - s * x[..., 0]
        ca, sa = np.cos(self.alpha1[legs]), np.sin(self.alpha1[legs])
        return np.stack([c * x[..., 0] + s * x[..., 1], ca * y + sa * x[..., 2],
                         ca * x[..., 2] - sa * y], axis=-1)

    def elbow_axes(self, qa, rate=False):
        """Each leg's elbow axis w_i in I (n, 3, 3) for actuated coordinates qa (n, 3):
        w = R_base Rz(q + theta) (0, −sin alpha1, cos alpha1); rate: ∂w_i/∂q_i instead."""
        ang = qa + self.theta
        sa, ca = np.sin(self.alpha1)[:, None], np.cos(self.alpha1)[:, None]
        Rb = self.R_base
        s, c = np.sin(ang)[..., None], np.cos(ang)[..., None]
        if rate:
            return c * (sa * Rb[:, :, 0]) + s * (sa * Rb[:, :, 1])
        return s * (sa * Rb[:, :, 0]) - c * (sa * Rb[:, :, 1]) + ca * Rb[:, :, 2]

    def newton(self, qa, R, steps=1):
        """Platform orientations (n, 3, 3) closing the legs at actuated coordinates qa (n, 3),
        from R (n, 3, 3). steps > 1: R is the home orientation (actives zero) and the actives
        go from zero to qa in `steps` equal steps, one Newton iteration each; then iterations
        at qa until every |F| <= TOL (or MAX_ITER more)."""
        cos2 = np.cos(self.alpha2)
        w_path = self.elbow_axes(qa * (np.arange(1, steps + 1) / steps)[:, None, None])
        for it in range(steps + MAX_ITER):
            w = w_path[min(it, steps - 1)]
            v = self.p @ np.swapaxes(R, 1, 2)                       # (n, leg, 3): R p_l
            F = np.einsum("nli,nli->nl", w, v) - cos2
            if it + 1 >= steps and np.abs(F).max(initial=0.0) <= TOL:
                break
            R = _turn(-_solve3(cross_last(v, w), F), R)
        return R

    def predict(self, qa_from, R_from, qa_to):
        """First-order prediction of the platform orientations (n, 3, 3) at actuated
        coordinates qa_to (n, 3) from closed poses (qa_from, R_from): the rotation δ with
        (v_l × w_l)·δ + (∂w_l/∂q_l · v_l) Δq_l = 0 (from the closed pose's Jacobian)."""
        v = self.p @ np.swapaxes(R_from, 1, 2)
        w, dw = self.elbow_axes(qa_from), self.elbow_axes(qa_from, rate=True)
        g = np.einsum("nli,nli->nl", dw, v)
        return _turn(_solve3(cross_last(v, w), -g * (qa_to - qa_from)), R_from)

    def platform_orientation(self, qa, max_step):
        """R (n, 3, 3): O in I for actuated coordinates qa (n, 3). Anchor samples spaced by at
        most `max_step` of active motion along the trajectory are followed from home (all at
        once); every sample then starts from the prediction of its preceding anchor."""
        n = qa.shape[0]
        if n == 0:
            return np.zeros((0, 3, 3))
        travel = np.concatenate([[0.0], np.cumsum(np.abs(np.diff(qa, axis=0)).max(axis=1))])
        marks = np.arange(0.0, travel[-1], max_step)
        anchors = np.unique(np.concatenate([[0], np.searchsorted(travel, marks, side="right") - 1]))
        qa_anchor = qa[anchors]
        steps = max(1, int(np.ceil(np.abs(qa_anchor).max(initial=0.0) / max_step)))
        R_anchor = self.newton(qa_anchor, np.broadcast_to(np.eye(3), (len(anchors), 3, 3)), steps)
        owner = np.searchsorted(anchors, np.arange(n), side="right") - 1
        return self.newton(qa, self.predict(qa_anchor[owner], R_anchor[owner], qa))

    def passive_angles(self, qa, R):
        """Passive coordinates (n, 4) — elbow 1, platform 1, elbow 2, elbow 3 — for actuated
        coordinates qa (n, 3) and platform orientation R (n, 3, 3). Each elbow angle places
        its leg's platform axis; platform 1's angle turns leg 1's distal end onto the
        platform body frame, whose x axis g is seen in leg 1's elbow frame."""
        v = self.p @ np.swapaxes(R, 1, 2)                                   # (n, leg, 3)
        g = R @ self.R_plat1[:, 0]
        x = self.in_elbow_frames(qa, np.concatenate([v, g[:, None]], axis=1), [0, 1, 2, 0])
        elbow = _about_z(x[:, :3])                                          # (n, 3)
        h = x[:, 3]
        ce, se = np.cos(elbow[:, 0]), np.sin(elbow[:, 0])
        c2, s2 = np.cos(self.alpha2[0]), np.sin(self.alpha2[0])
        # g's components along distal 1's end-frame x and y: Rz(elbow) Rx(alpha2) e_x, e_y
        plat = np.arctan2(c2 * (ce * h[:, 1] - se * h[:, 0]) + s2 * h[:, 2],
                          ce * h[:, 0] + se * h[:, 1])
        out = np.stack([elbow[:, 0], plat, elbow[:, 1], elbow[:, 2]], axis=1)
        return _wrap_near(out, self.home_passive)

    def assemble(self, qa, max_step=0.05):
        """Passive coordinates (n, 4) in the home pose's assembly mode; qa (n, 3) [rad]."""
        qa = np.asarray(qa, dtype=float).reshape(-1, 3)
        return self.passive_angles(qa, self.platform_orientation(qa, max_step))
