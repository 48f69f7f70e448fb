"""Joint-space trajectories: a validated container and vectorised generators (no loop over samples).

Units: angles rad (lengths m for prismatic joints), time s; t (N,), q/qd/qdd (N, n_joints).
Every bad input raises TrajectoryError naming the argument and, where it applies, the joint
(1-based) and the sample (0-based index and time).
"""
from __future__ import annotations

import operator
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from mbmap.engine.errors import TrajectoryError

__all__ = ["Trajectory", "sample_times", "quintic", "trapezoidal", "spline", "sinusoid",
           "from_samples", "check_limits", "concatenate"]
_SLACK = 1e-9          # relative slack of check_limits and of the junction check in concatenate
_MAX_SAMPLES = 10**8   # refuse rate * duration beyond this (memory)


def _floats(name, x) -> np.ndarray:
    if np.iscomplexobj(x):
        raise TrajectoryError(f"{name} must be real, got complex values")
    try:
        return np.array(x, dtype=np.float64, order="C")
    except (TypeError, ValueError) as exc:
        raise TrajectoryError(f"{name} must be numeric, got {type(x).__name__}: {exc}") from None


def _scalar(name, x, *, positive=True) -> float:
    a = _floats(name, x)
    if a.ndim != 0:
        raise TrajectoryError(f"{name} must be a scalar, got shape {a.shape}")
    v = float(a)
    if not np.isfinite(v) or (positive and v <= 0):
        raise TrajectoryError(f"{name} must be a finite number{' > 0' if positive else ''}, got {v}")
    return v


def _vector(name, x, n=None, *, scalar_ok=False, bound=None, per="joint",
            infinite_ok=False) -> np.ndarray:
    """(n,) array, finite (or ±inf with infinite_ok: no limit); bound '> 0' or '>= 0' checked
    per element. per: 'joint' or 'sample'."""
    a = _floats(name, x)
    scalar = scalar_ok and a.ndim == 0 and n is not None
    if scalar:
        a = np.full(n, _scalar(name, a, positive=False))
    if a.ndim != 1 or a.size == 0 or (n is not None and a.size != n):
        want = f"({n},)" if n is not None else ("(N,)" if per == "sample" else "(n,) with n >= 1")
        raise TrajectoryError(f"{name} must be {'a scalar or ' if scalar_ok else ''}"
                              f"shaped {want}, got shape {a.shape}")
    bad, what = (np.isnan(a) if infinite_ok else ~np.isfinite(a)), "finite"
    if bound is not None and not bad.any():
        bad, what = (a <= 0 if bound == "> 0" else a < 0), bound
    if bad.any():
        k = int(np.argmax(bad))
        where = "every joint" if scalar else f"joint {k + 1}" if per == "joint" else f"sample {k}"
        raise TrajectoryError(f"{name} must be {what}, but is {a[k]:.6g} at {where}")
    return a


def _times(name, x, *, min_len=1) -> np.ndarray:
    """(N,) finite, strictly increasing times [s]."""
    a = _vector(name, x, per="sample")
    if a.size < min_len:
        raise TrajectoryError(f"{name} needs at least {min_len} entries, got {a.size}")
    bad = np.diff(a) <= 0
    if bad.any():
        k = int(np.argmax(bad)) + 1
        raise TrajectoryError(f"{name} must be strictly increasing: {name}[{k}] = {a[k]:.6g} s "
                              f"is not after {name}[{k - 1}] = {a[k - 1]:.6g} s")
    return a


def _matrix(name, x, *, n_rows=None, n_cols=None, rows="sample", t=None) -> np.ndarray:
    """(n_rows, n_cols) finite array; errors name the row (sample and time t, or waypoint) and joint."""
    a = _floats(name, x)
    if (a.ndim != 2 or 0 in a.shape or a.shape[0] != (n_rows or a.shape[0])
            or a.shape[1] != (n_cols or a.shape[1])):
        want = f"({'N' if n_rows is None else n_rows}, {'n_joints' if n_cols is None else n_cols})"
        raise TrajectoryError(f"{name} must be shaped {want}, got shape {a.shape}")
    bad = ~np.isfinite(a)
    if bad.any():
        i, j = np.unravel_index(int(np.argmax(bad)), a.shape)
        at = f" (t = {t[i]:.6g} s)" if t is not None else ""
        raise TrajectoryError(f"{name} must be finite, but is {a[i, j]} at {rows} {i}{at}, joint {j + 1}")
    return a


