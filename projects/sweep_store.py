"""Design sweeps in the project file, group /sweeps/<name> (docs/file-format.md):

    attrs       definition (canonical JSON of the sweep definition), sha256, n_candidates,
                n_evaluated, complete (0/1), elapsed_seconds, updated, rank_by
    evaluated   (n,) uint8: 1 once the candidate has a record
    status      (n,) "ok" | "over_limit" | "failed" ("" while not evaluated)
    reason      (n,) why a candidate failed or broke a limit (or the warnings it raised)
    sequence    (n,) the candidate's module sequence
    parameters  (n, d) varied values [SI]; attrs columns (target names), units
    figures     (n, m) figure values (NaN where not evaluated or failed); attrs columns, units,
                better ("min"/"max" per figure)
    peak_effort (n, n_a max) per-actuator peak effort [N m or N], NaN-padded
    seconds     (n,) evaluation time of each candidate [s]
    best/<k>    the k-th best candidate by rank_by (k from 1): attrs index, robot (JSON), value;
                one result group per task trajectory, laid out as /results/<name>

Reading is `read_sweep(path, name)` -> SweepTable, whose `robot(index)` rebuilds any
candidate's robot; `pareto_front` marks the non-dominated candidates of two figures.
"""
from __future__ import annotations

import os
import time
from dataclasses import dataclass

import h5py
import numpy as np

from mbmap.engine.errors import ProjectFileError

from . import robot_json
from .h5file import check_format, load_project, open_file, rewrite
from .h5guard import create_checked
from .h5results import write_result
from .sweep_spec import FIGURES, SweepDefinition, parse

GROUP = "sweeps"
_STR = h5py.string_dtype("utf-8")


def _text(v) -> str:
    return v.decode("utf-8") if isinstance(v, bytes) else str(v)


@dataclass
class SweepTable:
    """A stored sweep. Arrays have one row per candidate (n_candidates)."""

    name: str
    definition_text: str
    sha256: str
    n_candidates: int
    complete: bool
    elapsed_seconds: float
    rank_by: str
    evaluated: np.ndarray          # (n,) bool
    status: np.ndarray             # (n,) str
    reason: np.ndarray             # (n,) str
    sequence: np.ndarray           # (n,) str
    parameter_names: list
    parameter_units: list
    parameters: np.ndarray         # (n, d)
    figure_names: list
    figure_units: list
    figure_better: list
    figures: np.ndarray            # (n, m)
    peak_effort: np.ndarray        # (n, n_a max)
    seconds: np.ndarray            # (n,)
    best: list                     # [(rank, index, group path)]

    @property
    def n_evaluated(self) -> int:
        return int(self.evaluated.sum())

    def definition(self) -> SweepDefinition:
        return parse(self.definition_text, None, source=f"sweep {self.name!r}")

    def robot(self, index: int):
        """The RobotSpec of candidate `index` (rebuilt from the definition)."""
        return self.definition().candidate(int(index)).robot

    def figure(self, name: str) -> np.ndarray:
        return self.figures[:, self.figure_names.index(name)]


def pareto_front(x, y, better=("min", "min")) -> np.ndarray:
    """(n,) bool: the points no other point dominates (at least as good in both figures and
    better in one), with "min" or "max" per axis; NaN points are never on the front."""
    sign = np.array([1.0 if b == "min" else -1.0 for b in better])
    pts = np.column_stack([np.asarray(x, float), np.asarray(y, float)]) * sign
    ok = np.all(np.isfinite(pts), axis=1)
    front = np.zeros(len(pts), bool)
    if not ok.any():
        return front
    unique, inverse = np.unique(pts[ok], axis=0, return_inverse=True)   # sorted by x, then y
    before = np.concatenate([[np.inf], np.minimum.accumulate(unique[:, 1])[:-1]])
    front[ok] = (unique[:, 1] < before)[inverse.ravel()]
    return front


def _units(defn: SweepDefinition) -> list:
    out = []
    for t in defn.targets:
        robot = next(r for _, r in defn.sequences if t.check_robot(r, defn.source))
        out.append(t.bounds(robot)[2])
    return out


