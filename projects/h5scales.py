"""HDF5 dimension scales and CF `units` for result groups, so that tools which know nothing of
MBMAP read the axes: netCDF readers (xarray with h5netcdf, ncdump, Panoply) see `time` as the
coordinate of every array's first axis and the label axes (joints, bodies, modules, cuts,
x/y/z) as named coordinates of the others.

Every result array's axis 0 is attached to the `time` dataset (made a scale). Every label axis
gets a string dataset of its labels in the same group, named after the axis (`active_joint`,
`passive_joint`, `body`, `module`, `cut`, `component`, `row`, `column`); an axis whose labels
differ from an earlier axis of that name is named after its array too (`pin_force_component`,
`jacobian_row`). Scale datasets carry `mbmap_axis = 1` and are not listed in the result's
`fields`. Beside every array's `unit` (MBMAP's spelling) a `units` attribute spells it as CF and
UDUNITS expect ("1" for dimensionless; left out where the unit differs per column).
"""
from __future__ import annotations

from collections import Counter

import h5py
import numpy as np

TIME = "time"
_LABEL_ATTRS = ("columns", "components", "subcomponents")
_STR = h5py.string_dtype("utf-8")


def cf_units(unit: str) -> str | None:
    """The CF/UDUNITS spelling of an MBMAP unit, or None when there is no single one."""
    if unit == "":
        return "1"
    if "per column" in unit or "|" in unit or unit.startswith("joint") or "effort" in unit:
        return None
    return unit


def _texts(value) -> list:
    return [v.decode() if isinstance(v, bytes) else str(v) for v in np.atleast_1d(value)]


def _scale(group: h5py.Group, name: str, labels: list) -> h5py.Dataset:
    d = group.create_dataset(name, data=np.array(labels, dtype=_STR), dtype=_STR)
    d.attrs["mbmap_axis"] = 1
    d.make_scale(name)
    return d


def attach(group: h5py.Group, fields) -> None:
    """Make `time` a dimension scale of result group `group`, create the label scales and
    attach them to the axes of every array in `fields`; add the CF `units` attributes."""
    if TIME not in group:
        return
    time = group[TIME]
    time.make_scale(TIME)
    axes = []                                     # (dataset, axis, name, labels)
    for field in fields:
        d = group[field]
        units = cf_units(_texts(d.attrs.get("unit", ""))[0])
        if units is not None:
            d.attrs["units"] = units
        if field == TIME:
            continue
        d.dims[0].attach_scale(time)
        dims = _texts(d.attrs.get("dims", []))
        for axis in range(1, d.ndim):
            name = dims[axis].replace(" ", "_") if axis < len(dims) else f"axis_{axis}"
            axes.append((field, axis, name, tuple(_texts(d.attrs.get(_LABEL_ATTRS[axis - 1], [])))))
    uses = Counter((name, labels) for _, _, name, labels in axes)
    common = {}
    for (name, labels), n in uses.most_common():
        common.setdefault(name, labels)           # a name's most used labels keep the name
    for field, axis, name, labels in axes:
        if common[name] != labels:
            name = f"{field}_{name}"
        if name in fields:                        # never shadow a result array
            name = f"{name}_axis"
        if name not in group:
            _scale(group, name, list(labels))
        group[field].dims[axis].attach_scale(group[name])


_SCALE_ATTRS = ("DIMENSION_LIST", "REFERENCE_LIST", "CLASS", "NAME")


def copy_group(source: h5py.Group, parent: h5py.Group, name: str) -> None:
    """Copy group `source` (of another file) into `parent` as `name`, with the scales of every
    result group inside it rebuilt.

    The objects are copied without their attributes, which are then copied one by one less
    the dimension-scale references: HDF5 would copy those as pointers into the source file
    (readers cannot follow them), and some HDF5 releases (the one in h5py 3.11) crash copying
    them at all."""
    parent.copy(source, parent, name, without_attrs=True)
    target = parent[name]
    members = [("", source)]
    source.visititems(lambda path, obj: members.append((path, obj)))
    axes, results = [], []
    for path, obj in members:
        dst = target[path] if path else target
        for key, value in obj.attrs.items():
            if key not in _SCALE_ATTRS:
                dst.attrs[key] = value
        if isinstance(obj, h5py.Dataset) and obj.attrs.get("mbmap_axis", 0) == 1:
            axes.append(path)
        elif isinstance(obj, h5py.Group) and "fields" in obj.attrs and TIME in obj:
            results.append(dst)
    for path in axes:
        del target[path]
    for group in results:
        attach(group, _texts(group.attrs["fields"]))
