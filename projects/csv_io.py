"""CSV: import of sampled joint motion q(t), export of results.

Import (`import_trajectory_csv`): comma-separated, lines starting with '#' and blank lines
ignored, one header line, then one line per sample. Header: `time` (or `t`) first, then one
position column per active joint, named `NAME` or `q:NAME`; optionally one velocity column
`qd:NAME` and one acceleration column `qdd:NAME` per joint (all or none of each). A name may
end in a unit in brackets, which must be SI (`time [s]`, `q:j1 [rad]` or `[m]`, `[rad/s]`,
`[m/s^2]`, ...). When the robot's active joint names are given and the position names are
those names, columns are matched by name; otherwise they are taken in order. Missing qd, qdd
come from differentiation (engine.trajectory.from_samples). The base's sampled motion may come
along, in the world frame at the base placement, each as three columns `FIELD:x`, `FIELD:y`,
`FIELD:z` (all three or none): `base_omega [rad/s]`, `base_omega_dot [rad/s^2]`,
`base_accel [m/s^2]`, `base_velocity [m/s]`, and `base_orientation [rad]` (X-Y-Z Euler angles
of the platform the base stands on, in the world, so that gravity stays fixed in the world
while the base turns) (trajectory_spec's "samples" parameters).

Export (`write_result_csv`, `export_result_csv`): `time [s]` then every stored array
flattened, one column per element, named `field:label.label [unit]`, e.g.
`effort:2_seven_bar/A [N m]`, `body_position:3_wrist/flange.z [m]`; numbers in Python's
shortest round-trip form. Written in blocks of rows (bounded memory) and atomically.
"""
from __future__ import annotations

import os
import re

import h5py
import numpy as np

from mbmap.engine.errors import MBMAPError, ProjectFileError
from mbmap.engine.evaluate import Result
from mbmap.engine.trajectory import from_samples

from .atomic import atomic_path
from .h5file import check_format, open_file
from .h5guard import check_finite
from .h5results import read_info, result_layout
from .trajectory_spec import BASE_FIELDS, TrajectorySpec

_UNITS = {"t": {"s"}, "q": {"rad", "m"}, "qd": {"rad/s", "m/s"},
          "qdd": {"rad/s^2", "m/s^2", "rad/s2", "m/s2", "rad/s²", "m/s²"},
          "base_omega": {"rad/s"}, "base_omega_dot": {"rad/s^2", "rad/s2", "rad/s²"},
          "base_accel": {"m/s^2", "m/s2", "m/s²"}, "base_velocity": {"m/s"},
          "base_orientation": {"rad"}}
_UNIT = re.compile(r"^(.*?)\s*\[([^\]]*)\]\s*$")
BLOCK_ROWS = 4096


# ---------------------------------------------------------------- import
def _read_lines(path):
    try:
        with open(path, encoding="utf-8-sig", newline="") as fh:
            text = fh.read()
    except FileNotFoundError:
        raise ProjectFileError(f"{path}: no such file") from None
    except UnicodeDecodeError as exc:
        raise ProjectFileError(f"{path}: not UTF-8 text (byte {exc.start}): not a CSV file") from None
    except OSError as exc:
        raise ProjectFileError(f"{path}: cannot read: {exc.strerror or exc}") from None
    lines = text.splitlines()
    keep = [i for i, s in enumerate(lines) if s.strip() and not s.lstrip().startswith("#")]
    if not keep:
        raise ProjectFileError(f"{path}: no header line (expected 'time,<joint>,...')")
    return lines, keep


def _column(path, name):
    """(kind 't'|'q'|'qd'|'qdd', joint name) of a header field, the unit checked."""
    m = _UNIT.match(name)
    base, unit = (m.group(1).strip(), m.group(2).strip()) if m else (name.strip(), None)
    if base.lower() in ("time", "t"):
        kind, joint = "t", ""
    elif base.split(":", 1)[0] in BASE_FIELDS:
        kind, joint = base.split(":", 1)
        if joint not in ("x", "y", "z"):
            raise ProjectFileError(f"{path}: header column {name!r}: expected {kind}:x, "
                                   f"{kind}:y or {kind}:z")
    elif base.startswith(("qd:", "qdd:", "q:")):
        kind, joint = base.split(":", 1)
        joint = joint.strip()
    else:
        kind, joint = "q", base
    if kind != "t" and not joint:
        raise ProjectFileError(f"{path}: header column {name!r} has no joint name")
    if unit is not None and unit not in _UNITS[kind]:
        raise ProjectFileError(f"{path}: header column {name!r}: unit '{unit}' is not SI "
                               f"(expected {' or '.join(sorted(_UNITS[kind]))}); convert the values")
    return kind, joint


