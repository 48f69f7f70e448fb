"""The Actuators form: one row per active joint, edits through the document (undoable, merged
per field), the engine's check on every value, the rows following the modules, and the efforts
(joint and motor side) against engine.evaluate."""
from dataclasses import replace

import numpy as np
from PySide6.QtCore import Qt

from mbmap.engine.evaluate import evaluate
from mbmap.engine.model import Actuator
from mbmap.module_library import RobotSpec

G, JM = 50.0, 1.0e-4            # gear ratio, rotor inertia [kg m²]


def _cell(w, joint, column, text):
    w.actuator_form.table.item(joint, column).setText(text)


def _reference(robot, spec):
    """engine.evaluate of `robot` along `spec`, without the app."""
    model = robot.build()
    tr = spec.generate(model)
    return tr, evaluate(model, tr.t, tr.q, tr.qd, tr.qdd)


def test_rows_follow_the_active_joints(make_window):
    w = make_window(RobotSpec.from_sequence("2 8 5"))
    form = w.actuator_form
    assert form.table.rowCount() == 6 and form.rigid.isChecked() and not form.table.isEnabled()
    labels = [form.table.verticalHeaderItem(r).text() for r in range(6)]
    assert labels == ["1 turn", "2 A", "2 C", "3 axis1", "3 axis2", "3 axis3"]
    assert form.names == w.model.active_names
    assert "actuators" in w.docks and w.docks["actuators"].windowTitle() == "Actuators"


def test_actuator_edits_change_robot_and_efforts_and_undo(make_window, wait_shown):
    robot = RobotSpec.from_sequence("2 3")
    w = make_window(robot)
    spec = w.doc.snapshot.trajectory
    form, stack = w.actuator_form, w.doc.undo_stack
    form.rigid.setChecked(False)
    assert w.doc.robot.actuators == (Actuator(), Actuator()) and form.table.isEnabled()
    _cell(w, 1, 0, "50")
    _cell(w, 1, 1, "1e-4")
    assert w.doc.robot.actuators[1] == Actuator(gear_ratio=G, rotor_inertia=JM)
    assert w.doc.robot.actuators[0] == Actuator()
    out = wait_shown(w)
    tr, rigid = _reference(robot, spec)
    expected = rigid["effort"].copy()
    expected[:, 1] += G * G * JM * tr.qdd[:, 1]
    assert out.result.n_samples == tr.n_samples
    assert np.allclose(out.result["effort"], expected, rtol=1e-10, atol=1e-9)
    assert np.allclose(out.result["effort"], _reference(w.doc.robot, spec)[1]["effort"])
    assert np.allclose(out.result["effort_motor"][:, 1], expected[:, 1] / G)
    assert not np.allclose(expected[:, 1], rigid["effort"][:, 1])
    # the motor-side and rigid-body efforts can be plotted
    name = out.model.active_names[1]
    w.plots.set_checked(f"effort_motor/{name}", True)
    w.plots.set_checked(f"effort_rigid/{name}", True)
    assert {"Motor-side efforts", "Rigid-body efforts"} <= set(w.plots.plots)
    assert np.allclose(w.plots.items[f"effort_motor/{name}"].yData, expected[:, 1] / G)
    assert np.allclose(w.plots.items[f"effort_rigid/{name}"].yData, rigid["effort"][:, 1])
    assert stack.count() == 3
    stack.undo()
    assert w.doc.robot.actuators[1] == Actuator(gear_ratio=G)
    assert form.table.item(1, 1).text() == "0"
    stack.undo()
    stack.undo()
    assert w.doc.robot.actuators is None and form.rigid.isChecked()
    stack.redo()
    assert w.doc.robot.actuators == (Actuator(), Actuator())


def test_successive_edits_of_one_field_merge(make_window):
    w = make_window(RobotSpec.from_sequence("2 3"))
    w.actuator_form.rigid.setChecked(False)
    count = w.doc.undo_stack.count()
    for value in ("10", "20", "30"):
        _cell(w, 0, 0, value)
    _cell(w, 0, 2, "0.01")
    assert w.doc.undo_stack.count() == count + 2
    assert w.doc.robot.actuators[0] == Actuator(gear_ratio=30.0, viscous=0.01)


def test_coulomb_negative_defaults_to_the_positive_one(make_window):
    w = make_window(RobotSpec.from_sequence("2 3"))
    w.actuator_form.rigid.setChecked(False)
    _cell(w, 0, 3, "0.2")
    assert w.doc.robot.actuators[0] == Actuator(coulomb=0.2)
    assert w.actuator_form.table.item(0, 4).text() == "0.2"      # shown, follows Coulomb +
    _cell(w, 0, 4, "0.3")
    assert w.doc.robot.actuators[0] == Actuator(coulomb=0.2, coulomb_negative=0.3)
    _cell(w, 0, 4, "0.2")
    assert w.doc.robot.actuators[0].coulomb_negative is None


def test_bad_values_are_refused_with_the_engine_message(make_window):
    w = make_window(RobotSpec.from_sequence("2 3"))
    form = w.actuator_form
    form.rigid.setChecked(False)
    _cell(w, 1, 1, "0.002")
    before, count = w.doc.robot, w.doc.undo_stack.count()
    for column, text, words in ((0, "0", "must not be zero"), (2, "-1", "must not be negative"),
                                (4, "-0.5", "must not be negative"), (1, "abc", "not a number"),
                                (3, "inf", "not a number")):
        _cell(w, 1, column, text)
        assert w.doc.robot == before and w.doc.undo_stack.count() == count
        message = form.error_text()
        assert words in message and "2_elbow_revolute/pitch" in message
        assert form.table.item(1, column).background().color().name() == "#fde7ea"
        assert words in form.table.item(1, column).toolTip()
    _cell(w, 1, 0, "2")                       # a good value: accepted, the marks go
    assert w.doc.robot.actuators[1] == Actuator(gear_ratio=2.0, rotor_inertia=0.002)
    assert form.error_text() == ""
    assert form.table.item(1, 0).background().style() == Qt.BrushStyle.NoBrush


def test_form_follows_module_insertion_and_removal(make_window):
    robot = RobotSpec.from_sequence("2 3")
    w = make_window(replace(robot, actuators=(Actuator(gear_ratio=100.0), Actuator())))
    form = w.actuator_form
    assert form.table.rowCount() == 2 and not form.rigid.isChecked()
    assert form.table.item(0, 0).text() == "100"
    w.insert_module("wrist")
    assert form.table.rowCount() == 5
    assert w.doc.robot.actuators is None and form.rigid.isChecked()       # with_modules reset
    assert form.note.isVisibleTo(form) and "reset" in form.note.text()
    assert "actuator models were reset" in w.status.currentMessage()
    w.doc.undo_stack.undo()
    assert form.table.rowCount() == 2 and w.doc.robot.actuators[0].gear_ratio == 100.0
    assert not form.note.isVisibleTo(form) and form.table.item(0, 0).text() == "100"
    w.assembly.select("module", 1)
    w.assembly._remove()
    assert form.table.rowCount() == 1 and w.doc.robot.actuators is None
    assert form.note.isVisibleTo(form)
    form.rigid.setChecked(False)
    assert w.doc.robot.actuators == (Actuator(),) and not form.note.isVisibleTo(form)
