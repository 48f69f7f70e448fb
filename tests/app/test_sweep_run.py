"""Defining and running a design sweep from the Sweeps dock: Define… stores a definition file
in the saved project (projects.sweep_run.define_sweep), Run/Resume evaluates it in a worker
thread with progress, Cancel stops between batches and keeps the records, and the window does
not save over the file meanwhile."""
import json
import threading
from types import SimpleNamespace

import pytest
from PySide6.QtWidgets import QFileDialog, QMessageBox

from mbmap.app import sweep_data, sweep_runner
from mbmap.module_library import catalog
from mbmap.projects.h5file import save_project
from mbmap.projects.project import Project
from mbmap.projects.sweep_run import define_sweep, run_sweep
from mbmap.projects.sweep_store import read_sweep, sweep_names

SWEEP = {"name": "s", "grid": {"payload.mass": [0, 1, 2], "2.L_out": [0.5, 0.6]}, "batch_size": 1}


@pytest.fixture
def project(tmp_path):
    """A saved T3-776 project without sweeps (as `mbmap new` makes it)."""
    path = str(tmp_path / "arm.h5")
    save_project(Project.new(catalog.t3_776()), path)
    return path


@pytest.fixture
def opened(make_window, project):
    w = make_window()
    assert w.files.open(project)
    return w


def _definition(tmp_path, data, name="sweep.json"):
    path = tmp_path / name
    path.write_text(data if isinstance(data, str) else json.dumps(data))
    return str(path)


def _choose(monkeypatch, file):
    monkeypatch.setattr(QFileDialog, "getOpenFileName", lambda *a, **k: (file, ""))


def _run(qtbot, panel):
    panel.run_button.click()
    qtbot.waitUntil(lambda: not panel.running, timeout=20000)


def test_define_and_run_from_the_dock(opened, qtbot, monkeypatch, tmp_path):
    w = opened
    panel = w.sweep_panel
    _choose(monkeypatch, _definition(tmp_path, SWEEP))
    panel.define_button.click()
    assert sweep_names(w.doc.path) == ["s"]
    assert panel.table.name == "s" and panel.proxy.rowCount() == 6
    assert "Sweep 's' defined from sweep.json: 6 candidates; Run evaluates them" in panel.feedback.text()
    assert panel.run_button.text() == "Run" and panel.run_button.isEnabled()
    assert not panel.cancel_button.isEnabled()
    seen = []
    panel.runner.progress.connect(seen.append)
    panel.run_button.click()
    assert panel.running and not panel.progress_text.isHidden()
    assert not panel.run_button.isEnabled() and not panel.define_button.isEnabled()
    assert panel.cancel_button.isEnabled()
    assert not w.files.save() and not w.files.save_as()           # the sweep rewrites the file
    assert "A sweep is running" in w.status.currentMessage()
    qtbot.waitUntil(lambda: not panel.running, timeout=20000)
    assert [p.done for p in seen] == [1, 2, 3, 4, 5, 6]
    assert panel.progress_text.isHidden() and panel.progress_bar.value() == 6
    assert panel.table.complete and panel.table.n_evaluated == 6 and panel.proxy.rowCount() == 6
    assert set(panel.table.status) == {"ok"}
    assert panel.status_label.text().startswith("6 of 6 candidates evaluated, complete")
    assert "Sweep 's' complete: 6 of 6 candidates evaluated (6 in this run" in panel.feedback.text()
    assert not panel.run_button.isEnabled() and panel.define_button.isEnabled()
    assert w.files.save()


def test_cancel_keeps_the_records_and_resume_completes(opened, qtbot, monkeypatch, tmp_path):
    panel = opened.sweep_panel
    define_sweep(opened.doc.path, SWEEP)
    panel.reload()
    clicked = threading.Event()
    real = sweep_runner.run_sweep

    def paused(*args, progress, **kwargs):
        """run_sweep whose first progress report waits until Cancel has been clicked."""
        def report(p):
            progress(p)
            if p.done == 1:
                clicked.wait(10)
        return real(*args, progress=report, **kwargs)

    monkeypatch.setattr(sweep_runner, "run_sweep", paused)
    panel.run_button.click()
    qtbot.waitUntil(lambda: panel.progress_bar.value() == 1)
    assert panel.progress_text.text().startswith("Sweep 's': 1/6 candidates, 0 failed, ")
    assert "/s, ETA " in panel.progress_text.text()
    panel.cancel_button.click()
    assert not panel.cancel_button.isEnabled() and "cancelling" in panel.progress_text.text()
    clicked.set()
    qtbot.waitUntil(lambda: not panel.running, timeout=20000)
    table = read_sweep(opened.doc.path, "s")
    assert table.n_evaluated == 1 and not table.complete
    assert panel.table.n_evaluated == 1
    assert [panel.table.status[i] for i in range(6)] == ["ok"] + [""] * 5
    assert "cancelled: 1 of 6 candidates evaluated" in panel.feedback.text()
    assert panel.run_button.text() == "Resume" and panel.run_button.isEnabled()
    _run(qtbot, panel)
    assert panel.table.complete and panel.table.n_evaluated == 6
    assert "complete: 6 of 6 candidates evaluated (5 in this run" in panel.feedback.text()
    assert panel.run_button.text() == "Run" and not panel.run_button.isEnabled()


