"""Sizing figures from a trajectory's results: what each actuator, pin and module interface
must carry, with the sample time of every peak, and the static payload capacity.

All functions take arrays with samples first (engine.evaluate.Result arrays)."""
from __future__ import annotations

import numpy as np

from .dynamics import inverse_dynamics
from .errors import MBMAPError
from .model import Model


def _peak(x, t):
    """(peak |x| (...), time of the peak (...)) over samples (axis 0)."""
    i = np.argmax(np.abs(x), axis=0)
    return np.take_along_axis(np.abs(x), i[None], 0)[0], t[i]


def actuator_figures(t, effort, qd, *, effort_limits=None, speed_limits=None) -> dict:
    """Per actuator (n_a,): peak and RMS effort, peak speed, peak and RMS power, energy drawn
    (∫ max(P, 0) dt, no regeneration) and net energy (∫ P dt) [J] over the trajectory, each
    peak with its time; `flags` lists every limit exceeded (joint index, kind, peak, limit, t)."""
    t = np.asarray(t, float)
    if len(t) < 2:
        raise MBMAPError("sizing figures need at least two samples")
    power = effort * qd
    out = {}
    out["peak_effort"], out["peak_effort_time"] = _peak(effort, t)
    out["rms_effort"] = np.sqrt(np.mean(effort ** 2, axis=0))
    out["peak_speed"], out["peak_speed_time"] = _peak(qd, t)
    out["peak_power"], out["peak_power_time"] = _peak(power, t)
    out["rms_power"] = np.sqrt(np.mean(power ** 2, axis=0))
    out["energy_drawn"] = np.trapezoid(np.maximum(power, 0.0), t, axis=0)
    out["energy_net"] = np.trapezoid(power, t, axis=0)
    flags = []
    for kind, limits, peak, when in (("effort", effort_limits, out["peak_effort"], out["peak_effort_time"]),
                                     ("speed", speed_limits, out["peak_speed"], out["peak_speed_time"])):
        if limits is None:
            continue
        limits = np.asarray(limits, float)
        for j in np.nonzero(peak > limits)[0]:
            flags.append({"joint": int(j), "kind": kind, "peak": float(peak[j]),
                          "limit": float(limits[j]), "time": float(when[j])})
    out["flags"] = flags
    return out


def load_figures(t, pin_force, interface_force, interface_moment) -> dict:
    """Peak pin force per cut (n_cut,) [N or N m], peak interface force and moment per module
    (n_mod,) [N, N m], magnitudes, each with its time."""
    t = np.asarray(t, float)
    out = {}
    out["peak_pin_force"], out["peak_pin_force_time"] = _peak(np.linalg.norm(pin_force, axis=-1), t)
    out["peak_interface_force"], out["peak_interface_force_time"] = _peak(
        np.linalg.norm(interface_force, axis=-1), t)
    out["peak_interface_moment"], out["peak_interface_moment_time"] = _peak(
        np.linalg.norm(interface_moment, axis=-1), t)
    return out


def payload_capacity(model_without: Model, model_unit: Model, q, effort_limits) -> dict:
    """Largest payload mass every actuator can hold still at each of the poses q (N, n_a),
    given joint-side effort limits (n_a,). model_unit carries 1 kg at the payload's centre of
    mass (and its inertia scaled to 1 kg); gravity efforts are linear in the payload mass, so
    tau(m) = tau_0 + m (tau_1 − tau_0). Returns mass [kg] (the worst pose), its `pose` index,
    the limiting `joint`, and `per_pose` (N,)."""
    q = np.asarray(q, float)
    z = np.zeros_like(q)
    tau0 = inverse_dynamics(model_without, q, z, z)
    slope = inverse_dynamics(model_unit, q, z, z) - tau0
    lim = np.broadcast_to(np.asarray(effort_limits, float), tau0.shape)
    if np.any(np.abs(tau0) > lim):
        i, j = np.argwhere(np.abs(tau0) > lim)[0]
        raise MBMAPError(f"the robot alone exceeds the effort limit of joint {j + 1} at pose {i} "
                         f"({abs(tau0[i, j]):.4g} > {lim[i, j]:.4g}): no payload can be held")
    with np.errstate(divide="ignore", invalid="ignore"):
        room = np.where(slope > 0, (lim - tau0) / slope, np.where(slope < 0, (-lim - tau0) / slope, np.inf))
    per_joint = np.where(np.isfinite(room), room, np.inf)
    per_pose = per_joint.min(axis=1)
    i = int(np.argmin(per_pose))
    return {"mass": float(per_pose[i]), "pose": i, "joint": int(np.argmin(per_joint[i])),
            "per_pose": per_pose}
