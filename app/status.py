"""The status bar: what is shown (preview or full run, timing), problem counts, the run's
progress bar and its Cancel button, and the unsaved-changes indicator."""
from __future__ import annotations

from PySide6.QtCore import Signal
from PySide6.QtWidgets import QLabel, QProgressBar, QPushButton, QStatusBar


class StatusBar(QStatusBar):
    cancelRequested = Signal()

    def __init__(self, parent=None):
        super().__init__(parent)
        self.info = QLabel("Ready")
        self.problems = QLabel()
        self.modified = QLabel()
        self.progress = QProgressBar(maximumWidth=180, textVisible=True)
        self.progress.setRange(0, 100)
        self.progress.setVisible(False)
        self.cancel = QPushButton("Cancel", toolTip="Stop the running analysis (Esc)")
        self.cancel.setVisible(False)
        self.cancel.clicked.connect(self.cancelRequested)
        self.addWidget(self.info, 1)
        self.addPermanentWidget(self.problems)
        self.addPermanentWidget(self.progress)
        self.addPermanentWidget(self.cancel)
        self.addPermanentWidget(self.modified)

    def set_running(self, running: bool) -> None:
        self.progress.setVisible(running)
        self.cancel.setVisible(running)
        if running:
            self.progress.setValue(0)

    def set_counts(self, errors: int, warnings: int) -> None:
        parts = []
        if errors:
            parts.append(f"<span style='color:#b00020'>✖ {errors} error{'s' * (errors > 1)}</span>")
        if warnings:
            parts.append(f"<span style='color:#b36b00'>⚠ {warnings} warning{'s' * (warnings > 1)}</span>")
        self.problems.setText("  ".join(parts) or "<span style='color:#246b2d'>✔ no problems</span>")

    CLEAN = {"new": "not saved yet", "opened": "no changes since opened", "saved": "saved"}

    def set_modified(self, dirty: bool, origin: str = "saved") -> None:
        """`origin`: what the clean state is ("new", "opened" or "saved", Document.origin)."""
        self.modified.setText("● unsaved changes" if dirty else self.CLEAN[origin])
        self.modified.setStyleSheet("color: #b36b00;" if dirty else "color: #666;")
