"""A whole trajectory's results: efforts, power, loads, poses, energies — as named arrays.

`iter_evaluate` yields results chunk by chunk (for bounded memory and incremental writing);
`evaluate` gathers them. Every array has samples first; `RESULT_FIELDS` gives units and
meaning, `result_shapes(model)` the per-sample shape of each.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .base_motion import BaseMotion, resolve_base
from .dynamics import DEFAULT_CHUNK, actuator_efforts, check_motion, evaluate_chunk
from .errors import MBMAPError
from .kinematics import active_jacobian, body_poses, tool_pose, tree_jacobian
from .model import PRISMATIC, Model
from .structure import cut_force_width

# name: (unit, description). "joint" units are rad/m per active joint (see Result.joint_units).
RESULT_FIELDS = {
    "time": ("s", "sample time"),
    "q": ("joint", "active joint positions"),
    "qd": ("joint/s", "active joint velocities"),
    "qdd": ("joint/s^2", "active joint accelerations"),
    "effort": ("joint effort", "joint-side actuator effort, actuator model included [N m or N]"),
    "effort_rigid": ("joint effort", "rigid-body joint effort [N m or N]"),
    "effort_motor": ("motor effort", "motor-side effort: effort / gear ratio [N m or N]"),
    "power": ("W", "actuator power: effort · joint velocity"),
    "q_passive": ("joint", "passive (linkage) joint positions"),
    "qd_passive": ("joint/s", "passive joint velocities"),
    "qdd_passive": ("joint/s^2", "passive joint accelerations"),
    "pin_force": ("N", "cut-joint force on side a from side b in the module input frame: "
                       "(x, z), or (x, y, z) when the model has point (ball) cuts, planar cuts "
                       "then (x, 0, z); zero for axis cuts"),
    "pin_moment": ("N m", "axis cut: constraint moment on side a from side b, (x, y) in the "
                          "cut joint's frame, z along its axis (zero for planar and point cuts)"),
    "closure_residual": ("m", "largest positional loop-closure residual (planar and point cuts) "
                              "over the modules"),
    "closure_residual_angle": ("rad", "largest angular loop-closure residual (axis cuts) over "
                                      "the modules"),
    "closure_condition": ("", "largest passive-Jacobian condition number over the modules"),
    "interface_force": ("N", "force on each module from what it is mounted on, module input frame"),
    "interface_moment": ("N m", "moment on each module about its input frame origin, input frame"),
    "joint_force": ("N", "force on each body from its parent at the joint, joint frame"),
    "joint_moment": ("N m", "moment on each body from its parent about the joint origin, joint frame"),
    "tool_position": ("m", "tool point in the world frame"),
    "tool_rotation": ("", "tool frame rotation R_W_tool"),
    "body_position": ("m", "every body frame's origin in the world frame"),
    "body_rotation": ("", "every body frame's rotation R_W_body"),
    "kinetic_energy": ("J", "kinetic energy of all bodies"),
    "potential_energy": ("J", "gravitational potential energy (base at its placement)"),
    "gravity_power": ("W", "power of gravity on all bodies"),
    "base_power": ("W", "power the moving base delivers to the robot"),
    "tool_power": ("W", "power of the external tool wrench"),
    "jacobian": ("m/joint | 1/joint", "tool geometric Jacobian (linear rows, then angular), world frame"),
}


def pin_width(model: Model) -> int:
    """Components per cut in `pin_force` (engine.structure.cut_force_width)."""
    return cut_force_width(m.structure for m in model.modules)


def result_shapes(model: Model, *, jacobian=False) -> dict:
    """Per-sample shape of every result array."""
    na, npas, nb, nm = model.n_active, model.n_passive, model.n_bodies, len(model.modules)
    n_cut = sum(len(m.structure.cuts) for m in model.modules)
    shapes = {"time": (), "q": (na,), "qd": (na,), "qdd": (na,), "effort": (na,),
              "effort_rigid": (na,), "effort_motor": (na,), "power": (na,),
              "q_passive": (npas,), "qd_passive": (npas,), "qdd_passive": (npas,),
              "pin_force": (n_cut, pin_width(model)), "pin_moment": (n_cut, 2),
              "closure_residual": (), "closure_residual_angle": (), "closure_condition": (),
              "interface_force": (nm, 3), "interface_moment": (nm, 3),
              "joint_force": (nb, 3), "joint_moment": (nb, 3),
              "tool_position": (3,), "tool_rotation": (3, 3),
              "body_position": (nb, 3), "body_rotation": (nb, 3, 3),
              "kinetic_energy": (), "potential_energy": (), "gravity_power": (),
              "base_power": (), "tool_power": ()}
    if jacobian:
        shapes["jacobian"] = (6, na)
    return shapes


def joint_units(model: Model) -> list[str]:
    """'rad' or 'm' per active joint."""
    return ["m" if model.kind[b] == PRISMATIC else "rad"
            for b in model.coord_body[: model.n_active]]


def _energies(model: Model, motion, R, p, base_v, base_w, f_in, n_in, g):
    """Kinetic, potential energy and the powers of gravity, base and tool wrench, each (n,);
    g (n, 3) gravity in the frame of the body poses R, p (the world frame with the base as
    placed, turned back per sample by a turned platform: base_gravity)."""
    n = R.shape[0]
    ke = np.zeros(n)
    pe = np.zeros(n)
    pg = np.zeros(n)
    for b in range(model.n_bodies):
        m, c, I = model.mass[b], model.com[b], model.inertia[b]
        if m == 0 and not np.any(I):
            continue
        w, v = motion.w[b], motion.v[b]
        vc = v + np.cross(w.T, c).T                         # (3, n) body frame
        ke += 0.5 * m * np.einsum("in,in->n", vc, vc) + 0.5 * np.einsum("in,ij,jn->n", w, I, w)
        g_b = np.einsum("nji,nj->in", R[:, b], g)            # gravity in the body frame
        pg += m * np.einsum("in,in->n", g_b, vc)
        pe -= m * np.einsum("ni,ni->n", p[:, b] + R[:, b] @ c, g)
    tb = model.tool_body
    fe = model.tool_rotation @ model.tool_force
    ne = model.tool_rotation @ model.tool_moment
    w, v = motion.w[tb], motion.v[tb]
    v_tool = v + np.cross(w.T, model.tool_position).T
    p_tool = fe @ v_tool + ne @ w
    p_base = np.einsum("ni,in->n", f_in[:, 0], base_v) + np.einsum("ni,in->n", n_in[:, 0], base_w)
    return ke, pe, pg, p_base, p_tool


def base_gravity(model: Model, base: BaseMotion | None, sl: slice, n_total: int) -> np.ndarray:
    """Gravity (n, 3) [m/s²] for the samples sl in the world frame of the robot as placed: the
    model's, turned into the platform by R_platformᵀ where the base motion turns it."""
    n = sl.stop - sl.start
    R_platform = None if base is None else base.slice(sl.start, sl.stop, n_total).platform_rotation(n)
    if R_platform is None:
        return np.broadcast_to(model.gravity, (n, 3))
    return np.einsum("nji,j->ni", R_platform, model.gravity)