def write_sweep(f: h5py.File, defn: SweepDefinition, records: dict, *, complete: bool,
                elapsed: float, best: list = ()) -> None:
    """Write (replace) /sweeps/<name> in the open project file `f`. records: index -> record
    (projects.sweep_eval); best: [(index, robot, {trajectory: Result}, model)] best first."""
    root = f.require_group(GROUP)
    if defn.name in root:
        del root[defn.name]
    g = root.create_group(defn.name)
    n = defn.n_candidates
    labels, values = defn.table_values()
    evaluated = np.zeros(n, np.uint8)
    status = np.full(n, "", dtype=object)
    reason = np.full(n, "", dtype=object)
    figures = np.full((n, len(defn.figures)), np.nan)
    n_a = max([len(r["peak_effort"]) for r in records.values()] + [0])
    peak = np.full((n, n_a), np.nan)
    seconds = np.full(n, np.nan)
    for i, r in records.items():
        evaluated[i] = 1
        status[i], reason[i], seconds[i] = r["status"], r["reason"], r["seconds"]
        figures[i] = [r["figures"].get(k, np.nan) for k in defn.figures]
        peak[i, :len(r["peak_effort"])] = r["peak_effort"]
    opts = {"compression": "gzip", "shuffle": True} if n > 256 else {}
    create_checked(g, "evaluated", evaluated, **opts)
    for key, arr in (("status", status), ("reason", reason), ("sequence", labels)):
        create_checked(g, key, arr.astype(object), dtype=_STR, **opts)
    d = create_checked(g, "parameters", values, **opts)
    d.attrs.update({"columns": np.array([t.text for t in defn.targets], dtype=object).astype(_STR),
                    "units": np.array(_units(defn), dtype=object).astype(_STR)})
    d = create_checked(g, "figures", figures, **opts)
    d.attrs.update({k: np.array(v, dtype=object).astype(_STR) for k, v in (
        ("columns", defn.figures), ("units", [FIGURES[k][0] for k in defn.figures]),
        ("better", [FIGURES[k][2] for k in defn.figures]))})
    create_checked(g, "peak_effort", peak, **opts).attrs["unit"] = "N m or N"
    create_checked(g, "seconds", seconds, **opts).attrs["unit"] = "s"
    g.attrs.update({"definition": defn.text, "sha256": defn.sha256, "n_candidates": n,
                    "n_evaluated": int(evaluated.sum()), "complete": int(complete),
                    "elapsed_seconds": float(elapsed), "rank_by": defn.rank_by,
                    "updated": time.strftime("%Y-%m-%dT%H:%M:%S%z")})
    bg = g.create_group("best", track_order=True)
    for rank, (index, robot, results, model) in enumerate(best, start=1):
        b = bg.create_group(str(rank), track_order=True)
        b.attrs.update({"index": int(index), "robot": robot_json.dumps(robot),
                        "value": float(records[index]["figures"][defn.rank_by])})
        for traj_name, result in results.items():
            write_result(b, traj_name, result, model, fingerprint=defn.sha256)


def store(path, defn: SweepDefinition, records: dict, *, complete: bool, elapsed: float,
          best: list = ()) -> None:
    """Atomically rewrite the project file `path` with the sweep's table (everything else kept)."""
    project = load_project(path)
    with rewrite(project, path, keep=list(project.results), source=path) as f:
        write_sweep(f, defn, records, complete=complete, elapsed=elapsed, best=best)


def delete(path, name: str) -> None:
    project = load_project(path)
    with rewrite(project, path, keep=list(project.results), source=path) as f:
        if GROUP in f and name in f[GROUP]:
            del f[GROUP][name]


def sweep_names(path) -> list:
    path = os.fspath(path)
    with open_file(path) as f:
        check_format(f, path)
        return list(f[GROUP]) if GROUP in f else []


