"""Module 12, the four-legged spherical shoulder (4-RRR): a fault-tolerant, redundantly
actuated spherical parallel module (beyond the seed's list; the paper's "four-legged spherical
shoulder").

Like module 9 (module_library.spherical), with four legs at 90° about the input z: leg i's
actuated base joint about u_i (inclined by `beta` from the input z, at azimuth 90°·(i − 1)), a
proximal arc (alpha1), an elbow, a distal arc (alpha2) and a joint about the platform axis v_i
(inclined by `gamma` from the platform z, at azimuth 90°·i in the platform frame); every axis
passes through the centre C = (0, 0, h). At q = 0 the platform frame is parallel to the input.

Three degrees of freedom, four actuators. The trajectory gives the three independent
coordinates, the base angles of legs 1–3 (the module's active joints); leg 4's base joint is
solved with the loops like a passive joint and is driven too: it is the module's redundant
actuator (`ModuleStructure.redundant`). How the efforts are shared among the four actuators,
the internal-load null space and the single-failure cases are engine.redundant's (docs/loops.md,
"Redundant actuation"). The tree runs through leg 1 to the platform; legs 2–4 are cut at their
platform joints and closed by axis coincidence (two equations each).
"""
from __future__ import annotations

import math

import numpy as np

from mbmap.engine.rotations import rot_x, rot_y, rot_z
from mbmap.engine.structure import Cut, Frame, Joint, ModuleStructure

from .module_type import ModuleType
from .schema import Parameter, angle, body_parameters, length
from .spherical import ARC_RADIUS, E_Z, _angle_about_z, _arc_mass, _arc_points, _leg_ik

LEGS = 4


def home_leg_angles(R_base, R_plat, a1, a2, branches):
    """Base-joint and elbow angles (each (legs,)) that put every leg at the home pose."""
    theta, phi = [], []
    for Rb, Rp, branch in zip(R_base, R_plat, branches):
        u, v = Rb @ E_Z, Rp @ E_Z
        wj = Rb.T @ _leg_ik(u, v, a1, a2, branch)
        th = _angle_about_z(wj[0], wj[1])
        ve = rot_x(a1).T @ (Rb @ rot_z(th)).T @ v
        theta.append(th)
        phi.append(_angle_about_z(ve[0], ve[1]))
    return np.array(theta), np.array(phi)


