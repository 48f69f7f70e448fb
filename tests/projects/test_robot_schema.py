"""The robot JSON Schema (draft 2020-12): a valid schema, the copy in docs/ is the generated
one, the bundled examples validate, and it refuses what the reader refuses (unknown type or
parameter, a value beyond its bounds, a wrong choice); robot files may carry "$schema"."""
import copy
import json
from pathlib import Path

import pytest

jsonschema = pytest.importorskip("jsonschema")

from mbmap.examples import PROJECTS, example_path  # noqa: E402
from mbmap.module_library.registry import lookup  # noqa: E402
from mbmap.projects import h5file, robot_json  # noqa: E402
from mbmap.projects.robot_schema import robot_schema, schema_text  # noqa: E402

DOCS = Path(__file__).resolve().parents[2] / "docs" / "robot.schema.json"


@pytest.fixture(scope="module")
def validator():
    schema = robot_schema()
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


def test_docs_copy_is_current():
    assert DOCS.read_text(encoding="utf-8") == schema_text(), "regenerate: mbmap schema -o docs/robot.schema.json"


@pytest.mark.parametrize("name", PROJECTS)
def test_bundled_examples_validate(validator, name):
    robot = h5file.load_project(example_path(f"{name}.h5")).robot
    for full in (False, True):
        errors = list(validator.iter_errors(robot_json.to_dict(robot, full=full)))
        assert errors == [], [e.message for e in errors]


def _t3():
    return robot_json.to_dict(h5file.load_project(example_path("t3_776.h5")).robot, full=True)


@pytest.mark.parametrize("edit, fragment", [
    (lambda d: d["modules"][1].update(type="six_bar"), "six_bar"),
    (lambda d: d["modules"][1]["params"].update(l99=1.0), "l99"),
    (lambda d: d["modules"][0]["params"].update(h_j=-1.0), "h_j"),
    (lambda d: d.update(gravity=[0, 0]), "gravity"),
    (lambda d: d.update(colour="red"), "colour"),
])
def test_schema_refuses_what_the_reader_refuses(validator, edit, fragment):
    d = _t3()
    edit(d)
    assert not validator.is_valid(d)
    with pytest.raises(Exception):
        robot_json.from_dict(copy.deepcopy(d), "robot.json").build()


def test_bounds_and_choices_come_from_the_parameter_schema():
    schema = robot_schema()
    variants = schema["properties"]["modules"]["items"]["oneOf"]
    seven = next(v for v in variants if "seven_bar" in v["properties"]["type"]["enum"])
    p = lookup("seven_bar").parameters[0]
    entry = seven["properties"]["params"]["properties"][p.name]
    assert entry["unit"] == p.unit and entry["default"] == p.default
    assert entry.get("minimum") == p.lower and entry.get("maximum") == p.upper
    with_choices = [(cls, q) for cls in (lookup(n) for n in ("five_bar", "seven_bar", "spherical_parallel",
                                                             "parallel_elbow"))
                    for q in cls.parameters if q.choices is not None]
    assert with_choices
    cls, q = with_choices[0]
    variant = next(v for v in variants if cls.name in v["properties"]["type"]["enum"])
    assert variant["properties"]["params"]["properties"][q.name]["enum"] == list(q.choices)


def test_robot_file_may_name_its_schema(tmp_path, validator):
    d = {"$schema": "./robot.schema.json", **_t3()}
    assert validator.is_valid(d)
    path = tmp_path / "robot.json"
    path.write_text(json.dumps(d))
    assert robot_json.to_dict(robot_json.load(path), full=True) == _t3()
