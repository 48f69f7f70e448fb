"""The spherical shoulder's legs: shared link data by default (what older files mean), each
leg its own with own_legs = 1."""
import numpy as np

from mbmap.engine.planar_closure import closure_kernel
from mbmap.engine.rotations import rot_x
from mbmap.module_library import ModuleSpec, RobotSpec

LEG_2 = {"alpha1_2": np.radians(70.0), "alpha2_2": np.radians(110.0), "proximal_2_mass": 3.0,
         "distal_2_mass": 0.25}


def _structure(params):
    return RobotSpec((ModuleSpec("spherical_parallel", params),)).build().modules[0].structure


def _by_name(st):
    return {j.name: j for j in st.joints}, {b.name: b for b in st.bodies}


def test_legs_share_leg_1s_data_unless_told_otherwise():
    shared = _structure({"alpha1": np.radians(80.0), "proximal_mass": 2.5, **LEG_2})
    joints, bodies = _by_name(shared)
    for i in (1, 2, 3):
        np.testing.assert_allclose(joints[f"elbow{i}"].rotation, rot_x(np.radians(80.0)), atol=1e-15)
        assert bodies[f"proximal {i}"].mass == 2.5
        assert bodies[f"distal {i}"].mass == 1.0


def test_own_legs_gives_legs_2_and_3_their_own_arcs_and_links():
    st = _structure({"own_legs": 1.0, "alpha1": np.radians(80.0), "proximal_mass": 2.5, **LEG_2})
    joints, bodies = _by_name(st)
    np.testing.assert_allclose(joints["elbow1"].rotation, rot_x(np.radians(80.0)), atol=1e-15)
    np.testing.assert_allclose(joints["elbow2"].rotation, rot_x(np.radians(70.0)), atol=1e-15)
    np.testing.assert_allclose(joints["elbow3"].rotation, rot_x(np.radians(90.0)), atol=1e-15)
    cut2 = next(c for c in st.cuts if c.name == "platform2")
    np.testing.assert_allclose(cut2.point_a, rot_x(np.radians(110.0)) @ [0, 0, 1], atol=1e-15)
    assert [bodies[f"proximal {i}"].mass for i in (1, 2, 3)] == [2.5, 3.0, 1.2]
    assert [bodies[f"distal {i}"].mass for i in (1, 2, 3)] == [1.0, 0.25, 1.0]
    # the home pose still closes with every leg its own
    qa, qp = st.home
    res, _ = closure_kernel(st).evaluate(np.concatenate([qa, qp])[None])
    assert np.abs(res).max() < 1e-14
