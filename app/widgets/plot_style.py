"""Shared look of the pyqtgraph plots: white background, readable axes, a colour cycle."""
from __future__ import annotations

import pyqtgraph as pg

pg.setConfigOptions(antialias=True, background="w", foreground="#222")

CURVE_COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2",
                 "#17becf", "#7f7f7f", "#bcbd22")


def style_plot(plot: pg.PlotItem, left: str, bottom: str | None = None, units: str | None = None):
    """Grid, labels and compact margins for one plot."""
    plot.showGrid(x=True, y=True, alpha=0.25)
    plot.setLabel("left", left, units=units)
    if bottom:
        plot.setLabel("bottom", bottom)
    plot.getAxis("left").setWidth(62)
    plot.setMenuEnabled(True)
    return plot


def pen(k: int, width: float = 1.6, **kw):
    return pg.mkPen(CURVE_COLOURS[k % len(CURVE_COLOURS)], width=width, **kw)


def fit_time_axis(plot, t) -> None:
    """Show the whole time span of `t` (N,) [s] on `plot`'s x axis (and the axes linked to it):
    a trajectory of another duration must never be read on the old axis."""
    if len(t):
        plot.setXRange(float(t[0]), float(t[-1]), padding=0)