def read_records(g: h5py.Group) -> dict:
    """index -> record of the evaluated candidates of a stored sweep group (for resuming)."""
    evaluated = np.nonzero(g["evaluated"][()])[0]
    status, reason = g["status"].asstr()[()], g["reason"].asstr()[()]
    figs, names = g["figures"][()], [_text(c) for c in g["figures"].attrs["columns"]]
    peak, seconds = g["peak_effort"][()], g["seconds"][()]
    out = {}
    for i in evaluated:
        p = peak[i]
        out[int(i)] = {"index": int(i), "status": str(status[i]), "reason": str(reason[i]),
                       "figures": {k: float(v) for k, v in zip(names, figs[i]) if np.isfinite(v)},
                       "peak_effort": [float(x) for x in p[np.isfinite(p)]],
                       "seconds": float(seconds[i])}
    return out


def read_sweep(path, name: str | None = None) -> SweepTable:
    """The stored sweep `name` (default: the only one) of the project file `path`."""
    path = os.fspath(path)
    with open_file(path) as f:
        check_format(f, path)
        names = list(f[GROUP]) if GROUP in f else []
        if name is None:
            if len(names) != 1:
                raise ProjectFileError(f"{path}: " + ("the project has no sweeps" if not names else
                                       f"name the sweep: {', '.join(map(repr, names))}"))
            name = names[0]
        if name not in names:
            raise ProjectFileError(f"{path}: no sweep named {name!r} (sweeps: "
                                   f"{', '.join(map(repr, names)) or 'none'})")
        g = f[GROUP][name]
        try:
            par, fig = g["parameters"], g["figures"]
            table = SweepTable(
                name=name, definition_text=_text(g.attrs["definition"]), sha256=_text(g.attrs["sha256"]),
                n_candidates=int(g.attrs["n_candidates"]), complete=bool(g.attrs["complete"]),
                elapsed_seconds=float(g.attrs["elapsed_seconds"]), rank_by=_text(g.attrs["rank_by"]),
                evaluated=g["evaluated"][()].astype(bool), status=g["status"].asstr()[()],
                reason=g["reason"].asstr()[()], sequence=g["sequence"].asstr()[()],
                parameter_names=[_text(c) for c in par.attrs["columns"]],
                parameter_units=[_text(c) for c in par.attrs["units"]], parameters=par[()],
                figure_names=[_text(c) for c in fig.attrs["columns"]],
                figure_units=[_text(c) for c in fig.attrs["units"]],
                figure_better=[_text(c) for c in fig.attrs["better"]], figures=fig[()],
                peak_effort=g["peak_effort"][()], seconds=g["seconds"][()],
                best=[(int(k), int(b.attrs["index"]), b.name) for k, b in g["best"].items()])
        except (KeyError, TypeError, ValueError) as exc:
            raise ProjectFileError(f"{path}:/{GROUP}/{name}: damaged sweep table ({exc})") from None
    _check_shapes(table, f"{path}:/{GROUP}/{name}")
    return table


def _check_shapes(table: SweepTable, where: str) -> None:
    """ProjectFileError unless every per-candidate array has one row per candidate and the
    column names match the arrays (a damaged or hand-edited file)."""
    n = table.n_candidates
    rows = {"evaluated": table.evaluated, "status": table.status, "reason": table.reason,
            "sequence": table.sequence, "parameters": table.parameters, "figures": table.figures,
            "peak_effort": table.peak_effort, "seconds": table.seconds}
    bad = [k for k, v in rows.items() if len(v) != n]
    for key, names in (("parameters", table.parameter_names), ("figures", table.figure_names)):
        arr = getattr(table, key)
        if arr.ndim != 2 or arr.shape[1] != len(names):
            bad.append(f"{key} columns")
    if len(table.figure_units) != len(table.figure_names) or len(table.figure_better) != len(table.figure_names):
        bad.append("figures units")
    if any(not 0 <= i < n for _, i, _ in table.best):
        bad.append("best")
    if bad:
        raise ProjectFileError(f"{where}: damaged sweep table ({', '.join(bad)} do not match its "
                               f"{n} candidates)")
