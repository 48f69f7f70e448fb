"""The results summary: per actuator peak and RMS effort and power with the time of each
peak; peak pin and interface loads; closure and conditioning warnings."""
from __future__ import annotations

from PySide6.QtCore import Qt, Signal
from PySide6.QtWidgets import QLabel, QTreeWidget, QTreeWidgetItem, QVBoxLayout, QWidget

from .. import units
from ..summary_data import summarize
from .stale import ShowsResults, StaleMark

_TIME = Qt.ItemDataRole.UserRole


class SummaryPanel(ShowsResults, QWidget):
    """`set_result(result, label)`; double-clicking a row emits `timeRequested(t)` (its peak)."""

    timeRequested = Signal(float)

    def __init__(self, parent=None):
        super().__init__(parent)
        self.header = QLabel("No results yet.")
        self.header.setWordWrap(True)
        self.tree = QTreeWidget()
        self.tree.setColumnCount(6)
        self.tree.setHeaderLabels(["", "peak", "at t [s]", "RMS", "peak power [W] | moment", "at t [s]"])
        self.tree.setRootIsDecorated(True)
        self.tree.setAlternatingRowColors(True)
        self.tree.setToolTip("Double-click a row to move the time cursor to its peak")
        self.warnings = QLabel()
        self.warnings.setWordWrap(True)
        self.warnings.setStyleSheet("color: #8a5300;")
        layout = QVBoxLayout(self)
        layout.setContentsMargins(2, 2, 2, 2)
        layout.addWidget(self.header)
        layout.addWidget(self.tree, 1)
        layout.addWidget(self.warnings)
        self.stale = StaleMark(layout, (self.tree, self.header, self.warnings))
        self.tree.itemDoubleClicked.connect(self._double_clicked)
        self.summary = None

    def set_result(self, result, label: str = "") -> None:
        s = self.summary = summarize(result)
        self.header.setText(f"<b>{label}</b> — {s.n_samples} samples over {s.duration:.3g} s")
        self.tree.clear()

        def group(title):
            g = QTreeWidgetItem([title])
            f = g.font(0)
            f.setBold(True)
            g.setFont(0, f)
            self.tree.addTopLevelItem(g)
            g.setExpanded(True)
            return g

        g = group("Actuators")
        for name, unit, pe, te, rms, pp, tp, rp in s.actuators:
            it = QTreeWidgetItem([name, f"{pe:.4g} {unit}", f"{te:.3f}", f"{rms:.4g} {unit}",
                                  f"{pp:.4g}", f"{tp:.3f}"])
            it.setData(0, _TIME, te)
            it.setToolTip(3, f"RMS power {rp:.4g} W")
            g.addChild(it)
        if s.pins:
            g = group("Pin loads (peak |F|; axis cuts |M|)")
            for name, f, t, unit in s.pins:
                it = QTreeWidgetItem([name, f"{f:.4g} {unit}", f"{t:.3f}"])
                it.setData(0, _TIME, t)
                g.addChild(it)
        g = group("Module interfaces (peak |F|, |M|)")
        for name, f, tf, m, tm in s.interfaces:
            it = QTreeWidgetItem([name, f"{f:.4g} N", f"{tf:.3f}", "", f"{m:.4g} N m", f"{tm:.3f}"])
            it.setData(0, _TIME, tf)
            g.addChild(it)
        if s.closure is not None:
            res, tr, cond, tc, ang, ta = s.closure
            g = group("Loop closure")
            for text, value, t in (("largest residual", units.show(res, "m", 3), tr),
                                   ("largest angular residual", units.show(ang, "rad", 3), ta),
                                   ("largest condition no.", f"{cond:.4g}", tc)):
                it = QTreeWidgetItem([text, value, f"{t:.3f}"])
                it.setData(0, _TIME, t)
                g.addChild(it)
        for c in range(6):
            self.tree.resizeColumnToContents(c)
        self.warnings.setText("\n".join(f"⚠ {w}" for w in s.warnings))
        self.warnings.setVisible(bool(s.warnings))

    def clear(self, message: str) -> None:
        self.tree.clear()
        self.header.setText(message)
        self.warnings.setVisible(False)

    def _double_clicked(self, item, _col):
        t = item.data(0, _TIME)
        if t is not None:
            self.timeRequested.emit(float(t))
