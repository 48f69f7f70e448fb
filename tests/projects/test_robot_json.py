"""The robot description JSON: round trips, layout (sorted, indent 2, SI), defaults of a
hand-written file, and clear errors naming the file and the key."""
import dataclasses
import json
import math

import numpy as np
import pytest

from mbmap.engine.base_motion import BaseMotion
from mbmap.engine.errors import ProjectFileError
from mbmap.engine.model import Actuator, Payload, Placement
from mbmap.module_library.catalog import EXAMPLES
from mbmap.module_library.registry import lookup
from mbmap.module_library.robot import ModuleSpec, RobotSpec
from mbmap.projects import robot_json


def everything() -> RobotSpec:
    """A robot using every key of the description."""
    spec = RobotSpec.from_sequence("2 7 5", name="all keys ω")
    return RobotSpec(
        spec.modules, ((0.1, -0.2, 0.3), (0.0, math.pi / 2, 0.0)), spec.name,
        base=Placement((0.1, 0.2, 0.3), (0.01, 0.02, 0.03)),
        tool=Placement((0.0, 0.0, 0.12), (math.pi, 0.0, 0.0)),
        payload=Payload(2.5, (0.0, 0.01, 0.05), ((0.02, 0.001, 0.0), (0.001, 0.03, 0.0), (0.0, 0.0, 0.04)),
                        (1.0, 2.0, -3.0), (0.1, 0.0, 0.2)),
        gravity=(0.0, -9.81, 0.0),
        actuators=tuple(Actuator(100.0 + k, 1e-4, 0.01, 0.2, None if k % 2 else 0.3) for k in range(6)),
        base_motion=BaseMotion((0.0, 0.0, 0.5), (0.0, 0.0, 0.1), (0.2, 0.0, 0.0), (1.0, 0.0, 0.0)))


@pytest.mark.parametrize("name", list(EXAMPLES) + ["everything"])
def test_round_trip_is_exact(name, tmp_path):
    spec = everything() if name == "everything" else EXAMPLES[name]()
    path = tmp_path / "robot.json"
    robot_json.save(spec, path)
    back = robot_json.load(path)
    assert back == spec                                     # dataclass equality, every field
    assert robot_json.dumps(back) == path.read_text()      # idempotent text
    m0, m1 = spec.build(), back.build()
    for key in ("position", "rotation", "mass", "inertia", "com", "coord_lower", "coord_upper",
                "gravity", "base_rotation", "tool_position", "tool_force"):
        assert np.array_equal(getattr(m0, key), getattr(m1, key)), key


def test_layout_sorted_indented_si():
    text = robot_json.dumps(everything())
    d = json.loads(text)
    assert text == robot_json._dump(d, "") + "\n"
    assert d["format"] == "mbmap-robot" and d["version"] == 1 and d["units"] == "SI"
    keys = [line.split('"')[1] for line in text.splitlines() if line.startswith('  "')]
    assert keys == sorted(keys)
    assert '  "gravity": [0.0, -9.81, 0.0],' in text       # short numeric lists on one line
    assert all((len(line) - len(line.lstrip())) % 2 == 0 for line in text.splitlines())
    assert d["modules"][1]["params"] == {}                   # only what is set on the module
    f = robot_json.to_dict(everything(), full=True)
    assert f["modules"][1]["params"] == {p.name: p.default for p in lookup("five_bar").parameters}
    assert "name" not in robot_json.to_dict(everything(), name=False)
    # SI: the default wrist limit is stored in rad, not degrees
    lim = f["modules"][2]["params"]["q1_max"]
    assert lim == pytest.approx(lookup("wrist").parameter("q1_max").default) and lim < 2 * math.pi
    assert robot_json.loads(text) == everything()


@pytest.mark.parametrize("cls, key", [(Placement, "base"), (Placement, "tool"), (Payload, "payload"),
                                      (BaseMotion, "base_motion"), (Actuator, "actuators")])
def test_description_covers_every_engine_field(cls, key):
    """If the engine grows a field (as Actuator.coulomb_negative did), the JSON format must too
    (and its version and docs/file-format.md with it)."""
    d = robot_json.to_dict(everything())[key]
    d = d[0] if isinstance(d, list) else d
    assert set(d) == {f.name for f in dataclasses.fields(cls)}


