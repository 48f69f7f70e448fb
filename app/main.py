"""Start the GUI: `run_gui(project_path=None, screenshot=None, dock=None)` (the CLI's
`mbmap gui`; `python -m app.main [PROJECT] [--screenshot OUT.png] [--dock NAME]`).

With `screenshot`, the window opens the project, runs its trajectory in full, renders itself,
writes the PNG and exits (for docs and checks): offscreen for the 2D panels, under a display
or xvfb-run for the 3D view too. `dock` names a panel to bring to the front of its tab group
(a key of `MainWindow.docks`, e.g. "sweeps").
"""
from __future__ import annotations

import os
import sys

from mbmap.examples import example_path

EXAMPLE = os.fspath(example_path("t3_776.h5"))      # package data, installed with MBMAP


def _quiet_offscreen_notes():
    """Drop the offscreen platform's harmless 'does not support propagateSizeHints()' notes."""
    from PySide6.QtCore import qInstallMessageHandler

    previous = None

    def handler(kind, context, message):
        if "propagateSizeHints" in message:
            return
        if previous is not None:
            previous(kind, context, message)
        else:
            sys.stderr.write(message + "\n")

    previous = qInstallMessageHandler(handler)


def ensure_app():
    """The QApplication (made once; OpenGL contexts shared so every 3D view renders)."""
    from PySide6.QtCore import QCoreApplication, Qt
    from PySide6.QtWidgets import QApplication

    app = QApplication.instance()
    if app is None:
        QCoreApplication.setAttribute(Qt.ApplicationAttribute.AA_ShareOpenGLContexts)
        _quiet_offscreen_notes()
        app = QApplication(sys.argv[:1])
        app.setOrganizationName("MBMAP")
        app.setApplicationName("mbmap")
        app.setApplicationDisplayName("MBMAP")
    return app


def initial_document(project_path=None):
    """(Document, error message or None): the project, else the bundled example, else a new
    T3-776-like arm with its default trajectory."""
    from mbmap.engine.errors import MBMAPError
    from mbmap.module_library import catalog

    from . import bridge
    from .document import Document, Snapshot
    from .file_actions import snapshot_from_project

    path = project_path or (EXAMPLE if os.path.exists(EXAMPLE) else None)
    if path:
        try:
            project = bridge.load_project(path)
            snapshot = snapshot_from_project(project)
            stored = bridge.stored_result(project, snapshot.current)
            # the bundled example opens as a new document; a project as itself ("opened")
            doc = Document(snapshot, path if project_path else None)
            doc.project = project            # its stored results, shown and saved with it
            if stored is not None:
                doc.results[snapshot.current] = (snapshot.robot, snapshot.trajectory, stored)
            return doc, None
        except (MBMAPError, OSError) as exc:
            if project_path:
                return None, bridge.describe_error(exc)
    robot = catalog.t3_776()
    spec = bridge.default_spec(robot.build())
    return Document(Snapshot(robot, ((bridge.DEFAULT_NAME, spec),), bridge.DEFAULT_NAME)), None


def wait_for(window, timeout_ms=60000) -> None:
    """Let the window finish its current analysis (preview and full run)."""
    from PySide6.QtCore import QElapsedTimer
    from PySide6.QtWidgets import QApplication

    clock = QElapsedTimer()
    clock.start()
    while window.service.busy and clock.elapsed() < timeout_ms:
        QApplication.processEvents()
        window.service.pool.waitForDone(20)
    for _ in range(5):
        QApplication.processEvents()


def take_screenshot(window, path: str) -> bool:
    """Run the full trajectory, let everything paint, write the window as PNG."""
    from PySide6.QtWidgets import QApplication

    wait_for(window)
    window.run_full()
    wait_for(window)
    window.set_time(window.plots.t[len(window.plots.t) // 2] if len(getattr(window.plots, "t", [])) else 0.0)
    for _ in range(10):
        QApplication.processEvents()
    image = window.grab()
    return image.save(path, "PNG")


def run_gui(project_path=None, screenshot=None, dock=None) -> int:
    """Open the GUI on `project_path` (or the example), with the panel `dock` in front; with
    `screenshot`, write the window to that PNG and exit. Returns the exit code."""
    app = ensure_app()
    from PySide6.QtCore import QTimer
    from PySide6.QtWidgets import QMessageBox

    from .window import MainWindow

    doc, error = initial_document(project_path)
    if doc is None:
        if screenshot:
            print(f"mbmap gui: {error}", file=sys.stderr)
            return 2
        QMessageBox.warning(None, "MBMAP", error)
        doc, _ = initial_document(None)
    window = MainWindow(doc, restore_layout=screenshot is None)
    if dock is not None and dock not in window.docks:
        print(f"mbmap gui: no panel {dock!r} (panels: {', '.join(window.docks)})", file=sys.stderr)
        return 2
    window.resize(1280, 800)
    window.show()
    if dock is not None:
        QTimer.singleShot(0, window.docks[dock].raise_)   # after the first-show layout
    if screenshot:
        ok = take_screenshot(window, screenshot)
        window.doc.undo_stack.setClean()
        window.close()
        if not ok:
            print(f"mbmap gui: cannot write {screenshot}", file=sys.stderr)
        return 0 if ok else 1
    return app.exec()


def _arguments(argv):
    import argparse

    parser = argparse.ArgumentParser(prog="python -m app.main", description="The MBMAP desktop app")
    parser.add_argument("project", nargs="?", help="project file (.h5)")
    parser.add_argument("--screenshot", metavar="OUT.png", help="write the window to a PNG and exit")
    parser.add_argument("--dock", metavar="NAME", help="panel to show in front, e.g. sweeps")
    return parser.parse_args(argv)


if __name__ == "__main__":
    args = _arguments(sys.argv[1:])
    sys.exit(run_gui(args.project, screenshot=args.screenshot, dock=args.dock))
