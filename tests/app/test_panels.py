"""Trajectory editor, plots (tree, readout, cursor), summary, base/tool form, screenshot."""
import math

import numpy as np

from mbmap.app.main import run_gui
from mbmap.module_library import RobotSpec


def test_trajectory_editor_kind_table_and_preview(make_window, wait_shown):
    w = make_window(RobotSpec.from_sequence("2 3"))
    ed = w.traj_editor
    ed.kind.setCurrentIndex(ed.kind.findData("quintic"))
    ed._kind_changed(0)
    spec = w.doc.snapshot.trajectory
    assert spec.kind == "quintic"
    assert ed.table.rowCount() == 2 and ed.table.columnCount() == 2
    ed.table.item(1, 1).setText("40")                    # joint 2 end, degrees
    assert math.isclose(w.doc.snapshot.trajectory.params["q1"][1], math.radians(40))
    assert wait_shown(w).ok
    assert any(p.listDataItems() for p in ed.plots)     # q, qd, qdd previewed
    ed.table.item(0, 0).setText("abc")
    assert "not a number" in ed.message.text()
    ed.kind.setCurrentIndex(ed.kind.findData("spline"))
    ed._kind_changed(0)
    assert w.doc.snapshot.trajectory.kind == "spline"
    ed.add_wp.click()
    assert len(w.doc.snapshot.trajectory.params["times"]) == 4
    assert wait_shown(w).ok


def test_plot_tree_readout_and_shared_cursor(make_window):
    w = make_window(RobotSpec.from_sequence("2 8 5"))
    p = w.plots
    assert set(p.plots) >= {"Actuator efforts", "Joint positions", "Pin forces"}
    p.set_checked("closure_residual", True)
    assert "Closure residual" in p.plots
    p.set_checked("closure_residual", False)
    assert "Closure residual" not in p.plots
    text = p.show_readout("Actuator efforts", 0.5)
    assert "t = 0.500 s" in text and "N m" in text
    # time axes linked
    first, *rest = p.plots.values()
    assert all(pl.getViewBox().linkedView(0) is first.getViewBox() for pl in rest)
    # the cursor is shared with the 3D view's slider
    p.cursors[0].setValue(1.0)
    assert abs(w.view3d.time - 1.0) < 1e-9
    w.view3d.slider.setValue(0)
    assert all(abs(c.value()) < 1e-9 for c in p.cursors)
    # limits drawn on the joint-position plot
    assert len(p.plots["Joint positions"]._limit_lines) == 2 * 6


def test_summary_peaks_match_result(make_window):
    w = make_window(RobotSpec.from_sequence("2 8 5"))
    r = w.outcome.result
    s = w.summary.summary
    name, unit, peak, t_peak, rms, *_ = s.actuators[1]
    e = r["effort"][:, 1]
    i = int(np.argmax(np.abs(e)))
    assert peak == e[i] and t_peak == r["time"][i]
    assert math.isclose(rms, float(np.sqrt(np.mean(e**2))))
    assert len(s.pins) == 2 and s.closure is not None


def test_base_tool_payload_form(make_window, wait_shown):
    w = make_window(RobotSpec.from_sequence("2 3"))
    f = w.robot_form.f
    f["payload.mass"].spin.setValue(5.0)
    assert w.doc.robot.payload.mass == 5.0
    f["tool.position"].fields[2].spin.setValue(100.0)     # mm
    assert math.isclose(w.doc.robot.tool.position[2], 0.1)
    f["gravity"].fields[2].spin.setValue(-3.7)
    assert w.doc.robot.gravity[2] == -3.7
    f["payload.mass"].spin.setValue(-1.0)
    assert w.doc.robot.payload.mass == 5.0 and f["payload.mass"].spin.styleSheet()
    assert wait_shown(w).ok


def test_screenshot_writes_png(tmp_path):
    out = tmp_path / "shot.png"
    assert run_gui(None, screenshot=str(out)) == 0
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20000
