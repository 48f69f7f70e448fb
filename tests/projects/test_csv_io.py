"""CSV import of sampled q(t) and CSV export of results."""
import csv

import numpy as np
import pytest

from mbmap.engine.errors import ProjectFileError
from mbmap.projects import csv_io, h5file
from mbmap.projects.export import export_csv, export_hdf5

NAMES = ["j1", "j2"]


def _write(path, header, rows, comments=()):
    lines = list(comments) + [",".join(header)] + [",".join(repr(float(v)) for v in r) for r in rows]
    path.write_text("\n".join(lines) + "\n")
    return path


def test_import_positions_only_matches_from_samples(tmp_path):
    t = np.linspace(0, 1, 21)
    q = np.stack([np.sin(t), t**2], axis=1)
    path = _write(tmp_path / "s.csv", ["time [s]", "j2 [rad]", "j1"], np.column_stack([t, q[:, 1], q[:, 0]]),
                  comments=["# recorded on the test bench", ""])
    spec = csv_io.import_trajectory_csv(path, NAMES)        # columns matched by name
    assert spec.kind == "samples" and set(spec.params) == {"t", "q"}
    assert np.array_equal(spec.params["q"], q) and np.array_equal(spec.params["t"], t)
    t2, q2 = csv_io.read_samples_csv(path)
    assert np.array_equal(q2, q[:, ::-1])                   # no names given: file order


def test_import_with_velocities_and_accelerations(tmp_path):
    t = np.array([0.0, 0.1, 0.3, 0.6])
    data = np.column_stack([t, t, -t, np.ones(4), -np.ones(4), np.zeros(4), np.zeros(4)])
    path = _write(tmp_path / "s.csv", ["t", "q:a", "q:b", "qd:a [rad/s]", "qd:b", "qdd:b", "qdd:a [rad/s^2]"], data)
    s = csv_io.read_samples(path, ["a", "b"])
    assert np.array_equal(s["qd"], np.column_stack([np.ones(4), -np.ones(4)]))
    assert s["qdd"].shape == (4, 2) and s["names"] == ["a", "b"]


@pytest.mark.parametrize("text, match", [
    ("time,j1,j2\n0,0,0\n1,1\n", r"line 3: 2 values, expected 3"),
    ("time,j1,j2\n0\n1\n2\n", r"line 2: 1 values, expected 3"),      # every line short
    ("time,j1,j2\n0,0,0\n1,x,1\n", r"line 3, column 2 \('j1'\): 'x' is not a number"),
    ("time,j1,j2\n0,0,0\n1,nan,1\n2,0,0\n", r"line 3, column 2 \('j1'\): value nan is not finite"),
    ("time,j1,j2\n0,0,0\n1,1,1\n1,2,2\n", r"line 4: time 1 s is not after"),
    ("time,j1\n0,0\n1,1\n2,2\n", r"1 position column\(s\) but the robot has 2 active joint"),
    ("time,j1,j3\n0,0,0\n1,1,1\n2,2,2\n", "name some but not all"),
    ("time,j1 [deg],j2\n0,0,0\n", r"unit 'deg' is not SI"),
    ("j1,time,j2\n0,0,0\n", "first header column must be 'time'"),
    ("time,j1,j2,qd:j1\n0,0,0,0\n1,1,1,1\n2,2,2,2\n", r"qd columns \['j1'\] must match"),
    ("time,j1,j2\n", "no data lines"),
    ("# only a comment\n", "no header line"),
    ("time,j1,j2\n0,0,0\n1,1,1\n", "needs at least 3"),
])
def test_bad_csv(tmp_path, text, match):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(ProjectFileError, match=match) as info:
        csv_io.import_trajectory_csv(path, NAMES)
    assert str(info.value).startswith(str(path)) and "\n" not in str(info.value)


def test_export_round_trips_every_number(t3_file, tmp_path):
    out = tmp_path / "r.csv"
    headers = csv_io.export_result_csv(t3_file, "default", out)
    res = h5file.read_result(t3_file, "default")
    with open(out, newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == headers and len(rows) == 1 + res.n_samples
    assert headers[:2] == ["time [s]", "q:1_base_revolute/turn [rad]"]
    assert "body_rotation:3_wrist/flange.z.x [-]" in headers   # dimensionless, said so
    assert "effort:2_seven_bar/C [N m]" in headers and "kinetic_energy [J]" in headers
    data = np.array(rows[1:], dtype=float)
    flat = np.concatenate([res[f].reshape(res.n_samples, -1) for f in res.arrays], axis=1)
    assert np.array_equal(data, flat)                         # shortest repr: exact
    col = headers.index("pin_force:2_seven_bar/H.z [N]")
    assert np.array_equal(data[:, col], res["pin_force"][:, 1, 1])


def test_export_some_fields_and_in_memory(t3_file, tmp_path):
    headers = csv_io.export_result_csv(t3_file, "default", tmp_path / "a.csv", ["effort", "tool_position"])
    assert len(headers) == 1 + 6 + 3
    res = h5file.read_result(t3_file, "default")
    assert export_csv(res, tmp_path / "b.csv", ["effort", "tool_position"]) == headers
    assert (tmp_path / "a.csv").read_text() == (tmp_path / "b.csv").read_text()
    with pytest.raises(ProjectFileError, match="no array 'torque'"):
        csv_io.export_result_csv(t3_file, "default", tmp_path / "c.csv", ["torque"])
    export_hdf5(res, tmp_path / "r.h5", name="default")
    import h5py
    with h5py.File(tmp_path / "r.h5") as f:
        assert f.attrs["format"] == "mbmap-results"
        assert np.array_equal(f["results/default/effort"][()], res["effort"])
