"""Planar closed-chain modules 6–8 (docs/modules.md): parallel elbow (four-bar), five-bar and
seven-bar. They move in the input x–z plane with joint axes along the input y (module_library
.planar gives the angle convention). Each loop is cut at one passive joint and closed by the
two in-plane equations of the cut point; `branch` parameters pick the assembly mode (+1: the
cut point lies to the left of the line from the first to the second circle centre named in
the parameter's description, seen with x right and z up; -1: to its right).

Joint angles are absolute or relative as stated per module; `phi0` offsets are added to the
actuated angles so that q = 0 is a natural home pose.
"""
from __future__ import annotations

import math

import numpy as np

from mbmap.engine.structure import Cut, Frame, Joint, ModuleStructure

from .module_type import ModuleType
from .planar import R_PLANE, circle_intersection, direction, point
from .schema import Parameter, angle, body_parameters, joint_limits, length, tube
from .serial import R_ARM_OUT


def _branch(name, default, description):
    return Parameter(name, "", default, -1.0, 1.0, description, choices=(-1.0, 1.0))


def _rod(name, length_, mass_end=0.0, radius=0.03):
    return tube((0, 0, 0), (length_, 0, 0), radius=radius, wall=0.004, end_mass=mass_end)


def _in_plane(r, beta):
    """A point at distance r and angle beta from a link's x axis, in the link frame (3,)."""
    return (r * math.cos(beta), r * math.sin(beta), 0.0)


def _pivot(name, parent, position, v, prefix=None, offset=0.0, active=False, in_plane=False):
    """A revolute joint about the plane normal; `in_plane`: placed in a link's own frame."""
    rotation = np.eye(3) if in_plane else R_PLANE
    lower, upper = (v[f"{prefix}_min"], v[f"{prefix}_max"]) if prefix else (-np.inf, np.inf)
    return Joint(name, "revolute", parent, position, rotation, active=active, offset=offset,
                 lower=lower, upper=upper)


class ParallelElbow(ModuleType):
    number, name, title, dof = 6, "parallel_elbow", "Parallel elbow (four-bar)", 1
    description = ("An actuated crank at A drives the output link, pivoted at the elbow E, "
                   "through a coupler BD. Defaults: a parallelogram, so the output link turns "
                   "with the crank.")
    parameters = (
        length("h_E", 0.1, "Elbow pivot E: height on the input z axis"),
        length("a_x", -0.15, "Crank pivot A relative to E, along the input x"),
        length("a_z", 0.0, "Crank pivot A relative to E, along the input z"),
        length("r1", 0.1, "Crank length AB", 0.0),
        length("r2", 0.15, "Coupler length BD", 0.0),
        length("r3", 0.1, "Output link: distance ED", 0.0),
        angle("beta3", 0.0, "Output link: angle of D from the link's axis"),
        length("L_out", 0.4, "Output link: output origin along its axis", 0.0),
        angle("phi0", -90.0, "Crank offset: -90° points the crank along the input z at q = 0"),
        _branch("branch", 1.0, "Assembly mode: D left (+1) or right (-1) of the line B -> E"),
        *joint_limits("q", "Crank", -80.0, 80.0),
        *body_parameters("crank", "Crank", *_rod("crank", 0.1, mass_end=2.0)),
        *body_parameters("coupler", "Coupler", *_rod("coupler", 0.15, radius=0.015)),
        *body_parameters("output", "Output link", *_rod("output", 0.4, mass_end=1.0)),
    )

    @classmethod
    def structure(cls, v, name):
        E = np.array([0.0, 0.0, v["h_E"]])
        A = E + np.array([v["a_x"], 0.0, v["a_z"]])
        D_local = _in_plane(v["r3"], v["beta3"])
        bodies = [cls.body(v, "crank", "crank", sketch=((0, 0, 0), (v["r1"], 0, 0))),
                  cls.body(v, "coupler", "coupler", sketch=((0, 0, 0), (v["r2"], 0, 0)), radius=0.015),
                  cls.body(v, "output", "output link",
                           sketch=((0, 0, 0), D_local, (0, 0, 0), (v["L_out"], 0, 0)))]
        joints = [_pivot("crank", -1, A, v, "q", v["phi0"], active=True),
                  _pivot("B", 0, (v["r1"], 0, 0), v, in_plane=True),
                  _pivot("E", -1, E, v)]
        cuts = [Cut("D", "planar", 2, D_local, 1, (v["r2"], 0, 0))]

        def guess(qa):
            crank = direction(qa[:, 0] + v["phi0"])
            B = point(A) + v["r1"] * crank
            D = circle_intersection(B, v["r2"], point(E), v["r3"], v["branch"])
            return np.stack([np.angle((D - B) * crank.conj()),
                             np.angle((D - point(E)) * np.exp(-1j * v["beta3"]))], axis=1)

        return ModuleStructure(name, bodies, joints, Frame(2, (v["L_out"], 0, 0), R_ARM_OUT),
                               cuts, guess)


