"""Planar geometry shared by the closed-chain modules: they move in the input frame's x–z
plane, joint axes along the input y. An absolute angle phi about +y points a link along
(cos phi, -sin phi) in (x, z): a positive angle turns +x towards -z (docs/loops.md).

Points of the plane are complex numbers w = x − i z, so that the direction at angle phi is
e^{i phi} and angles add by multiplication."""
from __future__ import annotations

import numpy as np

from mbmap.engine.rotations import rot_x

# Joint frame of a planar module joint: z along the input y, x along the input x at angle 0.
R_PLANE = rot_x(-np.pi / 2)


def point(p) -> complex:
    """A point (3,) of the input frame as x − i z."""
    return complex(p[0], -p[2])


def direction(phi):
    """Unit vectors at absolute angles phi (complex)."""
    return np.exp(1j * np.asarray(phi))


def circle_intersection(p1, r1, p2, r2, branch):
    """The point at distance r1 from p1 and r2 from p2 (complex, (n,)), on the left of the line
    p1 -> p2 (seen with x right, z up) for branch +1, on its right for -1. Where the circles do
    not meet the nearest point is returned; the closure Newton then reports it."""
    d = p2 - p1
    dist = np.maximum(np.abs(d), 1e-12)
    a = (r1 * r1 - r2 * r2 + dist * dist) / (2.0 * dist)
    h = np.sqrt(np.maximum(r1 * r1 - a * a, 0.0))
    # a quarter turn counter-clockwise in (x, z) multiplies by -i
    return p1 + (d / dist) * (a - 1j * branch * h)

