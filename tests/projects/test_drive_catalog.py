"""Motor and gearbox catalogues: the bundled illustrative ones read, units convert to SI, JSON
and CSV agree, and every bad catalogue is refused naming the file, the row and the column
without touching the project."""
import json
import math

import pytest

from mbmap.projects.drive_catalog import (EXAMPLE_GEARBOXES, EXAMPLE_MOTORS, CatalogError,
                                          read_catalog)

from .conftest import file_hashes

MOTOR_HEADER = ("name, rated_torque [N m], peak_torque [N m], no_load_speed [rpm], max_speed [rpm], "
                "rotor_inertia [kg cm^2], torque_constant [N m/A], resistance [ohm], mass [kg]")
MOTOR_ROW = "A, 0.5, 1.5, 3000, 4000, 0.4, 0.1, 0.8, 1.2"


def write(tmp_path, text, name="motors.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_the_bundled_catalogues_read_and_say_they_are_illustrative():
    motors, boxes = read_catalog(EXAMPLE_MOTORS, "motors"), read_catalog(EXAMPLE_GEARBOXES, "gearboxes")
    assert len(motors) >= 5 and len(boxes) >= 5
    for path in (EXAMPLE_MOTORS, EXAMPLE_GEARBOXES):
        assert "ILLUSTRATIVE" in open(path).read().splitlines()[0]


def test_units_convert_to_si_and_json_reads_the_same(tmp_path):
    m, = read_catalog(write(tmp_path, f"{MOTOR_HEADER}\n{MOTOR_ROW}\n"), "motors")
    assert m.no_load_speed == pytest.approx(3000 * 2 * math.pi / 60, rel=1e-15)
    assert m.rotor_inertia == pytest.approx(0.4e-4, rel=1e-15) and m.price is None
    doc = {"units": {"rated_torque": "N m", "peak_torque": "N m", "no_load_speed": "rpm",
                     "max_speed": "rpm", "rotor_inertia": "kg cm^2", "torque_constant": "N m/A",
                     "resistance": "ohm", "mass": "kg"},
           "motors": [{"name": "A", "rated_torque": 0.5, "peak_torque": 1.5, "no_load_speed": 3000,
                       "max_speed": 4000, "rotor_inertia": 0.4, "torque_constant": 0.1,
                       "resistance": 0.8, "mass": 1.2}]}
    assert read_catalog(write(tmp_path, json.dumps(doc), "m.json"), "motors") == [m]
    g, = read_catalog(write(tmp_path, "name, ratio, efficiency [%], rated_torque [N m], "
                            "peak_torque [N m], max_input_speed [rad/s], input_inertia [kg m^2], "
                            "mass [g], backlash [arcmin]\nG, 50, 80, 20, 40, 500, 1e-5, 450, 3\n",
                            "g.csv"), "gearboxes")
    assert (g.efficiency, g.mass) == pytest.approx((0.8, 0.45), rel=1e-15)
    assert g.backlash == pytest.approx(3 * math.pi / 10800, rel=1e-15)


BAD = {   # case -> (file text, file name, words the message must contain)
    "no header": ("# only a comment\n", "m.csv", ["empty"]),
    "missing column": (MOTOR_HEADER.replace(", mass [kg]", "") + "\n" + MOTOR_ROW.rsplit(",", 1)[0],
                       "m.csv", ["missing column", "mass"]),
    "unknown column": (MOTOR_HEADER + ", colour\n" + MOTOR_ROW + ", red\n", "m.csv",
                       ["column 10", "unknown column 'colour'"]),
    "twice": (MOTOR_HEADER + ", mass [kg]\n" + MOTOR_ROW + ", 1\n", "m.csv", ["'mass' appears twice"]),
    "wrong unit": (MOTOR_HEADER.replace("[rpm], max", "[Hz], max") + "\n" + MOTOR_ROW, "m.csv",
                   ["column 'no_load_speed'", "[Hz]", "[rpm]"]),
    "no unit": (MOTOR_HEADER.replace("mass [kg]", "mass") + "\n" + MOTOR_ROW, "m.csv",
                ["column 'mass'", "unit missing"]),
    "not a number": (MOTOR_HEADER + "\n" + MOTOR_ROW + "\n" + MOTOR_ROW.replace("A, 0.5", "B, half"),
                     "m.csv", ["row 3", "column 'rated_torque [N m]'", "not a number: 'half'"]),
    "negative": (MOTOR_HEADER + "\n" + MOTOR_ROW.replace("0.8, 1.2", "-0.8, 1.2"), "m.csv",
                 ["row 2", "column 'resistance [ohm]'", "must be a number > 0"]),
    "not finite": (MOTOR_HEADER + "\n" + MOTOR_ROW.replace("0.4,", "inf,"), "m.csv",
                   ["row 2", "rotor_inertia", "not a finite number"]),
    "peak below rated": (MOTOR_HEADER + "\n" + MOTOR_ROW.replace("0.5, 1.5", "2.0, 1.5"), "m.csv",
                         ["row 2", "column 'peak_torque'", "below the rated torque"]),
    "duplicate name": (MOTOR_HEADER + "\n" + MOTOR_ROW + "\n# a comment\n" + MOTOR_ROW, "m.csv",
                       ["row 4", "column 'name'", "'A' appears twice"]),
    "empty name": (MOTOR_HEADER + "\n" + MOTOR_ROW.replace("A,", " ,"), "m.csv",
                   ["row 2", "column 'name': empty"]),
    "short row": (MOTOR_HEADER + "\n" + MOTOR_ROW.rsplit(",", 1)[0], "m.csv",
                  ["row 2", "8 cells, the header has 9"]),
    "empty cell": (MOTOR_HEADER + "\n" + MOTOR_ROW.replace("0.1,", " ,"), "m.csv",
                   ["row 2", "column 'torque_constant [N m/A]': empty"]),
    "no rows": (MOTOR_HEADER + "\n", "m.csv", ["no motors"]),
    "bad JSON": ('{"motors": [', "m.json", ["not valid JSON", "line 1"]),
    "JSON entry": (json.dumps({"units": {}, "motors": [3]}), "m.json", ["row 1", "expected an object"]),
    "JSON kind": (json.dumps({"units": {}, "gearboxes": []}), "m.json", ["a 'motors' list"]),
    "extension": ("x", "m.xlsx", [".csv or .json"]),
    "JSON value": (json.dumps({"units": {"rated_torque": "N m", "peak_torque": "N m",
                                         "no_load_speed": "rpm", "max_speed": "rpm",
                                         "rotor_inertia": "kg m^2", "torque_constant": "N m/A",
                                         "resistance": "ohm", "mass": "kg"},
                               "motors": [{"name": "A", "rated_torque": 1, "peak_torque": 2,
                                           "no_load_speed": 1, "max_speed": 1, "rotor_inertia": 0,
                                           "torque_constant": True, "resistance": 1, "mass": 1}]}),
                   "m.json", ["row 1", "column 'torque_constant [N m/A]'", "expected a number"]),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_catalogues_are_refused_naming_file_row_and_column(tmp_path, case):
    text, name, words = BAD[case]
    path = write(tmp_path, text, name)
    with pytest.raises(CatalogError) as err:
        read_catalog(path, "motors")
    message = str(err.value)
    assert message.startswith(str(path))
    for w in words:
        assert w in message, (case, message)


def test_gearbox_efficiency_out_of_range(tmp_path):
    path = write(tmp_path, "name, ratio, efficiency, rated_torque [N m], peak_torque [N m], "
                 "max_input_speed [rpm], input_inertia [kg cm^2], mass [kg]\n"
                 "G, 50, 1.2, 20, 40, 3000, 0.1, 0.5\n", "g.csv")
    with pytest.raises(CatalogError, match=r"row 2, column 'efficiency': must be in \(0, 1\]"):
        read_catalog(path, "gearboxes")


def test_a_bad_catalogue_leaves_the_project_as_it_was(t3_file, tmp_path, cli):
    before = file_hashes(tmp_path)
    bad = write(tmp_path, MOTOR_HEADER + "\n" + MOTOR_ROW.replace("0.5", "x"))
    code, _, err = cli("size", t3_file, "--motors", bad, "--gearboxes", EXAMPLE_GEARBOXES)
    assert code == 2 and f"{bad}: row 2, column 'rated_torque [N m]'" in err
    missing = tmp_path / "nowhere.csv"
    code, _, err = cli("size", t3_file, "--motors", EXAMPLE_MOTORS, "--gearboxes", missing)
    assert code == 2 and f"{missing}: cannot read the catalogue" in err
    after = file_hashes(tmp_path)
    del after[bad.name]
    assert after == before
