"""Undo where the designer is: Ctrl+Z / Ctrl+Shift+Z (Ctrl+Y) undo and redo the document from
any field of the window once that field's edit is committed (Enter, or focus moved on); while
a field holds typed text not yet committed, the keys edit that text as usual. The toolbar's
undo and redo are fixed-width icon buttons whose tooltip names the step.
"""
from __future__ import annotations

from PySide6.QtCore import QEvent, QObject, QRectF, Qt
from PySide6.QtGui import QColor, QFont, QIcon, QKeySequence, QPainter, QPixmap
from PySide6.QtWidgets import QAbstractSpinBox, QApplication, QLineEdit, QToolButton

BUTTON_WIDTH = 34


def _uncommitted(widget) -> bool:
    """True while `widget` (the focus widget) holds typed text not yet made an edit."""
    if isinstance(widget, QAbstractSpinBox):
        if not hasattr(widget, "textFromValue"):             # a date or time edit
            return widget.lineEdit().isModified()
        shown = widget.prefix() + widget.textFromValue(widget.value()) + widget.suffix()
        return widget.lineEdit().text() != shown
    if isinstance(widget, QLineEdit):
        spin = widget.parent()
        if isinstance(spin, QAbstractSpinBox):
            return _uncommitted(spin)
        return widget.isModified()
    return False


class DocumentUndoKeys(QObject):
    """Installed on the application for `window`: lets the undo/redo shortcuts reach the
    window's actions from a field whose edit is committed."""

    def __init__(self, window):
        super().__init__(window)
        self.window = window
        QApplication.instance().installEventFilter(self)
        window.destroyed.connect(lambda *_: QApplication.instance().removeEventFilter(self))

    def eventFilter(self, obj, event):
        kind = event.type()
        if kind not in (QEvent.Type.ShortcutOverride, QEvent.Type.KeyPress) \
                or not isinstance(obj, (QLineEdit, QAbstractSpinBox)) \
                or not self.window.isAncestorOf(obj):
            return False
        if kind == QEvent.Type.KeyPress:
            if event.key() in (Qt.Key.Key_Return, Qt.Key.Key_Enter) and isinstance(obj, QLineEdit):
                obj.setModified(False)       # committed: Ctrl+Z now undoes the document
            return False
        pressed = QKeySequence(event.keyCombination())
        keys = self.window.act["undo"].shortcuts() + self.window.act["redo"].shortcuts()
        if pressed in keys and not _uncommitted(obj):
            event.ignore()                   # not the field's: the window's shortcut runs
            return True
        return False


def glyph_icon(glyph: str, size: int = 22) -> QIcon:
    """An icon drawn from one character (no icon theme is needed)."""
    pixmap = QPixmap(size, size)
    pixmap.fill(Qt.GlobalColor.transparent)
    painter = QPainter(pixmap)
    painter.setRenderHint(QPainter.RenderHint.Antialiasing)
    font = QFont()
    font.setPixelSize(int(size * 0.8))
    font.setBold(True)
    painter.setFont(font)
    painter.setPen(QColor("#224"))
    painter.drawText(QRectF(0, 0, size, size), Qt.AlignmentFlag.AlignCenter, glyph)
    painter.end()
    return QIcon(pixmap)


def fixed_undo_buttons(toolbar, undo_action, redo_action) -> None:
    """Icon-only undo/redo buttons of one width; the tooltip names the step ("Undo Add Wrist")."""
    for action, glyph in ((undo_action, "↶"), (redo_action, "↷")):
        action.setIcon(glyph_icon(glyph))
        button = toolbar.widgetForAction(action)
        if isinstance(button, QToolButton):
            button.setToolButtonStyle(Qt.ToolButtonStyle.ToolButtonIconOnly)
            button.setFixedWidth(BUTTON_WIDTH)
