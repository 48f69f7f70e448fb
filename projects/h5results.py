"""Result arrays in HDF5: one group per result, one plain dataset per array.

Every dataset is float64, shaped (N, ...) with samples first, chunked along the samples,
gzip-compressed with the shuffle filter and a Fletcher-32 checksum (so damaged bytes are
detected on reading). Attributes: `unit`, `description`, `dims` (the name of every axis) and the
labels of the other axes: `columns` (axis 1), `components` (axis 2), `subcomponents` (axis 3);
per-joint arrays also carry `column_units`. The group's attributes hold the fingerprint, the
MBMAP version and the labels needed to rebuild an `engine.evaluate.Result`.
"""
from __future__ import annotations

import datetime as _dt

import h5py
import numpy as np

from mbmap.engine.errors import MBMAPError, ProjectFileError
from mbmap.engine.evaluate import RESULT_FIELDS, Result, joint_units, labels, result_shapes
from mbmap.engine.model import PRISMATIC, Model

from mbmap.engine.sizing import SizingAccumulator

from . import h5scales, h5sizing
from .h5guard import check_finite
from .memory import check_memory
from .project import ResultInfo
from .version import MBMAP_VERSION

COMPRESSION = {"compression": "gzip", "compression_opts": 1, "shuffle": True, "fletcher32": True}
CHUNK_BYTES = 256 * 1024        # target size of one HDF5 chunk
MAX_CHUNK_ROWS = 2048           # = engine DEFAULT_CHUNK: every write covers whole chunks
XYZ = ["x", "y", "z"]
JACOBIAN_ROWS = ["vx", "vy", "vz", "wx", "wy", "wz"]
_STR = h5py.string_dtype("utf-8")
_INFO_ATTRS = ("fingerprint", "mbmap_version", "n_samples", "created", "fields", "seconds",
               "complete", "joint_units")
_LABEL_KEYS = ("active", "passive", "bodies", "modules", "cuts")


def _strings(items) -> np.ndarray:
    return np.array(list(items), dtype=_STR)


def _passive_units(model: Model) -> list:
    return ["m" if model.kind[b] == PRISMATIC else "rad" for b in model.coord_body[model.n_active:]]


def _axes(name: str, lab: dict) -> tuple:
    """(dims, labels of axes 1.., which units list applies) of one result array."""
    if name in ("q", "qd", "qdd", "effort", "effort_rigid", "effort_motor", "power"):
        return ("sample", "active joint"), [lab["active"]], "active"
    if name in ("q_passive", "qd_passive", "qdd_passive"):
        return ("sample", "passive joint"), [lab["passive"]], "passive"
    if name == "pin_force":
        return ("sample", "cut", "component"), [lab["cuts"], ["x", "z"]], None
    if name == "pin_moment":
        return ("sample", "cut", "component"), [lab["cuts"], ["x", "y"]], None
    if name in ("interface_force", "interface_moment"):
        return ("sample", "module", "component"), [lab["modules"], XYZ], None
    if name in ("joint_force", "joint_moment", "body_position"):
        return ("sample", "body", "component"), [lab["bodies"], XYZ], None
    if name == "tool_position":
        return ("sample", "component"), [XYZ], None
    if name == "tool_rotation":
        return ("sample", "row", "column"), [XYZ, XYZ], None
    if name == "body_rotation":
        return ("sample", "body", "row", "column"), [lab["bodies"], XYZ, XYZ], None
    if name == "jacobian":
        return ("sample", "row", "active joint"), [JACOBIAN_ROWS, lab["active"]], None
    return ("sample",), [], None


def _column_units(unit: str, units: list) -> list:
    base = {"joint": "", "joint/s": "/s", "joint/s^2": "/s^2"}
    if unit in base:
        return [u + base[unit] for u in units]
    if unit in ("joint effort", "motor effort"):
        return ["N" if u == "m" else "N m" for u in units]
    return [unit] * len(units)


def layout(model: Model, *, jacobian=False) -> dict:
    """name -> (per-sample shape, dataset attributes), for every result array of `model`."""
    return layout_from(result_shapes(model, jacobian=jacobian), labels(model), joint_units(model),
                       _passive_units(model))


def layout_from(shapes: dict, lab: dict, active_units: list, passive_units: list) -> dict:
    """name -> (per-sample shape, dataset attributes) from the per-sample `shapes`, the
    labels (engine.evaluate.labels) and the units ('rad'/'m') of active and passive joints."""
    units = {"active": list(active_units), "passive": list(passive_units)}
    out = {}
    for name, shape in shapes.items():
        unit, description = RESULT_FIELDS[name]
        dims, axis_labels, which = _axes(name, lab)
        if name == "pin_force" and shape[-1] == 3:      # a model with point (ball) cuts
            axis_labels = [lab["cuts"], XYZ]
        attrs = {"unit": unit, "description": description, "dims": _strings(dims)}
        for key, labs in zip(("columns", "components", "subcomponents"), axis_labels):
            attrs[key] = _strings(labs)
        if which:
            cu = _column_units(unit, units[which])
            attrs["column_units"] = _strings(cu)
            attrs["unit"] = cu[0] if len(set(cu)) == 1 else "per column, see column_units"
        out[name] = (tuple(shape), attrs)
    return out


