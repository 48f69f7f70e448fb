"""The PUMA 560 built from library modules (2 3 3 5) against the independent reference
(Pinocchio / Robotics Toolbox, tests/data/puma560_reference.json, see tests/data/README.md).
Tolerance: 1e-9 relative to the largest reference value of each set."""
import json
from dataclasses import replace

import numpy as np
import pytest

from mbmap.engine.actuator_space import mass_matrix
from mbmap.engine.base_motion import BaseMotion
from mbmap.engine.dynamics import inverse_dynamics
from mbmap.engine.model import Payload
from mbmap.module_library.catalog import puma560_from_dh

REL = 1e-9


@pytest.fixture(scope="module")
def ref(reference_dir):
    return json.loads((reference_dir / "puma560_reference.json").read_text())


@pytest.fixture(scope="module")
def spec(ref):
    links = [dict(a=L["a"], d=L["d"], alpha=L["alpha"], offset=L["offset"], m=L["m"],
                  r=L["r"], I=L["I"], qlim_rad=L["qlim"]) for L in ref["links"]]
    return puma560_from_dh(links)


def rel_err(value, expected):
    expected = np.asarray(expected)
    return np.abs(np.asarray(value) - expected).max() / np.abs(expected).max()


def test_structure_is_2_3_3_5(spec):
    assert [m.type for m in spec.modules] == ["base_revolute", "elbow_revolute",
                                              "elbow_revolute", "wrist"]


@pytest.mark.parametrize("key", ["rigid_gravity", "static_gravity"])
def test_gravity_sets(ref, spec, key):
    s = ref["samples"][key]
    q = np.array(s["q"])
    qd = np.array(s.get("qd", np.zeros_like(q)))
    qdd = np.array(s.get("qdd", np.zeros_like(q)))
    assert rel_err(inverse_dynamics(spec.build(), q, qd, qdd), s["tau"]) < REL


def test_payload(ref, spec):
    s = ref["samples"]["rigid_gravity_payload"]
    p = ref["payload"]
    model = replace(spec, payload=Payload(mass=p["mass"], com=tuple(p["point_in_frame6"]))).build()
    assert rel_err(inverse_dynamics(model, s["q"], s["qd"], s["qdd"]), s["tau"]) < REL


def test_payload_as_tool_wrench_matches_static_payload(ref, spec):
    """A 5 kg point mass held still is the same as its weight applied as a tool wrench."""
    s = ref["samples"]["static_gravity"]
    q = np.array(s["q"])
    model_mass = replace(spec, payload=Payload(mass=5.0, com=(0, 0, 0.1))).build()
    tau_mass = inverse_dynamics(model_mass, q, 0 * q, 0 * q)
    # weight in the tool frame depends on q: compare per sample through the world frame
    from mbmap.engine.evaluate import evaluate
    res = evaluate(spec.build(), np.arange(len(q)) * 1.0, q, 0 * q, 0 * q)
    R_tool = res["tool_rotation"]
    f_tool = np.einsum("nji,j->ni", R_tool, [0, 0, -9.81 * 5.0])   # weight, tool frame
    n_tool = np.cross([0, 0, 0.1], f_tool)                             # about the tool point
    for k in range(0, len(q), 7):
        m = replace(spec, payload=Payload(force=tuple(f_tool[k]), moment=tuple(n_tool[k]))).build()
        tau = inverse_dynamics(m, q[k:k + 1], 0 * q[k:k + 1], 0 * q[k:k + 1])
        assert rel_err(tau, tau_mass[k:k + 1]) < REL


def test_moving_base(ref, spec):
    s = ref["samples"]["base_motion"]
    twist = np.array(s["base_twist"])
    base = BaseMotion(omega=twist[:, 3:], omega_dot=np.array(s["base_acc_pin"])[:, 3:],
                      accel=np.array(s["base_a0_classical"]), velocity=twist[:, :3])
    tau = inverse_dynamics(spec.build(), s["q"], s["qd"], s["qdd"], base)
    assert rel_err(tau, s["tau"]) < REL


def test_moving_base_wrench(ref, spec):
    """The wrench the base applies to the first module equals Pinocchio's free-flyer wrench."""
    from mbmap.engine.evaluate import evaluate
    s = ref["samples"]["base_motion"]
    twist = np.array(s["base_twist"])
    base = BaseMotion(omega=twist[:, 3:], omega_dot=np.array(s["base_acc_pin"])[:, 3:],
                      accel=np.array(s["base_a0_classical"]), velocity=twist[:, :3])
    q = np.array(s["q"])
    res = evaluate(spec.build(), np.arange(len(q)) * 0.01, q, s["qd"], s["qdd"], base)
    wrench = np.concatenate([res["interface_force"][:, 0], res["interface_moment"][:, 0]], axis=1)
    assert rel_err(wrench, s["tau_base_wrench"]) < REL


def test_mass_matrix(ref, spec):
    s = ref["samples"]["mass_matrix"]
    assert rel_err(mass_matrix(spec.build(), s["q"]), s["M"]) < REL


def test_chunking_does_not_change_results(ref, spec):
    s = ref["samples"]["rigid_gravity"]
    model = spec.build()
    whole = inverse_dynamics(model, s["q"], s["qd"], s["qdd"])
    pieces = inverse_dynamics(model, s["q"], s["qd"], s["qdd"], chunk=7)
    assert np.abs(whole - pieces).max() <= 1e-12 * np.abs(whole).max()


def test_actuator_model_against_the_shipped_puma(ref, spec):
    """The PUMA as shipped by the Robotics Toolbox (rotor inertia, gear ratio, viscous and
    asymmetric Coulomb friction on): our actuator model reproduces it; 1e-9 relative."""
    from mbmap.engine.model import Actuator
    links = ref["links"]
    acts = tuple(Actuator(gear_ratio=L["G_default"], rotor_inertia=L["Jm_default"],
                          viscous=L["B_default"], coulomb=L["Tc_default"][0],
                          coulomb_negative=-L["Tc_default"][1]) for L in links)
    s = ref["samples"]["rtb_default_with_motor_inertia_and_friction"]
    from mbmap.engine.evaluate import evaluate
    q = np.array(s["q"])
    res = evaluate(replace(spec, actuators=acts).build(), np.arange(len(q)) * 0.1, q, s["qd"], s["qdd"])
    assert rel_err(res["effort"], s["tau"]) < REL
    G = np.array([L["G_default"] for L in links])
    assert np.allclose(res["effort_motor"] * G, res["effort"], rtol=1e-14)
