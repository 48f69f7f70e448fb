"""Closed-chain modules: the five-bar reference, closed-form parallelogram linkages, forward
dynamics consistency, assembly failures and singular poses."""
import json

import numpy as np
import pytest

from mbmap.engine.actuator_space import forward_acceleration
from mbmap.engine.errors import AssemblyError, ConditioningWarning, SingularityError
from mbmap.engine.evaluate import evaluate
from mbmap.module_library import ModuleSpec, RobotSpec, lookup

from . import planar_closed_form as pcf
from .robots import base_motion, payload, robot, smooth_motion


def _body(prefix, mp):
    I = mp["I_diag"]
    return {f"{prefix}_mass": mp["m"], f"{prefix}_com_x": mp["com_local"][0],
            f"{prefix}_com_y": 0.0, f"{prefix}_com_z": 0.0,
            f"{prefix}_ixx": I[0], f"{prefix}_iyy": I[2], f"{prefix}_izz": I[1],
            f"{prefix}_ixy": 0.0, f"{prefix}_ixz": 0.0, f"{prefix}_iyz": 0.0}


@pytest.fixture(scope="module")
def fivebar(reference_dir):
    ref = json.loads((reference_dir / "fivebar_reference.json").read_text())
    g, mp = ref["geometry"], ref["mass_properties"]
    params = {"h": g["A1"][2], "s": g["A2"][0] - g["A1"][0], "l1": g["L_crank1"],
              "l2": g["L_crank2"], "l3": g["L_link3"], "beta3": 0.0, "l4": g["L_link4"],
              "L_out": g["L_link3"], "phi0_1": 0.0, "phi0_2": 0.0, "branch": 1.0,
              "q1_min": -np.pi, "q1_max": np.pi, "q2_min": -np.pi, "q2_max": np.pi,
              **_body("arm", mp["crank1"]), **_body("crank", mp["crank2"]),
              **_body("forearm", mp["link3"]), **_body("rod", mp["link4"])}
    model = RobotSpec((ModuleSpec("five_bar", params),)).build()
    s = ref["samples"]
    res = evaluate(model, s["t"], s["q_active"], s["qd_active"], s["qdd_active"])
    return ref, model, res


def test_fivebar_torques(fivebar):
    ref, _, res = fivebar
    tau = np.array(ref["samples"]["tau_active"])
    assert np.abs(res["effort"] - tau).max() <= 1e-9 * np.abs(tau).max()


def test_fivebar_passive_angles(fivebar):
    ref, _, res = fivebar
    s = ref["samples"]
    assert np.abs(res["q_passive"] - np.array(s["q_passive_relative"])).max() <= 1e-10
    assert np.abs(res["qd_passive"] - np.array(s["qd_passive_relative"])).max() <= 1e-9
    assert np.abs(res["qdd_passive"] - np.array(s["qdd_passive_relative"])).max() <= 1e-8


def test_fivebar_pivots(fivebar):
    ref, model, res = fivebar
    s = ref["samples"]
    B1 = res["body_position"][:, model.body_names.index("1_five_bar/forearm")]
    assert np.abs(B1[:, [0, 2]] - np.array(s["B1_xz"])).max() <= 1e-12


def test_fivebar_pin_force_at_C(fivebar):
    ref, _, res = fivebar
    f = np.array(ref["samples"]["force_link4_on_link3_at_C_xz"])
    assert np.abs(res["pin_force"][:, 0] - f).max() <= 1e-9 * np.abs(f).max()


def test_fivebar_closure_and_passive_pins_carry_no_torque(fivebar):
    _, model, res = fivebar
    assert res["closure_residual"].max() <= 1e-10
    for name in ("1_five_bar/forearm", "1_five_bar/rod"):       # bodies on passive pins
        moment = res["joint_moment"][:, model.body_names.index(name), 2]
        assert np.abs(moment).max() <= 1e-9 * np.abs(res["effort"]).max()