class FourLeggedShoulder(ModuleType):
    number, name, title, dof = 12, "four_leg_shoulder", "Four-legged spherical shoulder (4-RRR)", 3
    description = ("Four RRR legs with every axis through one centre; four actuated base joints "
                   "for three rotational degrees of freedom (one redundant, so the module still "
                   "moves with any one actuator failed). The trajectory drives legs 1–3; leg 4 "
                   "follows and shares the load.")
    parameters = (
        length("h", 0.15, "Centre height on the input z axis"),
        angle("beta", 50.0, "Base axes' inclination from the input z", 0.0, 90.0),
        angle("gamma", 50.0, "Platform axes' inclination from the platform z", 0.0, 90.0),
        angle("alpha1", 90.0, "Proximal arc angle (base axis to elbow axis)", 1.0, 179.0),
        angle("alpha2", 90.0, "Distal arc angle (elbow axis to platform axis)", 1.0, 179.0),
        length("L_out", 0.1, "Output origin on the platform, along its z from the centre"),
        *(Parameter(f"branch_{i}", "", 1.0, -1.0, 1.0, f"Elbow branch of leg {i}", choices=(-1.0, 1.0))
          for i in range(1, LEGS + 1)),
        *(angle(f"q{i}_{b}", s * 60.0, f"Leg {i} base joint: {'lower' if s < 0 else 'upper'} limit")
          for i in (1, 2, 3) for b, s in (("min", -1), ("max", 1))),
        *body_parameters("proximal", "Each proximal arc link", *_arc_mass(math.pi / 2)),
        *body_parameters("distal", "Each distal arc link", *_arc_mass(math.pi / 2, mass=1.0)),
        *body_parameters("platform", "Platform (in its joint-1 frame)", 1.5, (0, 0, 0),
                         np.diag([0.004, 0.004, 0.006])),
    )
    presets = {
        # A shoulder for a 10 kg arm: centre 0.2 m up, stiffer and heavier arcs, a heavier platform.
        "10 kg arm": {"h": 0.2, "L_out": 0.12,
                      **{f"proximal_{k}": x for k, x in zip(("mass", "ixx", "iyy", "izz"),
                                                            (3.0, 0.012, 0.012, 0.022))},
                      "proximal_com_y": 0.0, "proximal_com_z": 0.095, "proximal_com_x": 0.0,
                      **{f"distal_{k}": x for k, x in zip(("mass", "ixx", "iyy", "izz"),
                                                          (2.5, 0.010, 0.010, 0.018))},
                      "distal_com_y": 0.0, "distal_com_z": 0.095, "distal_com_x": 0.0,
                      "platform_mass": 4.0, "platform_ixx": 0.02, "platform_iyy": 0.02,
                      "platform_izz": 0.03},
    }

    @classmethod
    def structure(cls, v, name):
        a1, a2 = v["alpha1"], v["alpha2"]
        centre = np.array([0.0, 0.0, v["h"]])
        R_base = [rot_z(math.pi / 2 * i) @ rot_y(v["beta"]) for i in range(LEGS)]
        R_plat = [rot_z(math.pi / 2 * (i + 1)) @ rot_y(v["gamma"]) for i in range(LEGS)]
        theta, phi = home_leg_angles(R_base, R_plat, a1, a2,
                                     [v[f"branch_{i + 1}"] for i in range(LEGS)])
        R_dist1 = R_base[0] @ rot_z(theta[0]) @ rot_x(a1) @ rot_z(phi[0])
        Rz_p = (R_dist1 @ rot_x(a2)).T @ R_plat[0]
        phi_p = math.atan2(Rz_p[1, 0], Rz_p[0, 0])

        prox = lambda i: cls.body(v, "proximal", f"proximal {i}", sketch=_arc_points(a1), radius=0.015)  # noqa: E731
        dist = lambda i: cls.body(v, "distal", f"distal {i}", sketch=_arc_points(a2), radius=0.015)  # noqa: E731
        v_in_body = [R_plat[0].T @ (R_plat[i] @ E_Z) for i in range(LEGS)]
        plat_sketch = [tuple(ARC_RADIUS * x) for x in v_in_body] + [tuple(ARC_RADIUS * v_in_body[0])]
        platform = cls.body(v, "platform", "platform", sketch=plat_sketch, radius=0.02)
        lim = lambda i: (v[f"q{i}_min"], v[f"q{i}_max"])  # noqa: E731
        bodies = [prox(1), dist(1), platform]
        joints = [Joint("base1", "revolute", -1, centre, R_base[0], active=True, offset=theta[0],
                        lower=lim(1)[0], upper=lim(1)[1]),
                  Joint("elbow1", "revolute", 0, (0, 0, 0), rot_x(a1)),
                  Joint("platform1", "revolute", 1, (0, 0, 0), rot_x(a2))]
        cuts = []
        axis_in_distal = tuple(rot_x(a2) @ E_Z)
        for i in range(1, LEGS):
            k = len(bodies)
            bodies += [prox(i + 1), dist(i + 1)]
            active = i < 3                      # leg 4's base joint: solved with the loops
            lower, upper = lim(i + 1) if active else (-np.inf, np.inf)
            joints += [Joint(f"base{i + 1}", "revolute", -1, centre, R_base[i], active=active,
                             offset=theta[i], lower=lower, upper=upper),
                       Joint(f"elbow{i + 1}", "revolute", k, (0, 0, 0), rot_x(a1))]
            cuts.append(Cut(f"platform{i + 1}", "axis", k + 1, axis_in_distal, 2, v_in_body[i]))
        # passive order (joint order): elbow1, platform1, elbow2, elbow3, base4, elbow4
        home = (np.zeros(3), np.array([phi[0], phi_p, phi[1], phi[2], 0.0, phi[3]]))
        output = Frame(2, R_plat[0].T @ (v["L_out"] * E_Z), R_plat[0].T)
        return ModuleStructure(name, bodies, joints, output, cuts, home=home,
                               redundant=(len(joints) - 2,))      # base4
