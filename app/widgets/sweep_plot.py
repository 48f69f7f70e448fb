"""One sweep figure against another: the candidates within their limits, those over a limit
(another colour and symbol), the Pareto front as a line through its candidates, and a ring
on the selected candidate. Clicking a point emits its candidate number."""
from __future__ import annotations

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import Signal

from .plot_style import CURVE_COLOURS, style_plot

OK_COLOUR, OVER_COLOUR, FRONT_COLOUR = CURVE_COLOURS[0], CURVE_COLOURS[3], CURVE_COLOURS[1]
LEGEND = (f"<span style='color:{OK_COLOUR}'>●</span> within limits &nbsp; "
          f"<span style='color:{OVER_COLOUR}'>▽</span> over a limit &nbsp; "
          f"<span style='color:{FRONT_COLOUR}'>—●—</span> Pareto front (within limits) &nbsp; "
          "◯ selected")


class SweepPlot(pg.PlotWidget):
    """`set_points(points, x_label, y_label)` with `sweep_data.plot_points`; `highlight(i)`;
    signal `candidateClicked(index)`. `LEGEND` is the key to show beside it (a legend inside
    the plot would hide points)."""

    candidateClicked = Signal(int)

    def __init__(self, parent=None):
        super().__init__(parent)
        plot = self.getPlotItem()
        style_plot(plot, "")
        self.ok = pg.ScatterPlotItem(size=7, symbol="o", pen=pg.mkPen("w", width=0.5),
                                     brush=pg.mkBrush(OK_COLOUR))
        self.over = pg.ScatterPlotItem(size=9, symbol="t", pen=pg.mkPen(OVER_COLOUR, width=1.2),
                                       brush=pg.mkBrush(255, 255, 255, 0))
        self.front = pg.PlotDataItem(pen=pg.mkPen(FRONT_COLOUR, width=2), symbol="o",
                                     symbolSize=9, symbolBrush=FRONT_COLOUR,
                                     symbolPen=pg.mkPen("w", width=0.8))
        self.ring = pg.ScatterPlotItem(size=17, symbol="o", pen=pg.mkPen("#111", width=2.2),
                                       brush=None)
        for item in (self.ok, self.over, self.front, self.ring):
            plot.addItem(item)
        self.ok.sigClicked.connect(self._clicked)
        self.over.sigClicked.connect(self._clicked)
        self.front.sigPointsClicked.connect(self._clicked)
        self.points = None
        self.front_indices = np.zeros(0, int)

    def set_points(self, points: dict, x_label: str, y_label: str) -> None:
        self.points = points
        plot = self.getPlotItem()
        plot.setLabel("bottom", x_label)
        plot.setLabel("left", y_label)
        x, y = points["x"], points["y"]
        for item, mask in ((self.ok, points["ok"] & ~points["front"]), (self.over, points["over"])):
            idx = np.nonzero(mask)[0]
            item.setData(x=x[idx], y=y[idx], data=idx)
        idx = np.nonzero(points["front"])[0]
        self.front_indices = idx[np.lexsort((y[idx], x[idx]))]
        self.front.setData(x=x[self.front_indices], y=y[self.front_indices],
                           data=self.front_indices)
        self.highlight(None)
        plot.enableAutoRange()

    def highlight(self, index) -> None:
        """Ring candidate `index` (nothing when it is None or not drawn)."""
        p = self.points
        if index is None or p is None or not (p["ok"][index] or p["over"][index]):
            self.ring.setData(x=[], y=[])
            return
        self.ring.setData(x=[p["x"][index]], y=[p["y"][index]])

    def _clicked(self, _item, points, *_event):
        if len(points):
            self.candidateClicked.emit(int(points[0].data()))