def evaluate_chunks(model: Model, t, q, qd, qdd, base: BaseMotion | None = None, *,
                    chunk: int = DEFAULT_CHUNK, velocities=True):
    """Yield (slice, evaluate_chunk output, joint-side effort, motor-side effort) chunk by
    chunk over t (N,), q, qd, qdd (N, n_active), the loops warm-started across chunks. With
    velocities=False the output lacks the base velocities (only energies need them).
    base: None uses the model's own base motion (engine.base_motion.resolve_base)."""
    base = resolve_base(model, base)
    q, qd, qdd = check_motion(model, q, qd, qdd)
    t = np.asarray(t, dtype=float)
    n_total = q.shape[0]
    if t.shape != (n_total,):
        raise MBMAPError(f"time: expected shape ({n_total},), got {t.shape}")
    warm = None
    for start in range(0, n_total, chunk):
        stop = min(start + chunk, n_total)
        sl = slice(start, stop)
        b = base.slice(start, stop, n_total) if base is not None else None
        out = evaluate_chunk(model, q[sl], qd[sl], qdd[sl], b, times=t[sl], reactions=True,
                             velocities=velocities, warm=warm)
        closure = out.get("closure")
        warm = closure.last if closure is not None else None
        effort, motor = actuator_efforts(model, out["tau"], qd[sl], qdd[sl])
        yield sl, out, effort, motor


