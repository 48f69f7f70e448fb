"""The module library: registry, schemas, validation messages, presets, sequences, defaults."""
import json
import math

import numpy as np
import pytest

from mbmap.engine.errors import ModelError, PhysicsWarning, ProjectFileError
from mbmap.engine.evaluate import evaluate
from mbmap.module_library import ModuleSpec, RobotSpec, all_types, lookup
from mbmap.module_library.module_type import ModuleType
from mbmap.module_library.presets import load_preset, save_preset
from mbmap.module_library.registry import Registry

SEED_ORDER = ["constant_link", "prismatic", "base_revolute", "elbow_revolute", "knuckle",
              "wrist", "parallel_elbow", "five_bar", "seven_bar", "spherical_parallel"]


def test_numbers_and_names():
    types = all_types()
    assert list(types) == SEED_ORDER + ["revolute", "stewart_platform", "four_leg_shoulder"]   # the seed's 0-9, then ours
    for number, name in enumerate(SEED_ORDER):
        assert lookup(number) is lookup(name) is lookup(str(number)) is types[name]
        assert types[name].number == number


def test_entry_point_group_lists_the_builtins():
    from importlib.metadata import entry_points
    eps = {ep.name for ep in entry_points(group="mbmap.modules")}
    if not eps:
        pytest.skip("MBMAP is not installed (pip install -e .): no entry points to read")
    assert set(SEED_ORDER) | {"revolute"} <= eps


def test_registry_refuses_duplicates():
    reg = Registry()
    reg.add(lookup("wrist"))

    class Other(ModuleType):
        number, name, title, dof, parameters = 5, "other", "Other", 0, ()

    with pytest.raises(ModelError, match="number 5"):
        reg.add(Other)


def test_schema_is_complete():
    for cls in all_types().values():
        names = [p.name for p in cls.parameters]
        assert len(names) == len(set(names)), cls.name
        for p in cls.parameters:
            assert p.unit is not None and p.description and p.group in ("kinematic", "dynamic")
            assert p.lower <= p.default <= p.upper or p.choices, (cls.name, p.name)
        assert {p.group for p in cls.parameters} == {"kinematic", "dynamic"}


@pytest.mark.parametrize("name", SEED_ORDER + ["revolute"])
def test_defaults_assemble_and_move_over_the_default_range(name):
    """Defaults give a realistic module that assembles across ±40 % of each joint's range."""
    cls = lookup(name)
    structure = cls.build()
    assert len(structure.active_joints) == cls.dof
    spec = RobotSpec((ModuleSpec(name),))
    model = spec.build()
    assert model.mass.sum() > 0.5          # realistic, not massless
    if model.n_active == 0:
        return
    lo, hi = model.coord_lower[: model.n_active], model.coord_upper[: model.n_active]
    mid = np.where(np.isfinite(lo + hi), 0.5 * (lo + hi), 0.0)
    half = np.where(np.isfinite(hi - lo), 0.4 * (hi - lo), 0.5)
    t = np.linspace(0, 2, 201)
    q = mid + half * np.sin(np.pi * t)[:, None] * np.where(np.arange(model.n_active) % 2, -1, 1)
    qd = np.gradient(q, t, axis=0)
    res = evaluate(model, t, q, qd, np.gradient(qd, t, axis=0))
    assert res["closure_residual"].max() <= 1e-10
    assert np.all(np.isfinite(res["effort"]))


@pytest.mark.parametrize("value, words", [
    (float("nan"), "not a finite number"), ("abc", "must be a number"), (99.0, "outside its bounds")])
def test_bad_parameter_values_are_named(value, words):
    with pytest.raises(ModelError, match=rf"module '2_elbow_revolute'.*'L_out'.*{words}"):
        RobotSpec((ModuleSpec("base_revolute"), ModuleSpec("elbow_revolute", {"L_out": value}))).build()


def test_negative_mass_and_bad_inertia_are_named():
    with pytest.raises(ModelError, match=r"'arm_mass'"):
        lookup("elbow_revolute").build({"arm_mass": -1.0}, "e")
    with pytest.raises(ModelError, match=r"module 'e'.*body 'arm'.*not positive semi-definite"):
        lookup("elbow_revolute").build({"arm_ixy": 0.5}, "e")


def test_triangle_inequality_warns_but_computes():
    with pytest.warns(PhysicsWarning, match="triangle inequality"):
        lookup("elbow_revolute").build({"arm_ixx": 0.0, "arm_iyy": 0.35, "arm_izz": 0.0}, "e")


def test_unknown_parameter_and_type():
    with pytest.raises(ModelError, match="unknown parameter"):
        lookup("wrist").build({"nope": 1.0})
    with pytest.raises(ModelError, match="unknown module type 'flux'"):
        RobotSpec.from_sequence("2 flux")
    with pytest.raises(ModelError, match="no module type has number 42"):
        RobotSpec.from_sequence("2 42")


