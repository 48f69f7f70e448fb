"""Trajectory specifications: what a project stores for a trajectory (generator kind and its
parameters), not the samples. `TrajectorySpec.generate(model)` makes the engine Trajectory and
checks it against the model's joint limits.

Kinds and their `params` (SI: rad or m per active joint, s, Hz; "(n,)" = one per active joint,
"scalar | (n,)" = one for all or one per joint), mirroring engine.trajectory:

    quintic      q0 (n,), q1 (n,), duration                          rest-to-rest quintic
    trapezoidal  q0 (n,), q1 (n,), v_max scalar|(n,), a_max scalar|(n,)
    spline       times (K,), waypoints (K, n)                         clamped cubic spline
    sinusoid     q0 (n,), amplitude scalar|(n,), frequency scalar|(n,) [Hz], duration,
                 phase scalar|(n,) (optional, default 0)
    samples      t (N,), q (N, n), qd (N, n) (optional), qdd (N, n) (optional), and the
                 base's sampled motion (optional, each (N, 3), world frame at the base
                 placement, engine.base_motion.BaseMotion): base_omega [rad/s],
                 base_omega_dot [rad/s²], base_accel [m/s²], base_velocity [m/s],
                 base_orientation [rad] (X-Y-Z Euler angles of the platform the base
                 placement is fixed to, in the world: gravity stays fixed in the world)

Every kind but "samples" needs exactly one of `rate` [Hz] and `n_samples`; "samples" takes
neither. Before a trajectory is generated its size is checked against the memory available
and its end points against the joint limits; once generated, every sample must be finite and
within the magnitudes of `MOTION_BOUNDS` (beyond them the dynamics overflow), and the time
step at least `MIN_STEP` (TrajectoryError naming the quantity, the joint and the time).
Parameters of "samples" are stored as read-only float64 arrays (datasets in the project file);
all others as JSON-able lists and floats.
"""
from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field, replace

import numpy as np

from mbmap.engine import trajectory as tr
from mbmap.engine.base_motion import BaseMotion
from mbmap.engine.errors import TrajectoryError
from mbmap.engine.evaluate import joint_units
from mbmap.engine.model import Model

from .memory import check_memory

KINDS = {
    "quintic": (("q0", "q1", "duration"), ()),
    "trapezoidal": (("q0", "q1", "v_max", "a_max"), ()),
    "spline": (("times", "waypoints"), ()),
    "sinusoid": (("q0", "amplitude", "frequency", "duration"), ("phase",)),
    "samples": (("t", "q"), ("qd", "qdd", "base_omega", "base_omega_dot", "base_accel",
                             "base_velocity", "base_orientation")),
}
BASE_FIELDS = {"base_omega": "omega", "base_omega_dot": "omega_dot", "base_accel": "accel",
               "base_velocity": "velocity",
               "base_orientation": "orientation"}  # samples parameter -> BaseMotion field
_GENERATORS = {"quintic": tr.quintic, "trapezoidal": tr.trapezoidal, "spline": tr.spline,
               "sinusoid": tr.sinusoid}
_SCALARS = {"duration"}                 # params that must be a single number
# largest |value| accepted per quantity (rad or m, per s, per s^2): far beyond any machine,
# well below where squares and products of them overflow in the dynamics
MOTION_BOUNDS = {"q": 1e6, "qd": 1e6, "qdd": 1e9}
MIN_STEP = 1e-9                         # s: the smallest time step between samples
COARSE_SAMPLES = 2001                   # samples of the quick limit check before generating
GENERATION_FACTOR = 2.7                 # peak memory of generating, in units of t, q, qd, qdd


def _short(value) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:50] + "..."


def _finite(x) -> bool:
    try:
        return math.isfinite(x)
    except OverflowError:                  # an integer beyond the float range
        return False


def _jsonable(value, where):
    """float, or (nested) list of floats, from a number / sequence / array."""
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        raise TrajectoryError(f"{where} must be a number or a list of numbers, got {_short(value)}") from None
    if a.dtype == object:
        raise TrajectoryError(f"{where} must be a number or a list of numbers, got {value!r}")
    if not np.all(np.isfinite(a)):
        raise TrajectoryError(f"{where} must be finite, got {a.tolist()}")
    return (a + 0.0).tolist()