@dataclass(frozen=True, eq=False)
class Trajectory:
    """Active-joint motion sampled at N times.

    t (N,) [s] strictly increasing; q (N, n) [rad or m]; qd (N, n) [rad/s or m/s];
    qdd (N, n) [rad/s^2 or m/s^2]. Stored as read-only C-contiguous float64 copies.
    """
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    name: str = ""

    def __post_init__(self):
        if not isinstance(self.name, str):
            raise TrajectoryError(f"name must be a str, got {type(self.name).__name__}")
        t = _times("t", self.t)
        q = _matrix("q", self.q, n_rows=t.size, t=t)
        qd, qdd = (_matrix(k, getattr(self, k), n_rows=t.size, n_cols=q.shape[1], t=t) for k in ("qd", "qdd"))
        for key, arr in zip(("t", "q", "qd", "qdd"), (t, q, qd, qdd)):
            arr.flags.writeable = False
            object.__setattr__(self, key, arr)

    @property
    def n_samples(self) -> int:
        return self.t.shape[0]

    @property
    def n_joints(self) -> int:
        return self.q.shape[1]

    @property
    def duration(self) -> float:
        """t[-1] - t[0] [s]."""
        return float(self.t[-1] - self.t[0])

    def slice(self, start, stop) -> "Trajectory":
        """Samples [start, stop) (Python index rules); times are kept, not re-zeroed."""
        try:
            idx = range(self.n_samples)[operator.index(start):operator.index(stop)]
        except TypeError:
            raise TrajectoryError(f"slice start and stop must be integers, got {start!r}, {stop!r}") from None
        if len(idx) == 0:
            raise TrajectoryError(f"slice({start}, {stop}) of {self.n_samples} samples is empty")
        s = np.s_[idx.start:idx.stop]
        return Trajectory(self.t[s], self.q[s], self.qd[s], self.qdd[s], self.name)


def sample_times(duration, *, rate=None, n_samples=None) -> np.ndarray:
    """(N,) uniform times [s] from 0 to duration inclusive.

    rate [Hz]: N = ceil(duration * rate) + 1, so the step is 1/rate when duration * rate is an
    integer and slightly less otherwise. n_samples: N itself (>= 2). Give exactly one.
    """
    duration = _scalar("duration", duration)
    if (rate is None) == (n_samples is None):
        raise TrajectoryError("give exactly one of rate [Hz] and n_samples, "
                              + ("not both" if rate is not None else "got neither"))
    if rate is not None:
        x = duration * _scalar("rate", rate)
        if not x < _MAX_SAMPLES:
            raise TrajectoryError(f"rate {rate} Hz for {duration:.6g} s gives over {_MAX_SAMPLES} samples")
        return np.linspace(0.0, duration, int(np.ceil(x - _SLACK * x)) + 1)
    if isinstance(n_samples, bool) or not isinstance(n_samples, (int, np.integer)):
        raise TrajectoryError(f"n_samples must be an integer, got {n_samples!r}")
    if n_samples < 2:
        raise TrajectoryError(f"n_samples must be >= 2 (both ends are sampled), got {n_samples}")
    return np.linspace(0.0, duration, int(n_samples))


def quintic(q0, q1, duration, *, rate=None, n_samples=None, name="") -> Trajectory:
    """Rest-to-rest quintic from q0 to q1 (n,) [rad] in duration [s]; zero qd, qdd at both ends."""
    q0 = _vector("q0", q0)
    q1 = _vector("q1", q1, q0.size)
    T = _scalar("duration", duration)
    t = sample_times(T, rate=rate, n_samples=n_samples)
    s, d = (t / T)[:, None], q1 - q0
    q = q0 + d * s**3 * (10.0 - 15.0 * s + 6.0 * s**2)
    qd = d / T * 30.0 * s**2 * (1.0 - s) ** 2
    qdd = d / T**2 * 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s)
    return Trajectory(t, q, qd, qdd, name)


def trapezoidal(q0, q1, v_max, a_max, *, rate=None, n_samples=None, name="") -> Trajectory:
    """Synchronised trapezoidal-velocity move from q0 to q1 (n,) [rad].

    v_max [rad/s], a_max [rad/s^2]: scalar or (n,), > 0. The duration T is that of the slowest
    joint's own time-optimal profile (triangular when it cannot reach v_max). Every joint then
    keeps its own a_max and cruises at the lower speed that makes it arrive at T, so no limit is
    exceeded, all joints start and stop together, and the slowest joint reaches its limits.
    """
    q0 = _vector("q0", q0)
    n = q0.size
    q1 = _vector("q1", q1, n)
    v = _vector("v_max", v_max, n, scalar_ok=True, bound="> 0")
    a = _vector("a_max", a_max, n, scalar_ok=True, bound="> 0")
    d = q1 - q0
    D = np.abs(d)
    if not D.any():
        raise TrajectoryError("q1 equals q0 for every joint: the move would take no time")
    T = float(np.max(np.where(D < v**2 / a, 2.0 * np.sqrt(D / a), D / v + v / a)))
    # cruise speed: smaller root of vc^2 - a T vc + a D = 0, in the cancellation-free form
    vc = np.minimum(2.0 * a * D / (a * T + np.sqrt(np.maximum((a * T) ** 2 - 4.0 * a * D, 0.0))), v)
    ta = vc / a
    t = sample_times(T, rate=rate, n_samples=n_samples)
    tc, tb = t[:, None], T - t[:, None]
    acc, dec = tc < ta, tb < ta
    s = np.where(acc, 0.5 * a * tc**2, np.where(dec, D - 0.5 * a * tb**2, vc * (tc - 0.5 * ta)))
    sd = np.where(acc, a * tc, np.where(dec, a * tb, vc))
    sdd = np.where(acc, a, np.where(dec, -a, 0.0))
    sign = np.sign(d)
    return Trajectory(t, q0 + sign * s, sign * sd, sign * sdd, name)


