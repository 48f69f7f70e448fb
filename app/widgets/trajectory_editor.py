"""The trajectory editor: the generator kind (quintic, trapezoidal, waypoint spline, sinusoid,
CSV samples), its per-joint values in a table (designer units), sampling, and a preview of
q, qd and qdd with the joints' position limits drawn."""
from __future__ import annotations

import math

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import Qt, Signal
from PySide6.QtWidgets import (QComboBox, QFileDialog, QFormLayout, QHBoxLayout,
                               QMessageBox, QPushButton, QSplitter, QTableWidget,
                               QTableWidgetItem, QVBoxLayout, QWidget)

from mbmap.engine.errors import MBMAPError
from mbmap.engine.evaluate import joint_units

from .. import bridge, units
from ..messages import display_message
from .fields import UnitSpinBox, error_label
from .plot_style import CURVE_COLOURS, fit_time_axis, style_plot

# kind -> per-joint columns (param, title, derivative or unit)
COLUMNS = {
    "quintic": [("q0", "start", 0), ("q1", "end", 0)],
    "trapezoidal": [("q0", "start", 0), ("q1", "end", 0), ("v_max", "v max", 1), ("a_max", "a max", 2)],
    "sinusoid": [("q0", "centre", 0), ("amplitude", "amplitude", 0), ("frequency", "freq [Hz]", "Hz"),
                 ("phase", "phase [°]", "rad")],
}
TITLES = {"quintic": "Quintic (rest to rest)", "trapezoidal": "Trapezoidal velocity",
          "spline": "Waypoint spline", "sinusoid": "Sinusoid", "samples": "CSV samples"}


def _short(name: str) -> str:
    """'2_seven_bar/A' -> '2 A'."""
    module, _, joint = name.partition("/")
    return f"{module.split('_')[0]} {joint}" if joint else name


def _per_joint(value, n):
    a = np.asarray(value, dtype=float)
    return np.full(n, float(a)) if a.ndim == 0 else a.reshape(-1)


def convert(spec, kind: str, n: int):
    """`spec` turned into a spec of `kind`, keeping start and end positions and duration."""
    p = spec.params
    rows = np.asarray(p["waypoints"] if "waypoints" in p else p.get("q", np.zeros((1, n))), float)
    q0 = _per_joint(p["q0"], n) if "q0" in p else rows[0]
    if "q1" in p:
        q1 = _per_joint(p["q1"], n)
    elif "amplitude" in p:
        q1 = q0 + _per_joint(p["amplitude"], n)
    else:
        q1 = rows[-1] if len(rows) > 1 else q0 + math.radians(30)
    T = float(p.get("duration", 2.0))
    if kind == "quintic":
        params = {"q0": q0.tolist(), "q1": q1.tolist(), "duration": T}
    elif kind == "trapezoidal":
        params = {"q0": q0.tolist(), "q1": q1.tolist(), "v_max": [1.0] * n, "a_max": [3.0] * n}
    elif kind == "sinusoid":
        params = {"q0": q0.tolist(), "amplitude": (0.5 * (q1 - q0)).tolist(),
                  "frequency": [0.5] * n, "phase": [0.0] * n, "duration": T}
    elif kind == "spline":
        params = {"times": [0.0, T / 2, T], "waypoints": [q0.tolist(), q1.tolist(), q0.tolist()]}
    else:
        params = dict(p)
    rate = spec.rate if getattr(spec, "rate", None) else None
    return bridge.make_spec(kind, params, rate=rate,
                            n_samples=None if rate else getattr(spec, "n_samples", None))


def adapt_trajectory(spec, model):
    """The model's default trajectory in the kind and sampling of `spec` (for a robot whose
    number of active joints changed)."""
    default = bridge.default_spec(model)
    kind = spec.kind if spec.kind != "samples" else default.kind
    new = convert(default, kind, model.n_active)
    if kind != "samples" and (spec.rate or spec.n_samples):
        new = bridge.spec_with(new, rate=spec.rate, n_samples=spec.n_samples)
    return new