def _parse(path, lines, keep, ncol):
    """(N, ncol) floats from the data lines; errors name the line and the column."""
    data_lines = [lines[i] for i in keep[1:]]
    if not data_lines:
        raise ProjectFileError(f"{path}: no data lines after the header")
    try:
        data = np.loadtxt(data_lines, delimiter=",", dtype=np.float64, ndmin=2)
        if data.shape[1] == ncol:
            return data
    except ValueError:
        pass                                 # every line as long as the header, or the line at fault
    header = [h.strip() for h in lines[keep[0]].split(",")]
    for i in keep[1:]:                       # error path only: find the first bad line
        cells = lines[i].split(",")
        if len(cells) != ncol:
            raise ProjectFileError(f"{path}, line {i + 1}: {len(cells)} values, expected {ncol} "
                                   f"(one per header column)")
        for c, cell in enumerate(cells):
            try:
                float(cell)
            except ValueError:
                raise ProjectFileError(f"{path}, line {i + 1}, column {c + 1} ({header[c]!r}): "
                                       f"{cell.strip()!r} is not a number") from None
    raise ProjectFileError(f"{path}: cannot read the numbers")


def read_samples(path, joint_names=None) -> dict:
    """{'t': (N,), 'q': (N, n), 'qd'?: (N, n), 'qdd'?: (N, n), 'names': [n]} from a CSV file;
    joint_names: the robot's active joint names (n is then checked, columns matched by name)."""
    path = os.fspath(path)
    lines, keep = _read_lines(path)
    header = [h.strip() for h in lines[keep[0]].split(",")]
    cols = [_column(path, h) for h in header]
    if cols[0][0] != "t" or any(k == "t" for k, _ in cols[1:]):
        raise ProjectFileError(f"{path}, line {keep[0] + 1}: the first header column must be "
                               f"'time' and only the first, got {header[0]!r}")
    groups = {k: [(j, c) for c, (kk, j) in enumerate(cols) if kk == k] for k in ("q", "qd", "qdd")}
    names = [j for j, _ in groups["q"]]
    if not names or len(set(names)) != len(names):
        raise ProjectFileError(f"{path}: the header needs one position column per joint, each "
                               f"name once; got {names}")
    order = list(range(len(names)))
    if joint_names is not None:
        joint_names = list(joint_names)
        if len(names) != len(joint_names):
            raise ProjectFileError(f"{path}: {len(names)} position column(s) but the robot has "
                                   f"{len(joint_names)} active joint(s) ({', '.join(joint_names)})")
        if set(names) == set(joint_names):
            order = [names.index(j) for j in joint_names]
        elif set(names) & set(joint_names):
            raise ProjectFileError(f"{path}: position columns {names} name some but not all of the "
                                   f"robot's active joints {joint_names}")
    names = [names[i] for i in order]
    data = _parse(path, lines, keep, len(header))
    bad = ~np.isfinite(data)
    if bad.any():
        r, c = np.argwhere(bad)[0]
        raise ProjectFileError(f"{path}, line {keep[1 + r] + 1}, column {c + 1} ({header[c]!r}): "
                               f"value {data[r, c]} is not finite")
    out = {"t": data[:, 0], "names": names}
    for k in ("q", "qd", "qdd"):
        g = dict(groups[k])
        if not g:
            continue
        if set(g) != set(names):
            raise ProjectFileError(f"{path}: {k} columns {sorted(g)} must match the position "
                                   f"columns {names} one to one")
        out[k] = data[:, [g[j] for j in names]]
    for k in BASE_FIELDS:
        g = {axis: c for c, (kk, axis) in enumerate(cols) if kk == k}
        if not g:
            continue
        if sorted(g) != ["x", "y", "z"]:
            raise ProjectFileError(f"{path}: {k} needs the three columns {k}:x, {k}:y, {k}:z, "
                                   f"got {sorted(g)}")
        out[k] = data[:, [g[a] for a in "xyz"]]
    t = out["t"]
    back = np.nonzero(np.diff(t) <= 0)[0]
    if back.size:
        i = int(back[0]) + 1
        raise ProjectFileError(f"{path}, line {keep[1 + i] + 1}: time {t[i]:.6g} s is not after the "
                               f"previous sample's {t[i - 1]:.6g} s (times must increase)")
    return out


def import_trajectory_csv(path, joint_names=None) -> TrajectorySpec:
    """A "samples" TrajectorySpec from a CSV file (see the module docstring)."""
    s = read_samples(path, joint_names)
    motion = {k: s[k] for k in ("t", "q", "qd", "qdd") if k in s}
    try:
        from_samples(**motion)              # differentiability (N >= 3) and finiteness
        return TrajectorySpec("samples", {**motion, **{k: s[k] for k in BASE_FIELDS if k in s}})
    except MBMAPError as exc:
        raise ProjectFileError(f"{os.fspath(path)}: {exc}") from None