def spline(times, waypoints, *, rate=None, n_samples=None, name="") -> Trajectory:
    """Clamped cubic spline (zero end velocities) through waypoints (K, n) [rad] at times (K,) [s].

    K >= 2. Samples run from times[0] to times[-1] (not shifted to start at 0).
    """
    tk = _times("times", times, min_len=2)
    w = _matrix("waypoints", waypoints, n_rows=tk.size, rows="waypoint")
    cs = CubicSpline(tk, w, axis=0, bc_type="clamped")
    t = tk[0] + sample_times(tk[-1] - tk[0], rate=rate, n_samples=n_samples)
    t[-1] = tk[-1]
    return Trajectory(t, cs(t), cs(t, 1), cs(t, 2), name)


def sinusoid(q0, amplitude, frequency, duration, *, phase=0.0, rate=None, n_samples=None,
             name="") -> Trajectory:
    """q = q0 + A sin(2 pi f t + phase) over [0, duration] [s], with analytic qd and qdd.

    q0 (n,) [rad]; amplitude [rad], frequency [Hz] (>= 0), phase [rad]: scalar or (n,).
    """
    q0 = _vector("q0", q0)
    n = q0.size
    amp = _vector("amplitude", amplitude, n, scalar_ok=True)
    w = 2.0 * np.pi * _vector("frequency", frequency, n, scalar_ok=True, bound=">= 0")
    ph = _vector("phase", phase, n, scalar_ok=True)
    t = sample_times(_scalar("duration", duration), rate=rate, n_samples=n_samples)
    arg = w * t[:, None] + ph
    sin = np.sin(arg)
    return Trajectory(t, q0 + amp * sin, amp * w * np.cos(arg), -amp * w**2 * sin, name)


def from_samples(t, q, qd=None, qdd=None, *, name="") -> Trajectory:
    """Trajectory from sampled q (N, n) at t (N,) [s], possibly non-uniform.

    A missing qd comes from np.gradient(q, t, edge_order=2), a missing qdd likewise from qd
    (given or computed); differentiating needs N >= 3.
    """
    t = _times("t", t)
    q = _matrix("q", q, n_rows=t.size, t=t)
    if (qd is None or qdd is None) and t.size < 3:
        raise TrajectoryError(f"t has {t.size} samples; differentiating needs at least 3 (edge_order=2)")
    if qd is None:
        qd = np.gradient(q, t, axis=0, edge_order=2)
    else:
        qd = _matrix("qd", qd, n_rows=t.size, n_cols=q.shape[1], t=t)
    if qdd is None:
        qdd = np.gradient(qd, t, axis=0, edge_order=2)
    return Trajectory(t, q, qd, qdd, name)


def _labels(name, x, n) -> list | None:
    if x is None:
        return None
    labels = list(x) if not isinstance(x, str) and np.iterable(x) else None
    if labels is None or len(labels) != n or not all(isinstance(s, str) for s in labels):
        raise TrajectoryError(f"{name} must be a sequence of {n} strings, got {x!r}")
    return labels


# limit key -> (quantity, unit suffix after the joint's unit) for TrajectoryError's facts
_QUANTITY = {"lower": ("position", ""), "upper": ("position", ""), "v_max": ("velocity", "/s"),
             "a_max": ("acceleration", "/s^2")}