def test_hand_written_minimal_file_takes_defaults():
    back = robot_json.loads('{"format": "mbmap-robot", "version": 1, '
                            '"modules": [{"type": "base_revolute", "params": {"h_j": 0.5}}, {"type": 8}]}')
    assert back.modules == (ModuleSpec("base_revolute", {"h_j": 0.5}), ModuleSpec("seven_bar", {}))
    assert back.connections == ((0.0, 0.0, 0.0),) and back.gravity == (0.0, 0.0, -9.81)
    assert back.actuators is None and back.name == "robot"


@pytest.mark.parametrize("text, where, what", [
    ('{"format": "mbmap-robot", "version": 1, "modules": [{"type": "base_revolute"}], "colour": 1}',
     "colour", "unknown key"),
    ('{"format": "mbmap-robot", "version": 1, "modules": [{"type": "base_revolute", "parms": {}}]}',
     "modules[0].parms", "unknown key"),
    ('{"format": "mbmap-robot", "version": 1, "modules": [{"type": "base_revolute", "params": {"hj": 1}}]}',
     "modules[0].params.hj", "has no parameter 'hj'"),
    ('{"format": "mbmap-robot", "version": 1, "modules": [{"type": "teleporter"}]}',
     "modules[0].type", "unknown module type 'teleporter'"),
    ('{"format": "mbmap-robot", "version": 1, "modules": [{"type": "base_revolute", "params": {"h_j": NaN}}]}',
     "modules[0].params.h_j", "finite"),
    ('{"format": "mbmap-robot", "version": 1, "modules": [{"type": "base_revolute", "params": {"h_j": "0.2"}}]}',
     "modules[0].params.h_j", "expected a number"),
    ('{"format": "mbmap-robot", "version": 1, "modules": [{"type": 2}, {"type": 3}], "connections": [[0, 0]]}',
     "connections[0]", "list of 3 numbers"),
    ('{"format": "mbmap-robot", "version": 1, "modules": [{"type": 2}], "payload": {"inertia": [[1, 0, 0]]}}',
     "payload.inertia", "3 x 3"),
    ('{"format": "mbmap-robot", "version": 1, "modules": [{"type": 2}], "actuators": [{"gear_ratio": 0}]}',
     "actuators[0]", "gear_ratio must not be zero"),
    ('{"format": "mbmap-robot", "version": 2, "modules": []}', "version", "newer than this MBMAP"),
    ('{"format": "mbmap-robot", "version": 0, "modules": []}', "version", "not supported"),
    ('{"format": "urdf", "version": 1}', "format", "not an MBMAP robot description"),
    ('{"format": "mbmap-robot", "version": 1, "modules": []}', "modules", "non-empty list"),
    ('{"format": "mbmap-robot", "version": 1, "units": "deg", "modules": [{"type": 2}]}', "units", "SI"),
    ('[1, 2]', "", "top level"),
    ('{"format": "mbmap-robot",\n "version": 1,,}', "", "not valid JSON: Expecting property name "
                                                          "enclosed in double quotes at line 2, column 15"),
])
def test_bad_descriptions_name_file_and_key(text, where, what, tmp_path):
    path = tmp_path / "arm.json"
    path.write_text(text)
    with pytest.raises(ProjectFileError) as exc:
        robot_json.load(path)
    msg = str(exc.value)
    assert msg.startswith(f"{path}: {where}") and what in msg and "\n" not in msg


def test_migration_hook(monkeypatch):
    """A version-0 description goes through MIGRATIONS[0] (a stand-in here: v1 is the first)."""
    def v0_to_v1(d):
        d["modules"] = [{"type": m} for m in d.pop("sequence")]
        d["version"] = 1
        return d
    monkeypatch.setitem(robot_json.MIGRATIONS, 0, v0_to_v1)
    back = robot_json.loads('{"format": "mbmap-robot", "version": 0, "sequence": ["base_revolute", "wrist"]}')
    assert [m.type for m in back.modules] == ["base_revolute", "wrist"]


def test_not_finite_values_refused_on_writing():
    spec = RobotSpec.from_sequence("2", name="x")
    bad = RobotSpec(spec.modules, gravity=(0.0, 0.0, float("inf")))
    with pytest.raises(ProjectFileError, match=r"gravity\[2\] is not a finite number"):
        robot_json.dumps(bad)


def test_unreadable_and_binary_files(tmp_path):
    with pytest.raises(ProjectFileError, match="cannot read"):
        robot_json.load(tmp_path / "missing.json")
    (tmp_path / "bin.json").write_bytes(b"\x89HDF\r\n\x1a\n\xff\xfe")
    with pytest.raises(ProjectFileError, match="not UTF-8"):
        robot_json.load(tmp_path / "bin.json")
