"""Motion of the robot's base: constant or sampled per time step, given in the world frame W."""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from .errors import ModelError, OverrideWarning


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
    origin [m/s²], `velocity` of the base origin [m/s] (enters energies and base power only)."""

    omega: tuple = (0.0, 0.0, 0.0)
    omega_dot: tuple = (0.0, 0.0, 0.0)
    accel: tuple = (0.0, 0.0, 0.0)
    velocity: tuple = (0.0, 0.0, 0.0)

    def sampled(self, n: int):
        """(omega, omega_dot, accel, velocity), each (n, 3)."""
        return tuple(_as_samples(getattr(self, k), n, k)
                     for k in ("omega", "omega_dot", "accel", "velocity"))

    @property
    def is_still(self) -> bool:
        return all(not np.any(np.asarray(getattr(self, k)))
                   for k in ("omega", "omega_dot", "accel", "velocity"))

    def slice(self, start: int, stop: int, n_total: int) -> "BaseMotion":
        parts = {}
        for k in ("omega", "omega_dot", "accel", "velocity"):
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
