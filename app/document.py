"""The edited document: one immutable snapshot (robot + trajectories) and an undo stack.

Robot descriptions (`RobotSpec`) and trajectory specifications are immutable, so every edit is
a new `Snapshot` and undo/redo just swaps snapshots. Widgets never change the robot in place:
they call `Document.edit(...)` and redraw on `changed`. Choosing which trajectory is edited is
not an undo step; undoing an edit goes back to the trajectory it was made on.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, replace

from PySide6.QtCore import QObject, Signal
from PySide6.QtGui import QUndoCommand, QUndoStack

from mbmap.engine.errors import MBMAPError, ProjectFileError

from . import bridge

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

    @property
    def names(self) -> tuple:
        return tuple(name for name, _spec in self.trajectories)

    def with_robot(self, robot) -> "Snapshot":
        return replace(self, robot=robot)

    def with_trajectory(self, spec, name: str | None = None) -> "Snapshot":
        name = name or self.current
        items = dict(self.trajectories)
        items[name] = spec
        return replace(self, trajectories=tuple(items.items()), current=name)

    def with_current(self, name: str) -> "Snapshot":
        if name not in self.names:
            raise ProjectFileError(f"no trajectory named {name!r}")
        return replace(self, current=name)

    def with_added(self, name: str, spec) -> "Snapshot":
        """`spec` appended as trajectory `name` (a new, allowed name) and selected."""
        self._check_new_name(name)
        return replace(self, trajectories=self.trajectories + ((name, spec),), current=name)

    def with_renamed(self, old: str, new: str) -> "Snapshot":
        """Trajectory `old` renamed `new`, in its place in the list."""
        if new == old:
            return self
        self._check_new_name(new)
        items = tuple((new if n == old else n, spec) for n, spec in self.trajectories)
        return replace(self, trajectories=items,
                       current=new if self.current == old else self.current)

    def without(self, name: str) -> "Snapshot":
        """Trajectory `name` removed (never the last one); its neighbour selected if it was."""
        names = self.names
        if len(names) <= 1:
            raise ProjectFileError(f"cannot remove trajectory {name!r}: a project keeps at "
                                   "least one trajectory")
        k = names.index(name)
        items = tuple(item for item in self.trajectories if item[0] != name)
        current = self.current if self.current != name else items[min(k, len(items) - 1)][0]
        return replace(self, trajectories=items, current=current)

    def _check_new_name(self, name: str) -> None:
        bridge.check_name(name)
        if name in self.names:
            raise ProjectFileError(f"a trajectory named {name!r} already exists")

    def unique_name(self, base: str) -> str:
        """`base`, or `base 2`, `base 3`, … : the first that no trajectory has."""
        base = base[:90]
        name, k = base, 1
        while name in self.names:
            k += 1
            name = f"{base} {k}"
        return name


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
        self.unreadable = {}   # trajectory name -> why its stored result could not be read
        self.origin = "opened" if path else "new"   # "new", "opened" or "saved": what the
        #                                              clean state is (shown in the status bar)

    def current_results(self) -> dict:
        """name -> engine Result of this session's full runs whose inputs are still current."""
        s = self._snapshot
        specs = dict(s.trajectories)
        return {n: res for n, (robot, spec, res) in self.results.items()
                if robot == s.robot and specs.get(n) == spec}

    def full_result(self, name: str):
        """The full-run Result of trajectory `name` for the current inputs, or None: computed in
        this session, or stored in the project file (read on first use, then kept)."""
        found = self.current_results().get(name)
        if found is not None or name in self.unreadable:
            return found
        s = self._snapshot
        spec = dict(s.trajectories)[name]
        if bridge.stored_status(self.project, s.robot, name, spec) != "current":
            return None
        try:
            found = bridge.read_stored(self.project, name)
        except (MBMAPError, OSError) as exc:
            self.unreadable[name] = bridge.describe_error(exc)
            return None
        self.results[name] = (s.robot, spec, found)
        return found

    def result_status(self, name: str) -> str:
        """'current' (a full run of exactly these inputs exists, here or in the file), 'stale'
        (one of other inputs) or 'missing'."""
        s = self._snapshot
        spec = dict(s.trajectories)[name]
        if name in self.current_results():
            return "current"
        stored = bridge.stored_status(self.project, s.robot, name, spec)
        if stored == "current" and name not in self.unreadable:
            return "current"
        return "stale" if stored == "stale" or name in self.results else "missing"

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

    # the list of trajectories (ProjectFileError with the reason when refused)
    def select_trajectory(self, name: str) -> None:
        """Edit, plot and run trajectory `name` (not an undo step, the document stays clean)."""
        if name != self._snapshot.current:
            self._set(self._snapshot.with_current(name))

    def add_trajectory(self, name: str, spec) -> None:
        self.edit(self._snapshot.with_added(name, spec), f"Add trajectory '{name}'")

    def duplicate_trajectory(self, name: str, new: str) -> None:
        """A copy of trajectory `name` as `new` (its full-run result, if current, too)."""
        snapshot = self._snapshot.with_added(new, dict(self._snapshot.trajectories)[name])
        self._carry_result(name, new)
        self.edit(snapshot, f"Duplicate trajectory '{name}'")

    def rename_trajectory(self, old: str, new: str) -> None:
        snapshot = self._snapshot.with_renamed(old, new)
        self._carry_result(old, new)
        self.edit(snapshot, f"Rename trajectory '{old}' to '{new}'")

    def remove_trajectory(self, name: str) -> None:
        self.edit(self._snapshot.without(name), f"Remove trajectory '{name}'")

    def _carry_result(self, name: str, new: str) -> None:
        found = self.full_result(name)
        if found is not None:
            s = self._snapshot
            self.results[new] = (s.robot, dict(s.trajectories)[name], found)

    def reset(self, snapshot: Snapshot, path: str | None = None, project=None,
              results: dict | None = None) -> None:
        """Start afresh (New, Open): no undo history, clean. `results`: name -> (robot, spec,
        engine Result) already computed (stored in the project)."""
        self.undo_stack.clear()
        self.results = dict(results or {})
        self.unreadable = {}
        self.project = project
        self.path = path
        self.origin = "opened" if path else "new"
        self._set(snapshot)
        self.undo_stack.setClean()
        self.pathChanged.emit(path or "")
        self.dirtyChanged.emit(False)

    def mark_saved(self, path: str, project=None) -> None:
        self.path = path
        self.origin = "saved"
        self.project = project if project is not None else self.project
        self.undo_stack.setClean()
        self.pathChanged.emit(path)
