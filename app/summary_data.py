"""Figures for the results summary: peaks (with the sample time of each) and RMS values of
the engine's result arrays, and closure/conditioning warnings. Statistics only, no physics."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import units

RESIDUAL_WARN = 1e-6     # m: a loop that does not close to 1 µm
CONDITION_WARN = 1e3     # passive-Jacobian condition number: near a singular pose


@dataclass
class Summary:
    actuators: list = field(default_factory=list)   # (name, unit, peak, t, rms, peak P, t, rms P)
    pins: list = field(default_factory=list)        # (name, peak |F| or |M|, t, unit)
    interfaces: list = field(default_factory=list)  # (module, peak |F| N, t, peak |M| N m, t)
    closure: tuple | None = None    # (max residual m, t, max condition, t, max angle rad, t)
    warnings: list = field(default_factory=list)
    duration: float = 0.0
    n_samples: int = 0


def _peak(values, t):
    """(signed value of the largest magnitude, its time)."""
    i = int(np.argmax(np.abs(values)))
    return float(values[i]), float(t[i])


def _rms(values):
    return float(np.sqrt(np.mean(np.square(values))))


def summarize(result) -> Summary:
    a, lab = result.arrays, result.labels
    t = a["time"]
    s = Summary(duration=float(t[-1] - t[0]) if len(t) else 0.0, n_samples=len(t))
    for j, name in enumerate(lab.get("active", [])):
        e, p = a["effort"][:, j], a["power"][:, j]
        pe, te = _peak(e, t)
        pp, tp = _peak(p, t)
        s.actuators.append((name, units.effort_unit(result.joint_units[j]), pe, te, _rms(e),
                            pp, tp, _rms(p)))
    for c, name in enumerate(lab.get("cuts", [])):
        values, unit, _ = units.cut_load(a, c)
        s.pins.append((name, *_peak(np.linalg.norm(values, axis=1), t), unit))
    for m, name in enumerate(lab.get("modules", [])):
        f = np.linalg.norm(a["interface_force"][:, m], axis=1)
        n = np.linalg.norm(a["interface_moment"][:, m], axis=1)
        s.interfaces.append((name, *_peak(f, t), *_peak(n, t)))
    if lab.get("cuts"):
        res, cond = a["closure_residual"], a["closure_condition"]
        ang = a["closure_residual_angle"] if "closure_residual_angle" in a else np.zeros_like(res)
        i, k, j = int(np.argmax(res)), int(np.argmax(cond)), int(np.argmax(ang))
        s.closure = (float(res[i]), float(t[i]), float(cond[k]), float(t[k]), float(ang[j]),
                     float(t[j]))
        if res[i] > RESIDUAL_WARN:
            s.warnings.append(f"loop closure residual reaches {units.show(res[i], 'm', 3)} at t = {t[i]:.3f} s "
                              f"(more than {RESIDUAL_WARN * 1e6:g} µm): results there are inexact")
        if cond[k] > CONDITION_WARN:
            s.warnings.append(f"a closed loop is close to a singular pose at t = {t[k]:.3f} s "
                              f"(condition number {cond[k]:.3g}): pin forces and efforts are sensitive there")
    for name in ("effort", "pin_force", "interface_force"):
        bad = ~np.isfinite(a[name])
        if bad.any():
            i = int(np.nonzero(bad.reshape(len(t), -1).any(axis=1))[0][0])
            s.warnings.append(f"{name} is not finite from t = {t[i]:.3f} s")
    return s
