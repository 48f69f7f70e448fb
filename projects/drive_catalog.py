"""Motor and gearbox catalogues (CSV or JSON; docs/actuator-selection.md gives the format).

CSV: one header line naming every column with its unit in brackets, e.g. `rated_torque [N m]`,
then one row per item; lines starting with '#' are comments. JSON: an object with `units`
(column -> unit, the header) and `motors` or `gearboxes` (a list of objects, column -> value).
Values are converted to SI (engine.drives). Every refused value names the file, the row (CSV:
its line number; JSON: its position in the list, from 1) and the column.
"""
from __future__ import annotations

import csv
import json
import math
import os
import re

from mbmap.engine.drives import Gearbox, Motor
from mbmap.engine.errors import MBMAPError

EXAMPLES = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                        "resources", "catalogues")
EXAMPLE_MOTORS = os.path.join(EXAMPLES, "motors_illustrative.csv")
EXAMPLE_GEARBOXES = os.path.join(EXAMPLES, "gearboxes_illustrative.csv")

# quantity -> unit -> factor to SI
UNITS = {
    "torque": {"N m": 1.0, "mN m": 1e-3},
    "speed": {"rad/s": 1.0, "rpm": 2.0 * math.pi / 60.0},
    "inertia": {"kg m^2": 1.0, "kg cm^2": 1e-4, "g cm^2": 1e-7},
    "torque_constant": {"N m/A": 1.0, "mN m/A": 1e-3},
    "resistance": {"ohm": 1.0},
    "mass": {"kg": 1.0, "g": 1e-3},
    "ratio": {"": 1.0, "-": 1.0},
    "fraction": {"": 1.0, "-": 1.0, "%": 0.01},
    "angle": {"rad": 1.0, "deg": math.pi / 180.0, "arcmin": math.pi / 10800.0},
    "price": None,                  # any currency (the unit is kept as written)
}

# column -> (quantity, required, check of the SI value: (test, what it must be))
_POSITIVE = (lambda v: v > 0, "a number > 0")
_NON_NEGATIVE = (lambda v: v >= 0, "a number >= 0")
MOTOR_COLUMNS = {
    "rated_torque": ("torque", True, _POSITIVE),
    "peak_torque": ("torque", True, _POSITIVE),
    "no_load_speed": ("speed", True, _POSITIVE),
    "max_speed": ("speed", True, _POSITIVE),
    "rotor_inertia": ("inertia", True, _NON_NEGATIVE),
    "torque_constant": ("torque_constant", True, _POSITIVE),
    "resistance": ("resistance", True, _POSITIVE),
    "mass": ("mass", True, _NON_NEGATIVE),
    "price": ("price", False, _NON_NEGATIVE),
}
GEARBOX_COLUMNS = {
    "ratio": ("ratio", True, _POSITIVE),
    "efficiency": ("fraction", True, (lambda v: 0 < v <= 1, "in (0, 1] (or (0, 100] %)")),
    "rated_torque": ("torque", True, _POSITIVE),
    "peak_torque": ("torque", True, _POSITIVE),
    "max_input_speed": ("speed", True, _POSITIVE),
    "input_inertia": ("inertia", True, _NON_NEGATIVE),
    "mass": ("mass", True, _NON_NEGATIVE),
    "price": ("price", False, _NON_NEGATIVE),
    "backlash": ("angle", False, _NON_NEGATIVE),
}
KINDS = {"motors": (MOTOR_COLUMNS, Motor), "gearboxes": (GEARBOX_COLUMNS, Gearbox)}
_HEADER = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*(?:\[([^\]]*)\])?\s*$")


class CatalogError(MBMAPError):
    """A catalogue that cannot be read, naming the file, row and column."""


def _header_text(col, unit):
    return f"{col} [{unit}]" if unit else col


def _parse_header(path, kind, names) -> list:
    """(column, unit, factor) per header cell, checked against the kind's columns."""
    columns = KINDS[kind][0]
    out, seen = [], set()
    for k, cell in enumerate(names, start=1):
        m = _HEADER.match(cell or "")
        if not m:
            raise CatalogError(f"{path}: header, column {k}: {cell!r} is not 'name [unit]'")
        col, unit = m.group(1), (m.group(2) or "").strip()
        if col in seen:
            raise CatalogError(f"{path}: header, column {k}: '{col}' appears twice")
        seen.add(col)
        if col == "name":
            out.append((col, unit, None))
            continue
        if col not in columns:
            raise CatalogError(f"{path}: header, column {k}: unknown column '{col}' for {kind} "
                               f"(known: name, {', '.join(columns)})")
        units = UNITS[columns[col][0]]
        if units is not None and unit not in units:
            choices = ", ".join(f"[{u}]" if u else "no unit" for u in units)
            raise CatalogError(f"{path}: header, column '{col}': unit {'[' + unit + ']' if unit else 'missing'}; "
                               f"use {choices}")
        out.append((col, unit, 1.0 if units is None else units[unit]))
    missing = [c for c, (_, required, _) in columns.items() if required and c not in seen]
    if "name" not in seen:
        missing.insert(0, "name")
    if missing:
        raise CatalogError(f"{path}: header: missing column(s) {', '.join(missing)} for {kind}")
    return out


