"""View → Units: the Units preference (length mm or m, angle deg or rad), remembered in the
settings and applied at once to every field, table, plot, the summary and messages. Files
(projects, CSV and HDF5 exports) always hold SI values with the unit in every column header."""
from __future__ import annotations

from PySide6.QtGui import QAction, QActionGroup

from . import units
from .widgets.fields import NumberField

CHOICES = {"length": (("mm", "Lengths in &mm"), ("m", "Lengths in m&etres")),
           "angle": (("deg", "Angles in &degrees"), ("rad", "Angles in &radians"))}


def make_units_menu(window, menu) -> dict:
    """Fill `menu` with the choices; the saved preference is applied first. Returns
    {(kind, unit): QAction}."""
    saved = {k: str(window.settings.value(f"units/{k}", units.DEFAULT[k])) for k in CHOICES}
    try:
        units.set_preference(**saved)
    except ValueError:          # a settings file of another version: keep the defaults
        pass
    actions = {}
    for kind, options in CHOICES.items():
        group = QActionGroup(menu)
        for unit, text in options:
            a = QAction(text, menu, checkable=True)
            a.setChecked(units.preference()[kind] == unit)
            a.triggered.connect(lambda _c=False, k=kind, u=unit: set_units(window, **{k: u}))
            group.addAction(a)
            menu.addAction(a)
            actions[(kind, unit)] = a
        menu.addSeparator()
    return actions


def set_units(window, **choice) -> None:
    """Make `choice` (length=..., angle=...) the preference and show everything in it."""
    units.set_preference(**choice)
    for kind, unit in choice.items():
        window.settings.setValue(f"units/{kind}", unit)
    for field in window.findChildren(NumberField):
        field.apply_units()
    window.param_form.index = None              # rebuilt: labels and tooltips in the new units
    window.traj_editor.forget_shown()
    window.plots.forget_structure()
    window.robot_form.apply_units()
    window.screen.document_changed(window.doc.snapshot)
    if window.shown is not None and window.shown.snapshot == window.doc.snapshot:
        window.screen.show_outcome(window.shown)
