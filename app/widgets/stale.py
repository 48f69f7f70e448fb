"""The mark of a results panel that shows an earlier state of the document than the one being
edited: a banner "Last valid result: …" above it and its contents greyed.

A panel is marked at once when the document changes; the banner and the grey appear only
after `DELAY_MS` unless the state cannot be evaluated, so a preview that arrives quickly does
not make the window flicker while the designer types.
"""
from __future__ import annotations

from PySide6.QtCore import QTimer
from PySide6.QtWidgets import QLabel

DELAY_MS = 400
BANNER_STYLE = "background: #fff4d6; color: #6b4a00; padding: 2px 4px; border-bottom: 1px solid #e0c070;"


class StaleMark:
    """`set_current(True)` when the panel shows the document's state; `set_current(False,
    text, at_once)` otherwise (`text` says whose result is shown). `current` is the state."""

    def __init__(self, banner_parent_layout, greyed=(), on_grey=None):
        """`greyed`: widgets disabled (drawn grey by Qt) while marked; `on_grey(bool)`: how a
        widget Qt does not grey (a plot canvas) shows the mark."""
        self.banner = QLabel()
        self.banner.setStyleSheet(BANNER_STYLE)
        self.banner.setWordWrap(True)
        self.banner.setVisible(False)
        banner_parent_layout.insertWidget(0, self.banner)
        self.greyed_widgets, self.on_grey = tuple(greyed), on_grey
        self.greyed = False          # whether the mark is drawn now
        self.current = True
        self._timer = QTimer(self.banner, singleShot=True, interval=DELAY_MS)
        self._timer.timeout.connect(self._show)

    def set_current(self, current: bool, text: str = "", at_once: bool = False) -> None:
        self.current = current
        self.banner.setText(f"Last valid result: {text}" if text else "Last valid result")
        self.banner.setToolTip(self.banner.text())
        if current:
            self._timer.stop()
            self._apply(False)
        elif at_once:
            self._timer.stop()
            self._apply(True)
        elif not self.banner.isVisibleTo(self.banner.parentWidget()):
            self._timer.start()

    def _show(self):
        if not self.current:
            self._apply(True)

    def _apply(self, stale: bool):
        self.greyed = stale
        self.banner.setVisible(stale)
        for widget in self.greyed_widgets:
            widget.setEnabled(not stale)
        if self.on_grey is not None:
            self.on_grey(stale)


class ShowsResults:
    """For a panel with a `stale` StaleMark: `current` and `set_current(...)`."""

    @property
    def current(self) -> bool:
        return self.stale.current

    def set_current(self, current: bool, text: str = "", at_once: bool = False) -> None:
        self.stale.set_current(current, text, at_once)