def _number(path, row, col, unit, value) -> float:
    where = f"{path}: row {row}, column '{_header_text(col, unit)}'"
    if isinstance(value, bool):
        raise CatalogError(f"{where}: expected a number, got {value!r}")
    if isinstance(value, (int, float)):
        v = float(value)
    else:
        text = str(value).strip()
        try:
            v = float(text)
        except ValueError:
            raise CatalogError(f"{where}: not a number: {text!r}") from None
    if not math.isfinite(v):
        raise CatalogError(f"{where}: not a finite number: {value!r}")
    return v


def _item(path, kind, header, row, cells: dict, names: set):
    columns, cls = KINDS[kind]
    name = str(cells.get("name") or "").strip()
    if not name:
        raise CatalogError(f"{path}: row {row}, column 'name': empty")
    if name in names:
        raise CatalogError(f"{path}: row {row}, column 'name': {name!r} appears twice")
    names.add(name)
    values = {}
    for col, unit, factor in header:
        if col == "name":
            continue
        raw = cells.get(col)
        if raw is None or (isinstance(raw, str) and not raw.strip()):
            if columns[col][1]:
                raise CatalogError(f"{path}: row {row}, column '{_header_text(col, unit)}': empty")
            continue
        v = _number(path, row, col, unit, raw) * factor
        test, must = columns[col][2]
        if not test(v):
            raise CatalogError(f"{path}: row {row}, column '{_header_text(col, unit)}': must be "
                               f"{must}, got {raw}")
        values[col] = v
    if values["peak_torque"] < values["rated_torque"]:
        raise CatalogError(f"{path}: row {row}, column 'peak_torque': below the rated torque "
                           f"({values['peak_torque']:.6g} < {values['rated_torque']:.6g} N m)")
    return cls(name=name, **values)


def _read_csv(path, kind, text):
    lines = [(n, line) for n, line in enumerate(text.splitlines(), start=1)
             if line.strip() and not line.lstrip().startswith("#")]
    if not lines:
        raise CatalogError(f"{path}: empty (no header line)")
    rows = list(csv.reader([line for _, line in lines], skipinitialspace=True))
    header = _parse_header(path, kind, [c.strip() for c in rows[0]])
    items, names = [], set()
    for (line_no, _), cells in zip(lines[1:], rows[1:]):
        if len(cells) != len(header):
            raise CatalogError(f"{path}: row {line_no}: {len(cells)} cells, the header has "
                               f"{len(header)}")
        items.append(_item(path, kind, header, line_no,
                           {col: cell for (col, _, _), cell in zip(header, cells)}, names))
    return items


def _read_json(path, kind, text):
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise CatalogError(f"{path}: not valid JSON (line {exc.lineno}, column {exc.colno}: "
                           f"{exc.msg})") from None
    if not isinstance(doc, dict) or not isinstance(doc.get(kind), list):
        raise CatalogError(f"{path}: expected an object with a '{kind}' list and 'units'")
    units = doc.get("units", {})
    if not isinstance(units, dict):
        raise CatalogError(f"{path}: 'units' must be an object (column -> unit)")
    entries = doc[kind]
    for row, entry in enumerate(entries, start=1):
        if not isinstance(entry, dict):
            raise CatalogError(f"{path}: row {row}: expected an object, got {type(entry).__name__}")
    present = ["name"] + sorted({k for e in entries for k in e} - {"name"})
    header = _parse_header(path, kind, [_header_text(c, str(units.get(c, ""))) for c in present])
    items, names = [], set()
    for row, entry in enumerate(entries, start=1):
        items.append(_item(path, kind, header, row, entry, names))
    return items


def read_catalog(path, kind: str) -> list:
    """The Motor or Gearbox items (kind "motors" / "gearboxes") of the catalogue file `path`
    (.csv or .json); CatalogError naming the file, row and column of what is wrong."""
    if kind not in KINDS:
        raise CatalogError(f"catalogue kind {kind!r}: use motors or gearboxes")
    path = os.fspath(path)
    ext = os.path.splitext(path)[1].lower()
    if ext not in (".csv", ".json"):
        raise CatalogError(f"{path}: a catalogue is a .csv or .json file")
    try:
        with open(path, encoding="utf-8-sig") as fh:
            text = fh.read()
    except UnicodeDecodeError:
        raise CatalogError(f"{path}: not UTF-8 text") from None
    except OSError as exc:
        raise CatalogError(f"{path}: cannot read the catalogue ({exc.strerror})") from None
    items = (_read_csv if ext == ".csv" else _read_json)(path, kind, text)
    if not items:
        raise CatalogError(f"{path}: no {kind} in the catalogue")
    return items
