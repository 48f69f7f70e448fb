"""Numbers typed with a unit are converted, a decimal comma is read as a decimal point, and
what cannot be read is refused with a message (through the window's fields)."""
import math

import pytest
from PySide6.QtCore import Qt

from mbmap.app import units
from mbmap.module_library import RobotSpec


def type_into(qtbot, spin, text):
    spin.setFocus()
    spin.lineEdit().selectAll()
    qtbot.keyClicks(spin.lineEdit(), text)
    qtbot.keyClick(spin.lineEdit(), Qt.Key.Key_Return)


@pytest.mark.parametrize("typed, si", [("0.25 m", 0.25), ("250 mm", 0.25), ("2,5", 0.0025),
                                       ("31.5", 0.0315), ("3 cm", 0.03)])
def test_length_field_reads_units_and_a_decimal_comma(make_window, qtbot, typed, si):
    w = make_window(RobotSpec.from_sequence("2 3"))
    w.assembly.select("module", 0)
    type_into(qtbot, w.param_form.fields["h_j"].spin, typed)
    assert math.isclose(w.doc.robot.modules[0].params["h_j"], si, rel_tol=1e-9)


@pytest.mark.parametrize("typed, si", [("15 deg", math.radians(15)), ("0.3 rad", 0.3),
                                       ("15", math.radians(15))])
def test_angle_field_reads_units(make_window, qtbot, typed, si):
    w = make_window(RobotSpec.from_sequence("2 3"))
    w.assembly.select("boundary", 0)
    type_into(qtbot, w.connection_form.fields[0].spin, typed)
    assert math.isclose(w.doc.robot.connections[0][0], si, abs_tol=1e-5)


def test_mass_field_reads_kg_and_g(make_window, qtbot):
    w = make_window(RobotSpec.from_sequence("2 3"))
    spin = w.robot_form.f["payload.mass"].spin
    type_into(qtbot, spin, "1.2 kg")
    assert math.isclose(w.doc.robot.payload.mass, 1.2)
    type_into(qtbot, spin, "300 g")
    assert math.isclose(w.doc.robot.payload.mass, 0.3)


@pytest.mark.parametrize("typed, words", [("1,000.5", "decimal separator"),
                                          ("0.2 kg", "not a unit"), ("2 parsecs", "unknown unit")])
def test_unreadable_text_is_refused_with_a_message(make_window, qtbot, typed, words):
    w = make_window(RobotSpec.from_sequence("2 3"))
    w.assembly.select("module", 0)
    before = w.doc.robot
    type_into(qtbot, w.param_form.fields["h_j"].spin, typed)
    assert w.doc.robot == before
    assert words in w.param_form.error_text("h_j")
    assert any(words in p.message for p in w.problems.problems)


def test_trajectory_cell_reads_units(make_window, qtbot, wait_shown):
    w = make_window(RobotSpec.from_sequence("2 3"))
    w.docks["trajectory"].raise_()
    table = w.traj_editor.table
    item = table.item(0, 1)                  # joint 1, amplitude (a sinusoid)
    table.editItem(item)
    editor = table.viewport().focusWidget()
    editor.selectAll()
    qtbot.keyClicks(editor, "0,5 rad")
    qtbot.keyClick(editor, Qt.Key.Key_Return)
    qtbot.waitUntil(lambda: math.isclose(w.doc.snapshot.trajectory.params["amplitude"][0], 0.5))
    wait_shown(w)


def test_parse_table():
    assert units.parse("200 mm", "m") == pytest.approx(0.2)
    assert units.parse("-1.5e2 mm", "m") == pytest.approx(-0.15)
    assert units.parse("90 °", "rad") == pytest.approx(math.pi / 2)
    assert units.parse("1 kg mm²", "kg m^2") == pytest.approx(1e-6)
    for bad in ("", "--1", "1..2", "1,2,3", "__import__('os')", "1 m; 2"):
        with pytest.raises(units.UnitError):
            units.parse(bad, "m")


@pytest.fixture
def restore_units():
    yield
    units.set_preference(**units.DEFAULT)


def test_units_preference_applies_to_fields_tables_plots_and_summary(
        make_window, qtbot, wait_shown, restore_units, settings):
    w = make_window(RobotSpec.from_sequence("2 8 5"))
    w.assembly.select("module", 0)
    assert w.param_form.fields["h_j"].spin.suffix() == " mm"
    w.units_actions[("length", "m")].trigger()
    w.units_actions[("angle", "rad")].trigger()
    wait_shown(w)
    w.assembly.select("module", 0)
    spin = w.param_form.fields["h_j"].spin
    assert spin.suffix() == " m" and spin.value() == pytest.approx(0.2)
    assert w.param_form.fields["q_max"].spin.suffix() == " rad"
    assert w.robot_form.f["tool.position"].fields[0].spin.suffix() == " m"
    type_into(qtbot, spin, "250 mm")                      # other units still read
    assert w.doc.robot.modules[0].params["h_j"] == pytest.approx(0.25)
    wait_shown(w)
    assert w.plots.curves["tool/x"].unit == "m"
    assert w.plots.curves["q/1_base_revolute/turn"].unit == "rad"
    header = w.traj_editor.table.horizontalHeaderItem(0).text()
    assert "rad" in header
    residual = [w.summary.tree.topLevelItem(i) for i in range(w.summary.tree.topLevelItemCount())
                if w.summary.tree.topLevelItem(i).text(0) == "Loop closure"][0].child(0).text(1)
    assert residual.endswith(" m")
    assert settings.value("units/length") == "m" and settings.value("units/angle") == "rad"
    w.assembly.select("boundary", 0)
    type_into(qtbot, w.connection_form.fields[0].spin, "0.5")     # radians now
    assert w.doc.robot.connections[0][0] == pytest.approx(0.5)


@pytest.mark.parametrize("typed, seconds", [("2,5", 2.5), ("1500 ms", 1.5), ("3", 3.0)])
def test_duration_reads_a_decimal_comma_and_units(make_window, qtbot, typed, seconds):
    w = make_window(RobotSpec.from_sequence("2 3"))
    w.docks["trajectory"].raise_()
    type_into(qtbot, w.traj_editor.duration, typed)
    assert w.doc.snapshot.trajectory.params["duration"] == pytest.approx(seconds)


def test_base_tool_and_connection_tooltips_name_the_shown_unit(make_window, restore_units):
    w = make_window(RobotSpec.from_sequence("2 3"))
    position = w.robot_form.f["base.position"].fields[0].spin
    euler = w.robot_form.f["base.euler"].fields[0].spin
    assert "[mm]" in position.toolTip() and "[°]" in euler.toolTip()
    w.units_actions[("length", "m")].trigger()
    w.units_actions[("angle", "rad")].trigger()
    assert "[m]" in position.toolTip() and "[mm]" not in position.toolTip()
    assert "[rad]" in euler.toolTip() and "°" not in euler.toolTip()
