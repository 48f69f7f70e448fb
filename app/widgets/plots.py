"""Result plots against time: curves chosen from a tree, one plot per group with a legend,
linked time axes, a crosshair readout, a time cursor shared with the 3D view, and the joints'
position limits drawn. Data are updated in place (`setData`) when only the numbers change."""
from __future__ import annotations

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import Qt, Signal
from PySide6.QtWidgets import QLabel, QSizePolicy, QSplitter, QTreeWidget, QTreeWidgetItem, QVBoxLayout, QWidget

from mbmap.engine.evaluate import joint_units

from .. import units
from ..curves import AXIS, GROUPS, curves, default_checked
from .plot_style import fit_time_axis, pen, style_plot
from .stale import ShowsResults, StaleMark

_KEY = Qt.ItemDataRole.UserRole
READOUT_HINT = "Hover for values · drag the orange cursor to scrub"
STALE_BACKGROUND = "#e4e4e4"     # the plots' background while they show an earlier state


class PlotPanel(ShowsResults, QWidget):
    """`set_result(result, model)`; signal `timeChanged(t)` when the cursor is dragged;
    `set_time(t)` moves the cursor."""

    timeChanged = Signal(float)
    updated = Signal()

    def __init__(self, parent=None):
        super().__init__(parent)
        self.tree = QTreeWidget()
        self.tree.setHeaderLabel("Curves")
        self.tree.setToolTip("Tick curves to plot them; each group is one plot")
        self.tree.setMinimumWidth(90)
        self.tree.setIndentation(10)
        self.view = pg.GraphicsLayoutWidget()
        self.readout = QLabel(READOUT_HINT)
        self.readout.setStyleSheet("color: #333; padding: 1px 4px;")
        self.readout.setSizePolicy(QSizePolicy.Policy.Ignored, QSizePolicy.Policy.Preferred)
        self.readout.setTextInteractionFlags(Qt.TextInteractionFlag.TextSelectableByMouse)
        right = QWidget()
        rl = QVBoxLayout(right)
        rl.setContentsMargins(0, 0, 0, 0)
        rl.setSpacing(0)
        rl.addWidget(self.readout)
        rl.addWidget(self.view, 1)
        split = QSplitter()
        split.addWidget(self.tree)
        split.addWidget(right)
        split.setStretchFactor(1, 1)
        split.setSizes([130, 570])
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.addWidget(split)
        self.stale = StaleMark(layout, (self.readout,), on_grey=lambda on: self.view.setBackground(
            STALE_BACKGROUND if on else "w"))
        self.curves = {}          # key -> Curve
        self.checked = {}         # key -> bool (kept across results)
        self.items = {}           # key -> PlotDataItem
        self.plots = {}           # group -> PlotItem
        self.cursors, self.hairs = [], []
        self.time = 0.0
        self.model = None
        self._structure = None
        self._span, self._rebuilt = None, False
        self.tree.itemChanged.connect(self._tree_changed)
        self.view.scene().sigMouseMoved.connect(self._mouse_moved)

    # data
    def set_result(self, result, model=None) -> None:
        if model is not None:
            self.model = model
        cs = curves(result)
        structure = tuple(c.key for c in cs)
        self.curves = {c.key: c for c in cs}
        self.t = np.asarray(result["time"])
        if structure != self._structure:
            self._structure = structure
            self.readout.setText(READOUT_HINT)       # values of other curves no longer apply
            self._fill_tree(cs, bool(model is not None and model.has_loops))
            self._rebuild()
        else:
            for key, item in self.items.items():
                item.setData(self.t, self.curves[key].values)
            self._draw_limits()
        span = (float(self.t[0]), float(self.t[-1])) if len(self.t) else None
        if span != self._span or self._rebuilt:
            self._span, self._rebuilt = span, False      # a zoom is kept while the span stays
            for plot in self.plots.values():
                fit_time_axis(plot, self.t)
        self.updated.emit()

    def forget_structure(self) -> None:
        """Rebuild the plots at the next result (the Units preference changed)."""
        self._structure = None

    def clear(self) -> None:
        self.curves, self.items, self._structure = {}, {}, None
        self.tree.clear()
        self.view.clear()
        self.plots = {}

    def _fill_tree(self, cs, has_loops):
        self.tree.blockSignals(True)
        self.tree.clear()
        groups = {}
        for g in GROUPS:
            node = QTreeWidgetItem([g])
            node.setToolTip(0, g)
            node.setFlags(node.flags() | Qt.ItemFlag.ItemIsAutoTristate | Qt.ItemFlag.ItemIsUserCheckable)
            groups[g] = node
        for c in cs:
            leaf = QTreeWidgetItem([c.label])
            leaf.setData(0, _KEY, c.key)
            leaf.setToolTip(0, f"{c.group}: {c.key.split('/', 1)[-1]} [{c.unit}]")
            leaf.setFlags(leaf.flags() | Qt.ItemFlag.ItemIsUserCheckable)
            on = self.checked.get(c.key, default_checked(c, has_loops))
            self.checked[c.key] = on
            leaf.setCheckState(0, Qt.CheckState.Checked if on else Qt.CheckState.Unchecked)
            groups[c.group].addChild(leaf)
        for g in GROUPS:
            if groups[g].childCount():
                self.tree.addTopLevelItem(groups[g])
                groups[g].setExpanded(any(self.checked[groups[g].child(i).data(0, _KEY)]
                                          for i in range(groups[g].childCount())))
        self.tree.blockSignals(False)

    def _tree_changed(self, item, _col):
        key = item.data(0, _KEY)
        changed = False
        leaves = [item] if key else [item.child(i) for i in range(item.childCount())]
        for leaf in leaves:
            k = leaf.data(0, _KEY)
            on = leaf.checkState(0) == Qt.CheckState.Checked
            if k and self.checked.get(k) != on:
                self.checked[k] = on
                changed = True
        if changed:
            self._rebuild()

    def set_checked(self, key: str, on: bool) -> None:
        """Tick or untick one curve (as the tree does)."""
        it = self._leaf(key)
        if it is not None:
            it.setCheckState(0, Qt.CheckState.Checked if on else Qt.CheckState.Unchecked)

    def _leaf(self, key):
        for i in range(self.tree.topLevelItemCount()):
            g = self.tree.topLevelItem(i)
            for j in range(g.childCount()):
                if g.child(j).data(0, _KEY) == key:
                    return g.child(j)
        return None

    # plots
    def _rebuild(self):
        self.view.clear()
        self.plots, self.items, self.cursors, self.hairs = {}, {}, [], []
        shown = [c for c in self.curves.values() if self.checked.get(c.key)]
        groups = [g for g in GROUPS if any(c.group == g for c in shown)]
        first = None
        for row, g in enumerate(groups):
            members = [c for c in shown if c.group == g]
            unit = members[0].unit if len({c.unit for c in members}) == 1 else ""
            plot = self.view.addPlot(row=row, col=0)
            style_plot(plot, AXIS[g], "time [s]" if row == len(groups) - 1 else None)
            plot.setLabel("left", AXIS[g], units=unit or None)
            plot.setToolTip(g)
            if row < len(groups) - 1:
                plot.getAxis("bottom").setStyle(showValues=False)
            legend = pg.LegendItem(labelTextSize="7pt", verSpacing=-10, horSpacing=4)
            legend.setSizePolicy(QSizePolicy.Policy.Preferred, QSizePolicy.Policy.Maximum)
            self.view.addItem(legend, row=row, col=1)
            self.view.ci.layout.setAlignment(legend, Qt.AlignmentFlag.AlignTop | Qt.AlignmentFlag.AlignLeft)
            for k, c in enumerate(members):
                self.items[c.key] = plot.plot(self.t, c.values, pen=pen(k), name=c.label)
                legend.addItem(self.items[c.key], c.label)
            if first is None:
                first = plot
            else:
                plot.setXLink(first)
            cursor = pg.InfiniteLine(self.time, angle=90, movable=True,
                                     pen=pg.mkPen("#ff8c00", width=2), hoverPen=pg.mkPen("#ff4500", width=3))
            cursor.setZValue(10)
            cursor.sigPositionChanged.connect(self._cursor_moved)
            hair = pg.InfiniteLine(angle=90, movable=False, pen=pg.mkPen("#888", style=Qt.PenStyle.DotLine))
            plot.addItem(cursor, ignoreBounds=True)
            plot.addItem(hair, ignoreBounds=True)
            self.cursors.append(cursor)
            self.hairs.append(hair)
            self.plots[g] = plot
        self._draw_limits()
        self._rebuilt = True

    def _draw_limits(self):
        """Dashed lines at the position limits of the plotted joints."""
        plot = self.plots.get("Joint positions")
        if plot is None or self.model is None:
            return
        for item in getattr(plot, "_limit_lines", []):
            plot.removeItem(item)
        plot._limit_lines = []
        names = list(self.model.active_names)
        ju = joint_units(self.model)
        members = [c for c in self.curves.values() if c.group == "Joint positions" and self.checked.get(c.key)]
        for k, c in enumerate(members):
            j = names.index(c.key.split("/", 1)[1]) if c.key.split("/", 1)[1] in names else None
            if j is None:
                continue
            f = units.joint_display(ju[j])[1]
            for lim in (self.model.coord_lower[j], self.model.coord_upper[j]):
                if np.isfinite(lim):
                    line = pg.InfiniteLine(lim * f, angle=0, pen=pen(k, 0.8, style=Qt.PenStyle.DashLine))
                    plot.addItem(line, ignoreBounds=True)
                    plot._limit_lines.append(line)

    # time cursor and crosshair
    def set_time(self, t: float) -> None:
        self.time = float(t)
        for c in self.cursors:
            c.blockSignals(True)
            c.setValue(self.time)
            c.blockSignals(False)

    def _cursor_moved(self, line):
        self.set_time(line.value())
        self.timeChanged.emit(self.time)

    def _mouse_moved(self, pos):
        for g, plot in self.plots.items():
            if plot.sceneBoundingRect().contains(pos):
                x = plot.vb.mapSceneToView(pos).x()
                self.show_readout(g, x)
                return

    def show_readout(self, group: str, x: float) -> str:
        """Move the crosshair to time x and show the values of `group`'s curves there."""
        for h in self.hairs:
            h.setValue(x)
        if not len(self.t):
            return ""
        i = int(np.clip(np.searchsorted(self.t, x), 0, len(self.t) - 1))
        parts = [f"t = {self.t[i]:.3f} s"]
        for c in self.curves.values():
            if c.group == group and self.checked.get(c.key):
                parts.append(f"{c.label}: {units.fmt(c.values[i], c.unit)}")
        text = "   ".join(parts)
        self.readout.setText(text)
        return text

    def export_png(self, path: str) -> bool:
        return self.view.grab().save(path, "PNG")
