"""Example robots built from library modules: the PUMA 560, the T3-776-like arm of the seed,
a SCARA and a five-bar arm. Each returns a `RobotSpec`."""
from __future__ import annotations

import math

import numpy as np

from mbmap.engine.errors import ModelError
from mbmap.engine.rotations import euler_xyz_from_matrix, rot_x, rot_z

from .robot import ModuleSpec, RobotSpec
from .schema import body_values
from .serial import R_ARM_OUT, R_ELBOW
from .spherical4 import FourLeggedShoulder
from .stewart import StewartPlatform

# PUMA 560, standard DH with the Corke & Armstrong-Helouvry mass properties (as published; COM
# and inertia about the COM in each link's distal frame). a, d [m], alpha [rad], m [kg].
PUMA560_DH = [
    dict(a=0.0, d=0.67183, alpha=math.pi / 2, m=0.0, r=(0, 0, 0), I=(0, 0.35, 0), qlim=(-160, 160)),
    dict(a=0.4318, d=0.0, alpha=0.0, m=17.4, r=(-0.3638, 0.006, 0.2275), I=(0.13, 0.524, 0.539), qlim=(-45, 225)),
    dict(a=0.0203, d=0.15005, alpha=-math.pi / 2, m=4.8, r=(-0.0203, -0.0141, 0.07), I=(0.066, 0.086, 0.0125), qlim=(-225, 45)),
    dict(a=0.0, d=0.4318, alpha=math.pi / 2, m=0.82, r=(0, 0.019, 0), I=(0.0018, 0.0013, 0.0018), qlim=(-110, 170)),
    dict(a=0.0, d=0.0, alpha=-math.pi / 2, m=0.34, r=(0, 0, 0), I=(0.0003, 0.0004, 0.0003), qlim=(-100, 100)),
    dict(a=0.0, d=0.0, alpha=0.0, m=0.09, r=(0, 0, 0.032), I=(0.00015, 0.00015, 0.00004), qlim=(-266, 266)),
]


def _massless(*prefixes) -> dict:
    out = {}
    for p in prefixes:
        out.update(body_values(p, 0.0, np.zeros(3), np.zeros((3, 3))))
    return out


def _link(L, offset, R):
    """Mass properties of a DH link given in its distal frame {j}, moved into a body frame B
    where {j} = B · T(offset) · R."""
    I = np.asarray(L["I"], dtype=float)
    I = np.diag(I) if I.ndim == 1 else I
    com = np.asarray(offset, float) + R @ np.asarray(L["r"], float)
    return L["m"], com, R @ I @ R.T


def _limits(prefix, L) -> dict:
    lo, hi = L.get("qlim", (-180, 180))
    if "qlim_rad" in L:
        lo, hi = (math.degrees(x) for x in L["qlim_rad"])
    return {f"{prefix}_min": math.radians(lo), f"{prefix}_max": math.radians(hi)}


def puma560_from_dh(links=PUMA560_DH, name="PUMA 560") -> RobotSpec:
    """A PUMA-560-like arm `2 3 3 5` from a standard DH table (a, d, alpha, offsets zero) with
    link mass properties in the distal DH frames. Needs the PUMA's structure: a1 = d2 = 0,
    a4 = a5 = d5 = d6 = a6 = alpha6 = 0, alpha2 = 0."""
    L = [dict(x) for x in links]
    for x in L:
        x.setdefault("offset", 0.0)
    need_zero = [(0, "a"), (1, "d"), (3, "a"), (4, "a"), (4, "d"), (5, "d"), (5, "a"), (5, "alpha"), (1, "alpha")]
    for j, key in need_zero:
        if abs(L[j][key]) > 1e-12:
            raise ModelError(f"PUMA-like DH table: {key}{j + 1} must be 0, got {L[j][key]}")
    if any(abs(x["offset"]) > 1e-12 for x in L):
        raise ModelError("PUMA-like DH table: joint offsets must be 0")
    a, d, al = ([x[k] for x in L] for k in ("a", "d", "alpha"))
    # Base revolute: rotor = Rz(q1); {1} = rotor · Tz(d1) · Rx(alpha1).
    m1 = {"h_j": 0.0, "h_out": d[0], **_limits("q", L[0]), **_massless("housing"),
          **body_values("rotor", *_link(L[0], (0, 0, d[0]), rot_x(al[0])))}
    # Connection 1: I2 = {1} · Rx(90°), so that the elbow axis (input y) is z1.
    c1 = rot_x(al[0]) @ rot_x(math.pi / 2)
    # Elbow 2: rotor = {1} · Rz(q2) (phi0 = 0); {2} = rotor · Tx(a2).
    m2 = {"h_j": 0.0, "d_axis": 0.0, "L_out": a[1], "phi0": 0.0, **_limits("q", L[1]),
          **_massless("housing"), **body_values("arm", *_link(L[1], (a[1], 0, 0), np.eye(3)))}
    # Connection 2: from O2 = rotor2 · Tx(a2) · R_ARM_OUT to I3 such that I3 · Rx(-90°) ·
    # Rz(phi0 = -90°) = {2}; the joint sits d3 along z2.
    phi0_3 = -math.pi / 2
    c2 = R_ARM_OUT.T @ (R_ELBOW @ rot_z(phi0_3)).T
    z2_in_I3 = c2.T @ R_ARM_OUT.T @ np.array([0.0, 0.0, 1.0])
    p_j3 = d[2] * z2_in_I3
    if abs(p_j3[0]) > 1e-12:
        raise ModelError("PUMA-like DH table: d3 must lie along the third module's y or z")
    m3 = {"h_j": p_j3[2], "d_axis": p_j3[1], "L_out": a[2], "phi0": phi0_3, **_limits("q", L[2]),
          **_massless("housing"), **body_values("arm", *_link(L[2], (a[2], 0, 0), rot_x(al[2])))}
    # Connection 3: I4 = {3} = rotor3 · Tx(a3) · Rx(alpha3); O3 = rotor3 · Tx(a3) · R_ARM_OUT.
    c3 = R_ARM_OUT.T @ rot_x(al[2])
    m4 = {"h_w": d[3], "alpha12": al[3], "alpha23": al[4], "L_out": 0.0,
          **_limits("q1", L[3]), **_limits("q2", L[4]), **_limits("q3", L[5]), **_massless("housing"),
          **body_values("body1", *_link(L[3], (0, 0, 0), rot_x(al[3]))),
          **body_values("body2", *_link(L[4], (0, 0, 0), rot_x(al[4]))),
          **body_values("body3", *_link(L[5], (0, 0, 0), np.eye(3)))}
    modules = (ModuleSpec("base_revolute", m1), ModuleSpec("elbow_revolute", m2),
               ModuleSpec("elbow_revolute", m3), ModuleSpec("wrist", m4))
    conns = tuple(tuple(float(a) if abs(a) > 1e-12 else 0.0 for a in euler_xyz_from_matrix(c))
                  for c in (c1, c2, c3))
    return RobotSpec(modules, conns, name=name)


