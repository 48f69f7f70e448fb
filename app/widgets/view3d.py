"""The 3D view (pyqtgraph.opengl): the robot drawn from its bodies' sketches — links as
cylinders, joints as discs, loop cut pins as red points, frames on demand, the tool path — and
animated along the result (play, pause, scrub with the time cursor shared with the plots).

The poses come from the engine's result arrays (`body_rotation`, `body_position`,
`tool_position`); the app only places meshes. Without an OpenGL context a label says so and
the animation controls still drive the shared time cursor.
"""
from __future__ import annotations

import numpy as np
from PySide6.QtCore import Qt, QTimer, Signal
from PySide6.QtWidgets import (QCheckBox, QHBoxLayout, QLabel, QPushButton, QSlider, QVBoxLayout,
                               QWidget)

from ..gl_support import gl_status
from .stale import ShowsResults, StaleMark

MODULE_COLOURS = ((0.29, 0.47, 0.76, 1), (0.85, 0.51, 0.17, 1), (0.25, 0.62, 0.35, 1),
                  (0.72, 0.29, 0.29, 1), (0.49, 0.36, 0.72, 1), (0.55, 0.43, 0.27, 1))


def _segment_frame(p0, p1):
    """4×4 placing a z-aligned unit-length mesh from p0 along p1 - p0 (body frame)."""
    d = np.asarray(p1, float) - np.asarray(p0, float)
    L = float(np.linalg.norm(d))
    z = d / L
    helper = np.array([1.0, 0, 0]) if abs(z[0]) < 0.9 else np.array([0, 1.0, 0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    M = np.eye(4)
    M[:3, :3] = np.c_[x, y, z]
    M[:3, 3] = p0
    return M, L


def _body_module(model):
    owner = np.zeros(model.n_bodies, dtype=int)
    for m, info in enumerate(model.modules):
        owner[list(info.bodies)] = m
    return owner


class RobotView(ShowsResults, QWidget):
    """`set_result(result, model)`, `set_time(t)`; signal `timeChanged(t)` when the designer
    plays or scrubs."""

    timeChanged = Signal(float)

    def __init__(self, parent=None, fps: int = 30):
        super().__init__(parent)
        ok, why = gl_status()
        self.gl = None
        if ok:
            import pyqtgraph.opengl as gl
            self._gl = gl
            self.gl = gl.GLViewWidget()
            self.gl.setBackgroundColor((250, 250, 252))
            self.gl.setMinimumSize(160, 160)
            grid = gl.GLGridItem(color=(0, 0, 0, 40))
            grid.setSize(2, 2)
            grid.setSpacing(0.1, 0.1)
            self.gl.addItem(grid)
            self.gl.addItem(gl.GLAxisItem(size=pg_vec(0.15)))
            self.canvas = self.gl
        else:
            self.canvas = QLabel(f"3D view unavailable: {why}.\nThe plots, forms and results "
                                 "work as usual; run under a display (or xvfb-run) for 3D.")
            self.canvas.setAlignment(Qt.AlignmentFlag.AlignCenter)
            self.canvas.setWordWrap(True)
            self.canvas.setStyleSheet("color: #666; background: #f4f5f7; border: 1px dashed #bbb;")
        self.play = QPushButton("▶", toolTip="Play or pause the animation (Space in the 3D view, Ctrl+P)")
        self.play.setFixedWidth(34)
        self.play.setCheckable(True)
        self.slider = QSlider(Qt.Orientation.Horizontal, toolTip="Scrub along the trajectory")
        self.slider.setRange(0, 0)
        self.label = QLabel("t = 0.000 s")
        self.label.setMinimumWidth(70)
        self.frames = QCheckBox("Frames", toolTip="Draw every body frame (x red, y green, z blue)")
        self.path = QCheckBox("Path", toolTip="Draw the tool point's path", checked=True)
        controls = QHBoxLayout()
        for w in (self.play, self.label):
            controls.addWidget(w)
        controls.addStretch(1)
        for w in (self.frames, self.path):
            controls.addWidget(w)
        layout = QVBoxLayout(self)
        layout.setContentsMargins(0, 0, 0, 0)
        layout.setSpacing(2)
        layout.addWidget(self.canvas, 1)
        layout.addWidget(self.slider)
        layout.addLayout(controls)
        self.stale = StaleMark(layout, (self.slider, self.label))
        self.timer = QTimer(self, interval=int(1000 / fps))
        self.timer.timeout.connect(self._tick)
        self.play.toggled.connect(self._play_toggled)
        self.slider.valueChanged.connect(self._scrubbed)
        self.frames.toggled.connect(lambda _on: self._update_pose())
        self.path.toggled.connect(lambda _on: self._update_path())
        self.result = self.model = None
        self.time, self.index = 0.0, 0
        self._meshes, self._key, self._extra = [], None, {}

    @property
    def has_gl(self) -> bool:
        return self.gl is not None

    # data
    def set_result(self, result, model) -> None:
        self.result, self.model = result, model
        t = result["time"]
        self.slider.blockSignals(True)
        self.slider.setRange(0, len(t) - 1)
        self.slider.blockSignals(False)
        if self.gl is not None:
            key = (tuple(s.tobytes() for s in model.sketch), model.radius.tobytes(), model.n_bodies)
            if key != self._key:
                self._key = key
                self._build_meshes()
            self._update_path()
        self.set_time(self.time)

    def _build_meshes(self):
        gl = self._gl
        for item in [m[0] for m in self._meshes] + list(self._extra.values()):
            self.gl.removeItem(item)
        self._meshes, self._extra = [], {}     # (mesh item, body, 4×4 in the body frame)
        model = self.model
        owner = _body_module(model)
        unit_cyl = gl.MeshData.cylinder(rows=1, cols=14, radius=[1.0, 1.0], length=1.0)
        for b, pts in enumerate(model.sketch):
            r = float(model.radius[b])
            colour = MODULE_COLOURS[owner[b] % len(MODULE_COLOURS)]
            for p0, p1 in zip(pts[:-1], pts[1:]):
                if np.linalg.norm(p1 - p0) < 1e-9:
                    continue
                M, L = _segment_frame(p0, p1)
                M = M @ np.diag([r, r, L, 1.0])
                item = gl.GLMeshItem(meshdata=unit_cyl, smooth=True, shader="shaded", color=colour)
                self.gl.addItem(item)
                self._meshes.append((item, b, M))
        for b in range(model.n_bodies):
            if model.kind[b] == 0:
                continue
            r = 1.5 * float(model.radius[b])
            M = np.eye(4)
            M[2, 3] = -0.4 * r
            M = M @ np.diag([r, r, 0.8 * r, 1.0])
            item = gl.GLMeshItem(meshdata=unit_cyl, smooth=True, shader="shaded",
                                 color=(0.2, 0.2, 0.22, 1))
            self.gl.addItem(item)
            self._meshes.append((item, b, M))
        self._extra["pins"] = gl.GLScatterPlotItem(pos=np.zeros((1, 3)), size=11, color=(0.85, 0.1, 0.1, 1))
        self._extra["path"] = gl.GLLinePlotItem(pos=np.zeros((2, 3)), color=(0.1, 0.6, 0.2, 1), width=2)
        self._extra["frames"] = gl.GLLinePlotItem(pos=np.zeros((2, 3)), mode="lines", width=2)
        self._extra["tool"] = gl.GLScatterPlotItem(pos=np.zeros((1, 3)), size=9, color=(0.1, 0.6, 0.2, 1))
        for item in self._extra.values():
            item.setGLOptions("translucent")
            self.gl.addItem(item)
        self._frame_camera()

    def _frame_camera(self):
        p = self.result["body_position"].reshape(-1, 3)
        tool = self.result["tool_position"]
        allp = np.vstack([p, tool])
        lo, hi = allp.min(axis=0), allp.max(axis=0)
        centre = 0.5 * (lo + hi)
        size = float(np.max(hi - lo)) or 1.0
        from PySide6.QtGui import QVector3D
        self.gl.setCameraPosition(pos=QVector3D(*centre), distance=1.25 * size + 0.25,
                                  elevation=18, azimuth=-60)

    def _update_path(self):
        if self.gl is None or self.result is None or "path" not in self._extra:
            return
        path = self._extra["path"]
        path.setVisible(self.path.isChecked())
        path.setData(pos=np.ascontiguousarray(self.result["tool_position"]))

    def _update_pose(self):
        if self.gl is None or self.result is None or not self._meshes:
            return
        import pyqtgraph as pg
        i = self.index
        R, p = self.result["body_rotation"][i], self.result["body_position"][i]
        T = np.zeros((len(R), 4, 4))
        T[:, :3, :3], T[:, :3, 3], T[:, 3, 3] = R, p, 1.0
        for item, b, M in self._meshes:
            item.setTransform(pg.Transform3D(*(T[b] @ M).ravel()))
        pins = self._pin_points(R, p)
        self._extra["pins"].setData(pos=pins if len(pins) else np.zeros((0, 3)))
        self._extra["tool"].setData(pos=self.result["tool_position"][i][None])
        frames = self._extra["frames"]
        frames.setVisible(self.frames.isChecked())
        if self.frames.isChecked():
            L = 0.08
            seg = np.empty((len(R) * 6, 3))
            col = np.empty((len(R) * 6, 4))
            rgb = np.array([[1, 0, 0, 1], [0, 0.7, 0, 1], [0, 0, 1, 1.0]])
            for b in range(len(R)):
                for k in range(3):
                    seg[6 * b + 2 * k] = p[b]
                    seg[6 * b + 2 * k + 1] = p[b] + L * R[b][:, k]
                    col[6 * b + 2 * k: 6 * b + 2 * k + 2] = rgb[k]
            frames.setData(pos=seg, color=col)

    def _pin_points(self, R, p):
        """World positions of the planar and ball-joint loop cuts (where each loop is cut)."""
        pts = []
        for info in self.model.modules:
            for cut in info.structure.cuts:
                if cut.through_points:
                    b = info.bodies[cut.body_a]
                    pts.append(p[b] + R[b] @ cut.point_a)
        return np.array(pts)

    # time
    def set_time(self, t: float) -> None:
        """Show the pose at time t (no timeChanged signal)."""
        self.time = float(t)
        if self.result is None:
            return
        times = self.result["time"]
        self.index = int(np.clip(np.searchsorted(times, self.time), 0, len(times) - 1))
        self.slider.blockSignals(True)
        self.slider.setValue(self.index)
        self.slider.blockSignals(False)
        self.label.setText(f"t = {times[self.index]:.3f} s")
        self._update_pose()

    def _scrubbed(self, index):
        if self.result is None:
            return
        self.set_time(float(self.result["time"][index]))
        self.timeChanged.emit(self.time)

    def _play_toggled(self, on):
        self.play.setText("⏸" if on else "▶")
        self.timer.start() if on else self.timer.stop()

    def _tick(self):
        if self.result is None:
            return
        times = self.result["time"]
        t = self.time + self.timer.interval() / 1000.0
        if t > times[-1]:
            t = times[0]
        self.set_time(t)
        self.timeChanged.emit(self.time)

    def keyPressEvent(self, event):
        if event.key() == Qt.Key.Key_Space:
            self.play.toggle()
        else:
            super().keyPressEvent(event)

    def grab_image(self):
        """The rendered 3D scene as a QImage (None without GL)."""
        return self.gl.grabFramebuffer() if self.gl is not None else None


def pg_vec(s):
    from PySide6.QtGui import QVector3D
    return QVector3D(s, s, s)
