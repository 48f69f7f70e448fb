"""Tests of engine.trajectory: generators, derivatives, limits, concatenation and bad input.

Units: rad, rad/s, rad/s^2, s. Expected values come from closed-form formulas written out here,
not from the code under test.
"""
import re

import numpy as np
import pytest

from mbmap.engine.errors import MBMAPError, TrajectoryError
from mbmap.engine.trajectory import (Trajectory, check_limits, concatenate, from_samples, quintic,
                               sample_times, sinusoid, spline, trapezoidal)

RATE = 1000.0                       # Hz; h = 1 ms for every finite-difference check
TRAP = dict(q0=[0.0, 0.0, 0.5], q1=[2.0, 1.0, -0.5], v_max=[1.0, 1.0, 1.0], a_max=[2.0, 2.0, 4.0])
KNOTS = [0.0, 1.0, 2.5, 4.0]
WAYPOINTS = [[0.0, 1.0, -1.0], [1.0, 0.5, 0.0], [0.5, -0.5, 1.0], [0.0, 0.0, 0.0]]


def trap_times(q0, q1, v_max, a_max):
    """Independent synchronised-trapezoid timing: duration T and per-joint switch times ta."""
    D, v, a = np.abs(np.subtract(q1, q0)), np.asarray(v_max), np.asarray(a_max)
    T = max(2 * np.sqrt(Dk / ak) if Dk < vk**2 / ak else Dk / vk + vk / ak for Dk, vk, ak in zip(D, v, a))
    vc = (a * T - np.sqrt(np.maximum(a**2 * T**2 - 4 * a * D, 0.0))) / 2   # textbook root
    return T, vc, vc / a


def time_in(msg):
    return float(re.search(r"at t = ([-+0-9.e]+) s", msg).group(1))


def first_sample_after(t_star, dt):
    """Time of the first grid sample k*dt strictly after t_star (t_star chosen off the grid)."""
    return np.ceil(t_star / dt) * dt


# ---------------------------------------------------------------- container and sampling
def test_trajectory_is_readonly_float64_copy():
    t = np.array([0, 1, 2])
    q = np.asfortranarray(np.arange(6, dtype=np.float32).reshape(3, 2))
    tr = Trajectory(t, q, np.zeros((3, 2)), np.zeros((3, 2)), name="x")
    assert tr.n_samples == 3 and tr.n_joints == 2 and tr.duration == 2.0
    for arr in (tr.t, tr.q, tr.qd, tr.qdd):
        assert arr.dtype == np.float64 and arr.flags.c_contiguous and not arr.flags.writeable
    with pytest.raises(ValueError):
        tr.q[0, 0] = 5.0
    q[0, 0] = 99.0
    assert tr.q[0, 0] == 0.0                      # exact: stored as a copy, not a view


def test_slice_keeps_times():
    tr = quintic([0.0], [1.0], 1.0, n_samples=11)
    part = tr.slice(2, 5)
    assert part.n_samples == 3
    np.testing.assert_allclose(part.t, [0.2, 0.3, 0.4], atol=1e-15)   # times kept, ulp tolerance
    np.testing.assert_array_equal(part.q, tr.q[2:5])
    assert tr.slice(-2, 11).n_samples == 2


def test_sample_times():
    t = sample_times(1.0, rate=100)
    assert t.size == 101 and t[0] == 0.0 and t[-1] == 1.0
    np.testing.assert_allclose(np.diff(t), 0.01, rtol=1e-12)        # uniform step 1/rate
    t = sample_times(0.255, rate=100)            # 25.5 steps -> 26 steps of 0.255/26 s
    assert t.size == 27 and t[-1] == 0.255 and np.diff(t).max() <= 0.01
    t = sample_times(0.3, rate=10)               # 0.3 * 10 = 3.0000000000000004 -> still 3 steps
    assert t.size == 4
    assert sample_times(2.0, n_samples=5).tolist() == [0.0, 0.5, 1.0, 1.5, 2.0]


