"""The actuator-selection dock, driven as a designer does: click Select drives, pick a joint,
read its candidates and torque–speed plot, type a catalogue path, store in the project."""
import shutil

import numpy as np
import pytest
from PySide6.QtCore import Qt

from mbmap.app.main import EXAMPLE
from mbmap.app.widgets.drive_panel import DrivePanel
from mbmap.engine.drives import envelope_torque
from mbmap.projects import drive_store
from mbmap.projects.drive_catalog import read_catalog

from .conftest import settle


def click(qtbot, widget):
    qtbot.mouseClick(widget, Qt.MouseButton.LeftButton)


def click_row(qtbot, table, row):
    rect = table.visualItemRect(table.item(row, 0))
    qtbot.mouseClick(table.viewport(), Qt.MouseButton.LeftButton, pos=rect.center())


def test_select_fills_choice_candidates_and_plot(make_window, qtbot):
    w = make_window()                                   # the bundled T3-776 example
    w.docks["drives"].raise_()
    assert w.docks["drives"].windowTitle() == "Actuator selection"
    panel = w.drive_panel
    assert isinstance(panel, DrivePanel)
    click(qtbot, panel.select_button)
    sel = panel.selection
    assert sel is not None and sel.feasible
    assert panel.choice.rowCount() == 6
    assert [panel.choice.item(j, 1).text() for j in range(6)] == [d.name for d in sel.drives]
    assert "fixed point after 2 passes" in panel.status.text()
    assert "illustrative" in panel.status.text()
    assert not panel.store_button.isEnabled()          # the example has no project file
    click_row(qtbot, panel.choice, 1)
    assert panel.selected_joint() == 1
    assert panel.candidates.rowCount() == len(sel.candidates[1])
    assert panel.candidates.item(0, 0).text() == sel.drives[1].name
    assert panel.candidates.item(0, 4).text() == "yes"
    assert "2_seven_bar/A" in panel.plot.titleLabel.text
    items = panel.plot.listDataItems()
    assert len(items) == 2 + len(panel.checks)          # envelope, continuous, one per trajectory
    x, y = items[0].getData()
    motor = sel.drives[1].motor
    assert y[:-1] == pytest.approx(envelope_torque([motor], (x[:-1] * 2 * np.pi / 60)[:, None])[:, 0])
    assert (x[-1], y[-1]) == pytest.approx((motor.max_speed * 60 / (2 * np.pi), 0.0))
    px, py = items[2].getData()
    assert len(px) == len(panel.checks["default"]["time"]) and np.all(py >= 0)


def test_a_typed_bad_catalogue_is_named_and_nothing_breaks(make_window, qtbot, tmp_path):
    w = make_window()
    panel = w.drive_panel
    bad = tmp_path / "m.csv"
    bad.write_text("name, ratio\nx, 3\n")
    panel.motors.clear()
    qtbot.keyClicks(panel.motors, str(bad))
    click(qtbot, panel.select_button)
    assert panel.selection is None
    assert str(bad) in panel.status.text() and "unknown column 'ratio'" in panel.status.text()
    assert "c00000" in panel.status.styleSheet()


def test_store_in_project_and_stale_after_an_edit(qtbot, settings, tmp_path):
    from mbmap.app.main import initial_document
    from mbmap.app.window import MainWindow
    path = tmp_path / "t3.h5"
    shutil.copy(EXAMPLE, path)
    doc, error = initial_document(str(path))
    assert error is None
    w = MainWindow(doc, settings=settings, restore_layout=False)
    qtbot.addWidget(w)
    w.show()
    settle(qtbot, w)
    panel = w.drive_panel
    assert "stores no selection" in panel.status.text()
    panel.objective.setCurrentText("margin")
    click(qtbot, panel.select_button)
    assert panel.store_button.isEnabled()
    click(qtbot, panel.store_button)
    stored = drive_store.read_selection(path)
    assert stored["stale"] == [] and stored["attrs"]["objective"] == "margin"
    assert stored["attrs"]["motors"] == [d.motor.name for d in panel.selection.drives]
    assert {m.name for m in read_catalog(panel.motors.text(), "motors")} >= set(stored["attrs"]["motors"])
    w.doc.edit_robot(w.doc.robot.with_param(1, "l1", 0.5), "longer upper arm")
    assert "changed since this selection" in panel.status.text()
    assert not panel.store_button.isEnabled()
    w.doc.undo_stack.setClean()
    w.service.cancel()
    w.service.wait(5000)


def test_a_joint_nothing_fits_shows_in_red_with_the_missed_rating(make_window, qtbot, tmp_path):
    w = make_window()
    panel = w.drive_panel
    tiny = tmp_path / "tiny.csv"
    tiny.write_text("name, rated_torque [N m], peak_torque [N m], no_load_speed [rpm], "
                    "max_speed [rpm], rotor_inertia [kg cm^2], torque_constant [N m/A], "
                    "resistance [ohm], mass [kg]\nTiny, 0.01, 0.03, 8000, 8000, 0.005, 0.012, 1.2, 0.05\n")
    panel.motors.setText("")
    qtbot.keyClicks(panel.motors, str(tiny))
    click(qtbot, panel.select_button)
    assert panel.selection is not None and not panel.selection.feasible
    assert panel.status.text().startswith("No drive fits joint 1 (1_base_revolute/turn)")
    assert "c00000" in panel.status.styleSheet() and not panel.store_button.isEnabled()
    cell = panel.choice.item(0, 4)
    assert cell.text().startswith("DOES NOT FIT: ") and " > " in cell.text()
    assert cell.foreground().color() == Qt.GlobalColor.red
    shown_red = [j for j in range(6) if panel.choice.item(j, 4).text().startswith("DOES NOT FIT")]
    assert shown_red == [j for j, _ in panel.selection.shortfalls()]
