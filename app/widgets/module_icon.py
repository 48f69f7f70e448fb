"""Small pictures of module types, drawn with QPainter from the module's own structure sketch.

The module is assembled alone with its default parameters and posed at q = 0 by the engine;
the app only projects the bodies' sketch polylines onto the picture plane (x right, z up, y
seen slightly from the side) and paints them.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np
from PySide6.QtCore import QPointF, Qt
from PySide6.QtGui import QColor, QIcon, QPainter, QPen, QPixmap

from mbmap.engine.errors import MBMAPError
from mbmap.engine.evaluate import evaluate
from mbmap.module_library import ModuleSpec, RobotSpec

COLOURS = ("#4a78c2", "#d9822b", "#3f9e5a", "#b8494b", "#7d5cb8", "#8c6d46", "#c25aa6")


def posed_sketches(type_name: str):
    """[(points (k, 3) world, radius)] of each body, and joint origins (m, 3), at q = 0."""
    model = RobotSpec((ModuleSpec(type_name),)).build()
    na = model.n_active
    zeros = np.zeros((1, na))
    res = evaluate(model, np.zeros(1), zeros, zeros, zeros)
    R, p = res["body_rotation"][0], res["body_position"][0]
    bodies = []
    for b, pts in enumerate(model.sketch):
        if len(pts):
            bodies.append((pts @ R[b].T + p[b], float(model.radius[b])))
    joints = p[np.asarray(model.kind) != 0]
    return bodies, joints


def _project(pts):
    pts = np.atleast_2d(pts)
    return np.c_[pts[:, 0] + 0.45 * pts[:, 1], pts[:, 2] + 0.25 * pts[:, 1]]


@lru_cache(maxsize=64)
def module_pixmap(type_name: str, size: int = 56) -> QPixmap:
    """A `size`×`size` picture of the module type (a grey cross if it cannot be built)."""
    pix = QPixmap(size, size)
    pix.fill(QColor("#f4f5f7"))
    painter = QPainter(pix)
    painter.setRenderHint(QPainter.RenderHint.Antialiasing)
    try:
        bodies, joints = posed_sketches(type_name)
    except (MBMAPError, ValueError):
        painter.setPen(QPen(QColor("#999"), 2))
        painter.drawLine(8, 8, size - 8, size - 8)
        painter.drawLine(8, size - 8, size - 8, 8)
        painter.end()
        return pix
    flat = [(_project(pts), r) for pts, r in bodies]
    allp = np.vstack([f for f, _ in flat] + [_project(joints)] if len(joints) else [f for f, _ in flat])
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    span = max(float(np.max(hi - lo)), 0.05)
    margin = 7
    scale = (size - 2 * margin) / span
    centre = 0.5 * (lo + hi)

    def to_px(xy):
        return QPointF(size / 2 + (xy[0] - centre[0]) * scale, size / 2 - (xy[1] - centre[1]) * scale)

    for k, (pts, radius) in enumerate(flat):
        pen = QPen(QColor(COLOURS[k % len(COLOURS)]), max(1.5, min(7.0, 2 * radius * scale)))
        pen.setCapStyle(Qt.PenCapStyle.RoundCap)
        painter.setPen(pen)
        for a, b in zip(pts[:-1], pts[1:]):
            painter.drawLine(to_px(a), to_px(b))
    painter.setPen(QPen(QColor("#222"), 1.2))
    painter.setBrush(QColor("white"))
    for xy in _project(joints) if len(joints) else []:
        painter.drawEllipse(to_px(xy), 2.6, 2.6)
    painter.end()
    return pix


def module_icon(type_name: str) -> QIcon:
    return QIcon(module_pixmap(type_name))
