"""What the Sweeps dock shows of a stored sweep (`projects.sweep_store.SweepTable`): its
columns in designer units, the status line, the default plot axes and the points of a
figure-against-figure plot with its Pareto front. Presentation only: every number comes from
the table, the front from `projects.sweep_store.pareto_front`."""
from __future__ import annotations

import shlex
from dataclasses import dataclass

import numpy as np

from mbmap.projects.sweep_spec import FIGURES
from mbmap.projects.sweep_store import pareto_front

from . import units

STATUS_TEXT = {"ok": "ok", "over_limit": "over limit", "failed": "failed", "": "pending"}


@dataclass
class Column:
    """One table column. kind: "index", "text", "status" or "number"; `values` (n,) are
    what is shown (numbers already in display units, NaN shown as a dash); `keys` (n,)
    float sort keys, NaN where there is nothing to sort by."""

    header: str
    kind: str
    values: np.ndarray
    keys: np.ndarray
    tooltip: str = ""


def _header(name: str, unit: str) -> str:
    return f"{name} [{unit}]" if unit else name


def figure_label(table, name: str) -> str:
    """"peak effort [N m]": a figure's name and display unit."""
    unit, _ = units.display(table.figure_units[table.figure_names.index(name)])
    return _header(name.replace("_", " "), unit)


def figure_values(table, name: str) -> np.ndarray:
    """(n,) the figure `name` of every candidate in display units (NaN where none)."""
    factor = units.display(table.figure_units[table.figure_names.index(name)])[1]
    return table.figure(name) * factor


def _rank(texts) -> np.ndarray:
    return np.unique(np.asarray(texts, dtype=str), return_inverse=True)[1].ravel().astype(float)


def columns(table) -> list[Column]:
    """Index, sequence, status, every varied parameter, every figure, and the reason."""
    index = np.arange(table.n_candidates)
    sequence = table.sequence
    out = [Column("#", "index", index, index.astype(float), "Candidate number"),
           Column("sequence", "text", sequence, _rank(sequence), "Module sequence (numbers "
                  "from the base out)"),
           Column("status", "status", table.status, _rank(table.status),
                  "ok, over limit (an effort or speed limit is exceeded), failed, or pending "
                  "(not evaluated yet)")]
    for k, (name, unit) in enumerate(zip(table.parameter_names, table.parameter_units)):
        shown, factor = units.display(unit)
        v = table.parameters[:, k] * factor
        out.append(Column(_header(name, shown), "number", v, v, f"Varied parameter {name}"))
    for name, better in zip(table.figure_names, table.figure_better):
        v = figure_values(table, name)
        desc = FIGURES.get(name, ("", name))[1]
        out.append(Column(figure_label(table, name), "number", v, v,
                          f"{desc} ({'larger' if better == 'max' else 'smaller'} is better)"))
    out.append(Column("reason", "text", table.reason, _rank(table.reason),
                      "Why a candidate failed or broke a limit"))
    return out


def status_line(table) -> str:
    """"27 of 27 candidates evaluated, complete; 6 failed, 2 over a limit; 0.8 s"."""
    failed = int(np.sum(table.status == "failed"))
    over = int(np.sum(table.status == "over_limit"))
    state = "complete" if table.complete else "incomplete (Resume evaluates the rest)"
    return (f"{table.n_evaluated} of {table.n_candidates} candidates evaluated, {state}; "
            f"{failed} failed, {over} over a limit; {table.elapsed_seconds:.1f} s")


def best_line(table) -> str:
    """The best candidates by the ranking figure, e.g. "Best by peak effort: #1 (29.59 N m)"."""
    if not table.best or table.rank_by not in table.figure_names:
        return ""
    values = figure_values(table, table.rank_by)
    unit = units.display(table.figure_units[table.figure_names.index(table.rank_by)])[0]
    items = ", ".join(f"#{i} ({units.fmt(values[i], unit)})" for _, i, _ in table.best)
    return f"Best by {table.rank_by.replace('_', ' ')}: {items}"


def default_axes(table) -> tuple[str, str]:
    """(x, y) figure names: the ranking figure against reach when there is one, else
    against the next figure."""
    names = table.figure_names
    x = table.rank_by if table.rank_by in names else names[0]
    others = [n for n in names if n != x]
    y = "reach" if "reach" in others else (others[0] if others else x)
    return x, y


def plot_points(table, x: str, y: str) -> dict:
    """The scatter of figure `y` against `x` [display units]: "x", "y" (n,) values and the
    (n,) bool masks "ok" and "over" (drawn; failed and pending candidates are not) and
    "front", the Pareto front of the candidates within their limits, each figure taken in
    its own better direction."""
    xs, ys = figure_values(table, x), figure_values(table, y)
    finite = np.isfinite(xs) & np.isfinite(ys)
    ok = finite & (table.status == "ok")
    over = finite & (table.status == "over_limit")
    better = (table.figure_better[table.figure_names.index(x)],
              table.figure_better[table.figure_names.index(y)])
    front = pareto_front(np.where(ok, xs, np.nan), np.where(ok, ys, np.nan), better=better)
    return {"x": xs, "y": ys, "ok": ok, "over": over, "front": front}


def define_hint(path: str | None) -> str:
    """What to do when the project holds no sweeps."""
    if not path:
        return ("No sweeps in this project. Sweeps are stored in the project file: save the "
                "project, then choose a sweep definition (JSON) with Define…, or define one "
                "with:\n\n    mbmap sweep PROJECT --define SWEEP.json")
    return ("No sweeps in this project. Choose a sweep definition (JSON) with Define…, or "
            f"define one with:\n\n    mbmap sweep {shlex.quote(path)} --define SWEEP.json"
            "\n\nthen press Reload.")


def duration(seconds: float) -> str:
    """"12 s", "4 min", "2.5 h": a rough remaining time."""
    if seconds < 60:
        return f"{seconds:.0f} s"
    if seconds < 3600:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h"


def progress_line(progress) -> str:
    """"1200/10000 candidates, 6 failed, 35/s, ETA 4 min" of a `SweepProgress`."""
    parts = [f"{progress.done}/{progress.total} candidates", f"{progress.failed} failed",
             f"{progress.rate:.0f}/s" if progress.rate >= 10 else f"{progress.rate:.1f}/s"]
    if progress.eta is not None:
        parts.append(f"ETA {duration(progress.eta)}")
    return ", ".join(parts)
