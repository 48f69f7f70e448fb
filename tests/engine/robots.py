"""Robots and motions shared by the engine tests: one robot per library module (the module in
a small chain), random smooth trajectories, consistent random base motion and payloads."""
from dataclasses import replace

import numpy as np

from mbmap.engine.base_motion import BaseMotion
from mbmap.engine.model import PRISMATIC, Payload
from mbmap.module_library import RobotSpec
from mbmap.module_library.catalog import t3_776
from mbmap.module_library.schema import body_values
from mbmap.module_library.spherical import _arc_mass

CHAINS = {"constant_link": "2 0 3", "prismatic": "1 3", "base_revolute": "2 3",
          "elbow_revolute": "3 3", "knuckle": "2 4", "wrist": "2 5",
          "parallel_elbow": "2 6 5", "five_bar": "2 7", "seven_bar": "2 8 5",
          "spherical_parallel": "2 9", "stewart_platform": "2 11",
          "four_leg_shoulder": "2 12"}


def _asymmetric_spherical() -> dict:
    """Spherical shoulder parameters with three different legs (own_legs = 1): each leg's arc
    angles, and thin-arc mass properties of its own mass, with a shifted centre of mass."""
    alphas = {1: (88.0, 93.0), 2: (80.0, 100.0), 3: (97.0, 85.0)}
    masses = {1: (1.2, 1.0), 2: (2.0, 0.4), 3: (0.7, 1.6)}
    out = {"own_legs": 1.0}
    for i in (1, 2, 3):
        tag = "" if i == 1 else f"_{i}"
        for k, link in enumerate(("proximal", "distal")):
            a = np.radians(alphas[i][k])
            out[f"alpha{k + 1}{tag}"] = a
            mass, com, inertia = _arc_mass(a, mass=masses[i][k])
            out.update(body_values(f"{link}{tag}", mass, com + 0.01 * np.array([i, -k, 1.0]),
                                   inertia))
    return out


def robot(name: str) -> RobotSpec:
    if name == "t3_776":
        return t3_776()
    if name == "spherical_asymmetric":
        spec = RobotSpec.from_sequence("2 9")
        sph = replace(spec.modules[1], params=_asymmetric_spherical())
        return replace(spec, modules=(spec.modules[0], sph))
    return RobotSpec.from_sequence(CHAINS[name])


ALL = [*CHAINS, "spherical_asymmetric", "t3_776"]


def smooth_motion(model, t, rng, amplitude=0.3):
    """Sums of two sines per active joint about a safe centre: q, qd, qdd (N, n_a)."""
    k = model.n_active
    centre = np.zeros(k)
    for j, b in enumerate(model.coord_body[:k]):
        if model.kind[b] == PRISMATIC:
            lo, hi = model.coord_lower[j], model.coord_upper[j]
            centre[j] = 0.5 * (lo + hi) if np.isfinite(lo + hi) else 0.0
    A = rng.uniform(0.3, 1.0, (2, k)) * amplitude / 2
    A[:, [model.kind[b] == PRISMATIC for b in model.coord_body[:k]]] *= 0.3
    for j, b in enumerate(model.coord_body[:k]):     # short strokes (the Stewart platform's
        lo, hi = model.coord_lower[j], model.coord_upper[j]      # legs): within 40 % of them
        if model.kind[b] == PRISMATIC and np.isfinite(lo + hi):
            A[:, j] *= min(1.0, 0.4 * 0.5 * (hi - lo) / A[:, j].sum())
    w = rng.uniform(2.0, 7.0, (2, k))
    ph = rng.uniform(0, 2 * np.pi, (2, k))
    T = t[:, None]
    q = centre + sum(A[i] * np.sin(w[i] * T + ph[i]) for i in range(2))
    qd = sum(A[i] * w[i] * np.cos(w[i] * T + ph[i]) for i in range(2))
    qdd = sum(-A[i] * w[i] ** 2 * np.sin(w[i] * T + ph[i]) for i in range(2))
    return q, qd, qdd


def base_motion(t, rng, *, vertical_spin_only=True):
    """Consistent base motion in base-frame coordinates: v(t), ω(t) analytic, ω̇ = dω/dt and the
    classical acceleration a = dv/dt + ω × v. With gravity on, spin about z only (so that
    gravity stays fixed in the base frame)."""
    T = t[:, None]
    w_amp = rng.uniform(-0.6, 0.6, 3)
    if vertical_spin_only:
        w_amp[:2] = 0.0
    w_f = rng.uniform(0.5, 2.0, 3)
    v_amp = rng.uniform(-0.5, 0.5, 3)
    v_f = rng.uniform(0.5, 2.0, 3)
    omega = w_amp * np.sin(w_f * T)
    omega_dot = w_amp * w_f * np.cos(w_f * T)
    v = v_amp * np.sin(v_f * T)
    vdot = v_amp * v_f * np.cos(v_f * T)
    accel = vdot + np.cross(omega, v)
    return BaseMotion(omega=omega, omega_dot=omega_dot, accel=accel, velocity=v)


def physical_inertia(rng, low, high):
    """A random inertia (3, 3) [kg m²] a real body can have: principal moments s_j + s_k from
    second moments s (3,) drawn in [low, high), so they meet the triangle inequality, turned
    by a random rotation."""
    R = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    s = rng.uniform(low, high, 3)
    return R @ np.diag(s.sum() - s) @ R.T


def payload(rng, *, wrench=True):
    return Payload(mass=rng.uniform(0.5, 3.0), com=tuple(rng.uniform(-0.05, 0.05, 3)),
                   inertia=tuple(map(tuple, physical_inertia(rng, 5e-5, 1e-3))),
                   force=tuple(rng.normal(size=3) * 5 if wrench else np.zeros(3)),
                   moment=tuple(rng.normal(size=3) if wrench else np.zeros(3)))
