"""Drives: a catalogue motor and gearbox on an active joint, and their check along a trajectory.

A drive is seen by the engine's actuator model (engine.model.Actuator, engine.dynamics
.drive_efforts): gear ratio G = the gearbox ratio, motor-side inertia J = rotor inertia + the
gearbox's inertia at its input, so the joint carries G² J qdd more. The gearbox efficiency η
acts on the torque it transmits, tau_out = the rigid-body joint effort:

    motor torque  tau_m = G J qdd + tau_out / (G η)   while the motor drives the load
                                                     (tau_out · qd >= 0),
                  tau_m = G J qdd + tau_out η / G     while the load drives the motor;
    motor speed   w_m   = G qd;     current i = tau_m / kt;     winding loss P = R i².

The torque–speed envelope of a motor (|tau_m| against |w_m|) is the peak torque, cut by the
voltage line from the stall torque kt² w_0 / R at standstill to zero at the no-load speed w_0,
and ends at the maximum speed. Prismatic joints read N for N m and m for rad (a screw's ratio
is motor rad per m). Units SI throughout: N m, rad/s, kg m², kg, ohm, N m/A.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .dynamics import drive_efforts
from .errors import MBMAPError
from .model import Actuator, Model, needs_motion
from .reduced import _merge


@dataclass(frozen=True)
class Motor:
    """One catalogue motor. Torques [N m], speeds [rad/s], rotor_inertia [kg m²],
    torque_constant [N m/A], resistance [ohm] (the one of i²R with i = torque / kt), mass [kg],
    price (any currency) or None."""

    name: str
    rated_torque: float
    peak_torque: float
    no_load_speed: float
    max_speed: float
    rotor_inertia: float
    torque_constant: float
    resistance: float
    mass: float
    price: float | None = None


@dataclass(frozen=True)
class Gearbox:
    """One catalogue gearbox. ratio [–] (input rate / output rate), efficiency (0, 1], output
    torques [N m], max_input_speed [rad/s], input_inertia [kg m²] (at the input shaft), mass
    [kg], price or None, backlash [rad] or None."""

    name: str
    ratio: float
    efficiency: float
    rated_torque: float
    peak_torque: float
    max_input_speed: float
    input_inertia: float
    mass: float
    price: float | None = None
    backlash: float | None = None


@dataclass(frozen=True)
class Drive:
    """A motor with a gearbox, as one joint's actuator."""

    motor: Motor
    gearbox: Gearbox

    @property
    def name(self) -> str:
        return f"{self.motor.name} + {self.gearbox.name}"

    @property
    def inertia(self) -> float:
        """Motor-side inertia [kg m²]: rotor and gearbox input."""
        return self.motor.rotor_inertia + self.gearbox.input_inertia

    @property
    def mass(self) -> float:
        return self.motor.mass + self.gearbox.mass

    @property
    def price(self) -> float | None:
        if self.motor.price is None or self.gearbox.price is None:
            return None
        return self.motor.price + self.gearbox.price

    @property
    def actuator(self) -> Actuator:
        return Actuator(gear_ratio=self.gearbox.ratio, rotor_inertia=self.inertia)


# check key -> (what a designer reads, unit of demand and rating)
CHECKS = {
    "motor_peak_torque": ("motor peak torque", "N m"),
    "motor_rated_torque": ("motor continuous torque (RMS)", "N m"),
    "motor_speed": ("motor maximum speed", "rad/s"),
    "envelope": ("motor torque-speed envelope", "N m"),
    "gearbox_peak_torque": ("gearbox peak output torque", "N m"),
    "gearbox_rated_torque": ("gearbox rated output torque (RMS)", "N m"),
    "gearbox_input_speed": ("gearbox maximum input speed", "rad/s"),
}
CHECK_KEYS = tuple(CHECKS)


def _values(items, attr) -> np.ndarray:
    """(k,) attribute `attr` of each of k catalogue items."""
    return np.array([float(getattr(item, attr)) for item in items])


def envelope_torque(motors, speed) -> np.ndarray:
    """Largest |motor torque| [N m] each motor gives at |speed| (N, k) [rad/s], motors (k,):
    min(peak, kt² (w_0 − |w|) / R) up to the maximum speed, zero beyond."""
    peak, w0, wmax, kt, R = (_values(motors, a) for a in ("peak_torque", "no_load_speed",
                                                          "max_speed", "torque_constant",
                                                          "resistance"))
    w = np.abs(speed)
    line = kt * kt * (w0 - w) / R
    return np.where(w <= wmax, np.clip(np.minimum(peak, line), 0.0, None), 0.0)


def _ratio(demand, rating):
    """demand / rating, inf where a positive demand meets a zero rating, 0 where both are 0."""
    safe = np.where(rating > 0, rating, 1.0)
    return np.where(rating > 0, demand / safe, np.where(demand > 0, np.inf, 0.0))


def _peak(values, t):
    mag = np.abs(values)
    i = np.argmax(mag, axis=0)
    return np.take_along_axis(mag, i[None], 0)[0], t[i]


