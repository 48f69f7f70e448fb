"""Elementary rotations and X-Y-Z Euler angles (seed eq. 1, 7, 8).

`R_A_B` maps coordinates in frame B to frame A. Angles in rad.
"""
import numpy as np


def rot_x(a: float) -> np.ndarray:
    """Rotation about x by `a` (3, 3)."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(a: float) -> np.ndarray:
    """Rotation about y by `a` (3, 3)."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a: float) -> np.ndarray:
    """Rotation about z by `a` (3, 3)."""
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def euler_xyz(angles) -> np.ndarray:
    """`Rx(a) · Ry(b) · Rz(c)`: X-Y-Z Euler angles about the current axes, (3,) rad -> (3, 3)."""
    a, b, c = (float(x) for x in angles)
    return rot_x(a) @ rot_y(b) @ rot_z(c)


def euler_xyz_from_matrix(R) -> np.ndarray:
    """Inverse of `euler_xyz` (3, 3) -> (3,) rad, with b in [-pi/2, pi/2]."""
    R = np.asarray(R, dtype=float)
    b = np.arcsin(np.clip(R[0, 2], -1.0, 1.0))
    if abs(R[0, 2]) < 1.0 - 1e-12:
        a = np.arctan2(-R[1, 2], R[2, 2])
        c = np.arctan2(-R[0, 1], R[0, 0])
    else:  # gimbal lock: only a + c (or a - c) is defined; put it all in a
        a = np.arctan2(R[2, 1], R[1, 1])
        c = 0.0
    return np.array([a, b, c])
