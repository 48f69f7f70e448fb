"""Module 11, the 6-UPS Gough–Stewart platform: a 6-DOF fully parallel positioning stage
(beyond the seed's list; the paper's "6-DOF fully parallel micro-manipulator").

Geometry (module input frame I, SI units). The six base joints lie on a circle of radius
`r_base` in I's x–y plane, in three pairs centred at azimuths 0°, 120°, 240° and `pair_base`
apart within each pair. The six platform joints lie on a circle of radius `r_platform` in the
platform frame's x–y plane, in three pairs centred at 60°, 180°, 300°, `pair_platform` apart.
Leg 2k+1 and leg 2k+2 (k = 0, 1, 2) start at the pair at 120°·k (-, then + side) and end at the
platform pairs either side of it, the classic triangular-hexagonal layout. At q = 0 (home) the
platform frame is parallel to I with its origin at (0, 0, `h`).

Each leg: a universal joint at the base (two passive revolutes, the first about the horizontal
normal to the leg at home, the second about the leg normal perpendicular to it), an actuated
prismatic joint along the leg (q = leg length − home length [m]) carrying the piston, and a
spherical joint at the platform. The leg frame has z along the leg and origin at the universal
joint centre; the cylinder's mass properties are given in that frame, the piston's in the same
orientation with origin at the platform ball centre (its COM usually at negative z).

Tree and cuts (docs/loops.md): leg 1 carries the platform — its platform ball is three
passive revolutes (about the leg, then two mutually orthogonal normals; a gimbal singularity
only when the platform turns 90° against leg 1, far beyond a real ball joint's range) — and
legs 2–6 are cut open at their platform balls and closed by point coincidence (three equations
each): 15 passive joints, 15 closure equations. Carrying the platform by leg 1 rather than by
a massless 6-DOF virtual chain keeps every tree body a physical one (no extra 6 coordinates
and no zero-mass chain to condition). The loops start from `forward_kinematics` (Newton on the
six leg lengths in pose space from the home pose, batched: the home branch) and the passive
angles of that pose (`passive_angles`); the engine's closure Newton then polishes them.
"""
from __future__ import annotations

import math

import numpy as np

from mbmap.engine.rotations import rot_x, rot_y
from mbmap.engine.structure import Body, Cut, Frame, Joint, ModuleStructure

from .module_type import ModuleType
from .schema import angle, body_mass_properties, body_parameters, length

E_Z = np.array([0.0, 0.0, 1.0])
# In the first universal-joint frame the leg runs along x; the second joint and the leg frame
# follow by fixed turns (see `_leg_frames`).
R_U2 = rot_x(math.pi / 2)        # second universal axis: leg × first axis
R_LEG = rot_y(math.pi / 2)       # leg frame: z along the leg
R_S2 = rot_y(math.pi / 2)        # ball: second axis normal to the leg
R_S3 = rot_x(-math.pi / 2)       # ball: third axis normal to both


def joint_circles(v) -> tuple[np.ndarray, np.ndarray]:
    """Base joints B (6, 3) in frame I and platform joints P (6, 3) in the platform frame [m]."""
    k = np.repeat(np.arange(3), 2)
    side = np.tile([-1.0, 1.0], 3)
    a_base = 2 * math.pi / 3 * k + side * v["pair_base"] / 2
    # leg 2k+1 ends on the platform pair at 120°k − 60°, leg 2k+2 on the pair at 120°k + 60°
    a_plat = 2 * math.pi / 3 * k + side * (math.pi / 3 - v["pair_platform"] / 2)
    B = v["r_base"] * np.stack([np.cos(a_base), np.sin(a_base), np.zeros(6)], axis=1)
    P = v["r_platform"] * np.stack([np.cos(a_plat), np.sin(a_plat), np.zeros(6)], axis=1)
    return B, P


def home_legs(v) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """At the home pose: base joints B (6, 3), platform joints in I (6, 3), leg lengths (6,)."""
    B, P = joint_circles(v)
    P_home = P + np.array([0.0, 0.0, v["h"]])
    return B, P_home, np.linalg.norm(P_home - B, axis=1)


def leg_lengths(v, R, p) -> np.ndarray:
    """Closed-form inverse kinematics: leg lengths (N, 6) [m] for platform poses R (N, 3, 3),
    p (N, 3) relative to frame I."""
    B, P = joint_circles(v)
    tips = np.einsum("nij,lj->nli", R, P) + p[:, None, :]
    return np.linalg.norm(tips - B[None], axis=2)


FK_ITERATIONS = 12
FK_STEP_LIMIT = 0.2      # largest platform change per iteration [m or rad]: stays on the home branch


