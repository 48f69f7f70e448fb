"""Sizing figures and payload capacity, against hand-computed values."""
from dataclasses import replace

import numpy as np
import pytest

from mbmap.engine.dynamics import inverse_dynamics
from mbmap.engine.errors import MBMAPError
from mbmap.engine.model import Payload
from mbmap.engine.sizing import SizingAccumulator, payload_capacity, sizing_figures
from mbmap.module_library import ModuleSpec, RobotSpec


def _sine_result(n=100001):
    t = np.linspace(0, 1, n)
    effort = np.column_stack([3 * np.sin(2 * np.pi * t), np.ones_like(t)])
    qd = np.column_stack([np.sin(2 * np.pi * t), -2 * np.ones_like(t)])
    pin = np.zeros((n, 1, 2))
    pin[:, 0, 0], pin[:, 0, 1] = 3 * t, 4 * t           # |F| = 5 t, peak 5 at t = 1
    return {"time": t, "effort": effort, "qd": qd, "pin_force": pin,
            "interface_force": np.zeros((n, 2, 3)), "interface_moment": np.ones((n, 2, 3))}


def test_sizing_figures_of_a_sine():
    f = sizing_figures(_sine_result(), effort_limits=[2.5, 5.0], speed_limits=[2.0, 1.0])
    assert np.allclose(f["peak_effort"], [3, 1]) and abs(f["peak_effort_time"][0] - 0.25) < 1e-4
    assert np.allclose(f["rms_effort"], [3 / np.sqrt(2), 1], rtol=1e-4)
    assert np.allclose(f["energy_net"], [1.5, -2.0], rtol=1e-6)        # ∫ 3 sin² = 1.5
    assert np.allclose(f["energy_drawn"], [1.5, 0.0], atol=1e-9)
    assert [(x["joint"], x["kind"]) for x in f["flags"]] == [(0, "effort"), (1, "speed")]
    assert f["peak_pin_force"][0] == pytest.approx(5.0) and f["peak_pin_force_time"][0] == 1.0
    assert np.allclose(f["peak_interface_moment"], np.sqrt(3))
    assert "peak_joint_force" not in f


def test_joint_forces_of_a_linkage():
    """With joint reactions, every joint's peak force — linkage pins included — is reported."""
    from mbmap.engine.evaluate import evaluate
    from mbmap.module_library import RobotSpec
    model = RobotSpec.from_sequence("7").build()
    t = np.linspace(0, 1, 201)
    q = 0.3 * np.sin(2 * np.pi * t)[:, None] * np.ones(2)
    res = evaluate(model, t, q, np.gradient(q, t, axis=0), 0 * q)
    f = sizing_figures(res)
    expected = np.linalg.norm(res["joint_force"], axis=-1).max(axis=0)
    assert np.allclose(f["peak_joint_force"], expected) and f["peak_joint_force"].shape == (4,)


def test_chunked_figures_equal_whole():
    """Figures gathered over uneven chunks equal those of the whole trajectory (1e-12)."""
    r = _sine_result(10001)
    whole = sizing_figures(r)
    acc = SizingAccumulator()
    edges = [0, 7, 1000, 1001, 5555, 10001]
    for a, b in zip(edges[:-1], edges[1:]):
        acc.update(*(r[k][a:b] for k in ("time", "effort", "qd", "pin_force",
                                          "interface_force", "interface_moment")))
    part = acc.figures()
    for key, value in whole.items():
        if key != "flags":
            assert np.allclose(part[key], value, rtol=1e-12, atol=1e-15), key


def test_payload_capacity_of_a_horizontal_arm():
    """An elbow arm held horizontal: the joint carries m g L for a payload at L; with the
    arm's own gravity effort tau0, capacity = (limit − |tau0|) / (g L)."""
    spec = RobotSpec((ModuleSpec("elbow_revolute", {"h_j": 0.0, "L_out": 0.5}),))
    q = np.array([[np.pi / 2]])                 # arm along +x
    tau0 = abs(inverse_dynamics(spec.build(), q, 0 * q, 0 * q)[0, 0])
    unit = replace(spec, payload=Payload(mass=1.0)).build()
    cap = payload_capacity(spec.build(), unit, q, [tau0 + 9.81 * 0.5 * 3.0])
    assert cap["mass"] == pytest.approx(3.0, rel=1e-12) and cap["joint"] == 0
    with pytest.raises(MBMAPError, match="no payload can be held"):
        payload_capacity(spec.build(), unit, q, [tau0 / 2])


def test_trajectory_sizing_equals_the_figures_of_the_full_result():
    """The lean per-candidate path of a sweep gives the figures of the full evaluation, across
    chunk boundaries, with a moving base, a payload and actuator models."""
    from mbmap.engine.base_motion import BaseMotion
    from mbmap.engine.evaluate import evaluate
    from mbmap.engine.model import Actuator
    from mbmap.engine.measures import manipulability, tool_kinematics
    from mbmap.engine.sizing import trajectory_sizing
    from mbmap.module_library.catalog import t3_776
    robot = replace(t3_776(), payload=Payload(mass=2.0, com=(0.0, 0.0, 0.05)),
                    actuators=tuple(Actuator(50.0, 1e-4, 0.01, 0.2) for _ in range(6)))
    model = robot.build()
    t = np.linspace(0.0, 1.0, 701)
    q = 0.3 * np.sin(np.pi * t)[:, None] * np.linspace(1.0, 0.5, 6)
    qd = np.gradient(q, t, axis=0)
    qdd = np.gradient(qd, t, axis=0)
    base = BaseMotion(omega=(0.0, 0.0, 0.2), accel=(0.3, 0.0, 0.0), velocity=(0.1, 0.0, 0.0))
    limits = [40, 60, 40, 5, 5, 2]
    full = sizing_figures(evaluate(model, t, q, qd, qdd, base, chunk=256), effort_limits=limits)
    lean = trajectory_sizing(model, t, q, qd, qdd, base, chunk=128, effort_limits=limits,
                             manipulability=True)
    m = manipulability(tool_kinematics(model, q)["jacobian"])
    assert lean.pop("min_manipulability") == pytest.approx(m.min(), rel=1e-12)
    assert lean.pop("min_manipulability_time") == t[np.argmin(m)]
    assert set(full) == set(lean)
    for key, value in full.items():
        if key == "flags":
            assert value == lean[key]
        else:
            np.testing.assert_allclose(lean[key], value, rtol=1e-12, atol=1e-12, err_msg=key)