def _array_sha(a: np.ndarray) -> str:
    """sha256 of the float64 C-order bytes (-0.0 counted as 0.0)."""
    return hashlib.sha256(np.ascontiguousarray(a + 0.0).tobytes()).hexdigest()


@dataclass(frozen=True, eq=False)
class TrajectorySpec:
    """A stored trajectory: generator `kind`, its `params` (SI), and `rate` [Hz] or `n_samples`.

    Equality and hashing go by the canonical form (see `canonical()`)."""

    kind: str
    params: dict = field(default_factory=dict)
    rate: float | None = None
    n_samples: int | None = None

    def __post_init__(self):
        if not isinstance(self.kind, str) or self.kind not in KINDS:
            raise TrajectoryError(f"unknown trajectory kind {_short(self.kind)} (known: "
                                  f"{', '.join(KINDS)})")
        if not isinstance(self.params, dict):
            raise TrajectoryError(f"{self.kind} trajectory: params must be a dict, got "
                                  f"{type(self.params).__name__}")
        need, optional = KINDS[self.kind]
        missing = [k for k in need if k not in self.params]
        unknown = sorted(set(self.params) - set(need) - set(optional))
        if missing or unknown:
            what = (f"missing parameter(s) {', '.join(missing)}" if missing
                    else f"unknown parameter(s) {', '.join(unknown)}")
            raise TrajectoryError(f"{self.kind} trajectory: {what} (expects {', '.join(need)}"
                                  f"{'; optional ' + ', '.join(optional) if optional else ''})")
        if self.kind == "samples":
            params = {}
            for k, v in self.params.items():
                try:
                    a = np.array(v, dtype=np.float64)   # copy: the spec owns its arrays
                except (TypeError, ValueError):
                    raise TrajectoryError(f"samples trajectory: parameter '{k}' must be an array of "
                                          f"numbers, got {type(v).__name__}") from None
                a.flags.writeable = False
                params[k] = a
            if self.rate is not None or self.n_samples is not None:
                raise TrajectoryError("samples trajectory: rate and n_samples do not apply (the "
                                      "sample times are given)")
        else:
            params = {k: _jsonable(v, f"{self.kind} trajectory: parameter '{k}'")
                      for k, v in self.params.items()}
            for k in _SCALARS & set(params):
                if not isinstance(params[k], float):
                    raise TrajectoryError(f"{self.kind} trajectory: parameter '{k}' must be one number")
            self._check_sampling()
        object.__setattr__(self, "params", params)

    def _check_sampling(self):
        if (self.rate is None) == (self.n_samples is None):
            raise TrajectoryError(f"{self.kind} trajectory: give exactly one of rate [Hz] and "
                                  f"n_samples, {'not both' if self.rate is not None else 'got neither'}")
        if self.rate is not None:
            if isinstance(self.rate, bool) or not isinstance(self.rate, (int, float)) \
                    or not _finite(self.rate) or self.rate <= 0:
                raise TrajectoryError(f"{self.kind} trajectory: rate must be a number > 0 [Hz], "
                                      f"got {self.rate!r}")
            object.__setattr__(self, "rate", float(self.rate))
        elif isinstance(self.n_samples, bool) or not isinstance(self.n_samples, (int, np.integer)) \
                or self.n_samples < 2:
            raise TrajectoryError(f"{self.kind} trajectory: n_samples must be an integer >= 2, "
                                  f"got {self.n_samples!r}")
        else:
            object.__setattr__(self, "n_samples", int(self.n_samples))

    # --- forms
    def to_json(self) -> dict:
        """JSON-able dict without the sample arrays of kind "samples" (stored beside it)."""
        d = {"kind": self.kind}
        if self.kind != "samples":
            d["params"] = dict(self.params)
            d["rate" if self.rate is not None else "n_samples"] = (
                self.rate if self.rate is not None else self.n_samples)
        return d

    def canonical(self) -> dict:
        """to_json() plus, for "samples", each array's shape and sha256 (for fingerprints)."""
        d = self.to_json()
        if self.kind == "samples":
            d["params"] = {k: {"shape": list(a.shape), "sha256": _array_sha(a)}
                           for k, a in self.params.items()}
        return d

    def __eq__(self, other):
        if not isinstance(other, TrajectorySpec):
            return NotImplemented
        return self.canonical() == other.canonical()

    def __hash__(self):
        from .robot_json import canonical
        return hash(canonical(self.canonical()))

    @property
    def n_joints(self) -> int:
        """Number of joints the spec moves (from q0, waypoints or q)."""
        key = {"spline": "waypoints", "samples": "q"}.get(self.kind, "q0")
        a = np.asarray(self.params[key])
        return int(a.shape[-1]) if a.ndim >= 1 else 1

    # --- generation
    def base_motion(self) -> BaseMotion | None:
        """The sampled base motion a "samples" trajectory carries (None: it carries none, and
        the robot's own base motion applies). A trajectory's base motion replaces the robot's
        for that trajectory; fields it leaves out are zero."""
        given = {f: self.params[k] for k, f in BASE_FIELDS.items() if k in self.params}
        if not given:
            return None
        n = len(self.params["t"])
        for k, f in BASE_FIELDS.items():
            if k in self.params and self.params[k].shape != (n, 3):
                raise TrajectoryError(f"samples trajectory: parameter '{k}' must have shape "
                                      f"({n}, 3) (one x, y, z per sample), got "
                                      f"{self.params[k].shape}")
        return BaseMotion(**given)

    def model_for(self, model: Model) -> Model:
        """`model` with this trajectory's sampled base motion, if it carries one."""
        base = self.base_motion()
        return model if base is None else replace(model, base_motion=base)

    def generate(self, model: Model, name: str = "") -> tr.Trajectory:
        """The engine Trajectory for `model`, checked against its active joints' position
        limits (TrajectoryError naming the joint and the time)."""
        na = model.n_active
        if self.n_joints != na:
            raise TrajectoryError(f"the {self.kind} trajectory moves "
                                  f"{self.n_joints} joint(s) but the robot has {na} active joint(s) "
                                  f"({', '.join(model.active_names)})")
        self._check_before(model, name)
        try:
            with np.errstate(over="ignore", invalid="ignore"):   # check_motion reports them
                if self.kind == "samples":
                    self.base_motion()                       # shapes checked
                    motion = {k: v for k, v in self.params.items() if k not in BASE_FIELDS}
                    traj = tr.from_samples(**motion, name=name)
                else:
                    sampling = ({"rate": self.rate} if self.rate is not None
                                else {"n_samples": self.n_samples})
                    traj = _GENERATORS[self.kind](**self.params, **sampling, name=name)
        except (ValueError, ArithmeticError) as exc:      # e.g. overflowing spline slopes
            raise TrajectoryError(f"the {self.kind} trajectory cannot be generated from these "
                                  f"parameters ({' '.join(str(exc).split()[:12])})") from None
        check_motion(traj, list(model.active_names))
        self._check_limits(traj, model)
        return traj

    def estimated_samples(self) -> float:
        """How many samples generate() makes (an upper bound for trapezoidal moves)."""
        p = self.params
        if self.kind == "samples":
            return float(len(p["t"]))
        if self.n_samples is not None:
            return float(self.n_samples)
        if self.kind == "spline":
            duration = float(np.ptp(p["times"])) if np.size(p["times"]) else 0.0
        elif self.kind == "trapezoidal":
            try:
                dist = np.abs(np.subtract(p["q1"], p["q0"]))
                v, a = np.broadcast_to(p["v_max"], dist.shape), np.broadcast_to(p["a_max"], dist.shape)
            except ValueError:                  # mismatched shapes: the generator says which
                return 0.0
            with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
                duration = float(np.max(dist / v + v / a, initial=0.0))
        else:
            duration = float(p["duration"])
        return duration * self.rate + 1.0

    def _check_before(self, model: Model, name: str) -> None:
        """Size against the memory available, end points against the joint limits: both
        before anything is generated."""
        label = f"trajectory {name!r}" if name else f"the {self.kind} trajectory"
        n = self.estimated_samples()
        if not math.isfinite(n) or n > tr._MAX_SAMPLES:
            raise TrajectoryError(f"{label}: {n:.4g} samples asked for, more than "
                                  f"{tr._MAX_SAMPLES:.0e} (lower the rate or the duration)")
        need = n * 8.0 * (1 + 3 * model.n_active) * GENERATION_FACTOR
        check_memory(need, f"{label} ({n:.4g} samples of {model.n_active} joints)", TrajectoryError)
        if self.kind in ("quintic", "trapezoidal"):          # monotonic between the ends
            lo, up = model.coord_lower[:model.n_active], model.coord_upper[:model.n_active]
            if any(np.shape(self.params[k]) != lo.shape for k in ("q0", "q1")):
                return                              # the generator names the shape at fault
            ends = np.array([self.params["q0"], self.params["q1"]], dtype=float)
            if np.any(ends > up + 1e-9 * np.abs(up)) or np.any(ends < lo - 1e-9 * np.abs(lo)):
                # a coarse copy finds where the move leaves its limits, without generating it
                coarse = _GENERATORS[self.kind](**self.params, n_samples=COARSE_SAMPLES)
                self._check_limits(coarse, model)

    @staticmethod
    def _check_limits(traj, model: Model) -> None:
        na = model.n_active
        big = np.finfo(float).max           # check_limits wants finite limits: inf -> huge
        lower = np.where(np.isfinite(model.coord_lower[:na]), model.coord_lower[:na], -big)
        upper = np.where(np.isfinite(model.coord_upper[:na]), model.coord_upper[:na], big)
        tr.check_limits(traj, lower=lower, upper=upper, joint_names=list(model.active_names),
                        joint_units=joint_units(model))


