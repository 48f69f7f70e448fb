"""Module 9, the 3-RRR spherical parallel shoulder (beyond the seed's list).

Three legs at 120° about the input z. Leg i: an actuated base joint about u_i (inclined by
`beta` from the input z, at azimuth 120°·i), a proximal arc link (arc angle alpha1), a passive
elbow joint about w_i, a distal arc link (alpha2) and a passive joint about the platform axis
v_i (inclined by `gamma` from the platform's z, at azimuth 120°·(i + 1) in the platform frame).
All axes pass through the centre C = (0, 0, h). The defaults are the "Agile Eye": mutually
orthogonal base axes, right-angle arcs.

At q = 0 the platform frame (the output) is parallel to the input frame: the actuated joints'
offsets are computed from the legs' inverse kinematics at that home pose. The tree runs through
leg 1 to the platform; legs 2 and 3 are cut at their platform joints and closed by axis
coincidence (two equations each). `branch_i` picks each leg's elbow: w_i on the +(u_i × v_i)
side (+1) or the other (-1). The legs share leg 1's arc angles and arc link parameters unless
`own_legs` = 1 gives legs 2 and 3 their own (alpha1_2, distal_3_mass, ...). The closure starts
from spherical_assembly (batched: platform orientation, then each leg in closed form).
"""
from __future__ import annotations

import math

import numpy as np

from mbmap.engine.errors import ModelError
from mbmap.engine.rotations import rot_x, rot_y, rot_z
from mbmap.engine.structure import Body, Cut, Frame, Joint, ModuleStructure

from .module_type import ModuleType
from .schema import Parameter, angle, body_parameters, length
from .spherical_assembly import SphericalLegs

ARC_RADIUS = 0.15   # drawn radius of the arc links [m]
E_Z = np.array([0.0, 0.0, 1.0])


def _arc_points(alpha, radius=ARC_RADIUS, k=12):
    """Points of an arc from radius·z to radius·Rx(alpha)·z, in the link frame (k, 3)."""
    return [tuple(radius * (rot_x(t) @ E_Z)) for t in np.linspace(0.0, alpha, k)]


def _arc_mass(alpha, mass=1.2, radius=ARC_RADIUS):
    """Mass properties of a thin arc link of total `mass` (k point masses along the arc)."""
    pts = np.array(_arc_points(alpha, radius, 24))
    w = mass / len(pts)
    com = pts.mean(axis=0)
    d = pts - com
    I = w * (np.sum(d * d) * np.eye(3) - d.T @ d)
    I[np.abs(I) < 1e-15] = 0.0
    return mass, com, I


def _leg_ik(u, v, alpha1, alpha2, branch):
    """Elbow axis w (3,) with u·w = cos alpha1, v·w = cos alpha2, on the branch side of u × v."""
    c1, c2, k = math.cos(alpha1), math.cos(alpha2), float(u @ v)
    den = 1.0 - k * k
    if den < 1e-12:
        raise ModelError("base and platform axes of a leg coincide at the home pose")
    a = (c1 - k * c2) / den
    b = (c2 - k * c1) / den
    c2_ = (1.0 - a * a - b * b - 2 * a * b * k) / den
    if c2_ < 0:
        raise ModelError("the legs cannot reach the home pose: arc angles too small for "
                         "the axis inclinations beta and gamma")
    return a * u + b * v + branch * math.sqrt(c2_) * np.cross(u, v)


def _angle_about_z(x, y):
    return math.atan2(x, -y)


