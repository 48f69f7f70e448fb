"""Module structures: the plain, immutable data a module type builds from its parameters.

A structure holds bodies, the joint that carries each body, the module's output frame and
the cuts that close its loops (docs/architecture.md, "Data flow"). Body k is carried by joint k;
a joint's parent is a body of the same module with a lower index, or -1 for the module's
input frame I. All geometry is in SI units, in the frames named in each field.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from .errors import ModelError, PhysicsWarning

JOINT_KINDS = ("fixed", "revolute", "prismatic")
CUT_KINDS = ("planar", "axis", "point")


def _vec3(value, what: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape != (3,):
        raise ModelError(f"{what}: expected 3 numbers, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ModelError(f"{what}: not a finite number ({arr.tolist()})")
    arr.flags.writeable = False
    return arr


def _mat3(value, what: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape != (3, 3):
        raise ModelError(f"{what}: expected a 3×3 matrix, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ModelError(f"{what}: not a finite number")
    arr.flags.writeable = False
    return arr


def _close(a, b, atol) -> bool:
    """np.allclose(a, b, atol=atol) for 3 × 3 arrays, without its overhead (model building
    runs it for every joint and body of every sweep candidate)."""
    return bool(np.all(np.abs(a - b) <= atol + 1e-5 * np.abs(b)))


def _rotation(value, what: str) -> np.ndarray:
    R = _mat3(value, what)
    if not _close(R @ R.T, np.eye(3), 1e-9) or np.linalg.det(R) < 0:
        raise ModelError(f"{what}: not a proper rotation matrix")
    return R


@dataclass(frozen=True)
class Body:
    """A rigid body: mass [kg], centre of mass `com` (3,) [m] and inertia about the COM
    `inertia` (3, 3) [kg m²], both in the body frame. `sketch` lists points (body frame, m)
    that the 3D view joins into a polyline; `radius` [m] is its drawn thickness."""

    name: str
    mass: float = 0.0
    com: np.ndarray = field(default_factory=lambda: np.zeros(3))
    inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))
    sketch: tuple = ()
    radius: float = 0.03

    def __post_init__(self):
        what = f"body '{self.name}'"
        mass = float(self.mass)
        if not np.isfinite(mass):
            raise ModelError(f"{what}: mass is not a finite number ({self.mass})")
        if mass < 0:
            raise ModelError(f"{what}: negative mass {mass} kg")
        object.__setattr__(self, "mass", mass)
        object.__setattr__(self, "com", _vec3(self.com, f"{what}: centre of mass"))
        inertia = _mat3(self.inertia, f"{what}: inertia")
        if not _close(inertia, inertia.T, 1e-12 * (1 + np.abs(inertia).max())):
            raise ModelError(f"{what}: inertia is not symmetric")
        moments = np.linalg.eigvalsh(inertia)
        scale = max(1.0, float(np.abs(moments).max()))
        if moments[0] < -1e-12 * scale:
            raise ModelError(
                f"{what}: inertia is not positive semi-definite "
                f"(principal moments {np.round(moments, 12).tolist()} kg m²)")
        a, b, c = moments
        if a + b < c - 1e-9 * scale:
            warnings.warn(
                f"{what}: principal moments {np.round(moments, 9).tolist()} kg m² break the "
                "triangle inequality (not physically realisable); computing on", PhysicsWarning,
                stacklevel=3)
        object.__setattr__(self, "inertia", inertia)
        object.__setattr__(self, "sketch", tuple(tuple(float(x) for x in p) for p in self.sketch))


@dataclass(frozen=True)
class Joint:
    """The joint carrying one body. Its frame is placed at `position` (3,) [m] in the parent
    frame with rotation `rotation` (3, 3) (parent -> joint frame at zero motion), then moves:
    revolute about the joint frame's z by (q + offset) [rad]; prismatic along `axis` (unit, in
    the joint frame) by (q + offset) [m]; fixed not at all. Limits are on q."""

    name: str
    kind: str
    parent: int = -1
    position: np.ndarray = field(default_factory=lambda: np.zeros(3))
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    axis: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    active: bool = False
    offset: float = 0.0
    lower: float = -np.inf
    upper: float = np.inf

    def __post_init__(self):
        what = f"joint '{self.name}'"
        if self.kind not in JOINT_KINDS:
            raise ModelError(f"{what}: unknown kind '{self.kind}' (expected one of {JOINT_KINDS})")
        object.__setattr__(self, "position", _vec3(self.position, f"{what}: position"))
        object.__setattr__(self, "rotation", _rotation(self.rotation, f"{what}: rotation"))
        axis = _vec3(self.axis, f"{what}: axis")
        norm = np.linalg.norm(axis)
        if norm < 1e-12:
            raise ModelError(f"{what}: axis has zero length")
        axis = axis / norm
        axis.flags.writeable = False
        object.__setattr__(self, "axis", axis)
        if self.kind == "fixed" and self.active:
            raise ModelError(f"{what}: a fixed joint cannot be active")
        if not np.isfinite(self.offset):
            raise ModelError(f"{what}: offset is not finite")
        if not self.lower <= self.upper:
            raise ModelError(f"{what}: lower limit {self.lower} exceeds upper limit {self.upper}")

    @property
    def moves(self) -> bool:
        return self.kind != "fixed"


@dataclass(frozen=True)
class Frame:
    """A frame fixed on `body` (-1: the module input frame): origin `position` (3,) [m] and
    rotation `rotation` (3, 3) relative to that body's frame."""

    body: int
    position: np.ndarray = field(default_factory=lambda: np.zeros(3))
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))

    def __post_init__(self):
        object.__setattr__(self, "position", _vec3(self.position, "frame position"))
        object.__setattr__(self, "rotation", _rotation(self.rotation, "frame rotation"))


