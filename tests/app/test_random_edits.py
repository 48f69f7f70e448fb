"""200 random edits, undos, redos, module insertions and removals, project opens, New and
trajectory selections through the window's widgets (seeded); after each, every panel shows the
document's joints, curves and number of samples."""
import os
import random

from PySide6.QtCore import Qt
from PySide6.QtWidgets import QDialog, QFileDialog

from mbmap.app.widgets.new_wizard import NewProjectWizard

from .facts import assert_consistent
from .test_refresh import EXAMPLES, activate_palette, focus

TYPES = ("elbow_revolute", "wrist", "constant_link", "parallel_elbow", "prismatic")
FILES = ("five_bar_arm.h5", "scara.h5", "puma560.h5")


def edit_a_parameter(w, qtbot, rng):
    robot = w.doc.robot
    w.assembly.select("module", rng.randrange(len(robot.modules)))
    fields = sorted(w.param_form.fields)
    if fields:
        field = w.param_form.fields[rng.choice(fields)]
        if hasattr(field, "spin"):
            field.spin.setValue(field.spin.value() * rng.uniform(0.7, 1.3) + rng.uniform(-1, 1))
        else:               # a choice (a switch such as link_data_only, an assembly branch)
            field.setCurrentIndex(rng.randrange(field.count()))


def insert(w, qtbot, rng):
    activate_palette(w, qtbot, rng.choice(TYPES))


def remove(w, qtbot, rng):
    if len(w.doc.robot.modules) > 1:
        w.assembly.select("module", rng.randrange(len(w.doc.robot.modules)))
        focus(w, qtbot, w.assembly.list)
        qtbot.keyClick(w.assembly.list, Qt.Key.Key_Delete)


def undo(w, qtbot, rng):
    w.act["undo"].trigger()


def redo(w, qtbot, rng):
    w.act["redo"].trigger()


def open_example(w, qtbot, rng):
    path = os.path.abspath(os.path.join(EXAMPLES, rng.choice(FILES)))
    QFileDialog.getOpenFileName = staticmethod(lambda *a, **k: (path, ""))
    w.act["open"].trigger()


def select_trajectory(w, qtbot, rng):
    table = w.traj_list.table
    row = rng.randrange(table.rowCount())
    table.scrollToItem(table.item(row, 0))
    qtbot.mouseClick(table.viewport(), Qt.MouseButton.LeftButton,
                     pos=table.visualItemRect(table.item(row, 1)).center())


def new_project(w, qtbot, rng):
    sequence = rng.choice(("2 3 5", "9 3", "2 8", "2 3"))
    NewProjectWizard.exec = lambda self: (self.robot_page.text.setText(sequence),
                                          QDialog.DialogCode.Accepted)[1]
    w.act["new"].trigger()


STEPS = (edit_a_parameter, edit_a_parameter, insert, remove, undo, undo, redo, open_example,
         select_trajectory, new_project)


def test_random_edits_keep_every_panel_current(make_window, qtbot, wait_shown, monkeypatch):
    monkeypatch.setattr(QFileDialog, "getOpenFileName", QFileDialog.getOpenFileName)
    monkeypatch.setattr(NewProjectWizard, "exec", NewProjectWizard.exec)   # both put back
    rng = random.Random(12)
    w = make_window()
    done = []
    for k in range(200):
        step = rng.choice(STEPS)
        step(w, qtbot, rng)
        done.append(step.__name__)
        wait_shown(w)
        try:
            assert_consistent(w)
        except AssertionError as exc:
            raise AssertionError(f"after step {k + 1} ({done[-5:]}): {exc}") from exc
