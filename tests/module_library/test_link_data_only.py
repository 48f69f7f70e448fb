"""The link_data_only switch: a module's housing then carries no mass, so published link data
entered for the moving bodies is the whole of the module's dynamics."""
import numpy as np
import pytest

from mbmap.engine.evaluate import evaluate
from mbmap.module_library import ModuleSpec, RobotSpec, all_types, lookup

HOUSED = [name for name in all_types()
          if any(p.name == "housing_mass" for p in lookup(name).parameters)]
ZERO_HOUSING = {f"housing_{k}": 0.0 for k in ("mass", "com_x", "com_y", "com_z", "ixx", "iyy",
                                              "izz", "ixy", "ixz", "iyz")}


def test_every_module_with_a_housing_has_the_switch():
    assert set(HOUSED) >= {"prismatic", "base_revolute", "elbow_revolute", "knuckle", "wrist"}
    for name in HOUSED:
        assert lookup(name).defaults()["link_data_only"] == 0.0


@pytest.mark.parametrize("name", HOUSED)
def test_link_data_only_equals_a_housing_zeroed_by_hand(name):
    """Behind an elbow (so the housing rides on a moving arm, 0.4 m out): efforts with the switch
    equal those with every housing parameter typed as zero, and differ from the default's."""
    def efforts(params):
        spec = RobotSpec((ModuleSpec("elbow_revolute"), ModuleSpec(name, params)),
                         connections=((0.3, 0.2, 0.0),))
        model = spec.build()
        n = 7
        t = np.linspace(0.0, 1.0, n)
        q = 0.2 * np.sin(np.outer(t, np.arange(1, model.n_active + 1)))
        qd = np.cos(np.outer(t, np.ones(model.n_active)))
        return evaluate(model, t, q, qd, np.ones_like(q))["effort"]

    switched = efforts({"link_data_only": 1.0, "housing_mass": 7.0})
    np.testing.assert_allclose(switched, efforts(ZERO_HOUSING), rtol=1e-13, atol=1e-12)
    assert np.abs(switched - efforts({})).max() > 1e-3


def test_the_switch_leaves_every_moving_body_as_entered():
    on = lookup("elbow_revolute").build({"link_data_only": 1.0, "arm_mass": 2.5})
    off = lookup("elbow_revolute").build({"arm_mass": 2.5})
    assert [b.mass for b in on.bodies] == [0.0, 2.5]
    assert off.bodies[0].mass > 0 and off.bodies[1].mass == 2.5
