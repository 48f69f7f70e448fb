"""Component-wise 3-vector arithmetic on batches laid out (3, n): row k holds component k of
n samples. Constant 3×3 matrices apply with `M @ v`; per-sample rotations about z apply from
cosines and sines (n,). These few kernels are the engine's inner loop."""
import numpy as np


def _shape(a: np.ndarray, b: np.ndarray) -> tuple:
    """The broadcast shape of a and b (the common case of equal shapes without numpy's
    per-call bookkeeping)."""
    return a.shape if a.shape == b.shape else np.broadcast_shapes(a.shape, b.shape)


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b for (3, n) batches."""
    out = np.empty(_shape(a, b))
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]
    return out


def cross_last(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b for vectors along the last axis (…, 3), broadcast like np.cross but without its
    per-call axis bookkeeping (which dominates on the small batches of a closure solve)."""
    out = np.empty(_shape(a, b))
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    np.subtract(a1 * b2, a2 * b1, out=out[..., 0])
    np.subtract(a2 * b0, a0 * b2, out=out[..., 1])
    np.subtract(a0 * b1, a1 * b0, out=out[..., 2])
    return out


def rotz_t(c: np.ndarray, s: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rz(q)ᵀ v: coordinates in the rotated frame of a vector given in the unrotated one."""
    out = np.empty_like(v)
    out[0] = c * v[0] + s * v[1]
    out[1] = c * v[1] - s * v[0]
    out[2] = v[2]
    return out


def rotz(c: np.ndarray, s: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rz(q) v."""
    out = np.empty_like(v)
    out[0] = c * v[0] - s * v[1]
    out[1] = s * v[0] + c * v[1]
    out[2] = v[2]
    return out


def cos_sin(theta: np.ndarray):
    """(cos θ, sin θ) of an angle array, from the half-angle tangent t = tan(θ/2):
    cos θ = (1 − t²)/(1 + t²), sin θ = 2t/(1 + t²). One vectorised transcendental instead of
    two (numpy's tan is SIMD-vectorised, its float64 sin and cos are not); within 3e-16 of
    np.cos and np.sin over the whole range (at θ = ±π, t ≈ 1.6e16 is still finite)."""
    t = np.tan(0.5 * theta)
    t2 = t * t
    r = t2 + 1.0
    np.divide(1.0, r, out=r)
    c = np.subtract(1.0, t2, out=t2)
    c *= r
    t *= r
    t *= 2.0
    return c, t


def neg_skew(p) -> np.ndarray:
    """The constant matrix S with S @ w == w × p, for a fixed vector p (3,)."""
    x, y, z = (float(e) for e in p)
    return np.array([[0.0, z, -y], [-z, 0.0, x], [y, -x, 0.0]])