# ---------------------------------------------------------------- boundary conditions
def test_quintic_boundaries_and_peak():
    q0, q1, T = np.array([0.0, 1.0, -0.5]), np.array([1.0, -1.0, 0.5]), 2.0
    tr = quintic(q0, q1, T, n_samples=2001, name="q")
    np.testing.assert_allclose(tr.q[[0, -1]], [q0, q1], atol=1e-12)          # end positions
    np.testing.assert_allclose(tr.qd[[0, -1]], 0.0, atol=1e-12)              # rest to rest
    np.testing.assert_allclose(tr.qdd[[0, -1]], 0.0, atol=1e-12)
    np.testing.assert_allclose(tr.q[1000], (q0 + q1) / 2, atol=1e-12)        # symmetric midpoint
    np.testing.assert_allclose(tr.qd[1000], 15 / 8 * (q1 - q0) / T, rtol=1e-12)  # peak 15 d / (8 T)


def test_trapezoid_long_move_reaches_but_never_exceeds_limits():
    tr = trapezoidal(**TRAP, rate=RATE)
    T, vc, ta = trap_times(**TRAP)
    assert tr.duration == pytest.approx(2.5, rel=1e-12)                       # D/v + v/a of joint 1
    np.testing.assert_allclose(tr.q[[0, -1]], [TRAP["q0"], TRAP["q1"]], atol=1e-12)
    np.testing.assert_allclose(tr.qd[[0, -1]], 0.0, atol=1e-12)              # zero end velocities
    peak_v, peak_a = np.abs(tr.qd).max(axis=0), np.abs(tr.qdd).max(axis=0)
    assert peak_v[0] == pytest.approx(1.0, rel=1e-12)                         # slowest joint hits v_max
    assert peak_a[0] == pytest.approx(2.0, rel=1e-12)                         # ... and a_max
    assert np.all(peak_v <= np.array(TRAP["v_max"]) * (1 + 1e-12))            # nobody exceeds
    assert np.all(peak_a <= np.array(TRAP["a_max"]) * (1 + 1e-12))
    np.testing.assert_allclose(peak_v, vc, rtol=1e-12)                        # cruise speeds


def test_trapezoid_triangular():
    q0, q1, v, a = [0.0], [0.5], 2.0, 2.0             # D = 0.5 < v^2/a = 2: never reaches v_max
    tr = trapezoidal(q0, q1, v, a, n_samples=1001)    # odd count: the peak t = T/2 is sampled
    T = 2 * np.sqrt(0.5 / a)
    assert tr.duration == pytest.approx(T, rel=1e-12)                         # 2 sqrt(D/a)
    assert np.abs(tr.qd).max() == pytest.approx(np.sqrt(a * 0.5), rel=1e-12)  # sqrt(a D) < v_max
    assert np.abs(tr.qdd).max() == pytest.approx(a, rel=1e-12)
    np.testing.assert_allclose([tr.q[-1, 0], tr.qd[-1, 0]], [0.5, 0.0], atol=1e-12)


def test_trapezoid_synchronises_all_joints():
    q0, q1 = [0.0, 1.0, 0.3, 2.0], [3.0, 0.8, -1.0, 2.0]    # the last joint does not move
    v, a = [2.0, 0.5, 3.0, 1.0], [1.0, 5.0, 0.5, 1.0]
    tr = trapezoidal(q0, q1, v, a, rate=RATE)
    T, _, _ = trap_times(q0, q1, v, a)
    assert tr.duration == pytest.approx(T, rel=1e-12)
    np.testing.assert_allclose(tr.q[-1], q1, atol=1e-12)                      # all end together
    np.testing.assert_allclose(tr.qd[-1], 0.0, atol=1e-12)
    late = tr.t >= 0.95 * T
    assert np.all(np.abs(tr.qd[late][:-1, :3]) > 0)                          # none arrives early
    np.testing.assert_array_equal(tr.q[:, 3], 2.0)                            # still joint stays put
    assert np.all(np.abs(tr.qd) <= np.array(v) * (1 + 1e-12))
    assert np.all(np.abs(tr.qdd) <= np.array(a) * (1 + 1e-12))


# ---------------------------------------------------------------- derivatives
def _generators():
    T, _, ta = trap_times(**TRAP)
    yield pytest.param(quintic([0.0, 1.0, -0.5], [1.0, -1.0, 0.5], 2.0, rate=RATE), [], id="quintic")
    yield pytest.param(trapezoidal(**TRAP, rate=RATE), list(ta) + list(T - ta), id="trapezoidal")
    yield pytest.param(spline(KNOTS, WAYPOINTS, rate=RATE), KNOTS, id="spline")
    yield pytest.param(sinusoid([0.1, -0.2], [0.5, 0.3], [1.0, 2.5], 2.0, phase=[0.0, 1.0], rate=RATE),
                       [], id="sinusoid")