class TrajectoryEditor(QWidget):
    """Signal `specEdited(spec, text, key)` for each accepted change."""

    specEdited = Signal(object, str, str)

    def __init__(self, parent=None):
        super().__init__(parent)
        self.spec, self.model = None, None
        self.kind = QComboBox(toolTip="How the active joints move")
        for k in bridge.KINDS:
            self.kind.addItem(TITLES[k], k)
        self.duration = UnitSpinBox("s", decimals=3, minimum=0.001, maximum=1e5, suffix=" s",
                                       singleStep=0.1, keyboardTracking=False,
                                       toolTip="Duration of the move [s]")
        self.sampling = QComboBox(toolTip="Sample the trajectory at a rate or with a number of samples")
        self.sampling.addItems(["rate [Hz]", "samples"])
        self.samples = UnitSpinBox("", decimals=0, minimum=2, maximum=1e7, keyboardTracking=False,
                                      toolTip="Sampling rate [Hz] or number of samples of a full run")
        self.table = QTableWidget()
        self.table.setToolTip("Per-joint values in the units of View → Units (a value may be typed "
                              "with its unit, e.g. 15 deg); edit a cell")
        self.add_wp = QPushButton("+ waypoint", toolTip="Append a waypoint (spline)")
        self.del_wp = QPushButton("− waypoint", toolTip="Remove the selected waypoint row")
        self.csv = QPushButton("CSV…", toolTip="Sampled positions from a CSV file: a header "
                               "line 'time, <joint>, …' (SI units), then one line per sample")
        self.message = error_label()
        form = QFormLayout()
        form.addRow("Kind", self.kind)
        form.addRow("Duration", self.duration)
        srow = QHBoxLayout()
        srow.addWidget(self.sampling)
        srow.addWidget(self.samples)
        form.addRow("Sampling", srow)
        buttons = QHBoxLayout()
        for b in (self.add_wp, self.del_wp, self.csv):
            buttons.addWidget(b)
        top = QWidget()
        tl = QVBoxLayout(top)
        tl.setContentsMargins(0, 0, 0, 0)
        tl.addLayout(form)
        tl.addWidget(self.table, 1)
        tl.addLayout(buttons)
        tl.addWidget(self.message)
        self.preview = pg.GraphicsLayoutWidget()
        self.preview.setMinimumHeight(150)
        self.plots = []
        for k, label in enumerate(("q", "qd", "qdd")):
            p = self.preview.addPlot(row=k, col=0)
            style_plot(p, label, "time [s]" if k == 2 else None)
            if k:
                p.setXLink(self.plots[0])
            self.plots.append(p)
        split = QSplitter(Qt.Orientation.Vertical)
        split.addWidget(top)
        split.addWidget(self.preview)
        split.setStretchFactor(0, 3)
        split.setStretchFactor(1, 2)
        self.table.setMinimumHeight(120)
        layout = QVBoxLayout(self)
        layout.setContentsMargins(2, 2, 2, 2)
        layout.addWidget(split)
        self.kind.activated.connect(self._kind_changed)
        self.duration.valueChanged.connect(lambda v: self._scalar("duration", v))
        self.samples.valueChanged.connect(lambda _v: self._sampling_changed())
        self.sampling.activated.connect(lambda _i: self._sampling_changed())
        self.table.itemChanged.connect(self._cell_changed)
        self.add_wp.clicked.connect(self._add_waypoint)
        self.del_wp.clicked.connect(self._remove_waypoint)
        self.csv.clicked.connect(lambda: self.import_csv())

    # showing
    def set_state(self, spec, model) -> None:
        """Show `spec`; `model` gives joints and limits (None: the robot does not build, no
        preview). Nothing is redrawn when neither the spec nor the joints and their limits
        changed."""
        if model is not None and model.n_active != spec.n_joints:
            model = None        # a trajectory of another robot: no joint names, no limits
        key = (spec, None if model is None else (model.active_names, model.coord_lower[:model.n_active].tobytes(),
                                                 model.coord_upper[:model.n_active].tobytes()))
        if key == getattr(self, "_shown", None):
            return
        self._shown = key
        self.spec, self.model = spec, model
        for w in (self.kind, self.duration, self.samples, self.sampling, self.table):
            w.blockSignals(True)
        self.kind.setCurrentIndex(max(self.kind.findData(spec.kind), 0))
        has_T = "duration" in spec.params
        self.duration.setEnabled(has_T)
        if has_T:
            self.duration.setValue(float(spec.params["duration"]))
        rate = getattr(spec, "rate", None)
        self.sampling.setCurrentIndex(0 if rate else 1)
        self.samples.setValue(float(rate or getattr(spec, "n_samples", 0) or 2))
        self.sampling.setEnabled(spec.kind != "samples")
        self.samples.setEnabled(spec.kind != "samples")
        self._fill_table()
        for w in (self.kind, self.duration, self.samples, self.sampling, self.table):
            w.blockSignals(False)
        self.add_wp.setVisible(spec.kind == "spline")
        self.del_wp.setVisible(spec.kind == "spline")
        self._draw_preview()

    def forget_shown(self) -> None:
        """Draw again at the next set_state (the Units preference changed)."""
        self._shown = None

    def _units(self):
        n = len(self.spec.params.get("q0", self.spec.params.get("waypoints", [[0]])[0]))
        ju = joint_units(self.model) if self.model is not None else ["rad"] * n
        names = list(self.model.active_names) if self.model is not None else [f"joint {k + 1}" for k in range(n)]
        return ju, names

    def _fill_table(self):
        p, kind = self.spec.params, self.spec.kind
        ju, names = self._units()
        t = self.table
        t.clear()
        if kind in COLUMNS:
            cols = COLUMNS[kind]
            n = len(np.atleast_1d(p["q0"]))
            t.setRowCount(n)
            t.setColumnCount(len(cols))
            headers = []
            for c, (key, title, what) in enumerate(cols):
                headers.append(title if isinstance(what, str) else
                               f"{title} [{units.joint_display(ju[0], what)[0]}]")
                vals = _per_joint(p[key], n)
                for r in range(n):
                    shown_u, f = self._cell_unit(what, ju[r] if r < len(ju) else "rad")
                    t.setItem(r, c, QTableWidgetItem(f"{vals[r] * f:.6g}"))
            t.setHorizontalHeaderLabels(headers)
            t.setVerticalHeaderLabels([_short(names[r]) if r < len(names) else f"joint {r + 1}"
                                       for r in range(n)])
            for r in range(min(n, len(names))):
                t.verticalHeaderItem(r).setToolTip(names[r])
        elif kind == "spline":
            times, wps = np.asarray(p["times"], float), np.asarray(p["waypoints"], float)
            t.setRowCount(len(times))
            t.setColumnCount(1 + wps.shape[1])
            t.setHorizontalHeaderLabels(["t [s]"] + [f"{_short(names[j]) if j < len(names) else j + 1} "
                                                     f"[{units.joint_display(ju[j] if j < len(ju) else 'rad')[0]}]"
                                                     for j in range(wps.shape[1])])
            for r in range(len(times)):
                t.setItem(r, 0, QTableWidgetItem(f"{times[r]:.6g}"))
                for j in range(wps.shape[1]):
                    f = units.joint_display(ju[j] if j < len(ju) else "rad")[1]
                    t.setItem(r, 1 + j, QTableWidgetItem(f"{wps[r, j] * f:.6g}"))
        else:
            tt = np.asarray(p.get("t", []), float)
            t.setRowCount(1)
            t.setColumnCount(1)
            t.setItem(0, 0, QTableWidgetItem(f"{len(tt)} samples, {tt[-1] - tt[0] if len(tt) else 0:.4g} s"))
            t.item(0, 0).setFlags(Qt.ItemFlag.ItemIsEnabled)
        t.resizeColumnsToContents()

    @staticmethod
    def _cell_si_unit(what, joint_unit) -> str:
        """The SI unit of a cell: `what` is a derivative of the joint's position (0, 1, 2) or
        a unit ("Hz", "rad")."""
        if isinstance(what, str):
            return what
        return joint_unit + ("", "/s", "/s^2")[what]

    @classmethod
    def _cell_unit(cls, what, joint_unit):
        return units.display(cls._cell_si_unit(what, joint_unit))

    def _draw_preview(self):
        for p in self.plots:
            p.clear()
        self.message.setVisible(False)
        if self.model is None:
            return
        try:
            self.spec.generate(self.model)
        except (MBMAPError, KeyError, TypeError, ValueError) as exc:
            self.message.setText(display_message(exc))   # e.g. where it leaves a limit
            self.message.setVisible(True)
        try:
            tr = bridge.generate_unchecked(self.spec)
        except (MBMAPError, KeyError, TypeError, ValueError):
            return
        tr = bridge.preview(tr, 400)
        ju, names = self._units()
        n = self.model.n_active
        lo, up = self.model.coord_lower[:n], self.model.coord_upper[:n]
        for d, (plot, arr) in enumerate(zip(self.plots, (tr.q, tr.qd, tr.qdd))):
            plot.setLabel("left", ("q", "qd", "qdd")[d], units=units.joint_display(ju[0], d)[0])
            for j in range(min(arr.shape[1], n)):
                f = units.joint_display(ju[j], d)[1]
                colour = CURVE_COLOURS[j % len(CURVE_COLOURS)]
                plot.plot(tr.t, arr[:, j] * f, pen=pg.mkPen(colour, width=1.5), name=names[j])
                if d == 0:
                    for lim in (lo[j], up[j]):
                        if np.isfinite(lim):
                            plot.addItem(pg.InfiniteLine(lim * f, angle=0, pen=pg.mkPen(colour, style=Qt.PenStyle.DashLine, width=0.8)))
            fit_time_axis(plot, tr.t)
            if d == 0:
                shown = tr.q[:, :n] * np.array([units.joint_display(u)[1] for u in ju[:n]])
                plot.setYRange(float(shown.min()), float(shown.max()), padding=0.25)

    # edits
    def _emit(self, params, text, key, kind=None, **sampling):
        try:
            spec = bridge.spec_with(self.spec, kind=kind or self.spec.kind, params=params, **sampling)
        except MBMAPError as exc:
            self.message.setText(str(exc))
            self.message.setVisible(True)
            return
        self.specEdited.emit(spec, text, key)

    def _kind_changed(self, _i):
        kind = self.kind.currentData()
        if kind == self.spec.kind:
            return
        if kind == "samples":
            self.import_csv()
            return
        n = self.model.n_active if self.model is not None else len(self.spec.params.get("q0", [0]))
        self.specEdited.emit(convert(self.spec, kind, n), f"Trajectory kind: {TITLES[kind]}", "")

    def _scalar(self, key, value):
        self._emit({**self.spec.params, key: float(value)}, f"Trajectory {key}", f"traj.{key}")

    def _sampling_changed(self):
        v = self.samples.value()
        if self.spec.kind == "samples":
            return
        if self.sampling.currentIndex() == 0:
            self._emit(self.spec.params, "Trajectory sampling", "traj.sampling", rate=float(v), n_samples=None)
        else:
            self._emit(self.spec.params, "Trajectory sampling", "traj.sampling", rate=None, n_samples=int(v))

    def _cell_changed(self, item):
        r, c = item.row(), item.column()
        ju, _ = self._units()
        kind = self.spec.kind
        if kind in COLUMNS:
            key, title, what = COLUMNS[kind][c]
            si_unit = self._cell_si_unit(what, ju[r] if r < len(ju) else "rad")
        elif kind == "spline":
            si_unit = "s" if c == 0 else (ju[c - 1] if c - 1 < len(ju) else "rad")
        else:
            return
        try:
            value = units.parse(item.text(), si_unit)
            if not math.isfinite(value):
                raise units.UnitError(f"'{item.text()}' is not a finite number")
        except units.UnitError as exc:
            self.message.setText(f"row {r + 1}, column {c + 1}: {exc}")
            self.message.setVisible(True)
            return
        p = {k: (np.array(v, dtype=float) if isinstance(v, (list, tuple, np.ndarray)) else v)
             for k, v in self.spec.params.items()}
        if kind in COLUMNS:
            vals = _per_joint(p[key], self.table.rowCount()).copy()
            vals[r] = value
            p[key] = vals
            text = f"Trajectory {key}, joint {r + 1}"
        else:
            if c == 0:
                p["times"][r] = value
            else:
                p["waypoints"][r, c - 1] = value
            text = f"Trajectory waypoint {r + 1}"
        self._emit({k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in p.items()},
                   text, f"traj.cell.{r}.{c}")

    def _add_waypoint(self):
        p = self.spec.params
        times, wps = list(p["times"]), [list(w) for w in p["waypoints"]]
        times.append(times[-1] + 1.0)
        wps.append(list(wps[-1]))
        self._emit({**p, "times": times, "waypoints": wps}, "Add waypoint", "")

    def _remove_waypoint(self):
        p = self.spec.params
        r = self.table.currentRow()
        if len(p["times"]) <= 2 or r < 0:
            return
        times = [x for k, x in enumerate(p["times"]) if k != r]
        wps = [w for k, w in enumerate(p["waypoints"]) if k != r]
        self._emit({**p, "times": times, "waypoints": wps}, "Remove waypoint", "")

    def import_csv(self, path: str | None = None) -> None:
        if not path:
            path, _ = QFileDialog.getOpenFileName(self, "Import trajectory samples", "",
                                                  "CSV files (*.csv *.txt)")
        if not path:
            self.set_state(self.spec, self.model)
            return
        try:
            names = list(self.model.active_names) if self.model is not None else None
            spec = bridge.import_csv(path, names)
        except MBMAPError as exc:
            QMessageBox.warning(self, "Import CSV", str(exc))
            self.set_state(self.spec, self.model)
            return
        self.specEdited.emit(spec, "Import trajectory CSV", "")