def check_motion(traj: tr.Trajectory, joint_names: list) -> None:
    """TrajectoryError unless every sample of `traj` is finite and within MOTION_BOUNDS and
    every time step is at least MIN_STEP; names the quantity, the joint and the time."""
    t = traj.t
    if t.size > 1:
        dt = np.diff(t)
        if not dt.min() >= MIN_STEP:
            i = int(np.argmin(dt))
            raise TrajectoryError(f"time step {dt[i]:.3g} s after t = {t[i]:.9g} s is below "
                                  f"{MIN_STEP:g} s: the derivatives would overflow")
    for key, bound in MOTION_BOUNDS.items():
        a = getattr(traj, key)
        with np.errstate(invalid="ignore"):
            bad = ~(np.abs(a) <= bound)
        if bad.any():
            i, j = np.argwhere(bad)[0]
            raise TrajectoryError(f"{key} of joint {joint_names[j] if j < len(joint_names) else j + 1} "
                                  f"is {a[i, j]:.6g} at t = {t[i]:.6g} s: beyond ±{bound:g} "
                                  "(non-finite or overflowing input)")


DEFAULT_DURATION = 2.0      # s
DEFAULT_RATE = 500.0        # Hz
DEFAULT_FREQUENCY = 0.5     # Hz: one full swing and back in DEFAULT_DURATION
DEFAULT_SPAN = {"rad": 0.5, "m": 0.1}   # half-range used where a joint limit is infinite


