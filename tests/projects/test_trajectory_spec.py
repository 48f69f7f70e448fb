"""TrajectorySpec (kinds, validation, limits) and default_trajectory_spec (inside the limits,
assembles for every closed-chain module, infinite limits)."""
import math

import numpy as np
import pytest

from mbmap.engine import trajectory as tr
from mbmap.engine.errors import TrajectoryError
from mbmap.engine.evaluate import evaluate
from mbmap.module_library.catalog import EXAMPLES
from mbmap.module_library.registry import all_types
from mbmap.module_library.robot import ModuleSpec, RobotSpec
from mbmap.projects.project import TrajectorySpec, default_trajectory_spec
from mbmap.projects.trajectory_spec import default_ranges


@pytest.fixture(scope="module")
def scara():
    return EXAMPLES["scara"]().build()      # 4 joints: revolute, revolute, prismatic, revolute


def test_each_kind_matches_the_engine_generator(scara):
    q0, q1 = [0.1, -0.2, 0.05, 0.0], [0.4, 0.3, 0.2, 1.0]
    cases = [
        (TrajectorySpec("quintic", {"q0": q0, "q1": q1, "duration": 1.0}, rate=200),
         tr.quintic(q0, q1, 1.0, rate=200)),
        (TrajectorySpec("trapezoidal", {"q0": q0, "q1": q1, "v_max": 1.0, "a_max": [2, 2, 1, 4]}, n_samples=300),
         tr.trapezoidal(q0, q1, 1.0, [2, 2, 1, 4], n_samples=300)),
        (TrajectorySpec("spline", {"times": [0, 1, 2], "waypoints": [q0, q1, q0]}, rate=100),
         tr.spline([0, 1, 2], [q0, q1, q0], rate=100)),
        (TrajectorySpec("sinusoid", {"q0": q1, "amplitude": 0.1, "frequency": [1, 2, 0.5, 1],
                                     "duration": 2.0, "phase": 0.3}, rate=50),
         tr.sinusoid(q1, 0.1, [1, 2, 0.5, 1], 2.0, phase=0.3, rate=50)),
    ]
    t = np.linspace(0, 1, 50)
    q = 0.1 + 0.05 * np.sin(np.outer(t, [1, 2, 3, 4]))
    cases.append((TrajectorySpec("samples", {"t": t, "q": q}), tr.from_samples(t, q)))
    for spec, ref in cases:
        got = spec.generate(scara, "x")
        for key in ("t", "q", "qd", "qdd"):
            assert np.array_equal(getattr(got, key), getattr(ref, key)), (spec.kind, key)
        assert got.name == "x"


def test_limits_checked_with_joint_name_and_time(scara):
    spec = TrajectorySpec("quintic", {"q0": [0, 0, 0.0, 0], "q1": [0, 0, 0.5, 0], "duration": 1.0}, rate=100)
    with pytest.raises(TrajectoryError, match=r"joint '5_prismatic/slide': position 0\.30\d* m exceeds the "
                                              r"upper limit 0\.3 m at t = 0\.\d+ s"):
        spec.generate(scara)


def test_joint_count_must_match(scara):
    spec = TrajectorySpec("quintic", {"q0": [0, 0], "q1": [1, 1], "duration": 1.0}, rate=100)
    with pytest.raises(TrajectoryError, match="moves 2 joint.*robot has 4 active joint"):
        spec.generate(scara)


@pytest.mark.parametrize("kwargs, match", [
    (dict(kind="cubic"), "unknown trajectory kind 'cubic'"),
    (dict(kind="quintic", params={"q0": [0], "q1": [1]}, rate=10), "missing parameter.*duration"),
    (dict(kind="quintic", params={"q0": [0], "q1": [1], "duration": 1, "speed": 2}, rate=10),
     "unknown parameter.*speed"),
    (dict(kind="quintic", params={"q0": [0], "q1": [1], "duration": 1}), "exactly one of rate"),
    (dict(kind="quintic", params={"q0": [0], "q1": [1], "duration": 1}, rate=10, n_samples=5), "not both"),
    (dict(kind="quintic", params={"q0": [0], "q1": [1], "duration": 1}, rate=-5), "rate must be a number > 0"),
    (dict(kind="quintic", params={"q0": [0], "q1": [1], "duration": 1}, n_samples=1), "n_samples must be"),
    (dict(kind="quintic", params={"q0": [0], "q1": [float("nan")], "duration": 1}, rate=10), "finite"),
    (dict(kind="quintic", params={"q0": [0], "q1": [1], "duration": [1, 2]}, rate=10), "one number"),
    (dict(kind="quintic", params={"q0": "abc", "q1": [1], "duration": 1}, rate=10), "list of numbers"),
    (dict(kind="samples", params={"t": [0, 1, 2], "q": [[0], [1], [2]]}, rate=10), "do not apply"),
    (dict(kind="samples", params={"t": [0, 1, 2], "q": [[0], [1, 2], [2]]}), "array of numbers"),
])
def test_bad_specs(kwargs, match):
    with pytest.raises(TrajectoryError, match=match):
        TrajectorySpec(**kwargs)