@pytest.mark.parametrize("tr, kinks", list(_generators()))
def test_derivatives_match_central_differences(tr, kinks):
    h = tr.t[1] - tr.t[0]
    qd_fd = (tr.q[2:] - tr.q[:-2]) / (2 * h)
    qdd_fd = (tr.q[2:] - 2 * tr.q[1:-1] + tr.q[:-2]) / h**2
    tm = tr.t[1:-1]
    far = np.all(np.abs(tm[:, None] - np.array(kinks)[None, :]) > 1.5 * h, axis=1) if kinks else tm == tm
    # central differences are O(h^2) (a sine's relative error is (w h)^2 / 6 = 4e-5 at 2.5 Hz):
    # within 1e-4 of each joint's peak at h = 1 ms, skipping samples within 1.5 h of the
    # acceleration jumps of the trapezoid and the jerk jumps of the spline at its knots
    assert np.all(np.abs(tr.qd[1:-1] - qd_fd)[far].max(axis=0) <= 1e-4 * np.abs(tr.qd).max(axis=0))
    assert np.all(np.abs(tr.qdd[1:-1] - qdd_fd)[far].max(axis=0) <= 1e-4 * np.abs(tr.qdd).max(axis=0))


def test_spline_through_waypoints_clamped():
    times = np.array(KNOTS) + 0.5
    tr = spline(times, WAYPOINTS, n_samples=401)          # step 0.01 s: knots are samples
    assert tr.t[0] == 0.5 and tr.t[-1] == 4.5
    np.testing.assert_allclose(tr.q[[0, 100, 250, 400]], WAYPOINTS, atol=1e-12)   # interpolates
    np.testing.assert_allclose(tr.qd[[0, -1]], 0.0, atol=1e-12)                    # clamped ends


def test_sinusoid_values():
    tr = sinusoid([0.1, -0.2], [0.5, 0.3], 2.0, 1.0, phase=[0.0, np.pi / 2], n_samples=9)
    t = np.linspace(0, 1, 9)[:, None]
    w = 2 * np.pi * 2.0
    np.testing.assert_allclose(tr.q, [0.1, -0.2] + np.array([0.5, 0.3]) * np.sin(w * t + [0, np.pi / 2]),
                               atol=1e-14)                                 # closed form
    np.testing.assert_allclose(tr.qd[0], [0.5 * w, 0.0], atol=1e-14)       # A w cos(phase)


def test_from_samples_differentiates_nonuniform_sine():
    rng = np.random.default_rng(1)
    u = np.linspace(0.0, 2.0, 2001)
    t = u + np.r_[0.0, rng.uniform(-0.3e-3, 0.3e-3, u.size - 2), 0.0]     # jittered 1 ms grid
    w = 2 * np.pi * 1.5
    tr = from_samples(t, np.sin(w * t)[:, None], name="meas")
    err_v = np.abs(tr.qd[:, 0] - w * np.cos(w * t))
    err_a = np.abs(tr.qdd[:, 0] + w**2 * np.sin(w * t))
    assert err_v.max() <= 1e-4 * w                 # second-order gradient: 1e-4 of the peak qd
    assert err_a[2:-2].max() <= 1e-3 * w**2        # interior qdd: 1e-3 of the peak qdd
    assert err_a.max() <= 2e-2 * w**2              # one-sided ends of the twice-differentiated q
    given = from_samples(t, tr.q, qd=np.zeros_like(tr.q))
    np.testing.assert_array_equal(given.qd, 0.0)   # a given qd is kept ...
    np.testing.assert_array_equal(given.qdd, 0.0)  # ... and differentiated for qdd


