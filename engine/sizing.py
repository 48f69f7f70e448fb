"""Sizing figures from a trajectory's results: what each actuator, pin and module interface
must carry, with the sample time of every peak, and the static payload capacity.

All functions take arrays with samples first (engine.evaluate.Result arrays)."""
from __future__ import annotations

import numpy as np

from . import measures
from .base_motion import resolve_base
from .dynamics import DEFAULT_CHUNK, inverse_dynamics
from .evaluate import evaluate_chunks, pin_width
from .kinematics import active_jacobian, body_poses, tree_jacobian
from .errors import MBMAPError
from .model import Model


class SizingAccumulator:
    """Sizing figures gathered chunk by chunk (bounded memory for long trajectories): feed
    `update(t, effort, qd, pin_force, interface_force, interface_moment)` with consecutive
    chunks (samples first), then read `figures()`. Peaks are magnitudes, each with its time."""

    def __init__(self):
        self._peaks = {}          # name -> (peak (…,), time (…,))
        self._sq = {}             # name -> sum of squares
        self._energy = None       # (drawn, net)
        self._n = 0
        self._last = None         # (t, power) of the previous chunk's last sample

    def _peak(self, name, values, t):
        mag = np.abs(values)
        i = np.argmax(mag, axis=0)
        peak = np.take_along_axis(mag, i[None], 0)[0]
        when = t[i]
        if name in self._peaks:
            old, old_t = self._peaks[name]
            better = peak > old
            peak, when = np.where(better, peak, old), np.where(better, when, old_t)
        self._peaks[name] = (peak, when)

    def update(self, t, effort, qd, pin_force, interface_force, interface_moment,
               joint_force=None, pin_moment=None):
        """joint_force (n, nb, 3), optional: every joint's reaction force (pins included);
        pin_moment (n, n_cut, 2), optional: the axis cuts' constraint moments."""
        t = np.asarray(t, float)
        if not len(t):
            return
        power = effort * qd
        parts = [("effort", effort), ("speed", qd), ("power", power),
                 ("pin_force", np.linalg.norm(pin_force, axis=-1)),
                 ("interface_force", np.linalg.norm(interface_force, axis=-1)),
                 ("interface_moment", np.linalg.norm(interface_moment, axis=-1))]
        if joint_force is not None:
            parts.append(("joint_force", np.linalg.norm(joint_force, axis=-1)))
        if pin_moment is not None:
            parts.append(("pin_moment", np.linalg.norm(pin_moment, axis=-1)))
        for name, values in parts:
            self._peak(name, values, t)
        for name, values in (("effort", effort), ("power", power)):
            self._sq[name] = self._sq.get(name, 0.0) + np.sum(values ** 2, axis=0)
        tt, pp = t, power
        if self._last is not None:          # the trapezoid across the chunk boundary
            tt, pp = np.concatenate([[self._last[0]], t]), np.concatenate([self._last[1][None], power])
        drawn = np.trapezoid(np.maximum(pp, 0.0), tt, axis=0) if len(tt) > 1 else 0.0 * pp[0]
        net = np.trapezoid(pp, tt, axis=0) if len(tt) > 1 else 0.0 * pp[0]
        self._energy = (drawn, net) if self._energy is None else (self._energy[0] + drawn,
                                                                  self._energy[1] + net)
        self._last = (t[-1], power[-1])
        self._n += len(t)

    def figures(self, *, effort_limits=None, speed_limits=None) -> dict:
        """Per actuator (n_a,): peak_effort, rms_effort, peak_speed, peak_power, rms_power,
        energy_drawn (∫ max(P, 0) dt) and energy_net (∫ P dt) [J]; per cut (n_cut,)
        peak_pin_force [N] and, when given, peak_pin_moment [N m]; per module (n_mod,) peak_interface_force / _moment; each peak with a
        `_time`; with joint forces, peak_joint_force per body (nb,): the load on every joint,
        linkage pins included; `flags`: every limit exceeded (joint index, kind, peak, limit,
        time)."""
        if self._n < 2:
            raise MBMAPError("sizing figures need at least two samples")
        out = {}
        for name, key in (("effort", "peak_effort"), ("speed", "peak_speed"), ("power", "peak_power"),
                          ("pin_force", "peak_pin_force"), ("pin_moment", "peak_pin_moment"),
                          ("interface_force", "peak_interface_force"),
                          ("interface_moment", "peak_interface_moment"),
                          ("joint_force", "peak_joint_force")):
            if name in self._peaks:
                out[key], out[key + "_time"] = self._peaks[name]
        out["rms_effort"] = np.sqrt(self._sq["effort"] / self._n)
        out["rms_power"] = np.sqrt(self._sq["power"] / self._n)
        out["energy_drawn"], out["energy_net"] = self._energy
        flags = []
        for kind, limits, key in (("effort", effort_limits, "peak_effort"),
                                  ("speed", speed_limits, "peak_speed")):
            if limits is None:
                continue
            limits = np.asarray(limits, float)
            for j in np.nonzero(out[key] > limits)[0]:
                flags.append({"joint": int(j), "kind": kind, "peak": float(out[key][j]),
                              "limit": float(limits[j]), "time": float(out[key + "_time"][j])})
        out["flags"] = flags
        return out


