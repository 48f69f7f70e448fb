"""The engine model: a robot's module structures assembled once into flat, immutable arrays.

In the spirit of Pinocchio's Model/Data split, a `Model` holds everything that does not change
along a run; per-run inputs (trajectory, base motion) and outputs live apart.

Tree coordinates: every moving joint of the robot has one coordinate. They are ordered with all
active joints first (module order, then the module's own order), then all passive joints.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base_motion import BaseMotion
from .errors import AssemblyError, ModelError
from .rotations import euler_xyz
from .structure import Body, Frame, Joint, ModuleStructure

FIXED, REVOLUTE, PRISMATIC = 0, 1, 2
_KIND_CODE = {"fixed": FIXED, "revolute": REVOLUTE, "prismatic": PRISMATIC}


@dataclass(frozen=True)
class Placement:
    """A frame given by its origin `position` (3,) [m] and X-Y-Z Euler angles `euler` (3,) [rad]."""

    position: tuple = (0.0, 0.0, 0.0)
    euler: tuple = (0.0, 0.0, 0.0)

    @property
    def rotation(self) -> np.ndarray:
        return euler_xyz(self.euler)


@dataclass(frozen=True)
class Payload:
    """A rigid body carried at the tool frame and a constant wrench applied to the tool.

    mass [kg]; `com` (3,) [m] and `inertia` (3, 3) [kg m²] about the COM, in the tool frame.
    `force` (3,) [N] and `moment` (3,) [N m]: the wrench the environment applies to the tool,
    in the tool frame, the moment taken about the tool point."""

    mass: float = 0.0
    com: tuple = (0.0, 0.0, 0.0)
    inertia: tuple = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    force: tuple = (0.0, 0.0, 0.0)
    moment: tuple = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Actuator:
    """Actuator of one active joint (all zero/one by default: a pure rigid-body result).

    gear_ratio G (motor rate = G · joint rate); rotor_inertia Jm [kg m²] (motor side); viscous
    B [N m s/rad] and Coulomb friction [N m], both on the motor side: `coulomb` while the joint
    moves in the positive sense, `coulomb_negative` (default: the same) in the negative sense.
    Joint-side effort the actuator must deliver:
        tau = tau_rigid + G² Jm qdd + G² B qd + |G| (coulomb [qd > 0] − coulomb_negative [qd < 0]),
    and the motor-side effort is tau / G (for prismatic joints read N for N m)."""

    gear_ratio: float = 1.0
    rotor_inertia: float = 0.0
    viscous: float = 0.0
    coulomb: float = 0.0
    coulomb_negative: float | None = None

    def __post_init__(self):
        for name in ("gear_ratio", "rotor_inertia", "viscous", "coulomb", "coulomb_negative"):
            value = getattr(self, name)
            if value is not None and not np.isfinite(value):
                raise ModelError(f"actuator {name} is not a finite number")
        if self.gear_ratio == 0:
            raise ModelError("actuator gear_ratio must not be zero")
        if min(self.rotor_inertia, self.viscous, self.coulomb,
               self.coulomb if self.coulomb_negative is None else self.coulomb_negative) < 0:
            raise ModelError("actuator rotor_inertia, viscous and Coulomb friction must not be negative")


@dataclass(frozen=True)
class ModuleInfo:
    """Where one module sits in the model. Global body indices `bodies`; tree coordinates of
    its active and passive joints; its input frame I fixed on body `input_body` (-1: the base
    frame) at `input_position` (3,), `input_rotation` (3, 3) in that body's frame."""

    name: str
    structure: ModuleStructure
    bodies: tuple
    active: tuple
    passive: tuple
    root_bodies: tuple
    input_body: int
    input_position: np.ndarray
    input_rotation: np.ndarray


