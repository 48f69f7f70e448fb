"""Export of an in-memory engine Result (what the desktop app holds after a run):
`export_csv(result, path)` and `export_hdf5(result, path)`. Exports of results stored in a
project file are `csv_io.export_result_csv` and `h5file.export_results`.
"""
from __future__ import annotations

from mbmap.engine.evaluate import Result

from . import csv_io
from .atomic import atomic_path
from .h5file import RESULTS_FORMAT, h5_writer, write_robot, write_root
from .h5results import write_result


def export_csv(result: Result, path, fields=None) -> list:
    """`result` as CSV (time, then every array flattened; see projects.csv_io); returns the
    column headers."""
    return csv_io.write_result_csv(result, path, fields)


def export_hdf5(result: Result, path, *, name: str = "result", robot=None, fingerprint: str = "") -> None:
    """`result` as a standalone results file (format "mbmap-results", /results/<name>, and
    /robot when `robot` (a RobotSpec) is given), written atomically."""
    with atomic_path(path, "results file") as tmp:
        with h5_writer(tmp) as f:
            write_root(f, RESULTS_FORMAT)
            f.attrs["source"] = "in-memory result"
            if robot is not None:
                write_robot(f, robot)
            write_result(f.create_group("results", track_order=True), name, result,
                         fingerprint=fingerprint)