def iter_evaluate(model: Model, t, q, qd, qdd, base: BaseMotion | None = None, *,
                  chunk: int = DEFAULT_CHUNK, jacobian=False):
    """Yield (slice, {name: array}) chunk by chunk over the trajectory t (N,), q, qd, qdd
    (N, n_active); base: None uses the model's own base motion."""
    base = resolve_base(model, base)
    q, qd, qdd = check_motion(model, q, qd, qdd)
    t = np.asarray(t, dtype=float)
    for sl, out, effort, motor in evaluate_chunks(model, t, q, qd, qdd, base, chunk=chunk):
        closure = out.get("closure")
        n = sl.stop - sl.start
        q_tree = out["q_tree"]
        R, p = body_poses(model, q_tree)
        R_tool, p_tool = tool_pose(model, R, p)
        motion = out["motion"]
        ke, pe, pg, pb, pt = _energies(model, motion, R, p, out["base_velocity"],
                                       out["base_omega"], out["f_in"], out["n_in"],
                                       base_gravity(model, base, sl, len(t)))
        na = model.n_active
        res = {
            "time": t[sl], "q": q[sl], "qd": qd[sl], "qdd": qdd[sl],
            "effort": effort, "effort_rigid": out["tau"], "effort_motor": motor,
            "power": effort * qd[sl],
            "q_passive": q_tree[:, na:], "qd_passive": out["qd_tree"][:, na:],
            "qdd_passive": out["qdd_tree"][:, na:],
            "pin_force": out["pin_force"], "pin_moment": out["pin_moment"],
            "closure_residual": (np.max([mc.residual_point for mc in closure.modules], axis=0)
                                 if closure is not None else np.zeros(n)),
            "closure_residual_angle": (np.max([mc.residual_axis for mc in closure.modules], axis=0)
                                       if closure is not None else np.zeros(n)),
            "closure_condition": (np.max([mc.condition for mc in closure.modules], axis=0)
                                  if closure is not None else np.ones(n)),
            "interface_force": out["f_in"], "interface_moment": out["n_in"],
            "joint_force": out["joint_force"], "joint_moment": out["joint_moment"],
            "tool_position": p_tool, "tool_rotation": R_tool,
            "body_position": p, "body_rotation": R,
            "kinetic_energy": ke, "potential_energy": pe, "gravity_power": pg,
            "base_power": pb, "tool_power": pt,
        }
        if jacobian:
            res["jacobian"] = active_jacobian(model, tree_jacobian(model, R, p), closure)
        yield sl, res


@dataclass
class Result:
    """Named result arrays (samples first) with their units; labels name the columns."""

    arrays: dict
    joint_units: list
    labels: dict = field(default_factory=dict)

    def __getitem__(self, name):
        return self.arrays[name]

    @property
    def n_samples(self) -> int:
        return len(self.arrays["time"])


def labels(model: Model) -> dict:
    """Column labels: active/passive joint names, body names, module names, cut names."""
    cuts = [f"{m.name}/{c.name}" for m in model.modules for c in m.structure.cuts]
    return {"active": list(model.active_names), "passive": list(model.coord_names[model.n_active:]),
            "bodies": list(model.body_names), "modules": [m.name for m in model.modules],
            "cuts": cuts}


def evaluate(model: Model, t, q, qd, qdd, base: BaseMotion | None = None, *,
             chunk: int = DEFAULT_CHUNK, jacobian=False) -> Result:
    """All results of a trajectory in memory (see iter_evaluate for long ones). base: None
    uses the model's own base motion (from its robot description); a base given replaces it
    with an OverrideWarning."""
    base = resolve_base(model, base)
    n = len(np.asarray(t))
    shapes = result_shapes(model, jacobian=jacobian)
    arrays = {k: np.empty((n, *s)) for k, s in shapes.items()}
    for sl, part in iter_evaluate(model, t, q, qd, qdd, base, chunk=chunk, jacobian=jacobian):
        for k, v in part.items():
            arrays[k][sl] = v
    return Result(arrays, joint_units(model), labels(model))