class FiveBar(ModuleType):
    number, name, title, dof = 7, "five_bar", "Five-bar", 2
    description = ("Two actuated ground joints: the upper arm at A1 and a drive crank at A2 = "
                   "A1 + (s, 0, 0); the forearm is pivoted at B1 on the upper arm and carries C "
                   "(l3, beta3) and the output (L_out along its axis); a rod joins B2 to C. "
                   "Both actuated angles are absolute (about the input y).")
    parameters = (
        length("h", 0.2, "Ground pivot A1: height on the input z axis"),
        length("s", 0.0, "Ground pivot A2 = A1 + (s, 0, 0); 0: coaxial joints"),
        length("l1", 0.5, "Upper arm length A1B1", 0.0),
        length("l2", 0.12, "Drive crank length A2B2", 0.0),
        length("l3", 0.12, "Forearm: distance B1C", 0.0),
        angle("beta3", 180.0, "Forearm: angle of C from the forearm's axis (180°: a rear extension)"),
        length("l4", 0.5, "Rod length B2C", 0.0),
        length("L_out", 0.5, "Forearm: output origin along its axis", 0.0),
        angle("phi0_1", -90.0, "Upper arm offset: -90° points it along the input z at q1 = 0"),
        angle("phi0_2", 180.0, "Drive crank offset: 180° points it along -x at q2 = 0, and so the forearm along +x"),
        _branch("branch", -1.0, "Assembly mode: C left (+1) or right (-1) of the line B1 -> B2"),
        *joint_limits("q1", "Upper arm", -90.0, 90.0),
        *joint_limits("q2", "Drive crank", -90.0, 90.0),
        *body_parameters("arm", "Upper arm", *_rod("arm", 0.5, mass_end=3.0, radius=0.04)),
        *body_parameters("crank", "Drive crank", *_rod("crank", 0.12, mass_end=2.0)),
        *body_parameters("forearm", "Forearm", *_rod("forearm", 0.5, mass_end=1.0)),
        *body_parameters("rod", "Rod", *_rod("rod", 0.5, radius=0.015)),
    )
    presets = {
        "parallelogram arm": {"s": 0.0, "l2": 0.12, "l3": 0.12, "l4": 0.5, "l1": 0.5,
                              "beta3": math.pi},
        "general five-bar": {"s": 0.2, "l1": 0.3, "l2": 0.3, "l3": 0.4, "l4": 0.4,
                             "beta3": 0.0, "L_out": 0.4, "phi0_1": 0.0, "phi0_2": 0.0, "branch": 1.0,
                             "q1_min": -math.pi, "q1_max": math.pi,
                             "q2_min": -math.pi, "q2_max": math.pi},
    }

    @classmethod
    def structure(cls, v, name):
        A1 = np.array([0.0, 0.0, v["h"]])
        A2 = A1 + np.array([v["s"], 0.0, 0.0])
        C_local = _in_plane(v["l3"], v["beta3"])
        bodies = [cls.body(v, "arm", "upper arm", sketch=((0, 0, 0), (v["l1"], 0, 0)), radius=0.045),
                  cls.body(v, "crank", "drive crank", sketch=((0, 0, 0), (v["l2"], 0, 0))),
                  cls.body(v, "forearm", "forearm",
                           sketch=(C_local, (0, 0, 0), (v["L_out"], 0, 0))),
                  cls.body(v, "rod", "rod", sketch=((0, 0, 0), (v["l4"], 0, 0)), radius=0.015)]
        joints = [_pivot("A1", -1, A1, v, "q1", v["phi0_1"], active=True),
                  _pivot("A2", -1, A2, v, "q2", v["phi0_2"], active=True),
                  _pivot("B1", 0, (v["l1"], 0, 0), v, in_plane=True),
                  _pivot("B2", 1, (v["l2"], 0, 0), v, in_plane=True)]
        cuts = [Cut("C", "planar", 2, C_local, 3, (v["l4"], 0, 0))]

        def guess(qa):
            arm = direction(qa[:, 0] + v["phi0_1"])
            crank = direction(qa[:, 1] + v["phi0_2"])
            B1 = point(A1) + v["l1"] * arm
            B2 = point(A2) + v["l2"] * crank
            C = circle_intersection(B1, v["l3"], B2, v["l4"], v["branch"])
            return np.stack([np.angle((C - B1) * arm.conj() * np.exp(-1j * v["beta3"])),
                             np.angle((C - B2) * crank.conj())], axis=1)

        return ModuleStructure(name, bodies, joints, Frame(2, (v["L_out"], 0, 0), R_ARM_OUT),
                               cuts, guess)