def default_ranges(model: Model):
    """(lower, upper) (n_active,) usable ranges: the joint limits, or ±0.5 rad / ±0.1 m about
    zero (or a span of twice that from the finite limit) where a limit is infinite."""
    na = model.n_active
    lo, up = model.coord_lower[:na], model.coord_upper[:na]
    w = np.array([DEFAULT_SPAN[u] for u in joint_units(model)])
    flo, fup = np.isfinite(lo), np.isfinite(up)
    lower = np.where(flo, lo, np.where(fup, up - 2 * w, -w))
    upper = np.where(fup, up, np.where(flo, lo + 2 * w, w))
    return lower, upper


def default_trajectory_spec(model: Model, *, duration=DEFAULT_DURATION,
                            rate=DEFAULT_RATE) -> TrajectorySpec:
    """A smooth motion inside every active joint's limits: a sinusoid about the middle of each
    range with amplitude 20 % of the range, starting at rest at 30 % of the range, reaching 70 %
    at duration/2 and returning at rest (frequency 1/duration, phase -pi/2); 2 s at 500 Hz.
    All joints move together, which keeps the built-in closed-chain modules assembled."""
    if model.n_active == 0:
        raise TrajectoryError("the robot has no active joint: there is nothing to move")
    lower, upper = default_ranges(model)
    mid, span = 0.5 * (lower + upper), upper - lower
    return TrajectorySpec("sinusoid", {"q0": mid, "amplitude": 0.2 * span,
                                       "frequency": 1.0 / float(duration), "duration": float(duration),
                                       "phase": -0.5 * math.pi}, rate=float(rate))
