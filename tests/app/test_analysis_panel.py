"""Design analysis dock: reach map (workspace_map) and candidate comparison (projects.compare)."""
import numpy as np

from mbmap.app.widgets.analysis_panel import CURRENT, REACH_SAMPLES, AnalysisPanel
from mbmap.module_library import RobotSpec
from mbmap.projects.compare import FIGURES


def test_dock_exists_and_follows_the_robot(make_window):
    w = make_window()
    dock = w.docks["analysis"]
    assert dock.windowTitle() == "Design analysis"
    assert isinstance(dock.widget(), AnalysisPanel)
    panel = w.analysis_panel
    assert [panel.tabs.tabText(i) for i in range(panel.tabs.count())] == ["Reach", "Compare",
                                                                          "Actuator failures"]
    assert panel.robot == w.doc.robot
    assert panel.sequences.text() == "2 8 5"          # the T3-776 example's module sequence


def test_reach_map_on_the_example_fills_both_views(make_window):
    w = make_window()                                  # the bundled T3-776 example
    panel = w.analysis_panel
    panel.reach_button.click()
    assert panel.reach_error.isHidden()
    valid = np.asarray(panel.reach["valid"])
    assert valid.size == REACH_SAMPLES
    n = int(valid.sum())
    assert n > 0
    for scatter in panel.scatters.values():
        x, y = scatter.getData()
        assert len(x) == len(y) == n
    assert panel.reach_label.text().startswith(f"{n} of {REACH_SAMPLES} sampled poses assemble")
    assert "manipulability max" in panel.reach_label.text()


def test_compare_fills_table_and_names_best(make_window):
    w = make_window(RobotSpec.from_sequence("2 3 3 5"))
    panel = w.analysis_panel
    panel.sequences.setText("2 3 3 5; 2 8 5")
    panel.compare_button.click()
    assert panel.compare_error.isHidden(), panel.compare_error.text()
    t = panel.table
    assert t.columnCount() == 3 and t.rowCount() == len(FIGURES)
    labels = [t.horizontalHeaderItem(j).text() for j in range(3)]
    assert labels == [CURRENT, "2 3 3 5", "2 8 5"]
    assert t.verticalHeaderItem(0).text() == "peak effort [N m]"
    row = [k for k, _ in FIGURES].index("peak_effort")
    values = [float(t.item(row, j).text()) for j in range(3)]
    assert all(v > 0 for v in values)
    best = labels[int(np.argmin([r["peak_effort"] for r in panel.rows]))]
    assert "Smallest peak effort" in panel.best_label.text() and best in panel.best_label.text()


def test_bad_sequence_shows_error_and_keeps_table(make_window):
    w = make_window(RobotSpec.from_sequence("2 3 3 5"))
    panel = w.analysis_panel
    panel.sequences.setText("2 8 5")
    assert panel.compare()
    before = panel.table.item(0, 1).text()
    panel.sequences.setText("2 99")
    assert not panel.compare()                          # no exception escapes
    assert not panel.compare_error.isHidden() and "99" in panel.compare_error.text()
    assert panel.table.columnCount() == 2 and panel.table.item(0, 1).text() == before
    panel.sequences.setText("2 8 5")                    # a good comparison clears the error
    assert panel.compare() and panel.compare_error.isHidden()


def test_out_of_reach_candidate_is_reported(make_window):
    w = make_window()                                   # T3-776: "2 3 3 5" cannot follow its tool path
    panel = w.analysis_panel
    panel.sequences.setText("2 3 3 5")
    assert not panel.compare()
    assert "out of reach" in panel.compare_error.text()


def test_results_of_an_earlier_robot_are_marked_not_current(make_window, qtbot):
    from PySide6.QtCore import Qt

    from .test_undo_status import focus, type_into

    w = make_window(RobotSpec.from_sequence("2 3 3 5"))
    panel = w.analysis_panel
    panel.reach_button.click()
    panel.sequences.setText("2 8 5")
    panel.compare_button.click()
    marks = (panel.reach_stale, panel.compare_stale)
    assert all(m.current and not m.greyed for m in marks)
    w.assembly.select("module", 1)
    spin = w.param_form.fields["h_j"].spin
    focus(w, qtbot, spin)
    type_into(qtbot, spin, "90")                            # the elbow's joint height [mm]
    assert w.doc.robot != panel._reach_for                 # the edit reached the document
    for m in marks:
        assert not m.current and m.greyed and not m.banner.isHidden()
        assert "compute it again" in m.banner.text()
    assert not panel.reach_plots.isEnabled() and not panel.table.isEnabled()
    qtbot.keyClick(spin.lineEdit(), Qt.Key.Key_Z, Qt.KeyboardModifier.ControlModifier)   # undo
    assert w.doc.robot == panel._reach_for
    assert all(m.current and not m.greyed for m in marks)
    assert panel.reach_plots.isEnabled() and panel.table.isEnabled()


def test_actuator_failures_tab_runs_every_single_failure(make_window, qtbot):
    """A base turn and the four-legged shoulder: clicking "Run failure cases" lists the base
    turn as not carried and, for each failed shoulder leg, the other four actuators' peak and
    RMS — the engine's figures; switching to "locked" runs again."""
    from PySide6.QtCore import Qt
    from mbmap.engine.redundant import single_failures
    w = make_window(RobotSpec.from_sequence("2 12"))
    panel = w.analysis_panel
    panel.tabs.setCurrentWidget(panel.failures)
    tab = panel.failures
    qtbot.mouseClick(tab.run_button, Qt.MouseButton.LeftButton)
    assert tab.summary.text() == "4 of 5 single failures carried"
    assert tab.table.rowCount() == 1 + 4 * 4
    assert tab.table.item(0, 0).text() == "1_base_revolute/turn"
    assert tab.table.item(0, 1).text() == "NOT CARRIED" and "t = " in tab.table.item(0, 2).text()
    a = w.outcome.result.arrays
    case = single_failures(w.outcome.model, a["time"], a["q"], a["qd"], a["qdd"])[1]
    e = case.effort[:, 2]
    assert tab.table.item(2, 0).text() == "2_four_leg_shoulder/base1"
    assert tab.table.item(2, 1).text() == "2_four_leg_shoulder/base2"
    assert float(tab.table.item(2, 4).text()) == float(f"{np.sqrt(np.mean(e * e)):.4g}")
    tab.mode.setCurrentIndex(tab.mode.findData("locked"))
    qtbot.mouseClick(tab.run_button, Qt.MouseButton.LeftButton)
    assert tab.summary.text().endswith("single failures carried")
