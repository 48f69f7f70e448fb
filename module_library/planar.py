"""Planar geometry shared by the closed-chain modules: they move in the input frame's x–z
plane, joint axes along the input y. An absolute angle phi about +y points a link along
u(phi) = (cos phi, -sin phi) in (x, z): a positive angle turns +x towards -z (LOOPS.md)."""
from __future__ import annotations

import numpy as np

from engine.rotations import rot_x

# Joint frame of a planar module joint: z along the input y, x along the input x at angle 0.
R_PLANE = rot_x(-np.pi / 2)


def direction(phi):
    """(..., 2) unit vectors (x, z) at absolute angles phi."""
    return np.stack([np.cos(phi), -np.sin(phi)], axis=-1)


def angle_of(vec):
    """Absolute angle of (..., 2) vectors (x, z)."""
    return np.arctan2(-vec[..., 1], vec[..., 0])


def circle_intersection(p1, r1, p2, r2, branch):
    """The point at distance r1 from p1 and r2 from p2 (each (n, 2) in x, z), on the left of
    the line p1 -> p2 (seen with x right, z up) for branch +1, on its right for -1. Where the
    circles do not meet the nearest point is returned; the closure Newton then reports it."""
    d_vec = p2 - p1
    d = np.maximum(np.linalg.norm(d_vec, axis=-1), 1e-12)
    e = d_vec / d[:, None]
    a = (r1 * r1 - r2 * r2 + d * d) / (2.0 * d)
    h = np.sqrt(np.maximum(r1 * r1 - a * a, 0.0))
    left = np.stack([-e[:, 1], e[:, 0]], axis=-1)
    return p1 + a[:, None] * e + (branch * h)[:, None] * left


def wrap(angle):
    """Angles wrapped to (-pi, pi]."""
    return np.angle(np.exp(1j * np.asarray(angle)))