def _parallel_elbow_closed_form(v, q, qd, qdd):
    """Parallelogram four-bar: crank and output link turn together, the coupler translates."""
    n = len(q)
    phi, phid, phidd = q + v["phi0"], qd, qdd
    E = np.array([0.0, v["h_E"]])
    A = E + np.array([v["a_x"], v["a_z"]])
    bodies = []
    for prefix, pivot in (("crank", A), ("output", E)):
        bodies.append({"m": v[f"{prefix}_mass"], "c": (v[f"{prefix}_com_x"], v[f"{prefix}_com_y"]),
                       "Izz": v[f"{prefix}_izz"], "phi": phi, "phid": phid, "phidd": phidd,
                       "dphi": [1.0], **pcf.fixed_pivot(pivot, n, 1)})
    coupler_angle = np.full(n, np.arctan2(-(E - A)[1], (E - A)[0]))
    bodies.append({"m": v["coupler_mass"], "c": (v["coupler_com_x"], v["coupler_com_y"]),
                   "Izz": v["coupler_izz"], "phi": coupler_angle, "phid": 0 * phi,
                   "phidd": 0 * phi, "dphi": [0.0],
                   **pcf.moving_pivot(A, v["r1"], phi, phid, phidd, [1.0])})
    return pcf.efforts(bodies, 1)


def test_parallelogram_four_bar_closed_form():
    v = lookup("parallel_elbow").defaults()
    model = RobotSpec((ModuleSpec("parallel_elbow"),)).build()
    t = np.linspace(0, 1, 101)
    q = 0.6 * np.sin(2 * np.pi * t)
    qd = 0.6 * 2 * np.pi * np.cos(2 * np.pi * t)
    qdd = -0.6 * (2 * np.pi) ** 2 * np.sin(2 * np.pi * t)
    res = evaluate(model, t, q[:, None], qd[:, None], qdd[:, None])
    expected = _parallel_elbow_closed_form(v, q, qd, qdd)
    assert np.abs(res["effort"] - expected).max() <= 1e-9 * np.abs(expected).max()


def test_parallelogram_five_bar_closed_form():
    """The parallelogram arm: forearm angle follows the drive crank, the rod turns with the
    upper arm (absolute-angle actuation of a two-link arm)."""
    v = lookup("five_bar").defaults()
    model = RobotSpec((ModuleSpec("five_bar"),)).build()
    t = np.linspace(0, 1, 101)
    amp, w = np.array([0.5, 0.4]), 2 * np.pi * np.array([1.0, 1.5])
    q = amp * np.sin(w * t[:, None])
    qd = amp * w * np.cos(w * t[:, None])
    qdd = -amp * w ** 2 * np.sin(w * t[:, None])
    res = evaluate(model, t, q, qd, qdd)
    n = len(t)
    A1 = np.array([0.0, v["h"]])
    p1, p2 = q[:, 0] + v["phi0_1"], q[:, 1] + v["phi0_2"]
    d1, d2 = qd[:, 0], qd[:, 1]
    a1, a2 = qdd[:, 0], qdd[:, 1]

    def body(prefix, phi, phid, phidd, dphi, pivot):
        return {"m": v[f"{prefix}_mass"], "c": (v[f"{prefix}_com_x"], v[f"{prefix}_com_y"]),
                "Izz": v[f"{prefix}_izz"], "phi": phi, "phid": phid, "phidd": phidd,
                "dphi": dphi, **pivot}

    bodies = [body("arm", p1, d1, a1, [1, 0], pcf.fixed_pivot(A1, n, 2)),
              body("crank", p2, d2, a2, [0, 1], pcf.fixed_pivot(A1, n, 2)),
              body("forearm", p2 - v["beta3"], d2, a2, [0, 1],
                   pcf.moving_pivot(A1, v["l1"], p1, d1, a1, [1, 0])),
              body("rod", p1, d1, a1, [1, 0], pcf.moving_pivot(A1, v["l2"], p2, d2, a2, [0, 1]))]
    expected = pcf.efforts(bodies, 2)
    assert np.abs(res["effort"] - expected).max() <= 1e-9 * np.abs(expected).max()