def test_refused_definitions_show_why(make_window, opened, monkeypatch, tmp_path):
    panel = opened.sweep_panel
    for data, why in (({"name": "s", "grid": {"2.L_out": [99.0]}}, "bad.json: "),
                      ("{not json", "bad.json"),
                      ({"name": "s", "figures": ["beauty"]}, "beauty")):
        _choose(monkeypatch, _definition(tmp_path, data, "bad.json"))
        assert not panel.define()
        assert why in panel.feedback.text() and panel.feedback.styleSheet() == "color: #c00000;"
        assert not panel.feedback.isHidden() and panel.pages.currentWidget() is panel.hint
    assert not panel.define(str(tmp_path / "missing.json"))
    assert "No such file" in panel.feedback.text()
    assert sweep_names(opened.doc.path) == []
    good = _definition(tmp_path, SWEEP)
    opened.doc.edit_robot(opened.doc.robot.with_param(1, "L_out", 0.55), "Edit L_out")
    assert not panel.define(good) and "unsaved changes: save it first" in panel.feedback.text()
    assert sweep_names(opened.doc.path) == []
    unsaved = make_window()
    assert not unsaved.sweep_panel.define(good)
    assert "Save the project first" in unsaved.sweep_panel.feedback.text()


def test_a_changed_definition_asks_before_starting_over(opened, monkeypatch, tmp_path):
    panel = opened.sweep_panel
    define_sweep(opened.doc.path, SWEEP)
    run_sweep(opened.doc.path, "s", serial=True)
    changed = _definition(tmp_path, dict(SWEEP, grid={"payload.mass": [0, 3, 6]}))
    asked = []
    answer = SimpleNamespace(value=QMessageBox.StandardButton.No)
    monkeypatch.setattr(QMessageBox, "question",
                        lambda *a, **k: asked.append(a[2]) or answer.value)
    assert not panel.define(changed)
    assert "The stored sweep 's' has evaluated candidates of another definition" in asked[0]
    assert "The stored sweep was kept" in panel.feedback.text()
    assert read_sweep(opened.doc.path, "s").n_evaluated == 6
    answer.value = QMessageBox.StandardButton.Yes
    assert panel.define(changed) and len(asked) == 2
    table = read_sweep(opened.doc.path, "s")
    assert table.n_candidates == 3 and table.n_evaluated == 0
    assert panel.table.n_candidates == 3 and panel.run_button.text() == "Run"
    assert panel.define(changed) and len(asked) == 2         # the same definition: no question


def test_progress_line():
    p = SimpleNamespace(done=1200, total=10000, failed=6, rate=35.2, eta=250.0)
    assert sweep_data.progress_line(p) == "1200/10000 candidates, 6 failed, 35/s, ETA 4 min"
    p = SimpleNamespace(done=0, total=3, failed=0, rate=0.5, eta=None)
    assert sweep_data.progress_line(p) == "0/3 candidates, 0 failed, 0.5/s"
    assert [sweep_data.duration(s) for s in (12, 600, 9000)] == ["12 s", "10 min", "2.5 h"]


def test_closing_the_window_stops_the_run_and_keeps_its_records(opened):
    panel = opened.sweep_panel
    define_sweep(opened.doc.path, SWEEP)
    panel.reload()
    assert panel.run()
    assert opened.close()
    assert panel.runner.pool.activeThreadCount() == 0
    table = read_sweep(opened.doc.path, "s")
    assert 1 <= table.n_evaluated <= 6 and table.complete == (table.n_evaluated == 6)


def test_the_table_follows_the_run_at_checkpoints(opened, qtbot, monkeypatch, tmp_path):
    """With checkpoints after every batch, the dock shows partial tables while it runs."""
    monkeypatch.setattr(sweep_runner, "CHECKPOINT_SECONDS", 0.0)
    panel = opened.sweep_panel
    slow = {"name": "slow", "grid": {"payload.mass": list(range(12))}, "batch_size": 1,
            "reach_samples": 20000}
    _choose(monkeypatch, _definition(tmp_path, slow))
    panel.define_button.click()
    shown = []
    panel.runner.stored.connect(lambda: shown.append(panel.table.n_evaluated))
    _run(qtbot, panel)
    assert any(0 < n < 12 for n in shown), shown
    assert shown == sorted(shown) and panel.table.n_evaluated == 12