def test_limits_in_order():
    with pytest.raises(ModelError, match="'q_min'.*exceeds 'q_max'"):
        lookup("base_revolute").build({"q_min": 1.0, "q_max": 0.5})


def test_sequences_accept_numbers_and_names():
    a = RobotSpec.from_sequence("2 8 5")
    b = RobotSpec.from_sequence(["base_revolute", "seven_bar", 5])
    c = RobotSpec.from_sequence("2,seven_bar,wrist")
    assert [m.type for m in a.modules] == [m.type for m in b.modules] == [m.type for m in c.modules]
    assert a.build().n_active == 6


def test_zero_pose_stands_straight_up():
    """With zero connections, 2 3 3 5 at q = 0 is vertical; each output parallel to its input."""
    model = RobotSpec.from_sequence("2 3 3 5").build()
    res = evaluate(model, [0.0], np.zeros((1, 6)), np.zeros((1, 6)), np.zeros((1, 6)))
    assert np.allclose(res["tool_position"][0, :2], 0, atol=1e-12)
    assert np.allclose(res["tool_rotation"][0], np.eye(3), atol=1e-12)


FOREARM_FORWARD = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])


@pytest.mark.parametrize("name, expected", [
    ("knuckle", np.eye(3)), ("parallel_elbow", np.eye(3)), ("spherical_parallel", np.eye(3)),
    ("five_bar", FOREARM_FORWARD), ("seven_bar", FOREARM_FORWARD)])
def test_output_frame_at_home(name, expected):
    """At q = 0 the output is parallel to the input, except for the five- and seven-bar whose
    forearm points forward (+x) at home: their output z lies along the forearm."""
    model = RobotSpec((ModuleSpec(name),)).build()
    k = model.n_active
    res = evaluate(model, [0.0], np.zeros((1, k)), np.zeros((1, k)), np.zeros((1, k)))
    assert np.allclose(res["tool_rotation"][0], expected, atol=1e-9)


def test_presets_round_trip(tmp_path):
    path = tmp_path / "elbow.json"
    save_preset(path, "elbow_revolute", {"L_out": 0.55, "arm_mass": 7.5})
    name, params = load_preset(path, "elbow_revolute")
    assert name == "elbow_revolute" and params["L_out"] == 0.55 and params["arm_mass"] == 7.5
    doc = json.loads(path.read_text())
    assert doc["format"] == "mbmap-module-preset" and doc["version"] == 1


def test_named_presets():
    five = lookup("five_bar")
    general = five.preset("general five-bar")
    assert general["s"] != 0
    assert five.preset("parallelogram arm")["l2"] == five.preset("parallelogram arm")["l3"]
    with pytest.raises(ModelError, match="no preset"):
        five.preset("nope")


@pytest.mark.parametrize("content, words", [
    ("not json", "not a valid JSON"), ('{"format": "other"}', "not an MBMAP module preset"),
    ('{"format": "mbmap-module-preset", "version": 9, "module": "wrist", "params": {}}', "version 9"),
    ('{"format": "mbmap-module-preset", "version": 1, "module": "wrist", "params": {"h_w": NaN}}', "not a valid JSON"),
    ('{"format": "mbmap-module-preset", "version": 1, "module": "wrist", "params": {"h_w": 99}}', "'h_w'"),
])
def test_bad_presets(tmp_path, content, words):
    path = tmp_path / "p.json"
    path.write_text(content)
    with pytest.raises(ProjectFileError, match=words) as info:
        load_preset(path)
    assert str(path) in str(info.value)


def test_preset_for_another_type(tmp_path):
    path = tmp_path / "w.json"
    save_preset(path, "wrist", {})
    with pytest.raises(ProjectFileError, match="for module type 'wrist', not 'knuckle'"):
        load_preset(path, "knuckle")


def test_t3_776_example():
    from mbmap.module_library.catalog import t3_776
    spec = t3_776()
    assert [lookup(m.type).number for m in spec.modules] == [2, 8, 5]
    assert math.isclose(spec.build().n_active, 6)


def test_physics_warning_names_the_instance_and_points_at_the_caller():
    spec = RobotSpec((ModuleSpec("base_revolute"),
                      ModuleSpec("seven_bar", {"coupler1_ixx": 0.0, "coupler1_iyy": 0.35,
                                               "coupler1_izz": 0.0})))
    for make in (spec.build, spec.structures, lambda: lookup("seven_bar").build(
            spec.modules[1].params, "2_seven_bar")):
        with pytest.warns(PhysicsWarning) as caught:
            make()
        (w,) = caught
        assert "module '2_seven_bar' (seven_bar)" in str(w.message)
        assert "body 'coupler DE'" in str(w.message)
        assert w.filename == __file__