@pytest.mark.parametrize("name", ["parallel_elbow", "five_bar", "seven_bar", "spherical_parallel",
                                  "stewart_platform", "four_leg_shoulder", "t3_776"])
def test_forward_dynamics_consistency(name):
    """M⁻¹ (tau − h) from the engine returns the commanded accelerations; 1e-8 relative."""
    rng = np.random.default_rng(7)
    from dataclasses import replace
    model = replace(robot(name), payload=payload(rng)).build()
    t = np.linspace(0, 1, 30)
    q, qd, qdd = smooth_motion(model, t, rng)
    base = base_motion(t, rng)
    res = evaluate(model, t, q, qd, qdd, base)
    back = forward_acceleration(model, q, qd, res["effort"], base)
    assert np.abs(back - qdd).max() <= 1e-8 * np.abs(qdd).max()


def test_links_too_short_to_close():
    spec = RobotSpec((ModuleSpec("base_revolute"), ModuleSpec("five_bar", {"l4": 0.1})))
    model = spec.build()
    t = np.linspace(0, 1, 11)
    q = np.zeros((11, 3))
    with pytest.raises(AssemblyError, match=r"module '2_five_bar'.*cannot close at t = 0 s"):
        evaluate(model, t, q, q, q)


def test_closure_fails_midway_names_the_time():
    """Links that close near home but not further out: the first failing time is named."""
    model = RobotSpec((ModuleSpec("parallel_elbow", {"r2": 0.16, "q_min": -3, "q_max": 3}),)).build()
    t = np.linspace(0, 1, 101)
    q = (2.5 * t)[:, None]
    with pytest.raises(AssemblyError, match=r"module '1_parallel_elbow'.*t = 0\.\d+ s"):
        evaluate(model, t, q, 0 * q, 0 * q)


def test_trajectory_through_singular_pose():
    """The parallelogram's change point: crank aligned with the ground link (q = 90°)."""
    model = RobotSpec((ModuleSpec("parallel_elbow", {"q_min": -3, "q_max": 3}),)).build()
    t = np.linspace(0, 1, 11)
    q = np.radians(np.linspace(70, 110, 11))[:, None]
    with pytest.raises(SingularityError, match=r"module '1_parallel_elbow'.*singular.*t = 0\.5 s"):
        evaluate(model, t, q, np.ones_like(q), 0 * q)


def test_near_singular_pose_warns():
    model = RobotSpec((ModuleSpec("parallel_elbow", {"q_min": -3, "q_max": 3}),)).build()
    t = np.linspace(0, 1, 11)
    q = np.radians(np.linspace(80, 89.9999, 11))[:, None]
    with pytest.warns(ConditioningWarning, match=r"1_parallel_elbow.*t = 1 s"):
        evaluate(model, t, q, 0 * q, 0 * q)


def test_block_inverse_for_loops_solved_one_after_another():
    """The seven-bar's passive Jacobian is block lower-triangular (loop E, then loop H): the
    block inverse equals the full one (1e-12 relative)."""
    from mbmap.engine.planar_closure import closure_kernel
    from mbmap.engine.smallmat import inverse
    model = RobotSpec((ModuleSpec("seven_bar"),)).build()
    kernel = closure_kernel(model.modules[0].structure)
    assert kernel.blocks == [([0, 1], [0, 1]), ([2, 3], [2, 3])]
    q = np.concatenate([np.zeros((5, 2)), model.modules[0].structure.assembly_guess(np.zeros((5, 2)))], axis=1)
    _, jac = kernel.evaluate(q)
    Jp = jac[:, 2:]
    assert np.abs(Jp[0:2, 2:4]).max() == 0
    X, _ = kernel.inverse(Jp)
    Y, _ = inverse(Jp)
    assert np.abs(X - Y).max() <= 1e-12 * np.abs(Y).max()