# ---------------------------------------------------------------- limits
def test_check_limits_names_joint_and_first_time():
    q0, q1, v, a = [0.0, 0.0], [2.0, 1.0], 1.0, 2.0
    tr = trapezoidal(q0, q1, v, a, rate=RATE)
    names = ["shoulder", "elbow"]
    # elbow accelerates at a = 2 from rest: |qd| = a t passes 0.3007 at t* = 0.3007 / a
    with pytest.raises(TrajectoryError) as exc:
        check_limits(tr, upper=[1.0004, 5.0], v_max=[5.0, 0.3007], joint_names=names)
    msg = str(exc.value)
    assert "joint 'elbow'" in msg and "velocity" in msg and "0.3007 rad/s" in msg
    assert time_in(msg) == pytest.approx(first_sample_after(0.3007 / a, 1 / RATE), abs=1e-9)
    # shoulder (ta = v/a = 0.5 s) cruises with q = v (t - ta/2): passes 1.0004 at t* = 1.0004 + 0.25
    with pytest.raises(TrajectoryError) as exc:
        check_limits(tr, upper=[1.0004, 5.0], joint_names=names)
    msg = str(exc.value)
    assert "joint 'shoulder'" in msg and "exceeds the upper limit 1.0004 rad" in msg
    assert time_in(msg) == pytest.approx(first_sample_after(1.2504, 1 / RATE), abs=1e-9)


def test_check_limits_sinusoid_position_acceleration_and_units():
    tr = sinusoid([0.0, 0.0], [0.1, 0.5], 1.0, 1.0, rate=RATE)
    with pytest.raises(TrajectoryError) as exc:     # 0.5 sin(2 pi t) > 0.4 from asin(0.8) / 2 pi
        check_limits(tr, lower=[-1.0, -1.0], upper=[1.0, 0.4])
    assert str(exc.value).startswith("joint 2: position")
    assert time_in(str(exc.value)) == pytest.approx(first_sample_after(np.arcsin(0.8) / (2 * np.pi), 1e-3),
                                                    abs=1e-9)
    with pytest.raises(TrajectoryError) as exc:     # qdd = -0.1 (2 pi)^2 sin(2 pi t) < -3.5 after t*
        check_limits(tr, a_max=[3.5, 100.0], joint_units=["m", "rad"])
    t_star = np.arcsin(3.5 / (0.1 * (2 * np.pi) ** 2)) / (2 * np.pi)
    assert "joint 1: acceleration -" in str(exc.value) and "±3.5 m/s^2" in str(exc.value)
    assert time_in(str(exc.value)) == pytest.approx(first_sample_after(t_star, 1e-3), abs=1e-9)
    with pytest.raises(TrajectoryError, match="below the lower limit -0.45 rad"):
        check_limits(tr, lower=[-0.2, -0.45])


def test_check_limits_passes_at_exact_limits():
    tr = trapezoidal([0.0, 0.0], [2.0, -1.0], 1.0, 2.0, rate=RATE)
    assert check_limits(tr, lower=[0.0, -1.0], upper=[2.0, 0.0], v_max=[1.0, 1.0], a_max=[2.0, 2.0]) is None
    assert check_limits(tr) is None


# ---------------------------------------------------------------- concatenation
def test_concatenate_shifts_times_and_drops_junction():
    a = quintic([0.0, 1.0], [1.0, 0.0], 1.0, n_samples=11, name="a")
    b = trapezoidal([1.0, 0.0], [0.0, 0.5], 1.0, 2.0, n_samples=21, name="b")
    b = Trajectory(b.t + 7.0, b.q, b.qd, b.qdd, b.name)         # b starts at t = 7 s
    c = concatenate([a, b])
    assert c.n_samples == 11 + 21 - 1 and c.name == "a + b"
    np.testing.assert_allclose(c.t[10:], 1.0 + (b.t - 7.0), atol=1e-14)  # b starts where a ended
    np.testing.assert_array_equal(c.q[11:], b.q[1:])
    np.testing.assert_array_equal(c.qdd[10], a.qdd[-1])         # junction sample taken from a
    assert concatenate([a]).n_samples == 11


