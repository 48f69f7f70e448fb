"""The sizing figures stored with every result, in its `sizing` subgroup: one small dataset per
figure (per actuator, per cut or per module), each with its unit and description. They are
gathered while the result is written (engine.sizing.SizingAccumulator), so long runs stay in
bounded memory."""
from __future__ import annotations

import h5py
import numpy as np

from mbmap.engine.errors import MBMAPError
from mbmap.engine.sizing import SizingAccumulator

from .h5guard import check_finite, create_checked

FIGURES = {
    "peak_effort": ("joint effort", "largest |effort| of each actuator [N m or N]"),
    "rms_effort": ("joint effort", "RMS effort of each actuator [N m or N]"),
    "peak_speed": ("joint/s", "largest |joint velocity| [rad/s or m/s]"),
    "peak_power": ("W", "largest |effort · velocity| of each actuator"),
    "rms_power": ("W", "RMS power of each actuator"),
    "energy_drawn": ("J", "∫ max(power, 0) dt per actuator (no regeneration)"),
    "energy_net": ("J", "∫ power dt per actuator"),
    "peak_pin_force": ("N", "largest |cut force| per loop cut (zero for axis cuts)"),
    "peak_pin_moment": ("N m", "largest |constraint moment| per axis cut (zero for planar and point cuts)"),
    "peak_interface_force": ("N", "largest |force| at each module's input frame"),
    "peak_interface_moment": ("N m", "largest |moment| at each module's input frame"),
    "peak_joint_force": ("N", "largest |reaction force| at each body's joint, linkage pins included"),
}
INPUTS = ("time", "effort", "qd", "pin_force", "interface_force", "interface_moment")


def gather(acc: SizingAccumulator, arrays: dict) -> None:
    acc.update(*(np.asarray(arrays[k]) for k in INPUTS),
               joint_force=np.asarray(arrays["joint_force"]) if "joint_force" in arrays else None,
               pin_moment=np.asarray(arrays["pin_moment"]) if "pin_moment" in arrays else None)


def write(group: h5py.Group, acc: SizingAccumulator) -> None:
    """Replace `group`'s sizing subgroup with the figures of `acc` (nothing for < 2 samples)."""
    if "sizing" in group:
        del group["sizing"]
    try:
        figures = acc.figures()
    except MBMAPError:         # fewer than two samples: no figures to store
        return
    g = group.create_group("sizing")
    for key, (unit, text) in FIGURES.items():
        for name, desc in ((key, text), (key + "_time", "sample time of " + text.split(" [")[0])):
            if name not in figures:
                continue
            d = create_checked(g, name, np.asarray(figures[name], dtype=np.float64))
            d.attrs.update({"unit": "s" if name.endswith("_time") else unit, "description": desc})


def read(group: h5py.Group) -> dict | None:
    """name -> array of the stored figures, or None if the result has none (their checksums
    were verified when the file was opened; NaN or infinity is refused as damage)."""
    if "sizing" not in group:
        return None
    out = {}
    for k, v in group["sizing"].items():
        out[k] = np.asarray(v[()])
        check_finite(out[k], f"{group.file.filename}:{v.name}")
    return out
