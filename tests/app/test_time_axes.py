"""Every time axis follows the trajectory's duration."""
from PySide6.QtCore import Qt

from mbmap.module_library import RobotSpec


def type_into(qtbot, spin, text):
    spin.setFocus()
    spin.selectAll()
    qtbot.keyClicks(spin, text)
    qtbot.keyClick(spin, Qt.Key.Key_Return)


def x_ranges(w):
    plots = list(w.plots.plots.values()) + list(w.traj_editor.plots)
    return [p.vb.viewRange()[0] for p in plots]


def test_time_axes_follow_the_duration(make_window, qtbot, wait_shown):
    w = make_window(RobotSpec.from_sequence("2 3"))
    w.docks["trajectory"].raise_()
    for T in (1.5, 25.0, 3.0, 1.0):
        type_into(qtbot, w.traj_editor.duration, f"{T}")
        wait_shown(w)
        qtbot.wait(50)
        for lo, hi in x_ranges(w):
            assert abs(lo) <= 0.05 * T and abs(hi - T) <= 0.05 * T, (T, lo, hi)