# ---------------------------------------------------------------- bad input
_Z = np.zeros((3, 2))
_TR = quintic([0.0, 0.0], [1.0, 1.0], 1.0, n_samples=5)
BAD = [
    (lambda: Trajectory(np.zeros((3, 1)), _Z, _Z, _Z), ["t", "shaped"]),
    (lambda: Trajectory([0, 1, 1], _Z, _Z, _Z), ["t must be strictly increasing", "t[2]"]),
    (lambda: Trajectory([0, 1, 2], _Z, np.zeros((3, 3)), _Z), ["qd", "shaped (3, 2)"]),
    (lambda: Trajectory([0, 1, 2], [[0, 0], [0, 0], [0, np.nan]], _Z, _Z),
     ["q must be finite", "sample 2", "t = 2 s", "joint 2"]),
    (lambda: Trajectory([0, 1, 2], [["a", "b"]] * 3, _Z, _Z), ["q must be numeric"]),
    (lambda: sample_times(0.0, rate=10), ["duration", "> 0"]),
    (lambda: sample_times(1.0, rate=10, n_samples=5), ["exactly one", "not both"]),
    (lambda: sample_times(1.0), ["exactly one", "neither"]),
    (lambda: sample_times(1.0, n_samples=1), ["n_samples", ">= 2"]),
    (lambda: sample_times(1.0, n_samples=2.5), ["n_samples", "integer"]),
    (lambda: sample_times(1.0, rate=-5), ["rate", "> 0"]),
    (lambda: quintic([0, 0], [1, 1, 1], 1.0, rate=10), ["q1", "(2,)"]),
    (lambda: quintic([0, np.inf], [1, 1], 1.0, rate=10), ["q0", "finite", "joint 2"]),
    (lambda: quintic([0, 0], [1, 1], np.nan, rate=10), ["duration", "finite"]),
    (lambda: trapezoidal([0, 0], [1, 1], [1, 0], 1, rate=10), ["v_max", "> 0", "joint 2"]),
    (lambda: trapezoidal([0, 0], [1, 1], 1, -2, rate=10), ["a_max", "> 0"]),
    (lambda: trapezoidal([0, 0], [1, 1], [1, 1, 1], 1, rate=10), ["v_max", "(2,)"]),
    (lambda: trapezoidal([1, 1], [1, 1], 1, 1, rate=10), ["q1 equals q0"]),
    (lambda: spline([0.0], [[0, 0]], rate=10), ["times", "at least 2"]),
    (lambda: spline([0, 1, 2], [[0, 0], [1, 1]], rate=10), ["waypoints", "shaped (3,"]),
    (lambda: spline([0, 2, 1], [[0, 0]] * 3, rate=10), ["times must be strictly increasing", "times[2]"]),
    (lambda: spline([0, 1], [[0, np.nan], [0, 0]], rate=10), ["waypoints", "waypoint 0", "joint 2"]),
    (lambda: sinusoid([0, 0], 1, [1, -1], 1.0, rate=10), ["frequency", ">= 0", "joint 2"]),
    (lambda: sinusoid([0, 0], [1, 1, 1], 1, 1.0, rate=10), ["amplitude", "(2,)"]),
    (lambda: from_samples([0, 1], [[0], [1]]), ["at least 3"]),
    (lambda: from_samples([0, 1, 2], [[0], [1]]), ["q", "shaped (3,"]),
    (lambda: check_limits(_TR, v_max=[1, 0]), ["v_max", "> 0", "joint 2"]),
    (lambda: check_limits(_TR, lower=[0, 2], upper=[1, 1]), ["lower limit", "joint 2"]),
    (lambda: check_limits(_TR, lower=[0, 0, 0]), ["lower", "(2,)"]),
    (lambda: check_limits(_TR, upper=[1, 1], joint_names=["a"]), ["joint_names", "2 strings"]),
    (lambda: check_limits("nope", upper=[1, 1]), ["traj", "Trajectory"]),
    (lambda: concatenate([]), ["empty"]),
    (lambda: concatenate([_TR, quintic([0], [1], 1.0, n_samples=5)]), ["trajs[1]", "joints"]),
    (lambda: concatenate([_TR, _TR]), ["trajs[1]", "position", "joint 1", "continuously"]),
    (lambda: _TR.slice(3, 3), ["slice", "empty"]),
]


@pytest.mark.parametrize("call, words", BAD, ids=[f"bad{k}" for k in range(len(BAD))])
def test_bad_input_raises_trajectory_error(call, words):
    with pytest.raises(TrajectoryError) as exc:
        call()
    assert isinstance(exc.value, MBMAPError)
    for word in words:
        assert word in str(exc.value), (word, str(exc.value))
