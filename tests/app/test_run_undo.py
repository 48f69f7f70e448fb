"""Full runs in the worker (progress, cancel, responsiveness), live previews, undo/redo."""
import time

from PySide6.QtWidgets import QApplication

from mbmap.app import bridge
from mbmap.module_library import RobotSpec


def test_full_run_reports_progress_and_result(make_window, qtbot):
    w = make_window(RobotSpec.from_sequence("2 8 5"))
    seen = []
    w.service.progress.connect(seen.append)
    with qtbot.waitSignal(w.service.runFinished, timeout=20000) as blocker:
        assert w.run_full()
        assert w.status.progress.isVisibleTo(w) and w.act["cancel"].isEnabled()
    out = blocker.args[0]
    assert out.ok and not out.preview and out.result.n_samples == 1001
    assert seen and seen[-1] == 100
    assert not w.status.progress.isVisibleTo(w) and w.act["run"].isEnabled()
    assert "Full run" in w.summary.header.text()
    assert w.doc.current_results()["default"] is out.result


def test_cancel_stops_a_long_run_and_window_stays_responsive(make_window, qtbot):
    robot = RobotSpec.from_sequence("2 8 5")
    spec = bridge.spec_with(bridge.default_spec(robot.build()), rate=40000.0)   # 80,001 samples
    w = make_window(robot, spec)
    before = w.outcome
    ticks = []
    from PySide6.QtCore import QTimer
    timer = QTimer(interval=10)
    timer.timeout.connect(lambda: ticks.append(time.perf_counter()))
    timer.start()
    with qtbot.waitSignal(w.service.runFinished, timeout=30000) as blocker:
        w.service.run(w.doc.snapshot, chunk=512)
        qtbot.waitUntil(lambda: w.status.progress.value() > 0, timeout=20000)
        qtbot.wait(150)                        # the event loop keeps running during the run
        assert w.service.running
        w.status.cancel.click()
    timer.stop()
    out = blocker.args[0]
    assert out.cancelled and not out.ok
    assert len(ticks) >= 3
    assert w.outcome is out and w.plots.curves  # the previous (preview) plots stay
    assert "cancelled" in w.status.info.text()
    assert before.ok


def test_undo_redo_every_kind_of_edit(make_window, wait_shown):
    w = make_window(RobotSpec.from_sequence("2 3"))
    s0 = w.doc.snapshot
    w.insert_module("wrist")
    s1 = w.doc.snapshot
    w.doc.edit_robot(w.doc.robot.with_connection(0, (0.1, 0, 0)), "conn", "conn:0")
    s2 = w.doc.snapshot
    spec = bridge.spec_with(w.doc.snapshot.trajectory, rate=250.0)
    w.doc.edit_trajectory(spec, "rate")
    s3 = w.doc.snapshot
    assert w.doc.dirty and "[*]" in w.windowTitle() and w.isWindowModified()
    stack = w.doc.undo_stack
    stack.undo()
    assert w.doc.snapshot == s2
    stack.undo()
    assert w.doc.snapshot == s1
    stack.undo()
    assert w.doc.snapshot == s0 and w.assembly.list.count() == 3
    assert not w.doc.dirty and not w.isWindowModified()
    stack.redo()
    stack.redo()
    stack.redo()
    assert w.doc.snapshot == s3
    assert wait_shown(w).snapshot == s3


def test_successive_edits_of_one_field_undo_together(make_window):
    w = make_window(RobotSpec.from_sequence("2 3"))
    w.assembly.select("module", 1)
    spin = w.param_form.fields["L_out"].spin
    for v in (410.0, 420.0, 430.0):
        spin.setValue(v)
    assert w.doc.undo_stack.count() == 1
    w.doc.undo_stack.undo()
    assert "L_out" not in w.doc.robot.modules[1].params


def test_live_preview_follows_an_edit_quickly(make_window, qtbot):
    w = make_window(RobotSpec.from_sequence("2 8 5"))
    w.assembly.select("module", 1)
    field = next(f for n, f in w.param_form.fields.items() if n.endswith("_mass"))
    t0 = time.perf_counter()
    with qtbot.waitSignal(w.outcomeShown, timeout=5000):
        field.spin.setValue(field.spin.value() + 1.0)
    elapsed = time.perf_counter() - t0
    assert w.outcome.snapshot == w.doc.snapshot and w.outcome.preview
    assert elapsed < 2.0        # generous on a loaded machine; the benchmark measures it
    QApplication.processEvents()