def test_equality_hash_and_json_form():
    a = TrajectorySpec("quintic", {"q0": np.array([0.0, -0.0]), "q1": (1, 2), "duration": 1}, rate=100)
    b = TrajectorySpec("quintic", {"q0": [0.0, 0.0], "q1": [1.0, 2.0], "duration": 1.0}, rate=100.0)
    assert a == b and hash(a) == hash(b)
    assert a.to_json() == {"kind": "quintic", "params": {"q0": [0.0, 0.0], "q1": [1.0, 2.0], "duration": 1.0},
                           "rate": 100.0}
    assert a != TrajectorySpec("quintic", b.params, n_samples=101)
    s = TrajectorySpec("samples", {"t": [0.0, 1.0, 2.0], "q": [[0.0], [1.0], [4.0]]})
    assert s.to_json() == {"kind": "samples"} and s.params["q"].shape == (3, 1)
    assert not s.params["q"].flags.writeable
    c = s.canonical()["params"]["q"]
    assert c["shape"] == [3, 1] and len(c["sha256"]) == 64


def _robots():
    """One robot per module type with joints, every example, and some closed-chain chains."""
    out = {f"module {c.number} {c.name}": RobotSpec((ModuleSpec(c.name),))
           for c in all_types().values() if c.dof > 0}
    out.update({name: f() for name, f in EXAMPLES.items()})
    for seq in ("2 6 5", "6 7 8", "1 8 4"):
        out[seq] = RobotSpec.from_sequence(seq)
    return out


@pytest.mark.parametrize("name, robot", list(_robots().items()))
def test_default_trajectory_stays_inside_limits_and_assembles(name, robot):
    model = robot.build()
    spec = default_trajectory_spec(model)
    assert spec.kind == "sinusoid" and spec.rate == 500.0 and spec.params["duration"] == 2.0
    traj = spec.generate(model)                     # check_limits inside
    assert traj.n_samples == 1001
    lo, up = model.coord_lower[:model.n_active], model.coord_upper[:model.n_active]
    frac = (traj.q - lo) / (up - lo)
    assert np.allclose(frac.min(axis=0), 0.3) and np.allclose(frac.max(axis=0), 0.7)
    assert np.allclose(traj.qd[[0, -1]], 0.0, atol=1e-12)   # starts and ends at rest
    step = slice(None, None, 20)
    res = evaluate(model, traj.t[step], traj.q[step], traj.qd[step], traj.qdd[step])
    assert np.all(res["closure_residual"] < 1e-9)


def test_default_with_infinite_limits():
    """Unlimited joints get ±0.5 rad / ±0.1 m ranges (a span of 1 rad / 0.2 m)."""
    class M:                           # the attributes default_ranges/joint_units use
        n_active = 4
        coord_lower = np.array([-np.inf, -np.inf, 0.2, -np.inf])
        coord_upper = np.array([np.inf, np.inf, np.inf, 1.0])
        kind = np.array([1, 2, 1, 1])
        coord_body = np.array([0, 1, 2, 3])
    lo, up = default_ranges(M)
    assert np.allclose(lo, [-0.5, -0.1, 0.2, 0.0]) and np.allclose(up, [0.5, 0.1, 1.2, 1.0])
    spec = default_trajectory_spec(M)
    assert np.allclose(spec.params["amplitude"], 0.2 * (up - lo))
    assert spec.params["phase"] == pytest.approx(-math.pi / 2)


def test_no_active_joint():
    model = RobotSpec.from_sequence("0").build()
    with pytest.raises(TrajectoryError, match="no active joint"):
        default_trajectory_spec(model)
