"""The inertial each exported body is written with (URDF and MJCF alike), so that simulators
which refuse non-physical mass data (MuJoCo: mass > 0, principal moments > 0 and A + B >= C
for every body that carries mass) load the file.

- A body that can only spin about its own joint axis (a revolute body whose ancestors are
  all welded to the base, e.g. a motor rotor given as mass 0, diag(0, 0, I)): only the
  inertia's z column acts on a fixed-base robot, so its transverse moments are raised to make
  the tensor realisable (Ixx = Iyy = Izz / 2 at least). The exported dynamics are unchanged.
- A flat body (mass in one plane, e.g. a thin arc link: A + B = C, which rounding can leave a
  few ulps short): the two smaller moments are raised by the same 1e-9 relative margin, with
  no warning (the change is of the order of rounding).
- Any other body whose principal moments break the triangle inequality: the two smaller
  moments are raised together by the least amount that satisfies it, with a PhysicsWarning
  naming the body; the exported dynamics then differ from MBMAP's by that change.
- A body with mass but zero moments (a point mass), or moments but no mass, gets MIN_MOMENT
  or MIN_MASS (negligible: below 1e-9 of any effort a real robot carries).
- A moving body with neither (the cross of a universal joint, the inner links of a ball
  joint) gets MIN_MASS and MIN_MOMENT about its frame origin: MuJoCo refuses massless moving
  bodies. A welded massless frame is written without an inertial.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from mbmap.engine.errors import PhysicsWarning
from mbmap.engine.model import FIXED, REVOLUTE, Model

MIN_MASS = 1e-12             # [kg]
MIN_MOMENT = 1e-12           # [kg m²]
_SLACK = 1e-9                # relative margin kept above the triangle inequality's bound


@dataclass(frozen=True)
class Inertial:
    """mass [kg], com (3,) [m] in the body frame, inertia (3, 3) [kg m²] about the com in the
    body frame; `note` says why the values differ from the model's ('' when they do not)."""
    mass: float
    com: np.ndarray
    inertia: np.ndarray
    note: str = ""

    @property
    def empty(self) -> bool:
        """A massless frame: nothing to write."""
        return self.mass == 0 and not np.any(self.inertia)


def _spins_about_own_axis(model: Model, b: int) -> bool:
    """Body `b` can only rotate about its joint's z axis (or not at all)."""
    if model.kind[b] not in (FIXED, REVOLUTE):
        return False
    p = int(model.parent[b])
    while p >= 0:
        if model.kind[p] != FIXED:
            return False
        p = int(model.parent[p])
    return True


def _triangle_ok(moments) -> bool:
    a, b, c = np.sort(moments)
    return a + b >= c * (1 + 0.5 * _SLACK)


def _flat(moments) -> bool:
    """A + B = C within rounding: a body whose mass lies in one plane."""
    a, b, c = np.sort(moments)
    return a + b >= c * (1 - _SLACK)


def exported_inertial(model: Model, b: int) -> Inertial:
    """The inertial body `b` of `model` is exported with (see the module notes)."""
    mass, com = float(model.mass[b]), np.asarray(model.com[b], float)
    inertia = np.array(model.inertia[b], float)
    if mass == 0 and not np.any(inertia):
        if model.kind[b] == FIXED:
            return Inertial(mass, com, inertia)
        return Inertial(MIN_MASS, com, MIN_MOMENT * np.eye(3))
    moments, axes = np.linalg.eigh(inertia)
    note = ""
    if not _triangle_ok(moments):
        name = model.body_names[b]
        if _spins_about_own_axis(model, b):
            transverse = max(inertia[0, 0], inertia[1, 1], 0.5 * inertia[2, 2] * (1 + _SLACK))
            inertia[:2, :2] = transverse * np.eye(2)
            inertia[:2, :2] += (np.abs(inertia[:2, 2]).sum() + MIN_MOMENT) * np.eye(2)
            note = (f"{name}: spins only about its joint axis; transverse moments written as "
                    f"{inertia[0, 0]:.6g} kg m² (no effect on the dynamics)")
        elif _flat(moments):
            lo, mid, hi = moments
            lift = max(0.5 * (hi * (1 + _SLACK) - lo - mid), 0.0)
            inertia = axes @ np.diag([lo + lift, mid + lift, hi]) @ axes.T
        else:
            lo, mid, hi = moments
            lift = max(0.5 * (hi * (1 + _SLACK) - lo - mid), 0.0)
            inertia = axes @ np.diag([lo + lift, mid + lift, hi]) @ axes.T
            note = (f"{name}: principal moments {np.round(moments, 9).tolist()} kg m² are not "
                    f"physically realisable; exported as "
                    f"{np.round([lo + lift, mid + lift, hi], 9).tolist()} kg m²")
            warnings.warn(note, PhysicsWarning, stacklevel=2)
        moments, axes = np.linalg.eigh(inertia)
    if moments[0] < MIN_MOMENT:
        inertia = axes @ np.diag(np.maximum(moments, MIN_MOMENT)) @ axes.T
    return Inertial(max(mass, MIN_MASS), com, 0.5 * (inertia + inertia.T), note)


def as_exported(model: Model) -> Model:
    """`model` with every body's mass and inertia as the exporters write them (the robot a
    URDF or MJCF reader gets back)."""
    import dataclasses
    rows = [exported_inertial(model, b) for b in range(model.n_bodies)]
    return dataclasses.replace(model, mass=np.array([r.mass for r in rows]),
                               inertia=np.array([r.inertia for r in rows]))