class SphericalParallel(ModuleType):
    number, name, title, dof = 9, "spherical_parallel", "Spherical parallel shoulder (3-RRR)", 3
    description = ("Three RRR legs with every axis through one centre; actuated base joints; "
                   "the output platform turns about the centre.")
    parameters = (
        length("h", 0.15, "Centre height on the input z axis"),
        angle("beta", math.degrees(math.acos(1 / math.sqrt(3))), "Base axes' inclination from the input z", 0.0, 90.0),
        angle("gamma", math.degrees(math.acos(1 / math.sqrt(3))), "Platform axes' inclination from the platform z", 0.0, 90.0),
        angle("alpha1", 90.0, "Proximal arc angle (base axis to elbow axis)", 1.0, 179.0),
        angle("alpha2", 90.0, "Distal arc angle (elbow axis to platform axis)", 1.0, 179.0),
        length("L_out", 0.1, "Output origin on the platform, along its z from the centre"),
        *(Parameter(f"branch_{i}", "", 1.0, -1.0, 1.0, f"Elbow branch of leg {i}", choices=(-1.0, 1.0))
          for i in (1, 2, 3)),
        *(angle(f"q{i}_{b}", s * 60.0, f"Leg {i} base joint: {'lower' if s < 0 else 'upper'} limit")
          for i in (1, 2, 3) for b, s in (("min", -1), ("max", 1))),
        *body_parameters("proximal", "Each proximal arc link (leg 1's when own_legs = 1)",
                         *_arc_mass(math.pi / 2)),
        *body_parameters("distal", "Each distal arc link (leg 1's when own_legs = 1)",
                         *_arc_mass(math.pi / 2, mass=1.0)),
        Parameter("own_legs", "", 0.0, 0.0, 1.0, "Legs 2 and 3: 0 the same arc angles and arc "
                  "link parameters as leg 1 (alpha1, alpha2, proximal_*, distal_*; the default, "
                  "which older files mean), 1 their own (alpha1_2, alpha2_2, proximal_2_*, ...: "
                  "asymmetric legs)", choices=(0.0, 1.0)),
        *(p for i in (2, 3) for p in (
            angle(f"alpha1_{i}", 90.0, f"Leg {i}'s proximal arc angle (own_legs = 1)", 1.0, 179.0),
            angle(f"alpha2_{i}", 90.0, f"Leg {i}'s distal arc angle (own_legs = 1)", 1.0, 179.0),
            *body_parameters(f"proximal_{i}", f"Leg {i}'s proximal arc link (own_legs = 1)",
                             *_arc_mass(math.pi / 2)),
            *body_parameters(f"distal_{i}", f"Leg {i}'s distal arc link (own_legs = 1)",
                             *_arc_mass(math.pi / 2, mass=1.0)))),
        Parameter("platform_frame", "", 0.0, 0.0, 1.0, "Frame of the platform's mass "
                  "properties: 1 the module's output frame O (set this to enter a platform's "
                  "data as a designer has it), 0 the platform body frame (leg 1's platform-"
                  "joint frame, tilted at home; the default, which older files mean)",
                  choices=(0.0, 1.0)),
        *body_parameters("platform", "Platform (in the frame platform_frame names)", 1.5,
                         (0, 0, 0), np.diag([0.004, 0.004, 0.006])),
    )

    @staticmethod
    def leg_prefix(v, i: int, what: str) -> str:
        """The parameter name (or body-parameter prefix) `what` of leg i (1..3): leg 1's
        unless own_legs = 1 gives legs 2 and 3 their own."""
        return f"{what}_{i}" if i > 1 and v.get("own_legs", 0.0) == 1.0 else what

    @classmethod
    def structure(cls, v, name):
        beta, gamma = v["beta"], v["gamma"]
        a1 = [v[cls.leg_prefix(v, i, "alpha1")] for i in (1, 2, 3)]
        a2 = [v[cls.leg_prefix(v, i, "alpha2")] for i in (1, 2, 3)]
        centre = np.array([0.0, 0.0, v["h"]])
        R_base = [rot_z(2 * math.pi * i / 3) @ rot_y(beta) for i in range(3)]
        R_plat = [rot_z(2 * math.pi * (i + 1) / 3) @ rot_y(gamma) for i in range(3)]
        # Home pose: platform parallel to the input; each leg's inverse kinematics.
        theta, phi = [], []
        for i in range(3):
            u, vv = R_base[i] @ E_Z, R_plat[i] @ E_Z
            w = _leg_ik(u, vv, a1[i], a2[i], v[f"branch_{i + 1}"])
            wj = R_base[i].T @ w
            th = _angle_about_z(wj[0], wj[1])
            R_prox = R_base[i] @ rot_z(th)
            ve = rot_x(a1[i]).T @ R_prox.T @ vv
            theta.append(th)
            phi.append(_angle_about_z(ve[0], ve[1]))
        R_dist1 = R_base[0] @ rot_z(theta[0]) @ rot_x(a1[0]) @ rot_z(phi[0])
        Rz_p = (R_dist1 @ rot_x(a2[0])).T @ R_plat[0]
        phi_p = math.atan2(Rz_p[1, 0], Rz_p[0, 0])

        def prox(i):
            return cls.body(v, cls.leg_prefix(v, i, "proximal"), f"proximal {i}",
                            sketch=_arc_points(a1[i - 1]), radius=0.015)

        def dist(i):
            return cls.body(v, cls.leg_prefix(v, i, "distal"), f"distal {i}",
                            sketch=_arc_points(a2[i - 1]), radius=0.015)
        # Platform body frame = leg 1's platform-joint frame; platform axes in that frame.
        v_in_body = [R_plat[0].T @ (R_plat[i] @ E_Z) for i in range(3)]
        plat_sketch = [tuple(ARC_RADIUS * x) for x in v_in_body] + [tuple(ARC_RADIUS * v_in_body[0])]
        platform = cls.body(v, "platform", "platform", sketch=plat_sketch, radius=0.02)
        R_out = R_plat[0].T                          # output frame O in the platform body frame
        p_out = R_out @ (v["L_out"] * E_Z)
        if v["platform_frame"] == 1.0:               # given about O: into the body frame
            platform = Body(platform.name, platform.mass, p_out + R_out @ platform.com,
                            R_out @ platform.inertia @ R_out.T, platform.sketch, platform.radius)
        lim = lambda i: (v[f"q{i}_min"], v[f"q{i}_max"])  # noqa: E731
        bodies = [prox(1), dist(1), platform, prox(2), dist(2), prox(3), dist(3)]
        joints = [
            Joint("base1", "revolute", -1, centre, R_base[0], active=True, offset=theta[0],
                  lower=lim(1)[0], upper=lim(1)[1]),
            Joint("elbow1", "revolute", 0, (0, 0, 0), rot_x(a1[0])),
            Joint("platform1", "revolute", 1, (0, 0, 0), rot_x(a2[0])),
            Joint("base2", "revolute", -1, centre, R_base[1], active=True, offset=theta[1],
                  lower=lim(2)[0], upper=lim(2)[1]),
            Joint("elbow2", "revolute", 3, (0, 0, 0), rot_x(a1[1])),
            Joint("base3", "revolute", -1, centre, R_base[2], active=True, offset=theta[2],
                  lower=lim(3)[0], upper=lim(3)[1]),
            Joint("elbow3", "revolute", 5, (0, 0, 0), rot_x(a1[2])),
        ]
        cuts = [Cut("platform2", "axis", 4, tuple(rot_x(a2[1]) @ E_Z), 2, v_in_body[1]),
                Cut("platform3", "axis", 6, tuple(rot_x(a2[2]) @ E_Z), 2, v_in_body[2])]
        # passive order: elbow1, platform1, elbow2, elbow3 (joint order)
        home = (np.zeros(3), np.array([phi[0], phi_p, phi[1], phi[2]]))
        output = Frame(2, p_out, R_out)
        legs = SphericalLegs(np.array(R_base), np.array(theta), np.array([R @ E_Z for R in R_plat]),
                             R_plat[0], np.array(a1), np.array(a2), home[1])
        return ModuleStructure(name, bodies, joints, output, cuts, legs.assemble, home=home)
