"""The edited document: one immutable snapshot (robot + trajectories) and an undo stack.

Robot descriptions (`RobotSpec`) and trajectory specifications are immutable, so every edit is
a new `Snapshot` and undo/redo just swaps snapshots. Widgets never change the robot in place:
they call `Document.edit(...)` and redraw on `changed`.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, replace

from PySide6.QtCore import QObject, Signal
from PySide6.QtGui import QUndoCommand, QUndoStack

MERGE_SECONDS = 1.0   # successive edits of one field within this time undo together


@dataclass(frozen=True)
class Snapshot:
    """Everything undo/redo covers. `trajectories`: ((name, spec), ...); `current`: the name
    of the trajectory being edited and run."""

    robot: object
    trajectories: tuple
    current: str = "default"

    @property
    def trajectory(self):
        return dict(self.trajectories)[self.current]

    def with_robot(self, robot) -> "Snapshot":
        return replace(self, robot=robot)

    def with_trajectory(self, spec, name: str | None = None) -> "Snapshot":
        name = name or self.current
        items = dict(self.trajectories)
        items[name] = spec
        return replace(self, trajectories=tuple(items.items()), current=name)


class _SnapshotCommand(QUndoCommand):
    """Replace the document's snapshot; `key` names the edited field so that a run of edits
    of one field (typing, spinning) merges into one undo step."""

    def __init__(self, doc, old, new, text, key):
        super().__init__(text)
        self.doc, self.old, self.new, self.key = doc, old, new, key
        self.stamp = time.monotonic()

    def redo(self):
        self.doc._set(self.new)

    def undo(self):
        self.doc._set(self.old)

    def id(self):
        return 1 if self.key else -1

    def mergeWith(self, other):
        if other.key != self.key or other.stamp - self.stamp > MERGE_SECONDS:
            return False
        self.new, self.stamp = other.new, other.stamp
        return True


class Document(QObject):
    """The project being edited. Signals: `changed(snapshot)` after every edit, undo, redo or
    reset; `pathChanged(path)`; `dirtyChanged(bool)`."""

    changed = Signal(object)
    pathChanged = Signal(str)
    dirtyChanged = Signal(bool)

    def __init__(self, snapshot: Snapshot, path: str | None = None, parent=None):
        super().__init__(parent)
        self.undo_stack = QUndoStack(self)
        self.undo_stack.cleanChanged.connect(self._clean_changed)
        self._snapshot = snapshot
        self.path = path
        self.project = None    # the projects.Project last opened or saved (stored results)
        self.results = {}      # trajectory name -> (robot, spec, engine Result) of full runs

    def current_results(self) -> dict:
        """name -> engine Result of this session's full runs whose inputs are still current."""
        s = self._snapshot
        specs = dict(s.trajectories)
        return {n: res for n, (robot, spec, res) in self.results.items()
                if robot == s.robot and specs.get(n) == spec}

    def _clean_changed(self, clean: bool) -> None:
        self.dirtyChanged.emit(not clean)

    @property
    def snapshot(self) -> Snapshot:
        return self._snapshot

    @property
    def robot(self):
        return self._snapshot.robot

    @property
    def dirty(self) -> bool:
        return not self.undo_stack.isClean()

    def _set(self, snapshot: Snapshot) -> None:
        self._snapshot = snapshot
        self.changed.emit(snapshot)

    def edit(self, snapshot: Snapshot, text: str, key: str | None = None) -> None:
        """Make `snapshot` current as one undoable step (nothing happens if it is unchanged)."""
        if snapshot == self._snapshot:
            return
        self.undo_stack.push(_SnapshotCommand(self, self._snapshot, snapshot, text, key))

    def edit_robot(self, robot, text: str, key: str | None = None) -> None:
        self.edit(self._snapshot.with_robot(robot), text, key)

    def edit_trajectory(self, spec, text: str, key: str | None = None) -> None:
        self.edit(self._snapshot.with_trajectory(spec), text, key)

    def reset(self, snapshot: Snapshot, path: str | None = None, project=None,
              results: dict | None = None) -> None:
        """Start afresh (New, Open): no undo history, clean. `results`: name -> (robot, spec,
        engine Result) already computed (stored in the project)."""
        self.undo_stack.clear()
        self.results = dict(results or {})
        self.project = project
        self.path = path
        self._set(snapshot)
        self.undo_stack.setClean()
        self.pathChanged.emit(path or "")
        self.dirtyChanged.emit(False)

    def mark_saved(self, path: str, project=None) -> None:
        self.path = path
        self.project = project if project is not None else self.project
        self.undo_stack.setClean()
        self.pathChanged.emit(path)