@dataclass(frozen=True)
class Model:
    """An assembled robot. Arrays are indexed by global body b (depth-first: parents first)."""

    modules: tuple
    body_names: tuple
    parent: np.ndarray          # (nb,) int, -1 = base frame (the first module's input frame)
    kind: np.ndarray            # (nb,) FIXED / REVOLUTE / PRISMATIC
    position: np.ndarray        # (nb, 3) joint origin in the parent frame at zero motion [m]
    rotation: np.ndarray        # (nb, 3, 3) parent -> joint frame at zero motion
    axis: np.ndarray            # (nb, 3) prismatic direction in the joint frame
    offset: np.ndarray          # (nb,) added to the joint coordinate
    coord: np.ndarray           # (nb,) tree coordinate of the joint, -1 for fixed
    mass: np.ndarray            # (nb,) [kg]
    com: np.ndarray             # (nb, 3) in the body frame [m]
    inertia: np.ndarray         # (nb, 3, 3) about the COM, body frame [kg m²]
    sketch: tuple               # per body: points (k, 3) in the body frame for drawing
    radius: np.ndarray          # (nb,) drawn thickness [m]
    needs_motion: np.ndarray    # (nb,) bool: the body's motion matters for efforts
    n_active: int
    n_passive: int
    coord_names: tuple          # (n_tree,) "module/joint"
    coord_lower: np.ndarray     # (n_tree,)
    coord_upper: np.ndarray
    coord_body: np.ndarray      # (n_tree,) body carried by each coordinate's joint
    actuators: tuple            # (n_active,) Actuator
    gravity: np.ndarray         # (3,) in W [m/s²]
    base_position: np.ndarray   # (3,) first module's input frame in W
    base_rotation: np.ndarray   # (3, 3) R_W_base
    tool_body: int
    tool_position: np.ndarray   # (3,) tool frame in the tool body's frame
    tool_rotation: np.ndarray   # (3, 3)
    tool_force: np.ndarray      # (3,) applied to the tool, tool frame [N]
    tool_moment: np.ndarray     # (3,) about the tool point, tool frame [N m]
    payload_body: int           # -1 when there is no payload body
    base_motion: BaseMotion | None = None   # the base's own motion, None: a still base


    @property
    def n_bodies(self) -> int:
        return len(self.parent)

    @property
    def n_tree(self) -> int:
        return self.n_active + self.n_passive

    @property
    def active_names(self) -> tuple:
        return self.coord_names[: self.n_active]

    @property
    def has_loops(self) -> bool:
        return any(m.structure.has_loops for m in self.modules)


def _frame_on_body(module_bodies, frame: Frame, input_body, input_pos, input_rot):
    """Resolve a module frame to (global body, position, rotation) in that body's frame."""
    if frame.body >= 0:
        return module_bodies[frame.body], frame.position, frame.rotation
    return input_body, input_pos + input_rot @ frame.position, input_rot @ frame.rotation


def needs_motion(parent, mass, inertia, tool_body: int) -> np.ndarray:
    """(nb,) bool: the bodies whose motion matters for efforts — those with mass or inertia,
    the tool body, and every body carrying one of them."""
    needs = (np.asarray(mass) > 0) | np.any(np.asarray(inertia) != 0, axis=(1, 2))
    needs[tool_body] = True
    for b in range(len(parent) - 1, -1, -1):  # a body whose descendants need motion needs it too
        if needs[b] and parent[b] >= 0:
            needs[parent[b]] = True
    return needs


