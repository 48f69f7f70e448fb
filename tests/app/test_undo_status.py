"""Undo where the designer is, a toolbar that does not shift, and status texts that are true:
"saved" only after a save, "evaluated in N ms" only for a result computed now, messages that
clear when they no longer apply."""
import os
import shutil

from PySide6.QtCore import Qt
from PySide6.QtWidgets import QFileDialog, QToolBar

from mbmap.module_library import RobotSpec

from .test_refresh import EXAMPLES, focus
from .test_sweep_panel import swept  # noqa: F401  (the fixture)


def type_into(qtbot, spin, text):
    spin.setFocus()
    spin.lineEdit().selectAll()
    qtbot.keyClicks(spin.lineEdit(), text)
    qtbot.keyClick(spin.lineEdit(), Qt.Key.Key_Return)


def test_ctrl_z_in_a_field_undoes_the_committed_edit(make_window, qtbot, wait_shown):
    w = make_window(RobotSpec.from_sequence("2 3"))
    w.assembly.select("module", 0)
    spin = w.param_form.fields["h_j"].spin
    before = w.doc.robot
    focus(w, qtbot, spin)
    type_into(qtbot, spin, "420")
    edited = w.doc.robot
    assert edited != before
    qtbot.keyClick(spin.lineEdit(), Qt.Key.Key_Z, Qt.KeyboardModifier.ControlModifier)
    assert w.doc.robot == before
    assert abs(spin.value() - 420.0) > 1e-6               # the form shows the value back
    qtbot.keyClick(spin.lineEdit(), Qt.Key.Key_Z, Qt.KeyboardModifier.ControlModifier
                   | Qt.KeyboardModifier.ShiftModifier)
    assert w.doc.robot == edited
    wait_shown(w)


def test_undo_buttons_keep_their_width_and_name_the_step(make_window, qtbot, wait_shown):
    w = make_window(RobotSpec.from_sequence("2 3"))
    tb = w.findChild(QToolBar, "toolbar")
    undo, redo = (tb.widgetForAction(w.act[k]) for k in ("undo", "redo"))
    widths = (undo.width(), redo.width())
    w.insert_module("wrist")
    qtbot.wait(50)
    assert "Add" in w.act["undo"].toolTip() and "Add" in undo.toolTip()
    assert (undo.width(), redo.width()) == widths
    w.act["undo"].trigger()
    qtbot.wait(50)
    assert (undo.width(), redo.width()) == widths
    assert "Add" in redo.toolTip()
    wait_shown(w)


def test_saved_only_after_a_save_and_timing_only_for_computed_results(
        make_window, qtbot, monkeypatch, tmp_path, wait_shown):
    w = make_window(RobotSpec.from_sequence("2 3"))
    assert w.status.modified.text() != "saved"             # a new project was never saved
    assert "evaluated in" in w.status.info.text()          # a preview computed just now
    path = os.path.abspath(os.path.join(EXAMPLES, "five_bar_arm.h5"))
    monkeypatch.setattr(QFileDialog, "getOpenFileName", lambda *a, **k: (path, ""))
    w.act["open"].trigger()
    out = wait_shown(w)
    assert w.status.modified.text() != "saved"             # opened, not saved
    if not out.computed:
        assert "evaluated in" not in w.status.info.text()  # read from the file
    copy = str(tmp_path / "copy.h5")
    monkeypatch.setattr(QFileDialog, "getSaveFileName", lambda *a, **k: (copy, ""))
    w.act["save_as"].trigger()
    assert w.status.modified.text() == "saved"


def test_stored_result_is_not_reported_as_evaluated(make_window, qtbot, tmp_path, wait_shown):
    w = make_window(RobotSpec.from_sequence("2 3"))
    with qtbot.waitSignal(w.service.runFinished, timeout=20000):
        w.act["run"].trigger()
    path = str(tmp_path / "run.h5")
    assert w.files._write(path)
    w2 = make_window(RobotSpec.from_sequence("2 3 5"))
    assert w2.files.open(path)
    out = wait_shown(w2)
    assert not out.preview and not out.computed
    assert "evaluated in" not in w2.status.info.text()
    assert "stored" in w2.status.info.text()


def test_open_candidate_enabled_on_first_click_and_its_message_clears(
        make_window, swept, tmp_path, qtbot, wait_shown):  # noqa: F811
    path = str(tmp_path / "copy.h5")
    shutil.copy(swept, path)
    w = make_window()
    assert w.files.open(path)
    w.docks["sweeps"].raise_()
    panel = w.sweep_panel
    view = panel.view
    cell = panel.proxy.index(0, 1)
    qtbot.waitUntil(lambda: view.viewport().rect().contains(view.visualRect(cell)))
    qtbot.mouseClick(view.viewport(), Qt.MouseButton.LeftButton,
                     pos=view.visualRect(cell).center())
    assert panel.open_button.isEnabled()
    panel.open_button.click()
    assert "Opened candidate" in panel.feedback.text() and panel.feedback.isVisibleTo(panel)
    wait_shown(w)
    w.act["undo"].trigger()                  # the candidate is no longer the robot
    assert not panel.feedback.isVisibleTo(panel)
    wait_shown(w)


def test_refused_trajectory_name_message_clears(make_window, qtbot, wait_shown):
    w = make_window(RobotSpec.from_sequence("2 3"))
    w.traj_list.add.click()
    wait_shown(w)
    w._list_edit(w.doc.rename_trajectory, "trajectory", "default")     # refused: exists
    assert w.traj_list.message.isVisibleTo(w.traj_list)
    assert "already exists" in w.status.currentMessage()
    w.assembly.select("module", 0)
    type_into(qtbot, w.param_form.fields["h_j"].spin, "400")
    wait_shown(w)
    assert not w.traj_list.message.isVisibleTo(w.traj_list)
    assert "already exists" not in w.status.currentMessage()


def test_a_project_given_on_the_command_line_opens_as_itself(tmp_path, qtbot):
    import shutil

    from mbmap.app.main import EXAMPLE, initial_document
    from mbmap.app.window import MainWindow

    path = tmp_path / "t3.h5"
    shutil.copyfile(EXAMPLE, path)
    doc, error = initial_document(str(path))
    assert error is None and doc.path == str(path) and doc.origin == "opened"
    w = MainWindow(doc, restore_layout=False)
    qtbot.addWidget(w)
    assert w.status.modified.text() == "no changes since opened"
    example, _ = initial_document(None)          # the bundled example: a new document
    assert example.path is None and example.origin == "new"
