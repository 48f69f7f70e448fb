"""Palette, assembly and connection editing through the window's widgets."""
import math

import numpy as np
from PySide6.QtCore import QMimeData, QPoint, Qt
from PySide6.QtGui import QDropEvent

from mbmap.module_library import RobotSpec, all_types


def test_palette_lists_every_registered_type_with_picture_and_filter(make_window):
    w = make_window()
    names = w.palette.type_names()
    assert names == list(all_types())
    for i in range(w.palette.list.count()):
        item = w.palette.list.item(i)
        cls = all_types()[item.data(Qt.ItemDataRole.UserRole)]
        assert not item.icon().isNull()
        assert str(cls.number) in item.text() and f"{cls.dof} DOF" in item.text() or cls.dof == 0
    w.palette.filter.setText("seven")
    assert w.palette.type_names() == ["seven_bar"]
    w.palette.filter.setText("3")
    assert "elbow_revolute" in w.palette.type_names()


def test_double_click_appends_and_drop_inserts(make_window, wait_shown):
    w = make_window(RobotSpec.from_sequence("2 3"))
    item = w.palette.list.item(w.palette.type_names().index("wrist"))
    w.palette.list.itemActivated.emit(item)
    assert [m.type for m in w.doc.robot.modules] == ["base_revolute", "elbow_revolute", "wrist"]
    assert len(w.doc.robot.connections) == 2
    out = wait_shown(w)
    assert out.ok and out.model.n_active == 5
    assert w.assembly.current() == ("module", 2)

    # a palette drop onto the first module's upper half inserts before it
    mime = QMimeData()
    mime.setData("application/x-mbmap-module", b"constant_link")
    lst = w.assembly.list
    rect = lst.visualItemRect(lst.item(0))
    event = QDropEvent(rect.topLeft() + QPoint(5, 2), Qt.DropAction.CopyAction, mime,
                       Qt.MouseButton.LeftButton, Qt.KeyboardModifier.NoModifier)
    lst.dropEvent(event)
    assert w.doc.robot.modules[0].type == "constant_link"
    assert len(w.doc.robot.modules) == 4


def test_reorder_remove_duplicate(make_window, wait_shown):
    w = make_window(RobotSpec.from_sequence("2 3 5"))
    w.assembly.select("module", 0)
    w.assembly.down.click()
    assert [m.type for m in w.doc.robot.modules] == ["elbow_revolute", "base_revolute", "wrist"]
    assert w.assembly.current() == ("module", 1)
    w.assembly.duplicate.click()
    assert [m.type for m in w.doc.robot.modules] == ["elbow_revolute", "base_revolute",
                                                      "base_revolute", "wrist"]
    w.assembly.remove.click()
    assert len(w.doc.robot.modules) == 3
    w.assembly.moveRequested.emit(2, 0)           # what a drag of the wrist to the top does
    assert w.doc.robot.modules[0].type == "wrist"
    assert wait_shown(w).ok


def test_boundary_edits_connection_in_degrees(make_window, wait_shown):
    w = make_window(RobotSpec.from_sequence("2 3 5"))
    before = wait_shown(w).result["tool_position"].copy()
    w.assembly.select("boundary", 1)
    assert w.editor.currentWidget() is w.connection_form
    field = w.connection_form.fields[0]
    assert field.spin.suffix().strip() == "°"
    field.spin.setValue(30.0)
    assert math.isclose(w.doc.robot.connections[1][0], math.radians(30.0))
    assert w.doc.robot.connections[0] == (0.0, 0.0, 0.0)
    out = wait_shown(w)
    assert not np.allclose(out.result["tool_position"], before)
    assert "30°" in w.assembly.list.item(3).text()
