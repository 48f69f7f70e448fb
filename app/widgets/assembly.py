"""The assembly: the robot's modules in order, with the boundary (connection) between each
pair. Reorder by drag, remove, duplicate; drop palette types in; selecting a boundary lets the
connection editor change its X-Y-Z Euler angles."""
from __future__ import annotations

from PySide6.QtCore import Qt, Signal
from PySide6.QtGui import QColor, QKeySequence, QShortcut
from PySide6.QtWidgets import (QAbstractItemView, QHBoxLayout, QListWidget, QListWidgetItem,
                               QToolButton, QVBoxLayout, QWidget)

from mbmap.module_library import lookup

from .. import units
from .module_icon import module_icon
from .palette import MIME

MODULE, BOUNDARY = "module", "boundary"
_KIND, _INDEX = Qt.ItemDataRole.UserRole, Qt.ItemDataRole.UserRole + 1


class _AssemblyList(QListWidget):
    """Module rows at 2k, boundary rows at 2k+1. Drops are reported, never applied here: the
    document makes the new robot and the list is rebuilt from it."""

    dropped = Signal(object, int)     # (type name str | source module index int, position)

    def __init__(self):
        super().__init__()
        self.setDragDropMode(QAbstractItemView.DragDropMode.DragDrop)
        self.setDefaultDropAction(Qt.DropAction.MoveAction)
        self.setDropIndicatorShown(True)
        self.setAcceptDrops(True)

    def mimeTypes(self):
        return [MIME, "application/x-qabstractitemmodeldatalist"]

    def dragEnterEvent(self, event):
        event.acceptProposedAction() if (event.mimeData().hasFormat(MIME) or event.source() is self) \
            else event.ignore()

    def dragMoveEvent(self, event):
        self.dragEnterEvent(event)
        super().dragMoveEvent(event)
        event.acceptProposedAction()

    def drop_position(self, pos) -> int:
        """The module position a drop at `pos` inserts before."""
        item = self.itemAt(pos)
        n_modules = (self.count() + 1) // 2
        if item is None:
            return n_modules
        index = item.data(_INDEX)
        if item.data(_KIND) == BOUNDARY:
            return index + 1
        rect = self.visualItemRect(item)
        return index if pos.y() < rect.center().y() else index + 1

    def dropEvent(self, event):
        position = self.drop_position(event.position().toPoint())
        if event.mimeData().hasFormat(MIME):
            self.dropped.emit(bytes(event.mimeData().data(MIME)).decode(), position)
        elif event.source() is self and self.currentItem() is not None \
                and self.currentItem().data(_KIND) == MODULE:
            self.dropped.emit(int(self.currentItem().data(_INDEX)), position)
        event.setDropAction(Qt.DropAction.IgnoreAction)
        event.accept()