def check_limits(traj, *, lower=None, upper=None, v_max=None, a_max=None, joint_names=None,
                 joint_units=None) -> None:
    """Raise TrajectoryError at the first (earliest) sample leaving a limit; else return None.

    lower, upper [rad or m], v_max [../s], a_max [../s^2]: each (n,) or None (not checked);
    v_max, a_max > 0; an infinite entry means that joint has no such limit. joint_names: n strings used in messages (else "joint k", 1-based).
    joint_units: n strings for messages, e.g. "rad" or "m" (default "rad" for all).
    A slack of 1e-9 * max(|limit|, 1) avoids false alarms at exact limits.
    """
    if not isinstance(traj, Trajectory):
        raise TrajectoryError(f"traj must be a Trajectory, got {type(traj).__name__}")
    n = traj.n_joints
    names = _labels("joint_names", joint_names, n)
    units = _labels("joint_units", joint_units, n) or ["rad"] * n
    specs = (("lower", lower, traj.q, "position {v} {u} is below the lower limit {lim} {u}"),
             ("upper", upper, traj.q, "position {v} {u} exceeds the upper limit {lim} {u}"),
             ("v_max", v_max, traj.qd, "velocity {v} {u}/s exceeds the limit {pm}{lim} {u}/s"),
             ("a_max", a_max, traj.qdd, "acceleration {v} {u}/s^2 exceeds the limit {pm}{lim} {u}/s^2"))
    checks = {}    # key -> (values (N, n), limit (n,), violated (N, n), message template)
    for key, lim, vals, msg in specs:
        if lim is not None:
            lim = _vector(key, lim, n, bound="> 0" if key in ("v_max", "a_max") else None,
                          infinite_ok=True)
            with np.errstate(invalid="ignore"):
                slack = _SLACK * np.maximum(np.abs(lim), 1.0)
            x = vals if key in ("lower", "upper") else np.abs(vals)
            checks[key] = (vals, lim, x < lim - slack if key == "lower" else x > lim + slack, msg)
    if "lower" in checks and "upper" in checks:
        lo, up = checks["lower"][1], checks["upper"][1]
        if (lo > up).any():
            k = int(np.argmax(lo > up))
            raise TrajectoryError(f"lower limit {lo[k]:.6g} exceeds upper limit {up[k]:.6g} at joint {k + 1}",
                                  joint=names[k] if names else None, quantity="position",
                                  value=float(lo[k]), limit=float(up[k]), unit=units[k])
    keys, checks = list(checks), list(checks.values())
    # (first violating sample, check index): the earliest sample wins; ties go to the check order
    hits = [(int(np.argmax(c[2].any(axis=1))), k) for k, c in enumerate(checks) if c[2].any()]
    if not hits:
        return
    i, c = min(hits)
    vals, lim, bad, template = checks[c]
    j = int(np.argmax(bad[i]))
    who = f"joint '{names[j]}'" if names else f"joint {j + 1}"
    what = template.format(v=f"{vals[i, j]:.6g}", lim=f"{lim[j]:.6g}", u=units[j],
                           pm="±" if vals[i, j] < 0 else "")
    quantity, suffix = _QUANTITY[keys[c]]
    limit = float(lim[j]) if quantity == "position" else float(np.copysign(lim[j], vals[i, j]))
    raise TrajectoryError(f"{who}: {what} at t = {traj.t[i]:.6g} s",
                          joint=names[j] if names else None, quantity=quantity,
                          value=float(vals[i, j]), limit=limit, unit=units[j] + suffix,
                          time=float(traj.t[i]))


def concatenate(trajs) -> Trajectory:
    """Join segments end to start into one Trajectory.

    Each segment is shifted in time to start where the previous one ended, and its first
    (junction) sample is dropped. Positions and velocities must match at each junction
    (relative/absolute tolerance 1e-9); accelerations may jump. Names are joined with " + ".
    """
    try:
        segs = list(trajs)
    except TypeError:
        raise TrajectoryError(f"trajs must be a sequence of Trajectory, got {type(trajs).__name__}") from None
    if not segs:
        raise TrajectoryError("trajs is empty: concatenate needs at least one Trajectory")
    for k, s in enumerate(segs):
        if not isinstance(s, Trajectory):
            raise TrajectoryError(f"trajs[{k}] must be a Trajectory, got {type(s).__name__}")
        if s.n_joints != segs[0].n_joints:
            raise TrajectoryError(f"trajs[{k}] has {s.n_joints} joints but trajs[0] has {segs[0].n_joints}")
    ts, end = [segs[0].t], segs[0].t[-1]
    for k in range(1, len(segs)):
        prev, cur = segs[k - 1], segs[k]
        for kind, a, b in (("position", prev.q[-1], cur.q[0]), ("velocity", prev.qd[-1], cur.qd[0])):
            gap = ~np.isclose(b, a, rtol=_SLACK, atol=_SLACK)
            if gap.any():
                j = int(np.argmax(gap))
                raise TrajectoryError(f"trajs[{k}] starts at {kind} {b[j]:.6g} but trajs[{k - 1}] ends at "
                                      f"{a[j]:.6g} (joint {j + 1}): segments must join continuously")
        ts.append(cur.t[1:] - cur.t[0] + end)
        end = end + cur.duration
    q, qd, qdd = (np.concatenate([getattr(segs[0], f)] + [getattr(s, f)[1:] for s in segs[1:]])
                  for f in ("q", "qd", "qdd"))
    name = " + ".join(s.name for s in segs if s.name)
    return Trajectory(np.concatenate(ts), q, qd, qdd, name)