def _rotate(R, w):
    """exp([w]×) R for rotation vectors w (N, 3) [rad] (Rodrigues), R (N, 3, 3)."""
    angle = np.linalg.norm(w, axis=1)
    k = w / np.where(angle > 0, angle, 1.0)[:, None]
    K = np.zeros((len(w), 3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -k[:, 2], k[:, 1], -k[:, 0]
    K = K - K.transpose(0, 2, 1)
    s, c = np.sin(angle)[:, None, None], np.cos(angle)[:, None, None]
    return (np.eye(3) + s * K + (1 - c) * (K @ K)) @ R


def forward_kinematics(v, lengths) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Platform poses R (N, 3, 3), p (N, 3) in frame I from leg lengths (N, 6) [m], every
    sample by Newton on the six leg equations from the home pose (so on its branch), batched;
    and the largest leg-length error (N,) [m] left (≈ 1e-15 where the legs assemble)."""
    B, P = joint_circles(v)
    n = len(lengths)
    R = np.broadcast_to(np.eye(3), (n, 3, 3)).copy()
    p = np.tile([0.0, 0.0, v["h"]], (n, 1))
    for _ in range(FK_ITERATIONS):
        arm = np.einsum("nij,lj->nli", R, P)                      # R P_i (N, 6, 3)
        leg = arm + p[:, None] - B[None]
        L = np.linalg.norm(leg, axis=2)
        err = L - lengths
        s = leg / L[..., None]
        J = np.concatenate([s, np.cross(arm, s)], axis=2)          # dL = J [dp; dθ]
        step = np.linalg.solve(J, -err[..., None])[..., 0]
        step = np.nan_to_num(step)                                 # singular samples stay put
        step /= np.maximum(1.0, np.abs(step).max(axis=1, keepdims=True) / FK_STEP_LIMIT)
        p = p + step[:, :3]
        R = _rotate(R, step[:, 3:])
    return R, p, np.abs(leg_lengths(v, R, p) - lengths).max(axis=1)


def passive_angles(v, R, p) -> np.ndarray:
    """The module's passive joint angles (N, 15) that put the platform at R (N, 3, 3), p (N, 3):
    per leg its universal joint from the leg direction, and leg 1's ball from the platform
    rotation (a Z-X-Y decomposition), in the structure's passive order."""
    B, P_home, L0 = home_legs(v)
    _, P = joint_circles(v)
    tips = np.einsum("nij,lj->nli", R, P) + p[:, None]
    out = []
    for i in range(6):
        R1 = _first_universal_rotation((P_home[i] - B[i]) / L0[i])
        d = (tips[:, i] - B[i]) @ R1                                  # leg direction in joint U_a
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        qa, qb = np.arctan2(d[:, 1], d[:, 0]), np.arcsin(np.clip(d[:, 2], -1.0, 1.0))
        out += [qa, qb]
        if i == 0:
            R_piston = R1 @ _rz(qa) @ R_U2 @ _rz(qb) @ R_LEG
            R_home = R1 @ R_U2 @ R_LEG @ R_S2 @ R_S3
            M = R_piston.transpose(0, 2, 1) @ R @ R_home @ (R_S2 @ R_S3).T   # Rz(s1) Rx(s2) Ry(s3)
            out += [np.arctan2(-M[:, 0, 1], M[:, 1, 1]), np.arcsin(np.clip(M[:, 2, 1], -1.0, 1.0)),
                    np.arctan2(-M[:, 2, 0], M[:, 2, 2])]
    return np.stack(out, axis=1)


def _rz(a):
    """Rotations about z by angles a (N,) -> (N, 3, 3)."""
    c, s, z, o = np.cos(a), np.sin(a), np.zeros_like(a), np.ones_like(a)
    return np.stack([c, -s, z, s, c, z, z, z, o], axis=1).reshape(-1, 3, 3)


def _first_universal_rotation(d) -> np.ndarray:
    """Frame of the first universal joint: x along the leg d, z the horizontal normal."""
    a = np.cross(E_Z, d)
    if np.linalg.norm(a) < 1e-9:        # a vertical leg: any horizontal normal
        a = np.array([1.0, 0.0, 0.0])
    a /= np.linalg.norm(a)
    return np.column_stack([d, np.cross(a, d), a])


def _in_frame(R, mass, com, inertia):
    """Mass properties given in a frame turned by R relative to the body frame."""
    return mass, R @ com, R @ inertia @ R.T


class StewartPlatform(ModuleType):
    number, name, title, dof = 11, "stewart_platform", "Gough–Stewart platform (6-UPS)", 6
    description = ("Six actuated legs (universal at the base, prismatic, ball at the platform) "
                   "between two joint circles; the output platform moves in all six degrees of "
                   "freedom. Active joints: the leg lengths from home.")
    parameters = (
        length("r_base", 0.15, "Base joint circle radius (input x–y plane)", 1e-4),
        length("r_platform", 0.1, "Platform joint circle radius (platform x–y plane)", 1e-4),
        angle("pair_base", 20.0, "Angle between the two base joints of a pair", 0.0, 119.0),
        angle("pair_platform", 20.0, "Angle between the two platform joints of a pair", 0.0, 119.0),
        length("h", 0.2, "Home height of the platform frame above the input frame", 1e-4),
        length("L_out", 0.0, "Output origin along the platform z from the platform frame"),
        length("stroke_min", -0.05, "Every leg: shortest extension from home"),
        length("stroke_max", 0.05, "Every leg: longest extension from home"),
        *body_parameters("cylinder", "Each leg cylinder (leg frame at the universal joint)",
                         0.4, (0, 0, 0.06), np.diag([6e-4, 6e-4, 5e-5])),
        *body_parameters("piston", "Each leg piston (leg frame at the platform ball)",
                         0.2, (0, 0, -0.06), np.diag([3e-4, 3e-4, 1e-5])),
        *body_parameters("platform", "Platform (in the platform frame)", 1.0, (0, 0, 0.01),
                         np.diag([3e-3, 3e-3, 5e-3])),
    )
    presets = {
        "micro-manipulator": {
            "r_base": 0.04, "r_platform": 0.025, "h": 0.05, "stroke_min": -0.004,
            "stroke_max": 0.004,
            "cylinder_mass": 0.02, "cylinder_com_z": 0.012, "cylinder_ixx": 1.5e-6,
            "cylinder_iyy": 1.5e-6, "cylinder_izz": 1e-7,
            "piston_mass": 0.01, "piston_com_z": -0.012, "piston_ixx": 7e-7,
            "piston_iyy": 7e-7, "piston_izz": 5e-8,
            "platform_mass": 0.05, "platform_com_z": 0.002, "platform_ixx": 1e-5,
            "platform_iyy": 1e-5, "platform_izz": 1.8e-5},
    }

    @classmethod
    def structure(cls, v, name):
        B, P_home, L0 = home_legs(v)
        _, P_plat = joint_circles(v)
        cyl = _in_frame(R_LEG, *body_mass_properties(v, "cylinder"))
        pis = body_mass_properties(v, "piston")
        cyl_len = 0.5 * float(L0.min())
        bodies, joints, cuts = [], [], []
        for i in range(6):
            d = (P_home[i] - B[i]) / L0[i]
            base = len(bodies)
            bodies += [Body(f"universal {i + 1}"),
                       Body(f"cylinder {i + 1}", *cyl, sketch=((0, 0, 0), tuple(R_LEG @ (cyl_len * E_Z))),
                            radius=0.012),
                       Body(f"piston {i + 1}", *pis, sketch=((0, 0, 0), (0, 0, -cyl_len)), radius=0.007)]
            joints += [Joint(f"U{i + 1}a", "revolute", -1, B[i], _first_universal_rotation(d)),
                       Joint(f"U{i + 1}b", "revolute", base, (0, 0, 0), R_U2),
                       Joint(f"leg{i + 1}", "prismatic", base + 1, (0, 0, 0), R_LEG, active=True,
                             offset=float(L0[i]), lower=v["stroke_min"], upper=v["stroke_max"])]
            if i == 0:
                R_home = _first_universal_rotation(d) @ R_U2 @ R_LEG @ R_S2 @ R_S3
                hexagon = tuple(map(tuple, np.vstack([P_plat, P_plat[:1]])))
                bodies += [Body("ball 1a"), Body("ball 1b"), Body("ball 1c"),
                           cls.body(v, "platform", "platform", sketch=hexagon, radius=0.01)]
                joints += [Joint("S1a", "revolute", 2, (0, 0, 0)),
                           Joint("S1b", "revolute", 3, (0, 0, 0), R_S2),
                           Joint("S1c", "revolute", 4, (0, 0, 0), R_S3),
                           Joint("platform", "fixed", 5, R_home.T @ (np.array([0, 0, v["h"]]) - P_home[0]),
                                 R_home.T)]
            else:
                cuts.append(Cut(f"ball{i + 1}", "point", base + 2, (0, 0, 0), 6, P_plat[i]))
        home = (np.zeros(6), np.zeros(15))
        output = Frame(6, (0.0, 0.0, v["L_out"]), np.eye(3))

        def guess(qa):
            R, p, _ = forward_kinematics(v, qa + L0)
            return passive_angles(v, R, p)

        return ModuleStructure(name, bodies, joints, output, cuts, guess, home=home)