def assemble(structures, connections=None, *, base: Placement = Placement(),
             tool: Placement = Placement(), payload: Payload | None = None,
             gravity=(0.0, 0.0, -9.81), actuators=None,
             base_motion: BaseMotion | None = None) -> Model:
    """Chain module structures into a model.

    connections: one X-Y-Z Euler triple [rad] per boundary (len(structures) - 1 of them), the
    rotation R_Ok_Ik+1 from module k's output frame to module k+1's input frame (seed eq. 1).
    base: the first module's input frame in the world W. tool: the tool frame in the last
    module's output frame. actuators: one `Actuator` per active joint, or None. base_motion:
    the base's motion every computation on the model uses unless given another (None or a
    still one: the base stands still).
    """
    structures = list(structures)
    if not structures:
        raise AssemblyError("a robot needs at least one module")
    n_mod = len(structures)
    if connections is None:
        connections = [(0.0, 0.0, 0.0)] * (n_mod - 1)
    connections = [np.asarray(c, dtype=float) for c in connections]
    if len(connections) != n_mod - 1:
        raise AssemblyError(f"{n_mod} modules need {n_mod - 1} connections, got {len(connections)}")
    for k, c in enumerate(connections):
        if c.shape != (3,) or not np.all(np.isfinite(c)):
            raise AssemblyError(f"connection {k + 1} (between modules {k + 1} and {k + 2}): "
                                "expected three finite Euler angles")
    gravity = np.asarray(gravity, dtype=float)
    if gravity.shape != (3,) or not np.all(np.isfinite(gravity)):
        raise ModelError("gravity: expected three finite numbers [m/s²]")

    rows = []  # (name, parent, kind, position, rotation, axis, offset, joint, body)
    infos_partial = []
    in_body, in_pos, in_rot = -1, np.zeros(3), np.eye(3)
    for k, st in enumerate(structures):
        if k > 0:
            in_rot = in_rot @ euler_xyz(connections[k - 1])
        first = len(rows)
        glob = [first + i for i in range(len(st.bodies))]
        roots = []
        for i, (body, joint) in enumerate(zip(st.bodies, st.joints)):
            if joint.parent < 0:
                parent, pos, rot = in_body, in_pos + in_rot @ joint.position, in_rot @ joint.rotation
                roots.append(glob[i])
            else:
                parent, pos, rot = glob[joint.parent], joint.position, joint.rotation
            rows.append((f"{st.name}/{body.name}", parent, joint, pos, rot, body))
        infos_partial.append((st, tuple(glob), tuple(roots), in_body, in_pos.copy(), in_rot.copy()))
        in_body, in_pos, in_rot = _frame_on_body(glob, st.output, in_body, in_pos, in_rot)

    tool_rot_on_body = in_rot @ tool.rotation
    tool_pos_on_body = in_pos + in_rot @ np.asarray(tool.position, dtype=float)
    tool_body = in_body
    if tool_body < 0:
        raise AssemblyError("the robot has no moving body to carry the tool")
    payload = payload or Payload()
    payload_body = -1
    if payload.mass > 0 or np.any(np.asarray(payload.inertia)):
        pb = Body("payload", payload.mass, payload.com, payload.inertia)
        rows.append(("payload", tool_body, Joint("payload", "fixed"), tool_pos_on_body,
                     tool_rot_on_body, pb))
        payload_body = len(rows) - 1

    # Tree coordinates: active first, then passive, each in module order.
    active_rows, passive_rows = [], []
    for st, glob, *_ in infos_partial:
        active_rows += [glob[i] for i in st.active_joints]
        passive_rows += [glob[i] for i in st.passive_joints]
    coord_rows = active_rows + passive_rows
    coord = -np.ones(len(rows), dtype=int)
    coord[coord_rows] = np.arange(len(coord_rows))

    nb = len(rows)
    parent = np.array([r[1] for r in rows], dtype=int)
    mass = np.array([r[5].mass for r in rows])
    inertia = np.array([r[5].inertia for r in rows])
    needs = needs_motion(parent, mass, inertia, tool_body)

    modules = []
    for st, glob, roots, ib, ip, ir in infos_partial:
        modules.append(ModuleInfo(
            name=st.name, structure=st, bodies=glob,
            active=tuple(int(coord[glob[i]]) for i in st.active_joints),
            passive=tuple(int(coord[glob[i]]) for i in st.passive_joints),
            root_bodies=roots, input_body=ib, input_position=ip, input_rotation=ir))

    if actuators is None:
        actuators = [Actuator()] * len(active_rows)
    actuators = tuple(actuators)
    if len(actuators) != len(active_rows):
        raise AssemblyError(f"{len(active_rows)} active joints but {len(actuators)} actuators")

    def frozen(a):
        a = np.ascontiguousarray(a)
        a.flags.writeable = False
        return a

    joints = [r[2] for r in rows]
    return Model(
        modules=tuple(modules),
        body_names=tuple(r[0] for r in rows),
        parent=frozen(parent),
        kind=frozen(np.array([_KIND_CODE[j.kind] for j in joints])),
        position=frozen(np.array([r[3] for r in rows], dtype=float)),
        rotation=frozen(np.array([r[4] for r in rows], dtype=float)),
        axis=frozen(np.array([j.axis for j in joints])),
        offset=frozen(np.array([j.offset for j in joints])),
        coord=frozen(coord),
        mass=frozen(mass), com=frozen(np.array([r[5].com for r in rows])),
        inertia=frozen(inertia),
        sketch=tuple(np.array(r[5].sketch, dtype=float).reshape(-1, 3) for r in rows),
        radius=frozen(np.array([r[5].radius for r in rows])),
        needs_motion=frozen(needs),
        n_active=len(active_rows), n_passive=len(passive_rows),
        coord_names=tuple(f"{rows[b][0].split('/')[0]}/{joints[b].name}" for b in coord_rows),
        coord_lower=frozen(np.array([joints[b].lower for b in coord_rows], dtype=float)),
        coord_upper=frozen(np.array([joints[b].upper for b in coord_rows], dtype=float)),
        coord_body=frozen(np.array(coord_rows, dtype=int)),
        actuators=actuators,
        gravity=frozen(gravity),
        base_position=frozen(np.asarray(base.position, dtype=float)),
        base_rotation=frozen(base.rotation),
        tool_body=tool_body, tool_position=frozen(tool_pos_on_body),
        tool_rotation=frozen(tool_rot_on_body),
        tool_force=frozen(np.asarray(payload.force, dtype=float)),
        tool_moment=frozen(np.asarray(payload.moment, dtype=float)),
        payload_body=payload_body,
        base_motion=None if base_motion is None or base_motion.is_still else base_motion)
