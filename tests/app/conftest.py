"""GUI tests run offscreen unless QT_QPA_PLATFORM says otherwise (set before Qt is imported).
For the 3D tests: QT_QPA_PLATFORM=xcb xvfb-run -a -s "-screen 0 1280x800x24" pytest tests/app
"""
import os

os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

import pytest  # noqa: E402
from PySide6.QtCore import QCoreApplication, QSettings, Qt  # noqa: E402

# Several GL views in one process need shared contexts, set before the QApplication exists.
QCoreApplication.setAttribute(Qt.ApplicationAttribute.AA_ShareOpenGLContexts)


@pytest.fixture(autouse=True)
def no_modal_questions(monkeypatch):
    """A test that forgets an unsaved change must not hang on the close prompt."""
    from PySide6.QtWidgets import QMessageBox
    monkeypatch.setattr(QMessageBox, "question",
                        lambda *a, **k: QMessageBox.StandardButton.Discard)


@pytest.fixture
def settings(tmp_path):
    return QSettings(str(tmp_path / "mbmap.ini"), QSettings.Format.IniFormat)


@pytest.fixture
def make_window(qtbot, settings):
    """make_window(robot=None, spec=None) -> a shown MainWindow whose first preview is done."""
    from mbmap.app.document import Document, Snapshot
    from mbmap.app.main import initial_document
    from mbmap.app.window import MainWindow

    windows = []

    def make(robot=None, spec=None):
        if robot is None:
            doc, _ = initial_document(None)
        else:
            from mbmap.app import bridge
            spec = spec or bridge.default_spec(robot.build())
            doc = Document(Snapshot(robot, (("default", spec),), "default"))
        w = MainWindow(doc, settings=settings, restore_layout=False)
        qtbot.addWidget(w)
        w.show()
        settle(qtbot, w)
        windows.append(w)
        return w

    yield make
    for w in windows:
        w.doc.undo_stack.setClean()
        w.service.cancel()
        w.sweep_panel.cancel()
        w.service.wait(5000)
        w.sweep_panel.runner.wait()


def settle(qtbot, window, timeout=10000):
    """Wait until the window shows an analysis of its current snapshot."""
    def shown():
        assert not window.service.busy
        assert window.outcome is not None and window.outcome.snapshot == window.doc.snapshot
    qtbot.waitUntil(shown, timeout=timeout)
    return window.outcome


@pytest.fixture
def wait_shown(qtbot):
    return lambda window, timeout=10000: settle(qtbot, window, timeout)