def t3_776() -> RobotSpec:
    """The seed's Cincinnati Milacron T3-776-like arm: base revolute, seven-bar, wrist (2 8 5),
    with a three-roll wrist of non-orthogonal (60°) twists."""
    wrist = {"alpha12": math.radians(60.0), "alpha23": math.radians(-60.0), "h_w": 0.12}
    # The wrist's input z must lie along the forearm: the seven-bar output z is the forearm.
    return RobotSpec((ModuleSpec("base_revolute", {"h_j": 0.35, "h_out": 0.1}),
                      ModuleSpec("seven_bar"), ModuleSpec("wrist", wrist)),
                     name="T3-776-like arm")


def scara() -> RobotSpec:
    """A SCARA: two vertical revolute axes with horizontal links, a vertical slide and a roll."""
    return RobotSpec((
        ModuleSpec("base_revolute", {"h_j": 0.4, "h_out": 0.05}),
        ModuleSpec("constant_link", {"out_x": 0.35, "out_z": 0.0}),
        ModuleSpec("base_revolute", {"h_j": 0.0, "h_out": 0.05}),
        ModuleSpec("constant_link", {"out_x": 0.3, "out_z": 0.0}),
        ModuleSpec("prismatic", {"dir_z": -1.0, "joint_z": 0.0, "stroke_max": 0.3, "out_z": 0.05}),
        ModuleSpec("base_revolute", {"h_j": 0.0, "h_out": 0.02}),
    ), name="SCARA")


def five_bar_arm() -> RobotSpec:
    """A parallel-link arm: base revolute and a parallelogram five-bar, then a wrist."""
    return RobotSpec((ModuleSpec("base_revolute"), ModuleSpec("five_bar"), ModuleSpec("wrist")),
                     name="five-bar arm")


def arm_with_hexapod() -> RobotSpec:
    """A serial arm carrying a micro-manipulator-sized Gough–Stewart platform as its
    fine-positioning stage (2 3 11): the arm places the stage, the six legs trim the pose."""
    return RobotSpec((ModuleSpec("base_revolute", {"h_j": 0.3, "h_out": 0.05}),
                      ModuleSpec("elbow_revolute"),
                      ModuleSpec("stewart_platform", StewartPlatform.presets["micro-manipulator"])),
                     name="arm with a hexapod fine-positioning stage")


def fault_tolerant_arm() -> RobotSpec:
    """A base turn, the four-legged shoulder sized for a 10 kg arm, an elbow and a wrist
    (2 12 3 5): any one shoulder actuator can fail and the arm still moves."""
    return RobotSpec((ModuleSpec("base_revolute"),
                      ModuleSpec("four_leg_shoulder", FourLeggedShoulder.presets["10 kg arm"]),
                      ModuleSpec("elbow_revolute"), ModuleSpec("wrist")),
                     name="fault-tolerant arm (four-legged shoulder)")


EXAMPLES = {"t3_776": t3_776, "puma560": puma560_from_dh, "scara": scara,
            "five_bar_arm": five_bar_arm, "arm_with_hexapod": arm_with_hexapod,
            "fault_tolerant_arm": fault_tolerant_arm}
