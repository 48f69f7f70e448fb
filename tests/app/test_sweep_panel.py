"""Sweeps dock: the design sweeps stored in the project file (projects.sweep_store), their
table, the figure-against-figure plot with its Pareto front, and opening a candidate."""
import shutil

import h5py
import numpy as np
import pytest
from PySide6.QtCore import QPointF, Qt

from mbmap.app.widgets.sweep_panel import SweepPanel
from mbmap.module_library import RobotSpec
from mbmap.projects.h5file import save_project
from mbmap.projects.project import Project
from mbmap.projects.sweep_run import define_sweep, run_sweep
from mbmap.projects.sweep_store import pareto_front, read_sweep

FOREARM = {"name": "forearm", "grid": {"2.l1": [0.5, 0.6, 0.7], "2.r6": [0.5, 0.6],
                                       "payload.mass": [0.1, 4.8]},
           "effort_limits": [200, 300, 200, 20, 20, 10], "keep_best": 2}
LIMITS = {"name": "limits", "grid": {"1.q_min": [-2.0, 3.0]}, "figures": ["peak_effort", "mass"]}


def _project(path):
    save_project(Project.new(RobotSpec.from_sequence("2 8 5")), str(path))
    return str(path)


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    """A "2 8 5" project with two finished sweeps: "forearm" (12 candidates: 8 ok, 2 over
    the effort limits, 2 whose loop cannot close) and "limits" (2 candidates, the second
    with q_min above q_max, so its robot does not build)."""
    path = _project(tmp_path_factory.mktemp("sweeps") / "swept.h5")
    for definition in (FOREARM, LIMITS):
        define_sweep(path, definition)
        run_sweep(path, definition["name"], serial=True)
    return path


@pytest.fixture
def opened(make_window, swept, tmp_path):
    """A window on a copy of the swept project, opened through File → Open."""
    path = str(tmp_path / "copy.h5")
    shutil.copy(swept, path)
    w = make_window()
    assert w.files.open(path)
    return w


def _column(panel, header):
    """The shown texts of a column, in the view's row order."""
    model, proxy = panel.model, panel.proxy
    c = model.column_of(header)
    return [proxy.data(proxy.index(r, c)) for r in range(proxy.rowCount())]


def test_dock_shows_the_stored_sweeps(opened):
    w = opened
    panel = w.sweep_panel
    assert w.docks["sweeps"].windowTitle() == "Sweeps"
    assert isinstance(w.docks["sweeps"].widget(), SweepPanel)
    assert w.tabifiedDockWidgets(w.docks["analysis"]).count(w.docks["sweeps"]) == 1
    assert [panel.sweeps.itemText(i) for i in range(panel.sweeps.count())] == ["forearm", "limits"]
    table = read_sweep(w.doc.path, "forearm")
    assert panel.table.name == "forearm"
    assert panel.proxy.rowCount() == table.n_candidates == 12
    headers = [c.header for c in panel.model.columns]
    assert headers[:6] == ["#", "sequence", "status", "2.l1 [mm]", "2.r6 [mm]", "payload.mass [kg]"]
    assert "peak effort [N m]" in headers and "reach [mm]" in headers and headers[-1] == "reason"
    assert _column(panel, "2.l1 [mm]")[:2] == ["500", "500"]
    assert set(_column(panel, "sequence")) == {"2 8 5"}
    assert panel.status_label.text().startswith(
        "12 of 12 candidates evaluated, complete; 2 failed, 2 over a limit;")
    assert "Best by peak effort: #0" in panel.status_label.text()
    failed = int(np.nonzero(table.status == "failed")[0][0])
    ix = panel.proxy.index(failed, panel.model.column_of("peak effort [N m]"))
    assert panel.proxy.data(ix) == "—"
    assert panel.proxy.data(ix, Qt.ItemDataRole.ToolTipRole) == table.reason[failed]
    assert "loop cannot close" in _column(panel, "reason")[failed]
    panel.sweeps.setCurrentText("limits")
    assert panel.table.name == "limits" and panel.proxy.rowCount() == 2


