"""The parameter form: generated from the schema, designer units, bounds, invalid values marked
with the engine's message, reset, presets; the model and the plots follow an edit."""
import math

import numpy as np

from mbmap.module_library import RobotSpec, lookup


def _field(w, name):
    return w.param_form.fields[name]


def test_form_follows_schema_and_units(make_window):
    w = make_window(RobotSpec.from_sequence("2 3 5"))
    w.assembly.select("module", 1)
    cls = lookup("elbow_revolute")
    assert set(w.param_form.fields) == {p.name for p in cls.parameters}
    assert _field(w, "L_out").spin.suffix().strip() == "mm"
    assert _field(w, "phi0").spin.suffix().strip() == "°"
    assert math.isclose(_field(w, "phi0").spin.value(), -90.0)
    tip = _field(w, "L_out").spin.toolTip()
    assert cls.parameter("L_out").description in tip and "mm" in tip


def test_edit_parameter_changes_model_and_plot(make_window, wait_shown):
    w = make_window(RobotSpec.from_sequence("2 3 5"))
    first = wait_shown(w)
    effort_before = w.plots.items["effort/2_elbow_revolute/pitch"].yData.copy()
    w.assembly.select("module", 1)
    _field(w, "arm_mass").spin.setValue(12.0)
    assert w.doc.robot.modules[1].params["arm_mass"] == 12.0
    out = wait_shown(w)
    arm = out.model.body_names.index("2_elbow_revolute/arm")
    assert out.model.mass[arm] == 12.0 and first.model.mass[arm] != 12.0
    effort_after = w.plots.items["effort/2_elbow_revolute/pitch"].yData
    assert not np.allclose(effort_before, effort_after)
    # millimetres on screen, metres inside
    _field(w, "L_out").spin.setValue(250.0)
    assert math.isclose(w.doc.robot.modules[1].params["L_out"], 0.25)


def test_out_of_bounds_value_refused_with_engine_message(make_window, wait_shown):
    w = make_window(RobotSpec.from_sequence("2 3 5"))
    w.assembly.select("module", 1)
    robot = w.doc.robot
    _field(w, "L_out").spin.setValue(-50.0)          # L_out >= 0
    assert w.doc.robot == robot
    message = w.param_form.error_text("L_out")
    assert "L_out" in message and "outside its bounds" in message


def test_inconsistent_values_marked_and_listed_without_crash(make_window, wait_shown):
    w = make_window(RobotSpec.from_sequence("2 3 5"))
    shown = wait_shown(w).result
    w.assembly.select("module", 1)
    _field(w, "q_min").spin.setValue(100.0)           # above q_max = 150? no: make it exceed
    _field(w, "q_max").spin.setValue(50.0)
    out = wait_shown(w)
    assert not out.ok
    errors = [p for p in w.problems.problems if p.severity == "error"]
    assert errors and errors[0].module == 1 and errors[0].parameter == "q_min"
    assert "q_min" in w.param_form.error_text("q_min")
    assert w.plots.curves                               # the last valid plots stay
    assert w.summary.summary is not None and shown is not None
    # activating the problem selects the module
    w.assembly.select("module", 0)
    w.problems.problemActivated.emit(errors[0])
    assert w.assembly.current() == ("module", 1)
    w.doc.undo_stack.undo()
    w.doc.undo_stack.undo()
    assert wait_shown(w).ok
    assert w.param_form.error_text("q_min") == ""


def test_reset_and_presets(make_window, tmp_path, monkeypatch):
    w = make_window(RobotSpec.from_sequence("2 7 5"))
    w.assembly.select("module", 1)
    _field(w, "l2").spin.setValue(_field(w, "l2").spin.value() + 10.0)
    assert "l2" in w.doc.robot.modules[1].params
    # reset button of r1
    from PySide6.QtWidgets import QToolButton
    grid_buttons = [b for b in w.param_form.widget().findChildren(QToolButton)
                    if b.toolTip().startswith("Reset l2 ")]
    grid_buttons[0].click()
    assert "l2" not in w.doc.robot.modules[1].params
    # built-in preset
    cls = lookup("five_bar")
    name = next(iter(cls.presets))
    w.param_form._builtin_preset(w.param_form.presets.findText(name))
    assert w.doc.robot.modules[1].params == dict(cls.presets[name])
    # save and load a preset file
    _field(w, "l2").spin.setValue(_field(w, "l2").spin.value() + 5.0)
    value = w.doc.robot.modules[1].params["l2"]
    path = str(tmp_path / "fb.json")
    from PySide6.QtWidgets import QFileDialog
    monkeypatch.setattr(QFileDialog, "getSaveFileName", lambda *a, **k: (path, ""))
    w.param_form._save_preset()
    w.param_form._builtin_preset(1)                    # defaults
    assert w.doc.robot.modules[1].params == {}
    w.param_form._load_preset(path)
    assert math.isclose(w.doc.robot.modules[1].params["l2"], value)