def check_columns(drives, t, tau_out, qd, qdd) -> dict:
    """Check k drives, column c of the arrays (N, k) driven by drives[c]: tau_out the
    rigid-body joint effort the gearbox delivers [N m], qd, qdd the joint motion, t (N,) [s].

    Returns arrays per sample (N, k): motor_torque, motor_speed, current [A], loss_power [W]
    (i²R), joint_effort (engine actuator model, reflected inertia included); per drive (k,):
    loss_energy and electrical_energy (∫ max(tau_m w_m + i²R, 0) dt) [J]; and `checks`: key of
    CHECKS -> dict of demand, rating, utilisation (demand / rating) and time [s] (k,) (NaN for
    the RMS checks, which hold for the whole trajectory)."""
    t = np.asarray(t, float)
    tau_out, qd, qdd = (np.asarray(a, float) for a in (tau_out, qd, qdd))
    if len(t) < 2:
        raise MBMAPError("a drive check needs a trajectory of at least two samples")
    motors, boxes = [d.motor for d in drives], [d.gearbox for d in drives]
    G, eta = _values(boxes, "ratio"), _values(boxes, "efficiency")
    joint, motor_side = drive_efforts([d.actuator for d in drives], tau_out, qd, qdd)
    rotor = motor_side - tau_out / G                      # G J qdd: the rotor's own inertia
    forward = tau_out * qd >= 0
    torque = rotor + tau_out / G * np.where(forward, 1.0 / eta, eta)
    speed = G * qd
    kt, R = _values(motors, "torque_constant"), _values(motors, "resistance")
    current = torque / kt
    loss = R * current ** 2
    electrical = np.maximum(torque * speed + loss, 0.0)
    checks = {}
    nan = np.full(len(drives), np.nan)

    def put(key, demand, rating, time):
        checks[key] = {"demand": demand, "rating": rating, "utilisation": _ratio(demand, rating),
                       "time": time}

    peak_tm, peak_tm_t = _peak(torque, t)
    peak_w, peak_w_t = _peak(speed, t)
    peak_out, peak_out_t = _peak(tau_out, t)
    put("motor_peak_torque", peak_tm, _values(motors, "peak_torque"), peak_tm_t)
    put("motor_rated_torque", np.sqrt(np.mean(torque ** 2, axis=0)), _values(motors, "rated_torque"), nan)
    put("motor_speed", peak_w, _values(motors, "max_speed"), peak_w_t)
    limit = envelope_torque(motors, speed)
    worst = np.argmax(_ratio(np.abs(torque), limit), axis=0)
    at = np.arange(len(drives))
    put("envelope", np.abs(torque)[worst, at], limit[worst, at], t[worst])
    put("gearbox_peak_torque", peak_out, _values(boxes, "peak_torque"), peak_out_t)
    put("gearbox_rated_torque", np.sqrt(np.mean(tau_out ** 2, axis=0)), _values(boxes, "rated_torque"), nan)
    put("gearbox_input_speed", peak_w, _values(boxes, "max_input_speed"), peak_w_t)
    return {"motor_torque": torque, "motor_speed": speed, "current": current, "loss_power": loss,
            "joint_effort": joint, "loss_energy": np.trapezoid(loss, t, axis=0),
            "electrical_energy": np.trapezoid(electrical, t, axis=0), "checks": checks}


def violations(checks: dict, index: int) -> list:
    """The checks drive `index` fails: dicts of check, what, demand, rating, excess (demand −
    rating), over (utilisation − 1), time [s] (NaN: the whole trajectory), worst first."""
    out = []
    for key, c in checks.items():
        u = float(c["utilisation"][index])
        if u > 1.0:
            demand, rating = float(c["demand"][index]), float(c["rating"][index])
            out.append({"check": key, "what": CHECKS[key][0], "unit": CHECKS[key][1],
                        "demand": demand, "rating": rating, "excess": demand - rating,
                        "over": u - 1.0, "time": float(c["time"][index])})
    return sorted(out, key=lambda v: -v["over"])


def drive_body(model: Model, joint: int) -> int:
    """The body that carries the drive of active joint `joint` (its housing): the body before
    the joint, i.e. the joint's parent (-1: the base)."""
    return int(model.parent[model.coord_body[joint]])


def with_drives(model: Model, drives) -> Model:
    """`model` with drives[j] (a Drive, or None to keep the model's actuator and add no mass)
    on active joint j: its actuator (ratio, motor-side inertia) replaces the model's, and its
    mass is a point mass at the joint's origin on the body before the joint (the housing of
    joint j moves with joint j − 1; on the base it loads no joint)."""
    drives = list(drives)
    if len(drives) != model.n_active:
        raise MBMAPError(f"{model.n_active} active joints but {len(drives)} drives")
    mass, com, inertia = model.mass.copy(), model.com.copy(), model.inertia.copy()
    actuators = list(model.actuators)
    for j, d in enumerate(drives):
        if d is None:
            continue
        actuators[j] = d.actuator
        b, carrier = int(model.coord_body[j]), drive_body(model, j)
        if carrier >= 0 and d.mass > 0:
            mass[carrier], com[carrier], inertia[carrier] = _merge(
                mass[carrier], com[carrier], inertia[carrier], d.mass, model.position[b],
                np.zeros((3, 3)))
    arrays = {}
    for key, value in (("mass", mass), ("com", com), ("inertia", inertia),
                       ("needs_motion", needs_motion(model.parent, mass, inertia, model.tool_body))):
        value = np.ascontiguousarray(value)
        value.flags.writeable = False
        arrays[key] = value
    return replace(model, actuators=tuple(actuators), **arrays)