def read_samples_csv(path):
    """(t (N,), q (N, n)) of a CSV file of sampled positions."""
    s = read_samples(path)
    return s["t"], s["q"]


# ---------------------------------------------------------------- export
def _text(v):
    return [x.decode() if isinstance(x, bytes) else str(x) for x in np.atleast_1d(v)]


def _headers(field, shape, attrs) -> list:
    """One header per element of a per-sample `shape`, in C order, each with its unit
    (`[-]` for a dimensionless quantity)."""
    labs = [_text(attrs[k]) for k in ("columns", "components", "subcomponents") if k in attrs]
    labs = labs[:len(shape)]
    if len(labs) < len(shape):
        labs += [[str(i) for i in range(n)] for n in shape[len(labs):]]
    idx = np.indices(shape).reshape(len(shape), -1).T if shape else np.zeros((1, 0), int)
    col_units = _text(attrs["column_units"]) if "column_units" in attrs else None
    unit = str(attrs.get("unit", ""))
    out = []
    for ix in idx:
        name = field + (":" + ".".join(labs[a][i] for a, i in enumerate(ix)) if len(ix) else "")
        u = col_units[ix[0]] if col_units is not None else unit
        out.append(f"{name} [{u or '-'}]")          # [-]: dimensionless
    return out


def _quote(h: str) -> str:
    return '"' + h.replace('"', '""') + '"' if any(c in h for c in ',"\n') else h


def _block(sources, fields, start, stop, where) -> np.ndarray:
    parts = []
    for f in fields:
        try:
            a = np.asarray(sources[f][start:stop], dtype=float)
        except (OSError, ValueError) as exc:
            raise ProjectFileError(f"{where}/{f}: cannot read samples {start}-{stop - 1}, the file "
                                   f"is damaged ({str(exc).split('(')[0].strip()})") from None
        check_finite(a, f"{where}/{f}", offset=start)
        parts.append(a.reshape(stop - start, -1))
    return np.concatenate(parts, axis=1) + 0.0


def _write_csv(out, sources: dict, layout: dict, n: int, where: str = "the result") -> list:
    """Write the arrays `sources` (field -> sliceable (n, ...)) as CSV to `out`, atomically."""
    fields = ["time"] + [f for f in layout if f != "time" and f in sources]
    headers = []
    for f in fields:
        shape, attrs = layout[f]
        headers += _headers(f, shape, attrs)
    with atomic_path(out, "CSV file") as tmp:
        with open(tmp, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(",".join(_quote(h) for h in headers) + "\n")
            row_fmt = ",".join(["%r"] * len(headers)) + "\n"
            for start in range(0, n, BLOCK_ROWS):
                stop = min(n, start + BLOCK_ROWS)
                block = _block(sources, fields, start, stop, where)
                fh.write((row_fmt * (stop - start)) % tuple(block.ravel().tolist()))
    return headers


def write_result_csv(result: Result, out, fields=None) -> list:
    """An in-memory engine Result as CSV; returns the column headers."""
    layout = result_layout(result)
    fields = list(result.arrays) if fields is None else ["time", *fields]
    _check_fields(fields, layout, "the result")
    return _write_csv(out, {f: result.arrays[f] for f in fields}, layout, result.n_samples)


def _check_fields(fields, available, where):
    bad = [f for f in fields if f not in available]
    if bad:
        raise ProjectFileError(f"{where} has no array {bad[0]!r} (has: {', '.join(available)})")


def export_result_csv(project_path, name, out, fields=None) -> list:
    """Result `name` of a project file as CSV, read block by block; returns the headers."""
    project_path = os.fspath(project_path)
    with open_file(project_path) as f:
        check_format(f, project_path)
        res = f.get("results")
        if not isinstance(res, h5py.Group) or name not in res:
            have = ", ".join(repr(n) for n in res) if isinstance(res, h5py.Group) else ""
            raise ProjectFileError(f"{project_path}: no result named {name!r} (results: {have or 'none'})")
        g = res[name]
        info = read_info(g, f"{project_path}:/results/{name}")
        fields = list(info.fields) if fields is None else ["time", *fields]
        _check_fields(fields, info.fields, f"{project_path}:/results/{name}")
        layout = {k: (g[k].shape[1:], dict(g[k].attrs)) for k in fields}
        return _write_csv(out, {k: g[k] for k in fields}, layout, info.n_samples,
                          f"{project_path}:/results/{name}")
