"""The spherical module takes the platform's mass properties about its output frame O (the
natural entry for a designer); platform_frame = 0 keeps the body frame, which is what robot
descriptions of version 1 meant."""
import json

import numpy as np

from mbmap.engine.evaluate import evaluate
from mbmap.engine import trajectory as tr
from mbmap.module_library import ModuleSpec, RobotSpec
from mbmap.projects import robot_json


def _efforts(params):
    model = RobotSpec((ModuleSpec("spherical_parallel", params),)).build()
    t = tr.sinusoid(q0=[0.0, 0.0, 0.0], amplitude=0.3, frequency=1.0, duration=0.5,
                    n_samples=26, phase=[0.0, 0.5, 1.0])
    return model, evaluate(model, t.t, t.q, t.qd, t.qdd)["effort"]


def test_a_point_mass_at_the_output_origin():
    light = {f"{b}_mass": 0.0 for b in ("proximal", "distal")} | {
        f"{b}_{k}": 0.0 for b in ("proximal", "distal")
        for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")}
    point = {"platform_com_x": 0.0, "platform_com_y": 0.0, "platform_com_z": 0.0,
             "platform_ixx": 0.0, "platform_iyy": 0.0, "platform_izz": 0.0, "platform_mass": 2.0}
    model, about_O = _efforts({**light, **point, "platform_frame": 1.0})
    # the same mass entered in the platform body frame: at the output origin, which the model
    # places at tool_position in that frame (the tool frame is the output frame here)
    c = model.tool_position
    _, in_body = _efforts({**light, **point, "platform_frame": 0.0, "platform_com_x": c[0],
                           "platform_com_y": c[1], "platform_com_z": c[2]})
    np.testing.assert_allclose(about_O, in_body, rtol=1e-12, atol=1e-12)
    _, naive = _efforts({**light, **point, "platform_frame": 0.0})     # the old trap
    assert np.abs(naive - about_O).max() > 0.05 * np.abs(about_O).max()


def test_older_descriptions_keep_their_meaning():
    """A description without platform_frame (every file written before it existed) means the
    platform body frame, as it did."""
    text = json.dumps({"format": "mbmap-robot", "version": 1,
                       "modules": [{"type": "spherical_parallel", "params": {"platform_mass": 3.0}}]})
    spec = robot_json.loads(text)
    assert spec.modules[0].full_params()["platform_frame"] == 0.0
    body = spec.structures()[0].bodies[2]
    assert body.name == "platform" and body.mass == 3.0
    np.testing.assert_array_equal(body.com, [0.0, 0.0, 0.0])
    np.testing.assert_array_equal(body.inertia, np.diag([0.004, 0.004, 0.006]))
