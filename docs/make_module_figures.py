"""Draw every module's frames and signs from its own geometry (default parameters):
docs/figures/module_<number>_<name>.png, referenced by docs/modules.md.

Each figure shows the module at its reference pose (active joints at the middle of their
ranges, passive joints from the closure): every body's sketch and frame (x red, y green,
z blue), the input frame I and the output frame O, every joint (filled: active, open:
passive) with a curved arrow for the positive sense of its coordinate, a dashed green arrow
at each joint for every length parameter that places it (where the joint goes as the parameter
grows: e.g. which side a positive f_y puts the bell-crank pivot), and for each loop cut its two
sides (a, b). Planar modules are drawn in their plane, the input frame's x–z plane
seen from −y (x to the right, z up, y into the page, so a positive turn about +y is
clockwise); the others in an oblique view.

Run: QT_QPA_PLATFORM=offscreen python docs/make_module_figures.py
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
from PySide6.QtCore import QPointF, QRectF, Qt
from PySide6.QtGui import QColor, QFont, QGuiApplication, QImage, QPainter, QPainterPath, QPen

from mbmap.engine import loops
from mbmap.engine.kinematics import body_poses
from mbmap.engine.model import REVOLUTE
from mbmap.module_library import ModuleSpec, RobotSpec, all_types, lookup
from mbmap.module_library.reference import _moved_by
from mbmap.projects.trajectory_spec import default_ranges

OUT = Path(__file__).resolve().parent / "figures"
W, H = 1100, 820
AXIS_COLOURS = (QColor(200, 30, 30), QColor(20, 150, 40), QColor(30, 70, 220))
BODY_COLOURS = [QColor(c) for c in ("#555555", "#8a5a00", "#6a3d9a", "#1f78b4", "#b15928",
                                     "#33a02c", "#e31a1c", "#ff7f00")]


def reference_pose(model):
    """World poses R (nb, 3, 3), p (nb, 3) with the actives mid-range, passives closed."""
    lo, up = default_ranges(model)
    qa = 0.5 * (lo + up)
    q_tree = np.zeros((1, model.n_tree))
    q_tree[0, :model.n_active] = qa
    if model.has_loops:
        z = np.zeros((model.n_active, 1))
        closure = loops.solve_all(model, qa[:, None], z, z)
        q_tree[0, model.n_active:] = closure.q_p[:, 0]
    R, p = body_poses(model, q_tree)
    return q_tree[0], R[0], p[0]


class View:
    """World point (3,) -> picture point: planar x–z seen from −y, or an oblique view."""

    def __init__(self, planar, points):
        if planar:
            self.P = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
        else:
            az, el = math.radians(35.0), math.radians(20.0)
            right = np.array([math.cos(az), math.sin(az), 0.0])
            up = np.array([-math.sin(el) * math.sin(az), math.sin(el) * math.cos(az),
                           math.cos(el)])
            self.P = np.stack([right, up])
        xy = np.asarray(points) @ self.P.T
        lo, hi = xy.min(axis=0), xy.max(axis=0)
        span = max(float((hi - lo).max()), 0.05)
        self.scale = min((W - 360) / span, (H - 220) / span) * 0.75
        self.centre = 0.5 * (lo + hi)

    def __call__(self, x) -> QPointF:
        u, v = (np.asarray(x) @ self.P.T - self.centre) * self.scale
        return QPointF((W - 300) / 2 + u, H / 2 + 30 - v)


def _arrow_head(painter, tip: QPointF, frm: QPointF, size=9.0):
    d = np.array([tip.x() - frm.x(), tip.y() - frm.y()])
    n = np.linalg.norm(d)
    if n < 1e-9:
        return
    d /= n
    side = np.array([-d[1], d[0]])
    a = np.array([tip.x(), tip.y()]) - size * d
    path = QPainterPath(tip)
    path.lineTo(QPointF(*(a + 0.5 * size * side)))
    path.lineTo(QPointF(*(a - 0.5 * size * side)))
    path.closeSubpath()
    painter.fillPath(path, painter.pen().color())


def draw_frame(painter, view, R, p, length, label, width=2.0):
    o = view(p)
    for k in range(3):
        painter.setPen(QPen(AXIS_COLOURS[k], width))
        tip = view(p + length * R[:, k])
        painter.drawLine(o, tip)
        _arrow_head(painter, tip, o, 7.0)
        painter.drawText(tip + QPointF(3, -3), "xyz"[k])
    painter.setPen(QPen(Qt.black))
    painter.drawText(o + QPointF(6, 14), label)


def draw_turn(painter, view, R, p, radius, colour):
    """A curved arrow about the joint axis z of frame (R, p): the positive sense."""
    ts = np.linspace(0.3, 1.7 * math.pi, 40)
    pts = [view(p + radius * (math.cos(t) * R[:, 0] + math.sin(t) * R[:, 1])) for t in ts]
    painter.setPen(QPen(colour, 1.6))
    for a, b in zip(pts[:-1], pts[1:]):
        painter.drawLine(a, b)
    _arrow_head(painter, pts[-1], pts[-3], 9.0)


def offset_senses(cls, st, moved) -> list:
    """Per body, [(length parameter, unit direction (3,) in the parent body's frame)]: where the
    body's joint goes when the parameter grows (rebuild and compare, as the frames table)."""
    base = cls.defaults()
    out = [[] for _ in st.bodies]
    for b, names in enumerate(moved):
        for name in names:
            p = next(x for x in cls.parameters if x.name == name)
            if p.unit != "m":
                continue
            step = 0.01 if base[name] + 0.01 <= p.upper else -0.01
            d = (cls.build({name: base[name] + step}).joints[b].position - st.joints[b].position) / step
            if np.linalg.norm(d) > 1e-6:
                out[b].append((name, d / np.linalg.norm(d)))
    return out


def draw_offset(painter, view, origin, direction, length, label):
    """A dashed arrow from origin (3,) along direction (3,): the positive sense of an offset."""
    painter.setPen(QPen(QColor(0, 110, 0), 1.6, Qt.DashLine))
    a, tip = view(origin), view(origin + length * direction)
    painter.drawLine(a, tip)
    painter.setPen(QPen(QColor(0, 110, 0), 1.6))
    _arrow_head(painter, tip, a, 7.0)
    d = tip - a
    n = math.hypot(d.x(), d.y()) or 1.0
    painter.drawText(tip + QPointF(14 * d.x() / n - 4 * len(label), 14 * d.y() / n + 4), f"+{label}")


def figure(name: str) -> QImage:
    cls = lookup(name)
    spec = RobotSpec((ModuleSpec(name),))
    model = spec.build()
    st = model.modules[0].structure
    q, R, p = reference_pose(model)
    planar = bool(st.cuts) and all(c.kind == "planar" for c in st.cuts)
    sketches = [p[b] + (R[b] @ np.asarray(s).T).T for b, s in enumerate(model.sketch) if len(s)]
    out = model.modules[0].structure.output
    R_out = R[out.body] @ out.rotation if out.body >= 0 else out.rotation
    p_out = p[out.body] + R[out.body] @ out.position if out.body >= 0 else out.position
    view = View(planar, np.vstack([np.zeros((1, 3)), p, p_out[None], *sketches]))
    size = float(np.ptp(np.vstack([p, p_out[None], *sketches]) @ view.P.T, axis=0).max()) or 0.2
    L = 0.12 * size

    img = QImage(W, H, QImage.Format_ARGB32)
    img.fill(Qt.white)
    painter = QPainter(img)
    painter.setRenderHint(QPainter.Antialiasing)
    painter.setFont(QFont("DejaVu Sans", 10))
    title = QFont("DejaVu Sans", 14)
    title.setBold(True)
    painter.setFont(title)
    painter.drawText(QPointF(20, 32), f"{cls.number} {cls.name} — {cls.title}")
    painter.setFont(QFont("DejaVu Sans", 10))
    painter.drawText(QPointF(20, 54), "planar view: input x–z plane seen from −y (y into the "
                     "page; a positive turn about +y is clockwise)" if planar else
                     "oblique view (azimuth 35°, elevation 20°)")
    for b, s in enumerate(model.sketch):
        colour = BODY_COLOURS[b % len(BODY_COLOURS)]
        if len(s) > 1:
            pts = [view(p[b] + R[b] @ x) for x in s]
            painter.setPen(QPen(colour, 5.0, c=Qt.RoundCap))
            for a, c in zip(pts[:-1], pts[1:]):
                painter.drawLine(a, c)
    draw_frame(painter, view, np.eye(3), np.zeros(3), 1.4 * L, "I (input)", 3.0)
    draw_frame(painter, view, R_out, p_out, 1.4 * L, "O (output)", 3.0)
    legend = []
    moved = _moved_by(cls, cls.build())
    senses = offset_senses(cls, cls.build(), moved)
    for b, body in enumerate(st.bodies):
        j = st.joints[b]
        draw_frame(painter, view, R[b], p[b], L, f"{b + 1}", 1.2)
        R_parent = R[j.parent] if j.parent >= 0 else np.eye(3)
        for k, (label, d) in enumerate(senses[b]):
            draw_offset(painter, view, p[b], R_parent @ d, (0.9 + 0.25 * k) * L, label)
        o = view(p[b])
        if moved[b]:                    # the parameters that place this joint
            painter.setPen(QPen(QColor(90, 90, 90)))
            painter.drawText(o + QPointF(-12 - 7 * len(", ".join(moved[b])), -10),
                             f"{j.name}: {', '.join(moved[b])}")
        if j.kind != "fixed":
            active = b in st.active_joints
            painter.setPen(QPen(Qt.black, 1.5))
            painter.setBrush(Qt.black if active else Qt.white)
            painter.drawEllipse(o, 5, 5)
            painter.setBrush(Qt.NoBrush)
            if j.kind == "revolute":
                draw_turn(painter, view, R[b], p[b], 0.45 * L, QColor(120, 0, 120))
            else:
                painter.setPen(QPen(QColor(120, 0, 120), 2.0))
                tip = view(p[b] + 0.8 * L * (R[b] @ j.axis))
                painter.drawLine(o, tip)
                _arrow_head(painter, tip, o)
        kind = ("active " if b in st.active_joints else "passive " if j.kind != "fixed" else "") + j.kind
        legend.append(f"{b + 1}  {body.name}: frame of joint '{j.name}' ({kind})")
    for cut in st.cuts:
        for side, body, local in (("a", cut.body_a, cut.point_a), ("b", cut.body_b, cut.point_b)):
            x = p[body] + R[body] @ (local if cut.kind == "planar" else 0.6 * size * np.asarray(local))
            pt = view(x)
            painter.setPen(QPen(QColor(0, 120, 160), 2.0))
            painter.drawEllipse(pt, 8 if side == "a" else 12, 8 if side == "a" else 12)
            painter.drawText(pt + QPointF(10, -10 if side == "a" else 18),
                             f"cut {cut.name}: {side}")
        legend.append(f"cut {cut.name} ({cut.kind}): a = {st.bodies[cut.body_a].name}, "
                      f"b = {st.bodies[cut.body_b].name}")
    painter.setPen(QPen(Qt.black))
    y = 90
    painter.drawText(QPointF(W - 290, y), "bodies (mass properties in these frames):")
    for text in legend:
        y += 18
        rect = QRectF(W - 290, y - 13, 285, 40)
        painter.drawText(rect, Qt.TextWordWrap, text)
        y += 14 if len(text) > 44 else 0
    y += 30
    painter.drawText(QPointF(W - 290, y), "filled: active joint, open: passive;")
    painter.drawText(QPointF(W - 290, y + 16), "purple arrow: positive sense of q;")
    painter.drawText(QPointF(W - 290, y + 32), "x red, y green, z blue;")
    painter.drawText(QPointF(W - 290, y + 48), "grey: joint, the parameters placing it;")
    painter.drawText(QPointF(W - 290, y + 64), "green dashed: where a joint goes as a")
    painter.drawText(QPointF(W - 290, y + 80), "length parameter grows (its + sense)")
    painter.end()
    return img


def main() -> int:
    app = QGuiApplication.instance() or QGuiApplication(sys.argv)  # noqa: F841
    OUT.mkdir(exist_ok=True)
    for name in all_types():
        cls = lookup(name)
        path = OUT / f"module_{cls.number}_{cls.name}.png"
        if not figure(name).save(str(path)):
            raise SystemExit(f"cannot write {path}")
        print(path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
