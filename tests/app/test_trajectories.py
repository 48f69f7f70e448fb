"""Several trajectories per project: the Trajectories list (add, duplicate, rename, remove, each
undoable), selection driving the editor, plots, summary and 3D view, and saving all of them
with the stored results of the ones not selected."""
import shutil

import numpy as np
from PySide6.QtWidgets import QFileDialog

from mbmap.app import bridge
from mbmap.app.main import EXAMPLE
from mbmap.module_library import RobotSpec
from mbmap.projects.h5file import load_project, read_result


def _names(w):
    return w.doc.snapshot.names


def _row(w, name):
    table = w.traj_list.table
    return next(r for r in range(table.rowCount()) if table.item(r, 0).text() == name)


def _select(w, name):
    w.traj_list.table.selectRow(_row(w, name))
    assert w.doc.snapshot.current == name


def _rename_in_table(qtbot, w, old, new):
    """Type a new name over `old` in the list, as a double-click edit does."""
    w.traj_list.table.item(_row(w, old), 0).setText(new)
    qtbot.wait(20)                      # the rename is reported once the editor is done


def test_add_duplicate_rename_remove_and_undo(make_window, qtbot):
    w = make_window(RobotSpec.from_sequence("2 3"))
    tl, stack = w.traj_list, w.doc.undo_stack
    assert _names(w) == ("default",) and not tl.remove.isEnabled()
    tl.add.click()
    assert _names(w) == ("default", "trajectory") and w.doc.snapshot.current == "trajectory"
    assert w.doc.snapshot.trajectory == bridge.default_spec(w.doc.robot.build())
    tl.duplicate.click()
    assert _names(w) == ("default", "trajectory", "trajectory copy")
    assert dict(w.doc.snapshot.trajectories)["trajectory copy"] == w.doc.snapshot.trajectory
    _rename_in_table(qtbot, w, "trajectory copy", "fast move")
    assert _names(w) == ("default", "trajectory", "fast move")
    assert w.doc.snapshot.current == "fast move" and tl.table.rowCount() == 3
    _select(w, "default")
    assert tl.remove.isEnabled()
    tl.remove.click()
    assert _names(w) == ("trajectory", "fast move") and w.doc.snapshot.current == "trajectory"
    assert stack.count() == 4                      # selecting is not an undo step
    for _ in range(4):
        stack.undo()
    assert _names(w) == ("default",) and not w.doc.dirty
    assert tl.table.rowCount() == 1 and tl.table.item(0, 0).text() == "default"
    for _ in range(4):
        stack.redo()
    assert _names(w) == ("trajectory", "fast move")
    stack.undo()
    assert _names(w) == ("default", "trajectory", "fast move")
    assert w.doc.snapshot.current == "default"     # undo goes back to where the edit was made


def test_bad_names_and_removing_the_last_are_refused(make_window, qtbot):
    w = make_window(RobotSpec.from_sequence("2 3"))
    tl = w.traj_list
    tl.add.click()
    before, count = w.doc.snapshot, w.doc.undo_stack.count()
    for bad, words in (("a/b", "not allowed"), (".hidden", "not allowed"), ("", "not allowed"),
                       ("default", "already exists"), ("x" * 101, "not allowed")):
        _rename_in_table(qtbot, w, "trajectory", bad)
        assert w.doc.snapshot == before and w.doc.undo_stack.count() == count
        assert words in tl.message.text() and tl.message.isVisibleTo(tl)
        assert tl.table.item(_row(w, "trajectory"), 0).text() == "trajectory"   # put back
    w.doc.remove_trajectory("trajectory")
    w._list_edit(w.doc.remove_trajectory, "default")
    assert _names(w) == ("default",) and "at least one" in tl.message.text()


def test_selection_drives_editor_plots_summary_and_view(make_window, wait_shown):
    robot = RobotSpec.from_sequence("2 3")
    w = make_window(robot)
    assert len(w.plots.t) == 1001
    short = bridge.spec_with(bridge.default_spec(robot.build()), rate=None, n_samples=301)
    w.doc.add_trajectory("short", short)
    out = wait_shown(w)
    assert out.snapshot.current == "short" and out.result.n_samples == 301
    assert len(w.plots.t) == 301 and len(w.view3d.result["time"]) == 301
    assert w.summary.header.text().startswith("<b>short:")
    assert w.traj_editor.spec == short and w.traj_editor.samples.value() == 301
    table = w.traj_list.table
    assert [table.item(r, 3).text() for r in range(2)] == ["1,001", "301"]
    assert [table.item(r, 4).text() for r in range(2)] == ["missing", "missing"]
    _select(w, "default")
    wait_shown(w)
    assert len(w.plots.t) == 1001 and len(w.view3d.result["time"]) == 1001
    assert "default" in w.summary.header.text() and w.traj_editor.spec != short