def test_sorting_by_a_figure_is_numeric(opened):
    panel = opened.sweep_panel
    header = "peak effort [N m]"
    c = panel.model.column_of(header)
    for order in (Qt.SortOrder.AscendingOrder, Qt.SortOrder.DescendingOrder):
        panel.view.sortByColumn(c, order)
        texts = _column(panel, header)
        shown = [float(t) for t in texts if t != "—"]
        assert shown == sorted(shown, reverse=order == Qt.SortOrder.DescendingOrder)
        assert shown != [float(t) for t in sorted(texts) if t != "—"]   # not as strings
        assert texts[-2:] == ["—", "—"]                                   # failed ones last
    panel.view.sortByColumn(0, Qt.SortOrder.DescendingOrder)
    assert _column(panel, "#") == [str(i) for i in range(11, -1, -1)]
    panel.hide_failed.setChecked(True)
    assert panel.proxy.rowCount() == 10 and "failed" not in _column(panel, "status")


def test_plot_marks_the_pareto_front(opened):
    panel = opened.sweep_panel
    table = read_sweep(opened.doc.path, "forearm")
    assert (panel.x_axis.currentText(), panel.y_axis.currentText()) == ("peak_effort", "reach")
    for x, y in (("peak_effort", "reach"), ("peak_power", "min_manipulability")):
        panel.x_axis.setCurrentText(x)
        panel.y_axis.setCurrentText(y)
        ok = table.status == "ok"
        fx, fy = (np.where(ok, table.figure(n), np.nan) for n in (x, y))
        better = tuple(table.figure_better[table.figure_names.index(n)] for n in (x, y))
        expected = np.nonzero(pareto_front(fx, fy, better=better))[0]
        assert len(expected) >= 2
        assert sorted(panel.plot.front_indices) == list(expected)
        drawn = [p.data() for p in panel.plot.ok.points()] + list(panel.plot.front_indices)
        assert sorted(drawn) == list(np.nonzero(ok)[0])                 # failed not drawn
        over = [p.data() for p in panel.plot.over.points()]
        assert sorted(over) == list(np.nonzero(table.status == "over_limit")[0])
    axis = panel.plot.getPlotItem().getAxis
    assert (axis("bottom").labelText, axis("left").labelText) == ("peak power [W]",
                                                                  "min manipulability [m^3]")


def test_selecting_a_row_rings_its_point_and_clicking_a_point_selects_its_row(opened, qtbot):
    panel = opened.sweep_panel
    opened.docks["sweeps"].raise_()
    vb = panel.plot.getPlotItem().getViewBox()
    qtbot.waitUntil(lambda: vb.viewRange()[0][1] > 100)      # auto-ranged once painted
    panel.select_candidate(3)
    assert panel.selected() == 3 and panel.open_button.isEnabled()
    x, y = panel.plot.ring.getData()
    assert (list(x), list(y)) == ([panel.points["x"][3]], [panel.points["y"][3]])
    for target in (int(panel.plot.front_indices[0]), int(np.nonzero(panel.points["over"])[0][0])):
        pos = panel.plot.mapFromScene(vb.mapViewToScene(QPointF(panel.points["x"][target],
                                                                panel.points["y"][target])))
        qtbot.mouseClick(panel.plot.viewport(), Qt.MouseButton.LeftButton, pos=pos)
        assert panel.selected() == target
        assert list(panel.plot.ring.getData()[0]) == [panel.points["x"][target]]


def test_open_candidate_replaces_the_robot_and_undo_restores_it(opened, qtbot, wait_shown):
    w = opened
    panel = w.sweep_panel
    w.docks["sweeps"].raise_()
    before = w.doc.robot
    table = read_sweep(w.doc.path, "forearm")
    panel.select_candidate(4)
    panel.open_button.click()
    assert w.doc.robot == table.robot(4) != before
    assert w.doc.undo_stack.undoText() == "Open sweep candidate 4"
    assert "Opened candidate 4" in panel.feedback.text()
    wait_shown(w)
    w.act["undo"].trigger()
    assert w.doc.robot == before
    cell = panel.proxy.index(panel.proxy.row_of(5), 1)
    panel.view.scrollTo(cell)
    qtbot.waitUntil(lambda: panel.view.viewport().rect().contains(panel.view.visualRect(cell)))
    where = panel.view.visualRect(cell).center()
    qtbot.mouseClick(panel.view.viewport(), Qt.MouseButton.LeftButton, pos=where)
    qtbot.mouseDClick(panel.view.viewport(), Qt.MouseButton.LeftButton, pos=where)   # opens too
    assert w.doc.robot == table.robot(5)
    assert "over a limit" in panel.feedback.text()
    wait_shown(w)
    assert table.status[8] == "failed" and panel.open_candidate(8)   # it builds: it opens, and says so
    assert w.doc.robot == table.robot(8) and "failed in the sweep" in panel.feedback.text()
    wait_shown(w)


