"""The module palette: every registered module type (plugins too) with its number, name, a
small picture and its DOF. Filter box; drag a type into the assembly or double-click to append."""
from __future__ import annotations

from PySide6.QtCore import QMimeData, QSize, Qt, Signal
from PySide6.QtWidgets import QLineEdit, QListWidget, QListWidgetItem, QVBoxLayout, QWidget

from mbmap.module_library import all_types

from .module_icon import module_icon

MIME = "application/x-mbmap-module"


class _TypeList(QListWidget):
    """A list whose drags carry the module type name as MIME data."""

    def mimeTypes(self):
        return [MIME]

    def mimeData(self, items):
        data = QMimeData()
        if items:
            data.setData(MIME, items[0].data(Qt.ItemDataRole.UserRole).encode())
            data.setText(items[0].data(Qt.ItemDataRole.UserRole))
        return data


class ModulePalette(QWidget):
    """Signals `appendRequested(type_name)` on double-click or Enter."""

    appendRequested = Signal(str)

    def __init__(self, parent=None):
        super().__init__(parent)
        self.filter = QLineEdit(placeholderText="Filter modules (number, name)…", clearButtonEnabled=True)
        self.filter.setToolTip("Show only module types whose number, name or title contains this text")
        self.list = _TypeList()
        self.list.setObjectName("palette")
        self.list.setIconSize(QSize(44, 44))
        self.list.setDragEnabled(True)
        self.list.setDragDropMode(QListWidget.DragDropMode.DragOnly)
        self.list.setSpacing(1)
        layout = QVBoxLayout(self)
        layout.setContentsMargins(2, 2, 2, 2)
        layout.addWidget(self.filter)
        layout.addWidget(self.list)
        self.filter.textChanged.connect(self.apply_filter)
        self.list.itemActivated.connect(self._activated)
        self.populate()

    def populate(self):
        self.list.clear()
        for name, cls in all_types().items():
            dof = f"{cls.dof} DOF" if cls.dof else "rigid"
            item = QListWidgetItem(module_icon(name), f"{cls.number}  {cls.title}\n{name} · {dof}")
            item.setData(Qt.ItemDataRole.UserRole, name)
            item.setToolTip(f"<b>{cls.number} {cls.title}</b> ({name}, {dof})<br>{cls.description}"
                            "<br><i>Double-click to append, or drag into the assembly.</i>")
            self.list.addItem(item)

    def apply_filter(self, text: str):
        words = text.lower().split()
        for i in range(self.list.count()):
            item = self.list.item(i)
            cls = all_types()[item.data(Qt.ItemDataRole.UserRole)]
            hay = f"{cls.number} {cls.name} {cls.title}".lower()
            item.setHidden(not all(w in hay for w in words))

    def type_names(self) -> list[str]:
        """Visible type names, top to bottom."""
        return [self.list.item(i).data(Qt.ItemDataRole.UserRole) for i in range(self.list.count())
                if not self.list.item(i).isHidden()]

    def _activated(self, item):
        self.appendRequested.emit(item.data(Qt.ItemDataRole.UserRole))
