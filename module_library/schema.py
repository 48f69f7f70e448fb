"""Parameter schemas: every module parameter has a name, unit, default, bounds, description and
group (kinematic or dynamic, seed: Kinematic_input / Dynamic_input). Values are SI inside."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mbmap.engine.errors import ModelError

KINEMATIC, DYNAMIC = "kinematic", "dynamic"


@dataclass(frozen=True)
class Parameter:
    """One scalar parameter. unit: 'm', 'rad', 'kg', 'kg m^2', '' (pure number), ...
    `choices`: the only allowed values (e.g. an assembly branch of +1 / -1)."""

    name: str
    unit: str
    default: float
    lower: float
    upper: float
    description: str
    group: str = KINEMATIC
    choices: tuple | None = None

    def check(self, value, where: str) -> float:
        """The value as float, or ModelError naming `where` (the module) and the parameter."""
        try:
            x = float(value)
        except (TypeError, ValueError):
            raise ModelError(f"{where}: parameter '{self.name}' must be a number, got {value!r}",
                             parameter=self.name, quantity="parameter") from None
        except OverflowError:             # an integer beyond the float range
            x = math.inf
        if not math.isfinite(x):
            raise ModelError(f"{where}: parameter '{self.name}' is not a finite number ({value!r})",
                             parameter=self.name, quantity="parameter")
        if self.choices is not None:
            if x not in self.choices:
                raise ModelError(f"{where}: parameter '{self.name}' must be one of "
                                 f"{list(self.choices)}, got {x:g}", parameter=self.name,
                                 quantity="parameter", value=x)
        elif not self.lower <= x <= self.upper:
            raise ModelError(f"{where}: parameter '{self.name}' = {x:g} {self.unit} is outside its "
                             f"bounds [{self.lower:g}, {self.upper:g}] {self.unit}",
                             parameter=self.name, quantity="parameter", value=x,
                             limit=self.lower if x < self.lower else self.upper, unit=self.unit)
        return x


def length(name, default, description, lower=-5.0, upper=5.0) -> Parameter:
    return Parameter(name, "m", default, lower, upper, description)


def angle(name, default_deg, description, lower_deg=-360.0, upper_deg=360.0) -> Parameter:
    return Parameter(name, "rad", math.radians(default_deg), math.radians(lower_deg),
                     math.radians(upper_deg), description)


def joint_limits(prefix: str, label: str, lower_deg: float, upper_deg: float) -> list[Parameter]:
    return [angle(f"{prefix}_min", lower_deg, f"{label}: lower joint limit"),
            angle(f"{prefix}_max", upper_deg, f"{label}: upper joint limit")]


def body_parameters(prefix: str, label: str, mass: float, com, inertia) -> list[Parameter]:
    """The ten dynamic parameters of one body: mass, COM (body frame) and inertia about the COM
    (body frame: Ixx, Iyy, Izz, Ixy, Ixz, Iyz)."""
    inertia = np.asarray(inertia, dtype=float)
    p = [Parameter(f"{prefix}_mass", "kg", mass, 0.0, 1e4, f"{label}: mass", DYNAMIC)]
    for axis, value in zip("xyz", com):
        p.append(Parameter(f"{prefix}_com_{axis}", "m", float(value), -10.0, 10.0,
                           f"{label}: centre of mass, {axis} in the body frame", DYNAMIC))
    for key, (i, j) in (("ixx", (0, 0)), ("iyy", (1, 1)), ("izz", (2, 2)),
                        ("ixy", (0, 1)), ("ixz", (0, 2)), ("iyz", (1, 2))):
        lo = 0.0 if i == j else -1e3
        p.append(Parameter(f"{prefix}_{key}", "kg m^2", float(inertia[i, j]), lo, 1e3,
                           f"{label}: inertia about the COM, {key[1:].upper()} in the body frame",
                           DYNAMIC))
    return p


LINK_DATA_ONLY = "link_data_only"


def housing_parameters(mass: float, com, inertia) -> list[Parameter]:
    """The housing's ten body parameters (a body welded to the module's input) and the
    module's `link_data_only` switch, which leaves the housing without mass."""
    return [*body_parameters("housing", "Housing", mass, com, inertia),
            Parameter(LINK_DATA_ONLY, "", 0.0, 0.0, 1.0, "Housing: link data only — 1: the "
                      "housing carries no mass (its parameters are ignored), so the moving bodies "
                      "hold exactly the published link data entered for them; 0: the housing's "
                      "mass properties count (the default, which older files mean)", DYNAMIC,
                      choices=(0.0, 1.0))]


def body_mass_properties(values: dict, prefix: str):
    """(mass, com (3,), inertia (3, 3)) from the ten body parameters."""
    g = lambda k: values[f"{prefix}_{k}"]  # noqa: E731
    com = np.array([g("com_x"), g("com_y"), g("com_z")])
    ixy, ixz, iyz = g("ixy"), g("ixz"), g("iyz")
    inertia = np.array([[g("ixx"), ixy, ixz], [ixy, g("iyy"), iyz], [ixz, iyz, g("izz")]])
    return g("mass"), com, inertia


def body_values(prefix: str, mass, com, inertia) -> dict:
    """The ten body parameters {prefix_mass, prefix_com_x, ..., prefix_iyz} of a body with
    mass [kg], COM (3,) and inertia about the COM (3, 3): the inverse of body_mass_properties."""
    out = {f"{prefix}_mass": float(mass)}
    for k, axis in enumerate("xyz"):
        out[f"{prefix}_com_{axis}"] = float(com[k])
    for key, (i, j) in (("ixx", (0, 0)), ("iyy", (1, 1)), ("izz", (2, 2)),
                        ("ixy", (0, 1)), ("ixz", (0, 2)), ("iyz", (1, 2))):
        out[f"{prefix}_{key}"] = float(inertia[i, j])
    return out


def tube(p0, p1, *, radius=0.04, wall=0.004, density=2700.0, end_mass=0.0):
    """Mass properties of a hollow tube from p0 to p1 (body frame, m) with a point mass
    `end_mass` at p0 (a motor and gearbox): (mass, com (3,), inertia about COM (3, 3)).
    Used for realistic defaults: aluminium tubes of a mid-size industrial arm."""
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    L = float(np.linalg.norm(p1 - p0))
    m_t = density * math.pi * (radius**2 - (radius - wall) ** 2) * max(L, 1e-3)
    r2 = radius**2 + (radius - wall) ** 2
    i_axial, i_trans = 0.5 * m_t * r2, m_t * (3 * r2 + L**2) / 12.0
    u = (p1 - p0) / L if L > 1e-9 else np.array([0.0, 0.0, 1.0])
    I_t = i_trans * np.eye(3) + (i_axial - i_trans) * np.outer(u, u)
    c_t = 0.5 * (p0 + p1)
    m = m_t + end_mass
    com = (m_t * c_t + end_mass * p0) / m
    I = I_t.copy()
    for mass, c in ((m_t, c_t), (end_mass, p0)):
        d = c - com
        I += mass * (d @ d * np.eye(3) - np.outer(d, d))
    I[np.abs(I) < 1e-15] = 0.0
    return m, com, I
