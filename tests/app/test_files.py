"""New (wizard), Save/Open round trip, recent files, exports, the unsaved-changes prompt."""
import os

import numpy as np
import pytest
from PySide6.QtWidgets import QDialog, QFileDialog, QMessageBox

from mbmap.app.widgets.new_wizard import NewProjectWizard
from mbmap.module_library import RobotSpec


def test_wizard_accepts_a_module_sequence(qtbot):
    wiz = NewProjectWizard()
    qtbot.addWidget(wiz)
    page = wiz.robot_page
    page.text.setText("2 8 5")
    assert page.isComplete()
    assert [m.type for m in wiz.robot().modules] == ["base_revolute", "seven_bar", "wrist"]
    page.text.setText("2 99")
    assert not page.isComplete() and "99" in page.status.text()
    page.text.setText("base_revolute, elbow_revolute")
    robot = wiz.robot()
    spec = wiz.trajectory(robot.build())
    assert spec.kind == "quintic" and spec.rate == 500.0


def test_new_replaces_document(make_window, monkeypatch):
    w = make_window()
    monkeypatch.setattr(NewProjectWizard, "exec", lambda self: (self.robot_page.text.setText("2 3 3 5"),
                                                                 QDialog.DialogCode.Accepted)[1])
    assert w.files.new()
    assert [m.type for m in w.doc.robot.modules] == ["base_revolute", "elbow_revolute",
                                                      "elbow_revolute", "wrist"]
    assert not w.doc.dirty and w.doc.undo_stack.count() == 0


def test_save_open_round_trip_with_results(make_window, qtbot, tmp_path, monkeypatch, wait_shown):
    w = make_window(RobotSpec.from_sequence("2 8 5"))
    w.assembly.select("module", 0)
    w.param_form.fields["h_j"].spin.setValue(420.0)
    with qtbot.waitSignal(w.service.runFinished, timeout=20000):
        w.run_full()
    full = w.outcome.result
    path = str(tmp_path / "arm.h5")
    monkeypatch.setattr(QFileDialog, "getSaveFileName", lambda *a, **k: (path, ""))
    assert w.files.save()
    assert os.path.exists(path) and not w.doc.dirty and path in w.windowTitle()
    robot, specs = w.doc.robot, w.doc.snapshot.trajectories

    w2 = make_window(RobotSpec.from_sequence("2 3"))
    assert w2.files.open(path)
    assert w2.doc.robot == robot and w2.doc.snapshot.trajectories == specs
    out = wait_shown(w2)
    assert not out.preview and out.ok                   # the stored result, shown as is
    assert np.allclose(out.result["effort"], full["effort"])
    assert w2.files.recent()[0] == os.path.abspath(path)
    assert w2.recent_menu.actions()


def test_open_bad_file_shows_message(make_window, tmp_path, monkeypatch):
    w = make_window()
    bad = tmp_path / "bad.h5"
    bad.write_text("not hdf5")
    shown = []
    monkeypatch.setattr(QMessageBox, "warning", lambda *a, **k: shown.append(a[2]))
    assert not w.files.open(str(bad))
    assert shown and "bad.h5" in shown[0]


def test_exports(make_window, tmp_path):
    w = make_window(RobotSpec.from_sequence("2 3"))
    csv = str(tmp_path / "r.csv")
    assert w.files.export_results("csv", csv)
    header = open(csv).readline()
    assert header.startswith("time") and "effort" in header
    h5 = str(tmp_path / "r.h5")
    assert w.files.export_results("hdf5", h5) and os.path.getsize(h5) > 0
    png = str(tmp_path / "p.png")
    assert w.files.export_plots(png)
    assert open(png, "rb").read(8) == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("answer, closes", [(QMessageBox.StandardButton.Cancel, False),
                                            (QMessageBox.StandardButton.Discard, True)])
def test_unsaved_changes_prompt_on_close(make_window, monkeypatch, answer, closes):
    w = make_window(RobotSpec.from_sequence("2 3"))
    asked = []
    monkeypatch.setattr(QMessageBox, "question", lambda *a, **k: asked.append(a[1]) or answer)
    w.close()
    assert asked == []                                   # clean: no question
    w.show()
    w.insert_module("wrist")
    assert w.doc.dirty and "unsaved" in w.status.modified.text()
    w.close()
    assert asked == ["Unsaved changes"]
    assert w.isVisible() != closes