def _keys(result):
    return result.arrays.keys() if hasattr(result, "arrays") else result.keys()


def sizing_figures(result, *, effort_limits=None, speed_limits=None) -> dict:
    """SizingAccumulator.figures of a whole in-memory result (engine.evaluate.Result or a dict
    of its arrays)."""
    acc = SizingAccumulator()
    acc.update(*(result[k] for k in ("time", "effort", "qd", "pin_force", "interface_force",
                                     "interface_moment")),
               joint_force=result["joint_force"] if "joint_force" in _keys(result) else None,
               pin_moment=result["pin_moment"] if "pin_moment" in _keys(result) else None)
    return acc.figures(effort_limits=effort_limits, speed_limits=speed_limits)


def trajectory_sizing(model: Model, t, q, qd, qdd, base=None, *, chunk=DEFAULT_CHUNK,
                      effort_limits=None, speed_limits=None, manipulability=False) -> dict:
    """The sizing figures of a trajectory t (N,), q, qd, qdd (N, n_active) on `model`, equal
    to sizing_figures(evaluate(...)) but evaluated chunk by chunk without the arrays sizing
    does not use (poses, energies): what a design sweep runs per candidate. With
    `manipulability`, also `min_manipulability` [m³] (the smallest translational
    manipulability along the trajectory, engine.measures) and its `_time`, from the same
    loop solutions."""
    base = resolve_base(model, base)
    acc = SizingAccumulator()
    t = np.asarray(t, dtype=float)
    qd = np.asarray(qd, dtype=float)
    lowest = (np.inf, np.nan)
    for sl, out, effort, _ in evaluate_chunks(model, t, q, qd, qdd, base, chunk=chunk,
                                              velocities=False):
        n = sl.stop - sl.start
        acc.update(t[sl], effort, qd[sl], out.get("pin_force", np.zeros((n, 0, pin_width(model)))),
                   out["f_in"], out["n_in"], joint_force=out["joint_force"],
                   pin_moment=out.get("pin_moment", np.zeros((n, 0, 2))))
        if manipulability:
            R, p = body_poses(model, out["q_tree"])
            m = measures.manipulability(active_jacobian(model, tree_jacobian(model, R, p),
                                                        out.get("closure")))
            i = int(np.argmin(m))
            if m[i] < lowest[0]:
                lowest = (float(m[i]), float(t[sl][i]))
    figures = acc.figures(effort_limits=effort_limits, speed_limits=speed_limits)
    if manipulability:
        figures["min_manipulability"], figures["min_manipulability_time"] = lowest
    return figures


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
