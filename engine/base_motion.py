"""Motion of the robot's base: constant or sampled per time step, given in the world frame W,
and the orientation of the platform the robot stands on (a ship, a vehicle, a turning table)."""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from .errors import ModelError, OverrideWarning

FIELDS = ("omega", "omega_dot", "accel", "velocity", "orientation")


def euler_xyz_batch(angles) -> np.ndarray:
    """Rx(a) Ry(b) Rz(c) (n, 3, 3) for X-Y-Z Euler angles (n, 3) [rad] (rotations.euler_xyz)."""
    ca, sa = np.cos(angles[:, 0]), np.sin(angles[:, 0])
    cb, sb = np.cos(angles[:, 1]), np.sin(angles[:, 1])
    cc, sc = np.cos(angles[:, 2]), np.sin(angles[:, 2])
    return np.stack([
        np.stack([cb * cc, -cb * sc, sb], axis=1),
        np.stack([ca * sc + sa * sb * cc, ca * cc - sa * sb * sc, -sa * cb], axis=1),
        np.stack([sa * sc - ca * sb * cc, sa * cc + ca * sb * sc, ca * cb], axis=1)], axis=1)


def _as_samples(value, n: int, what: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape == (3,):
        arr = np.broadcast_to(arr, (n, 3))
    if arr.shape != (n, 3):
        raise ModelError(f"base motion {what}: expected (3,) or ({n}, 3), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = int(np.nonzero(~np.all(np.isfinite(arr), axis=1))[0][0])
        raise ModelError(f"base motion {what}: not finite at sample {bad}")
    return arr


@dataclass(frozen=True)
class BaseMotion:
    """Base frame motion, world coordinates, each (3,) constant or (N, 3) sampled:
    `omega` [rad/s], `omega_dot` [rad/s²], `accel` the classical linear acceleration of the base
    origin [m/s²], `velocity` of the base origin [m/s] (enters energies and base power only),
    `orientation` the X-Y-Z Euler angles [rad] of the platform the robot's base placement is
    fixed to, in W: the robot's base frame is R_platform · R_placement, so gravity (fixed in W)
    turns in the base frame as the platform turns. Keep it consistent with omega (the rate of
    the platform's turning) when both are sampled; zero: the base placement is in W as given."""

    omega: tuple = (0.0, 0.0, 0.0)
    omega_dot: tuple = (0.0, 0.0, 0.0)
    accel: tuple = (0.0, 0.0, 0.0)
    velocity: tuple = (0.0, 0.0, 0.0)
    orientation: tuple = (0.0, 0.0, 0.0)

    def sampled(self, n: int):
        """(omega, omega_dot, accel, velocity), each (n, 3)."""
        return tuple(_as_samples(getattr(self, k), n, k) for k in FIELDS[:4])

    def platform_rotation(self, n: int) -> np.ndarray | None:
        """The platform's rotation in W per sample (n, 3, 3), None when it is not turned."""
        angles = _as_samples(self.orientation, n, "orientation")
        if not np.any(angles):
            return None
        return euler_xyz_batch(angles)

    @property
    def is_still(self) -> bool:
        """Nothing to compute with: no motion and a platform not turned."""
        return self.is_fixed and not np.any(np.asarray(self.orientation))

    @property
    def is_fixed(self) -> bool:
        """No motion (the platform may still be turned, which only turns gravity)."""
        return all(not np.any(np.asarray(getattr(self, k))) for k in FIELDS[:4])

    def slice(self, start: int, stop: int, n_total: int) -> "BaseMotion":
        parts = {}
        for k in FIELDS:
            arr = np.asarray(getattr(self, k), dtype=float)
            parts[k] = arr if arr.shape == (3,) else _as_samples(arr, n_total, k)[start:stop]
        return BaseMotion(**parts)


def resolve_base(model, base: BaseMotion | None, *, stacklevel: int = 3) -> BaseMotion | None:
    """The base motion a computation on `model` uses: `base` when given, else the one the
    model carries from its robot description (`model.base_motion`, None for a still base).
    A `base` that replaces a moving one the model carries warns (OverrideWarning) at the
    caller `stacklevel` frames up (3: the caller of the function calling resolve_base)."""
    own = model.base_motion
    if base is None:
        return own
    if own is not None and base is not own:
        warnings.warn("the base motion given replaces the robot's own base motion (from its "
                      "robot description); leave it out to use the robot's", OverrideWarning,
                      stacklevel=stacklevel)
    return base