@dataclass(frozen=True)
class Cut:
    """A loop cut: the two sides `a` and `b` that must meet.

    - `planar`: the points `point_a` (body a frame) and `point_b` (body b frame) coincide in the
      module's plane, the input frame's x–z plane (two equations: x and z in frame I).
    - `axis`: the unit axes `point_a` and `point_b` (directions in each body's frame, through a
      common centre) coincide (two equations, across the axis).
    - `point`: the points `point_a` and `point_b` coincide in space (three equations: x, y, z
      in frame I) — a ball joint cut open.
    The closure force λ of a planar cut is the force on body a from body b, (x, z) in frame I
    [N]; of a point cut, (x, y, z) in frame I [N].
    """

    name: str
    kind: str
    body_a: int
    point_a: np.ndarray
    body_b: int
    point_b: np.ndarray

    def __post_init__(self):
        if self.kind not in CUT_KINDS:
            raise ModelError(f"cut '{self.name}': unknown kind '{self.kind}'")
        object.__setattr__(self, "point_a", _vec3(self.point_a, f"cut '{self.name}': point a"))
        object.__setattr__(self, "point_b", _vec3(self.point_b, f"cut '{self.name}': point b"))

    @property
    def rows(self) -> int:
        """Number of closure equations (and cut-force components) of this cut."""
        return 3 if self.kind == "point" else 2

    @property
    def through_points(self) -> bool:
        """The cut joins points (planar, point) rather than axes through a common centre."""
        return self.kind != "axis"


def cut_rows(cuts) -> list[slice]:
    """The rows of each cut in a module's stacked closure equations."""
    out, start = [], 0
    for cut in cuts:
        out.append(slice(start, start + cut.rows))
        start += cut.rows
    return out


def cut_force_width(structures) -> int:
    """Components per cut in a model's `pin_force` result: 3 when any cut is a point cut
    ((x, y, z) in the module input frame; planar cuts then read (x, 0, z)), else 2 (planar
    (x, z), axis moments)."""
    return 3 if any(c.kind == "point" for st in structures for c in st.cuts) else 2


@dataclass(frozen=True)
class ModuleStructure:
    """What one module instance is made of.

    `assembly_guess(q_active (N, n_a)) -> (N, n_p)`: passive positions near the documented
    assembly mode, used to start the loop-closure Newton iteration for every sample at once.
    `home`: (q_active (n_a,), q_passive (n_p,)), one assembled pose in the documented assembly
    mode; modules without an assembly guess are solved by continuation from it.
    `redundant`: indices of passive joints that are actuated too (redundant actuation: they
    move as the loops make them, and share the load, engine.redundant).
    """

    name: str
    bodies: tuple
    joints: tuple
    output: Frame
    cuts: tuple = ()
    assembly_guess: Callable | None = None
    home: tuple | None = None
    redundant: tuple = ()

    def __post_init__(self):
        object.__setattr__(self, "bodies", tuple(self.bodies))
        object.__setattr__(self, "joints", tuple(self.joints))
        object.__setattr__(self, "cuts", tuple(self.cuts))
        where = f"module '{self.name}'"
        if len(self.bodies) != len(self.joints):
            raise ModelError(f"{where}: {len(self.bodies)} bodies but {len(self.joints)} joints")
        for k, joint in enumerate(self.joints):
            if not -1 <= joint.parent < k:
                raise ModelError(f"{where}: joint '{joint.name}' has parent {joint.parent}; "
                                 f"a parent must be -1 (input frame) or an earlier body")
        n_body = len(self.bodies)
        if not -1 <= self.output.body < n_body:
            raise ModelError(f"{where}: output frame on body {self.output.body}, which does not exist")
        for cut in self.cuts:
            for b in (cut.body_a, cut.body_b):
                if not 0 <= b < n_body:
                    raise ModelError(f"{where}: cut '{cut.name}' names body {b}, which does not exist")
        passive = self.passive_joints
        for k in self.redundant:
            if k not in passive:
                raise ModelError(f"{where}: redundant actuator {k} is not a passive moving joint")
        n_eq = sum(cut.rows for cut in self.cuts)
        if n_eq != len(self.passive_joints):
            raise ModelError(f"{where}: {len(self.passive_joints)} passive joints but "
                             f"{n_eq} closure equations; a well-formed module has as many of each")

    @property
    def active_joints(self) -> list[int]:
        return [k for k, j in enumerate(self.joints) if j.active]

    @property
    def passive_joints(self) -> list[int]:
        return [k for k, j in enumerate(self.joints) if j.moves and not j.active]

    @property
    def has_loops(self) -> bool:
        return bool(self.cuts)