class SevenBar(ModuleType):
    number, name, title, dof = 8, "seven_bar", "Seven-bar", 2
    description = ("Two loops: the upper arm (actuated at A) carries the elbow B and a "
                   "bell-crank pivot F; a drive crank at C (actuated) moves the bell-crank "
                   "through coupler DE, and the bell-crank moves the forearm through coupler GH. "
                   "Defaults: two parallelograms, so the forearm's absolute angle follows the "
                   "drive crank (the T3-776's decoupled elbow drive). Actuated angles absolute.")
    parameters = (
        length("h", 0.3, "Shoulder pivot A: height on the input z axis"),
        length("c_x", 0.0, "Elbow-drive pivot C relative to A, along the input x"),
        length("c_z", -0.15, "Elbow-drive pivot C relative to A, along the input z"),
        length("l1", 0.6, "Upper arm: distance AB to the elbow", 0.0),
        length("f_x", 0.0, "Bell-crank pivot F in the upper arm's frame, along the arm"),
        length("f_y", 0.0, "Bell-crank pivot F in the upper arm's frame, across the arm"),
        length("r3", 0.12, "Drive crank length CD", 0.0),
        length("r4", 0.15, "Coupler length DE", 0.0),
        length("r5e", 0.12, "Bell-crank: distance FE", 0.0),
        length("r5g", 0.12, "Bell-crank: distance FG", 0.0),
        angle("gamma5", 180.0, "Bell-crank: angle from FE to FG"),
        length("r6", 0.6, "Coupler length GH", 0.0),
        length("r2h", 0.12, "Forearm: distance BH", 0.0),
        angle("beta2", 180.0, "Forearm: angle of H from the forearm's axis"),
        length("L_out", 0.6, "Forearm: output origin along its axis", 0.0),
        angle("phi0_1", -90.0, "Upper arm offset: -90° points it along the input z at q1 = 0"),
        angle("phi0_2", 0.0, "Drive crank offset: 0 points it along the input x at q2 = 0"),
        _branch("branch_E", -1.0, "Assembly mode of E: left (+1) or right (-1) of the line D -> F"),
        _branch("branch_H", 1.0, "Assembly mode of H: left (+1) or right (-1) of the line G -> B"),
        *joint_limits("q1", "Upper arm", -80.0, 80.0),
        *joint_limits("q2", "Elbow drive", -75.0, 75.0),
        *body_parameters("arm", "Upper arm", *_rod("arm", 0.6, mass_end=4.0, radius=0.05)),
        *body_parameters("crank", "Drive crank", *_rod("crank", 0.12, mass_end=2.0)),
        *body_parameters("coupler1", "Coupler DE", *_rod("c1", 0.15, radius=0.015)),
        *body_parameters("bell", "Bell-crank", *tube((-0.12, 0, 0), (0.12, 0, 0), radius=0.02)),
        *body_parameters("coupler2", "Coupler GH", *_rod("c2", 0.6, radius=0.015)),
        *body_parameters("forearm", "Forearm", *tube((-0.12, 0, 0), (0.6, 0, 0), end_mass=1.0)),
    )

    @classmethod
    def structure(cls, v, name):
        A = np.array([0.0, 0.0, v["h"]])
        C = A + np.array([v["c_x"], 0.0, v["c_z"]])
        F_local = (v["f_x"], v["f_y"], 0.0)
        G_local = _in_plane(v["r5g"], v["gamma5"])
        H_local = _in_plane(v["r2h"], v["beta2"])
        bodies = [
            cls.body(v, "arm", "upper arm", sketch=((0, 0, 0), (v["l1"], 0, 0), (0, 0, 0), F_local), radius=0.05),
            cls.body(v, "crank", "drive crank", sketch=((0, 0, 0), (v["r3"], 0, 0))),
            cls.body(v, "coupler1", "coupler DE", sketch=((0, 0, 0), (v["r4"], 0, 0)), radius=0.015),
            cls.body(v, "bell", "bell-crank", sketch=((v["r5e"], 0, 0), (0, 0, 0), G_local), radius=0.02),
            cls.body(v, "coupler2", "coupler GH", sketch=((0, 0, 0), (v["r6"], 0, 0)), radius=0.015),
            cls.body(v, "forearm", "forearm", sketch=(H_local, (0, 0, 0), (v["L_out"], 0, 0))),
        ]
        joints = [_pivot("A", -1, A, v, "q1", v["phi0_1"], active=True),
                  _pivot("C", -1, C, v, "q2", v["phi0_2"], active=True),
                  _pivot("D", 1, (v["r3"], 0, 0), v, in_plane=True),
                  _pivot("F", 0, F_local, v, in_plane=True),
                  _pivot("G", 3, G_local, v, in_plane=True),
                  _pivot("B", 0, (v["l1"], 0, 0), v, in_plane=True)]
        cuts = [Cut("E", "planar", 2, (v["r4"], 0, 0), 3, (v["r5e"], 0, 0)),
                Cut("H", "planar", 5, H_local, 4, (v["r6"], 0, 0))]

        def guess(qa):
            arm = direction(qa[:, 0] + v["phi0_1"])
            crank = direction(qa[:, 1] + v["phi0_2"])
            F = point(A) + (v["f_x"] + 1j * v["f_y"]) * arm     # the arm frame's y is i·x
            B = point(A) + v["l1"] * arm
            D = point(C) + v["r3"] * crank
            E = circle_intersection(D, v["r4"], F, v["r5e"], v["branch_E"])
            bell = (E - F) / max(v["r5e"], 1e-12)
            G = F + v["r5g"] * bell * np.exp(1j * v["gamma5"])
            H = circle_intersection(G, v["r6"], B, v["r2h"], v["branch_H"])
            return np.stack([np.angle((E - D) * crank.conj()), np.angle(bell * arm.conj()),
                             np.angle((H - G) * bell.conj()),
                             np.angle((H - B) * arm.conj() * np.exp(-1j * v["beta2"]))], axis=1)

        return ModuleStructure(name, bodies, joints, Frame(5, (v["L_out"], 0, 0), R_ARM_OUT),
                               cuts, guess)