def test_candidate_whose_robot_does_not_build_is_refused(opened):
    w = opened
    panel = w.sweep_panel
    panel.sweeps.setCurrentText("limits")
    before, steps = w.doc.robot, w.doc.undo_stack.count()
    panel.select_candidate(1)
    assert not panel.open_candidate()
    assert w.doc.robot == before and w.doc.undo_stack.count() == steps
    assert not panel.feedback.isHidden()
    assert "Candidate 1 cannot be opened" in panel.feedback.text() and "q_min" in panel.feedback.text()
    assert "cannot be opened" in w.status.currentMessage()


def test_project_without_sweeps_shows_how_to_define_one(make_window, tmp_path):
    w = make_window()
    panel = w.sweep_panel
    assert panel.pages.currentWidget() is panel.hint
    assert "No sweeps in this project" in panel.hint.text() and "save the project" in panel.hint.text()
    path = _project(tmp_path / "plain.h5")
    assert w.files.open(path)
    assert panel.pages.currentWidget() is panel.hint
    assert "No sweeps in this project. Choose a sweep definition (JSON) with Define…" in panel.hint.text()
    assert f"mbmap sweep {path} --define SWEEP.json" in panel.hint.text()
    assert panel.sweeps.count() == 0 and not panel.sweeps.isEnabled()


def test_saving_and_reloading_refresh_the_dock(opened, tmp_path):
    w = opened
    panel = w.sweep_panel
    panel.select_candidate(2)
    moved = str(tmp_path / "moved.h5")
    assert w.files._write(moved)                                   # Save As: sweeps travel along
    assert panel.path == moved and panel.table.name == "forearm" and panel.selected() == 2
    define_sweep(moved, dict(LIMITS, name="again"))
    run_sweep(moved, "again", serial=True)
    panel.reload_button.click()
    assert [panel.sweeps.itemText(i) for i in range(panel.sweeps.count())] == ["again", "forearm", "limits"]
    assert panel.table.name == "forearm"


def test_damaged_or_missing_files_show_the_error(qtbot, swept, tmp_path):
    panel = SweepPanel()
    qtbot.addWidget(panel)
    panel.set_path(str(tmp_path / "gone.h5"))
    assert panel.pages.currentWidget() is panel.hint and "no such file" in panel.hint.text()
    junk = tmp_path / "junk.h5"
    junk.write_text("not a project")
    panel.set_path(str(junk))
    assert "not an HDF5 file" in panel.hint.text()
    broken = str(tmp_path / "broken.h5")
    shutil.copy(swept, broken)
    with h5py.File(broken, "a") as f:
        del f["sweeps/forearm/figures"]
        status = f["sweeps/limits/status"]
        del f["sweeps/limits/status"]
        f["sweeps/limits"].create_dataset("status", data=[b"ok"], dtype=status.dtype)
    panel.set_path(broken)
    assert panel.table is None and "damaged" in panel.hint.text()
    panel.sweeps.setCurrentText("limits")
    assert panel.table is None and "damaged" in panel.hint.text()
    assert not panel.open_candidate(0)


def test_a_sweep_not_run_yet_lists_its_candidates_as_pending(qtbot, tmp_path):
    path = _project(tmp_path / "todo.h5")
    define_sweep(path, {"name": "todo", "grid": {"2.l1": [0.5, 0.6]}})
    panel = SweepPanel()
    qtbot.addWidget(panel)
    opened = []
    panel.openRequested.connect(lambda robot, text: opened.append((robot, text)))
    panel.set_path(path)
    assert panel.status_label.text().startswith("0 of 2 candidates evaluated, incomplete")
    assert _column(panel, "status") == ["pending", "pending"]
    assert not panel.points["ok"].any() and not panel.points["front"].any()
    assert len(panel.plot.front_indices) == 0
    assert panel.open_candidate(1)
    assert opened == [(read_sweep(path, "todo").robot(1), "Open sweep candidate 1")]