def result_layout(result: Result) -> dict:
    """layout_from() for an in-memory engine Result (passive joints taken as revolute, as in
    every built-in module)."""
    shapes = {k: tuple(np.shape(a)[1:]) for k, a in result.arrays.items()}
    lab = {k: list(result.labels.get(k, [])) for k in _LABEL_KEYS}
    return layout_from(shapes, lab, result.joint_units, ["rad"] * len(lab["passive"]))


def _chunk_rows(n: int, shape: tuple) -> int:
    row = 8 * int(np.prod(shape, dtype=np.int64))
    rows = 1 << max(0, int(np.floor(np.log2(max(CHUNK_BYTES // max(row, 1), 1)))))
    return max(1, min(rows, MAX_CHUNK_ROWS, n))


class NonFiniteResult(MBMAPError):
    """An evaluation produced NaN or infinity: the message names the quantity, the module or
    joint and the sample time. Such results are never stored."""


def check_result_chunk(layout: dict, arrays: dict, sl: slice) -> None:
    """Refuse a chunk (samples `sl`) of result `arrays` holding NaN or infinity, naming the
    quantity, the module (body, joint or cut) and the sample time (NonFiniteResult). One
    check for every place results are made: the project file's writer and the window."""
    for field in layout:
        a = np.asarray(arrays[field], dtype=np.float64)
        if not np.isfinite(a).all():
            raise NonFiniteResult(_non_finite(layout, field, a, arrays.get("time"), sl.start))


def _non_finite(layout, field, a, time, start) -> str:
    """Where the first NaN/infinity of `a` (a chunk of array `field` from sample `start`)
    is: the quantity, the module (body, joint or cut) of axis 1, the sample time."""
    idx = np.argwhere(~np.isfinite(a))[0]
    labels = layout[field][1].get("columns")
    at = f" of {labels[idx[1]]}" if labels is not None and len(idx) > 1 and idx[1] < len(labels) else ""
    t = f"t = {float(time[idx[0]]):.6g} s" if time is not None and np.isfinite(time[idx[0]]) \
        else f"sample {start + int(idx[0])}"
    return (f"the evaluation gave {a[tuple(idx)]} for {field}{at} at {t} "
            f"({RESULT_FIELDS[field][1]}): the input overflows the computation there")


class ResultWriter:
    """Creates the datasets of one result in `parent` (the /results group) and fills them
    slice by slice; `finish()` marks the result complete. Shapes are checked on every write.

    layout: from `layout()`/`layout_from()`; lab: engine.evaluate.labels; active_units and
    passive_units: 'rad' or 'm' per joint."""

    def __init__(self, parent: h5py.Group, name: str, n_samples: int, *, fingerprint: str,
                 layout: dict, lab: dict, active_units, passive_units):
        if name in parent:
            del parent[name]
        self.group = g = parent.create_group(name)
        self.n = int(n_samples)
        self.layout = layout
        g.attrs.update({"fingerprint": fingerprint, "mbmap_version": MBMAP_VERSION,
                        "trajectory": name, "n_samples": self.n, "complete": 0, "seconds": 0.0,
                        "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
                        "fields": _strings(layout), "joint_units": _strings(active_units),
                        "passive_units": _strings(passive_units)})
        for key in _LABEL_KEYS:
            g.attrs[f"labels_{key}"] = _strings(lab.get(key, []))
        self.datasets = {}
        for field, (shape, attrs) in layout.items():
            full = (self.n, *shape)
            opts = {"chunks": (_chunk_rows(self.n, shape), *shape), **COMPRESSION} if all(full) else {}
            d = g.create_dataset(field, shape=full, dtype="f8", **opts)
            d.attrs.update(attrs)
            self.datasets[field] = d
        self.sizing = SizingAccumulator()

    @classmethod
    def for_model(cls, parent, name, model: Model, n_samples, *, fingerprint, jacobian=False,
                  fields=None):
        """A writer of `model`'s result arrays (only `fields`, when given: a result stored by
        an older MBMAP keeps its own set of arrays)."""
        lay = layout(model, jacobian=jacobian)
        if fields is not None:
            lay = {k: v for k, v in lay.items() if k in fields}
        return cls(parent, name, n_samples, fingerprint=fingerprint, layout=lay, lab=labels(model),
                   active_units=joint_units(model), passive_units=_passive_units(model))

    def write(self, sl: slice, arrays: dict) -> None:
        """Write samples `sl` of every array; arrays: name -> (stop - start, *shape)."""
        missing = set(self.datasets) - set(arrays)
        if missing:
            raise RuntimeError(f"result chunk lacks {sorted(missing)}")
        for field, d in self.datasets.items():
            a = np.asarray(arrays[field], dtype=np.float64)
            if a.shape != (sl.stop - sl.start, *d.shape[1:]):
                raise RuntimeError(f"result '{field}': chunk shape {a.shape}, expected "
                                   f"{(sl.stop - sl.start, *d.shape[1:])}")
            if not np.isfinite(a).all():
                raise NonFiniteResult(_non_finite(self.layout, field, a, arrays.get("time"),
                                                  sl.start) + "; nothing was stored")
            if a.size:
                d[sl] = a
        h5sizing.gather(self.sizing, arrays)

    def finish(self, seconds: float = 0.0, note: str = "") -> ResultInfo:
        """Mark the result complete; `note` (e.g. why a simulation stopped) is kept as the
        group's "note" attribute."""
        h5sizing.write(self.group, self.sizing)
        if note:
            self.group.attrs["note"] = note
        h5scales.attach(self.group, self.datasets)
        self.group.attrs["seconds"] = float(seconds)
        self.group.attrs["complete"] = 1
        return ResultInfo(self.group.name.rsplit("/", 1)[-1], self.group.attrs["fingerprint"],
                          MBMAP_VERSION, self.n, self.group.attrs["created"], tuple(self.layout),
                          float(seconds))


def write_result(parent: h5py.Group, name: str, result: Result, model: Model | None = None, *,
                 fingerprint: str, seconds: float = 0.0) -> ResultInfo:
    """Write an in-memory engine Result (all its arrays) as result `name`; labels and units
    from `model` when given, else from the Result itself."""
    if model is not None:
        w = ResultWriter.for_model(parent, name, model, result.n_samples, fingerprint=fingerprint,
                                   jacobian="jacobian" in result.arrays, fields=set(result.arrays))
    else:
        lab = {k: list(result.labels.get(k, [])) for k in _LABEL_KEYS}
        w = ResultWriter(parent, name, result.n_samples, fingerprint=fingerprint,
                         layout=result_layout(result), lab=lab, active_units=result.joint_units,
                         passive_units=["rad"] * len(lab["passive"]))
    w.write(slice(0, result.n_samples), result.arrays)
    return w.finish(seconds)


def _attr(group, key, where):
    if key not in group.attrs:
        raise ProjectFileError(f"{where}: missing attribute '{key}' (damaged or not written by MBMAP)")
    return group.attrs[key]


def _texts(value) -> list:
    return [v.decode() if isinstance(v, bytes) else str(v) for v in np.atleast_1d(value)]


def read_info(group: h5py.Group, where: str) -> ResultInfo:
    """The ResultInfo of result group `group`; `where` ("file.h5:/results/x") for messages."""
    vals = {k: _attr(group, k, where) for k in _INFO_ATTRS}
    if int(vals["complete"]) != 1:
        raise ProjectFileError(f"{where}: the result is incomplete (its run did not finish)")
    fields = _texts(vals["fields"])
    unknown = [f for f in fields if f not in RESULT_FIELDS]
    if unknown:
        raise ProjectFileError(f"{where}: unknown result array '{unknown[0]}'")
    return ResultInfo(group.name.rsplit("/", 1)[-1], str(vals["fingerprint"]),
                      str(vals["mbmap_version"]), int(vals["n_samples"]), str(vals["created"]),
                      tuple(fields), float(vals["seconds"]))


def read_group(group: h5py.Group, where: str, fields=None) -> Result:
    """An engine Result from a result group: the named `fields` (default all stored)."""
    info = read_info(group, where)
    wanted = list(info.fields) if fields is None else list(fields)
    arrays = {}
    for field in wanted:
        if field not in info.fields:
            raise ProjectFileError(f"{where}: no result array '{field}' (stored: {', '.join(info.fields)})")
        if field not in group or not isinstance(group[field], h5py.Dataset):
            raise ProjectFileError(f"{where}/{field}: dataset missing (damaged file)")
        d = group[field]
        if d.shape[:1] != (info.n_samples,):
            raise ProjectFileError(f"{where}/{field}: {d.shape[0] if d.shape else 0} samples, "
                                   f"expected {info.n_samples} (damaged file)")
        check_memory(d.size * 8.0, f"{where}/{field} ({d.shape})", ProjectFileError)
        try:
            arrays[field] = d[()]
        except (OSError, ValueError) as exc:
            raise ProjectFileError(f"{where}/{field}: cannot read the data, the file is damaged "
                                   f"({str(exc).split('(')[0].strip()})") from None
        check_finite(arrays[field], f"{where}/{field}", arrays.get("time"))
    labs = {key: _texts(_attr(group, f"labels_{key}", where)) for key in _LABEL_KEYS}
    return Result(arrays, _texts(_attr(group, "joint_units", where)), labs)