def test_run_full_runs_the_selected_trajectory(make_window, qtbot, wait_shown):
    robot = RobotSpec.from_sequence("2 3")
    w = make_window(robot)
    short = bridge.spec_with(w.doc.snapshot.trajectory, rate=None, n_samples=51)
    w.doc.add_trajectory("short", short)
    wait_shown(w)
    with qtbot.waitSignal(w.service.runFinished, timeout=20000) as blocker:
        w.run_full()
    assert blocker.args[0].snapshot.current == "short" and not w.outcome.preview
    assert w.traj_list.table.item(_row(w, "short"), 4).text() == "current"
    assert w.traj_list.table.item(_row(w, "default"), 4).text() == "missing"
    w.doc.edit_trajectory(bridge.spec_with(w.doc.snapshot.trajectory, n_samples=61), "samples")
    assert w.traj_list.table.item(_row(w, "short"), 4).text() == "stale"


def test_module_edit_remakes_every_trajectory(make_window):
    w = make_window(RobotSpec.from_sequence("2 3"))
    w.traj_list.add.click()
    w.insert_module("wrist")
    assert [sp.n_joints for _n, sp in w.doc.snapshot.trajectories] == [5, 5]
    assert "trajectories were remade" in w.status.currentMessage()
    w.doc.undo_stack.undo()
    assert [sp.n_joints for _n, sp in w.doc.snapshot.trajectories] == [2, 2]


def test_save_writes_every_trajectory(make_window, qtbot, tmp_path, monkeypatch):
    w = make_window(RobotSpec.from_sequence("2 3"))
    w.traj_list.add.click()
    w.traj_list.duplicate.click()
    _rename_in_table(qtbot, w, "trajectory copy", "copy")
    w.doc.edit_trajectory(bridge.spec_with(w.doc.snapshot.trajectory, rate=250.0), "rate")
    path = str(tmp_path / "many.h5")
    monkeypatch.setattr(QFileDialog, "getSaveFileName", lambda *a, **k: (path, ""))
    assert w.files.save()
    project = load_project(path)
    assert list(project.trajectories) == ["default", "trajectory", "copy"]
    assert project.trajectories == dict(w.doc.snapshot.trajectories)
    assert project.trajectories["copy"].rate == 250.0


def test_stored_results_of_other_trajectories_survive_a_save(make_window, qtbot, tmp_path,
                                                              wait_shown):
    path = str(tmp_path / "t3.h5")
    shutil.copy(EXAMPLE, path)
    original = load_project(path)
    assert {n: original.status(n) for n in original.results} == {"default": "current",
                                                                "reach": "current"}
    reach_before = read_result(path, "reach")
    w = make_window(RobotSpec.from_sequence("2 3"))
    assert w.files.open(path)
    assert wait_shown(w).snapshot.current == "default"
    _select(w, "reach")
    out = wait_shown(w)                      # the stored result, read when first selected
    assert not out.preview and out.result.n_samples == 151
    assert np.array_equal(out.result["effort"], reach_before["effort"])
    _select(w, "default")
    w.doc.edit_trajectory(bridge.spec_with(w.doc.snapshot.trajectory, rate=50.0), "rate")
    assert w.traj_list.table.item(_row(w, "default"), 4).text() == "stale"
    assert w.files.save()
    saved = load_project(path)
    assert saved.status("reach") == "current" and saved.status("default") == "stale"
    assert np.array_equal(read_result(path, "reach")["effort"], reach_before["effort"])
    with qtbot.waitSignal(w.service.runFinished, timeout=20000):
        w.run_full()
    assert w.files.save()
    saved = load_project(path)
    assert saved.status("default") == "current" and saved.status("reach") == "current"
    assert saved.results["default"].n_samples == 101
    w.doc.rename_trajectory("reach", "reach 2")        # the stored result follows the name
    assert w.traj_list.table.item(_row(w, "reach 2"), 4).text() == "current"
    assert w.files.save()
    assert load_project(path).status("reach 2") == "current"


def test_a_run_finishing_after_another_is_selected_is_kept_not_shown(make_window, qtbot,
                                                                       wait_shown):
    w = make_window(RobotSpec.from_sequence("2 3"))
    w.doc.add_trajectory("other", bridge.spec_with(w.doc.snapshot.trajectory, rate=100.0))
    wait_shown(w)
    with qtbot.waitSignal(w.service.runFinished, timeout=20000):
        assert w.run_full()                       # runs "other"
        _select(w, "default")                     # before the run reports
    out = wait_shown(w)
    assert out.snapshot.current == "default" and out.preview
    assert "Full run of 'other' finished" in w.status.currentMessage()
    assert w.traj_list.table.item(_row(w, "other"), 4).text() == "current"
    _select(w, "other")
    assert not w.outcome.preview and w.outcome.result.n_samples == 201


def test_the_example_passes_its_stored_results_to_the_first_save(make_window, tmp_path,
                                                                  monkeypatch):
    w = make_window()                               # the bundled example, as a new document
    assert w.doc.path is None and w.doc.snapshot.names == ("default", "reach")
    assert [w.traj_list.table.item(r, 4).text() for r in range(2)] == ["current", "current"]
    path = str(tmp_path / "mine.h5")
    monkeypatch.setattr(QFileDialog, "getSaveFileName", lambda *a, **k: (path, ""))
    assert w.files.save()
    saved = load_project(path)
    assert {n: saved.status(n) for n in saved.results} == {"default": "current",
                                                          "reach": "current"}