class AssemblyPanel(QWidget):
    """Signals: `selected(kind, index)` (kind 'module', 'boundary' or '' for none);
    `insertRequested(type, position)`, `moveRequested(source, position)`,
    `removeRequested(index)`, `duplicateRequested(index)`."""

    selected = Signal(str, int)
    insertRequested = Signal(str, int)
    moveRequested = Signal(int, int)
    removeRequested = Signal(int)
    duplicateRequested = Signal(int)

    def __init__(self, parent=None):
        super().__init__(parent)
        self.list = _AssemblyList()
        self.list.setObjectName("assembly")
        self.list.setToolTip("The robot's modules from the base out. Drag to reorder; drop palette "
                             "modules here; select a boundary (↳) to edit its connection angles.")
        buttons = QHBoxLayout()
        self.up = QToolButton(text="▲", toolTip="Move the selected module towards the base")
        self.down = QToolButton(text="▼", toolTip="Move the selected module towards the tool")
        self.duplicate = QToolButton(text="Duplicate", toolTip="Duplicate the selected module (Ctrl+D)")
        self.remove = QToolButton(text="Remove", toolTip="Remove the selected module (Del)")
        for b in (self.up, self.down, self.duplicate, self.remove):
            buttons.addWidget(b)
        buttons.addStretch(1)
        layout = QVBoxLayout(self)
        layout.setContentsMargins(2, 2, 2, 2)
        layout.addWidget(self.list)
        layout.addLayout(buttons)
        self.list.dropped.connect(self._dropped)
        self.list.currentItemChanged.connect(self._current_changed)
        self.up.clicked.connect(lambda: self._move(-1))
        self.down.clicked.connect(lambda: self._move(+1))
        self.duplicate.clicked.connect(self._duplicate)
        self.remove.clicked.connect(self._remove)
        QShortcut(QKeySequence.StandardKey.Delete, self.list, self._remove,
                  context=Qt.ShortcutContext.WidgetShortcut)
        QShortcut(QKeySequence("Ctrl+D"), self.list, self._duplicate,
                  context=Qt.ShortcutContext.WidgetShortcut)
        self._n_modules = 0

    def set_robot(self, robot, select: tuple | None = None) -> None:
        """Show `robot`; keep the selection (or select `select` = (kind, index))."""
        keep = select or self.current()
        self.list.blockSignals(True)
        self.list.clear()
        self._n_modules = len(robot.modules)
        for k, m in enumerate(robot.modules):
            cls = lookup(m.type)
            edited = " ✎" if m.params else ""
            item = QListWidgetItem(module_icon(m.type), f"{k + 1}. {cls.title}  [{cls.number}]{edited}")
            item.setData(_KIND, MODULE)
            item.setData(_INDEX, k)
            item.setToolTip(f"{k + 1}_{m.type}: {cls.description}"
                            + (f"\n{len(m.params)} parameter(s) differ from the defaults" if m.params else ""))
            item.setFlags(item.flags() | Qt.ItemFlag.ItemIsDragEnabled)
            self.list.addItem(item)
            if k < len(robot.connections):
                deg = ", ".join(units.show(a, "rad", 4) for a in robot.connections[k])
                b = QListWidgetItem(f"      ↳ connection {k + 1}→{k + 2}: ({deg})")
                b.setData(_KIND, BOUNDARY)
                b.setData(_INDEX, k)
                b.setForeground(QColor("#555"))
                b.setToolTip("X-Y-Z Euler angles from this module's output frame to the next "
                             "module's input frame; select to edit")
                b.setFlags(b.flags() & ~Qt.ItemFlag.ItemIsDragEnabled)
                self.list.addItem(b)
        self.list.blockSignals(False)
        kind, index = keep
        if kind == BOUNDARY and index >= len(robot.connections):
            kind, index = MODULE, index
        if kind == MODULE and self._n_modules:
            self.select(MODULE, min(index, self._n_modules - 1))
        elif kind == BOUNDARY:
            self.select(BOUNDARY, index)
        else:
            self.selected.emit("", -1)

    def select(self, kind: str, index: int) -> None:
        row = 2 * index + (1 if kind == BOUNDARY else 0)
        if 0 <= row < self.list.count():
            self.list.setCurrentRow(row)
            self._current_changed(self.list.item(row), None)

    def current(self) -> tuple:
        item = self.list.currentItem()
        return (item.data(_KIND), int(item.data(_INDEX))) if item is not None else ("", -1)

    def _current_changed(self, item, _previous):
        if item is None:
            self.selected.emit("", -1)
        else:
            self.selected.emit(item.data(_KIND), int(item.data(_INDEX)))

    def _selected_module(self):
        kind, index = self.current()
        return index if kind == MODULE else None

    def _dropped(self, what, position):
        if isinstance(what, str):
            self.insertRequested.emit(what, position)
        elif position not in (what, what + 1):
            self.moveRequested.emit(what, position)

    def _move(self, step):
        k = self._selected_module()
        if k is not None and 0 <= k + step < self._n_modules:
            self.moveRequested.emit(k, k + step + (1 if step > 0 else 0))

    def _duplicate(self):
        k = self._selected_module()
        if k is not None:
            self.duplicateRequested.emit(k)

    def _remove(self):
        k = self._selected_module()
        if k is not None and self._n_modules > 1:
            self.removeRequested.emit(k)
