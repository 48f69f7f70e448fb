"""One path from the document to the screen: after every change of the document each panel
shows the robot, joints, curves and samples the document holds (issue reproductions)."""
import os

from PySide6.QtCore import QMimeData, QPoint, Qt
from PySide6.QtGui import QDropEvent
from PySide6.QtWidgets import QDialog, QFileDialog

from mbmap.app.widgets.new_wizard import NewProjectWizard

from .facts import assert_consistent

EXAMPLES = os.path.join(os.path.dirname(__file__), "..", "..", "resources", "examples")


def focus(w, qtbot, widget):
    """Give `widget` the keyboard focus in an active window (window shortcuts need one; under
    a bare X server without a window manager the window must be activated first)."""
    w.activateWindow()
    qtbot.waitUntil(w.isActiveWindow, timeout=3000)
    widget.setFocus()


def new_project(w, monkeypatch, sequence):
    """File → New with `sequence` typed in the wizard."""
    monkeypatch.setattr(NewProjectWizard, "exec", lambda self: (
        self.robot_page.text.setText(sequence), QDialog.DialogCode.Accepted)[1])
    w.act["new"].trigger()


def activate_palette(w, qtbot, type_name):
    """Double-click a palette entry (what the designer does to append it)."""
    lst = w.palette.list
    item = lst.item(w.palette.type_names().index(type_name))
    lst.scrollToItem(item)
    rect = lst.visualItemRect(item)
    qtbot.mouseClick(lst.viewport(), Qt.MouseButton.LeftButton, pos=rect.center())
    qtbot.mouseDClick(lst.viewport(), Qt.MouseButton.LeftButton, pos=rect.center())


def drop_palette(w, type_name):
    mime = QMimeData()
    mime.setData("application/x-mbmap-module", type_name.encode())
    lst = w.assembly.list
    pos = lst.viewport().rect().bottomLeft() + QPoint(5, -5)
    lst.dropEvent(QDropEvent(pos, Qt.DropAction.CopyAction, mime, Qt.MouseButton.LeftButton,
                             Qt.KeyboardModifier.NoModifier))


def test_removing_a_second_wrist_updates_every_panel(make_window, qtbot, monkeypatch,
                                                      wait_shown):
    w = make_window()
    new_project(w, monkeypatch, "2")
    wait_shown(w)
    drop_palette(w, "parallel_elbow")
    wait_shown(w)
    activate_palette(w, qtbot, "elbow_revolute")
    activate_palette(w, qtbot, "wrist")
    lst = w.palette.list
    lst.setCurrentRow(w.palette.type_names().index("wrist"))
    focus(w, qtbot, lst)
    qtbot.keyClick(lst, Qt.Key.Key_Return)
    wait_shown(w)
    assert [m.type for m in w.doc.robot.modules][-2:] == ["wrist", "wrist"]
    w.assembly.select("module", len(w.doc.robot.modules) - 1)
    focus(w, qtbot, w.assembly.list)
    qtbot.keyClick(w.assembly.list, Qt.Key.Key_Delete)
    assert [m.type for m in w.doc.robot.modules][-1] == "wrist"
    assert len(w.doc.robot.modules) == 4
    out = wait_shown(w)
    assert out.ok
    assert not [p for p in w.problems.problems if p.severity == "error"]
    assert_consistent(w)
    w.act["undo"].trigger()
    wait_shown(w)
    assert_consistent(w)
    w.act["redo"].trigger()
    wait_shown(w)
    assert_consistent(w)


def test_opening_a_project_replaces_every_panel(make_window, monkeypatch, wait_shown):
    w = make_window()
    new_project(w, monkeypatch, "9 3 5")
    wait_shown(w)
    path = os.path.abspath(os.path.join(EXAMPLES, "five_bar_arm.h5"))
    monkeypatch.setattr(QFileDialog, "getOpenFileName", lambda *a, **k: (path, ""))
    w.act["open"].trigger()
    wait_shown(w)
    assert "five" in w.windowTitle().lower()
    assert len(w.doc.snapshot.names) == 2
    assert_consistent(w)
    assert w.status.modified.text() == "no changes since opened"


def test_a_failing_panel_is_reported_and_the_others_still_update(make_window, qtbot,
                                                                  monkeypatch, wait_shown):
    w = make_window()
    new_project(w, monkeypatch, "2 3")
    wait_shown(w)

    def broken(*_a, **_k):
        raise RuntimeError("cannot draw")
    monkeypatch.setattr(w.actuator_form, "set_robot", broken)
    activate_palette(w, qtbot, "wrist")
    out = wait_shown(w)
    display = [p for p in w.problems.problems if p.stage == "display"]
    assert display and "actuators" in display[0].message and "cannot draw" in display[0].message
    assert "error" in w.status.problems.text()
    assert out.ok and w.plots.current and w.summary.current
    names = tuple(w.doc.robot.build().active_names)
    assert tuple(w.traj_editor.model.active_names) == names
    assert [k.split("/", 1)[1] for k in w.plots.curves if k.startswith("q/")] == list(names)
    assert w.summary.summary.n_samples == out.result.n_samples
