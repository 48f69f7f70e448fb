"""The HDF5 project file: round trips, plain-h5py readability, units and labels, stale
detection, atomic saves (failures midway leave the previous file byte-identical), format
versions."""
import dataclasses
import errno
import os

import h5py
import numpy as np
import pytest

from mbmap.engine.errors import ProjectFileError
from mbmap.engine.evaluate import RESULT_FIELDS, evaluate, result_shapes
from mbmap.module_library.catalog import t3_776
from mbmap.module_library.robot import RobotSpec
from mbmap.projects import h5file
from mbmap.projects.atomic import TMP_MARK
from mbmap.projects.project import TrajectorySpec, fingerprint

from .conftest import file_hashes, small_project


def test_project_round_trip(tmp_path):
    p = small_project(t3_776())
    t = np.linspace(0, 1, 11)
    p.add_trajectory("recorded ω", TrajectorySpec("samples", {"t": t, "q": np.outer(t, np.ones(6)) * 0.1,
                                                             "qd": np.full((11, 6), 0.1)}))
    p.add_trajectory("move", TrajectorySpec("trapezoidal", {"q0": [0] * 6, "q1": [0.2] * 6,
                                                            "v_max": 1, "a_max": 2}, n_samples=50))
    path = tmp_path / "p.h5"
    h5file.save_project(p, path)
    assert p.path == os.fspath(path) and p.results == {}
    back = h5file.load_project(path)
    assert back.robot == p.robot
    assert list(back.trajectories) == ["default", "recorded ω", "move"]       # order kept
    assert back.trajectories == p.trajectories and back.path == os.fspath(path)
    assert np.array_equal(back.trajectories["recorded ω"].params["qd"], np.full((11, 6), 0.1))


def test_results_equal_the_engine_and_read_with_plain_h5py(t3_file):
    p = h5file.load_project(t3_file)
    model = p.robot.build()
    traj = p.trajectories["default"].generate(model)
    ref = evaluate(model, traj.t, traj.q, traj.qd, traj.qdd)
    res = h5file.read_result(t3_file, "default")
    assert set(res.arrays) == set(RESULT_FIELDS) - {"jacobian"}
    for k, a in ref.arrays.items():
        assert np.array_equal(res[k], a), k
    assert res.labels == ref.labels and res.joint_units == ref.joint_units
    # without MBMAP: plain h5py sees datasets, units, descriptions, labels
    with h5py.File(t3_file, "r") as f:
        assert f.attrs["format"] == "mbmap-project" and f.attrs["format_version"] == 1
        assert f.attrs["mbmap_version"] and "mbmap-robot" in f["robot"].asstr()[()]
        g = f["results/default"]
        assert g.attrs["fingerprint"] == p.fingerprint("default")
        for name, shape in result_shapes(model).items():
            d = g[name]
            assert d.shape == (201, *shape) and d.dtype == np.float64
            assert d.attrs["description"] == RESULT_FIELDS[name][1]
            assert len(d.attrs["dims"]) == d.ndim
            if d.size:
                assert d.compression == "gzip" and d.chunks[0] <= 2048 and d.fletcher32
        q = g["q"]
        assert list(q.attrs["columns"]) == list(model.active_names) and q.attrs["unit"] == "rad"
        assert g["effort"].attrs["unit"] == "N m" and g["qdd"].attrs["unit"] == "rad/s^2"
        assert list(g["body_rotation"].attrs["dims"]) == ["sample", "body", "row", "column"]
        assert list(g["pin_force"].attrs["columns"]) == ["2_seven_bar/E", "2_seven_bar/H"]
        assert g["kinetic_energy"].attrs["unit"] == "J"


def test_prismatic_units(tmp_path):
    p = small_project(RobotSpec.from_sequence("1 2"))
    path = tmp_path / "p.h5"
    h5file.save_project(p, path)
    from mbmap.projects.runner import run_project
    run_project(path)
    with h5py.File(path) as f:
        g = f["results/default"]
        assert list(g["q"].attrs["column_units"]) == ["m", "rad"]
        assert g["q"].attrs["unit"] == "per column, see column_units"
        assert list(g["effort"].attrs["column_units"]) == ["N", "N m"]
        assert list(g["qd"].attrs["column_units"]) == ["m/s", "rad/s"]


def test_stale_detection(t3_file):
    p = h5file.load_project(t3_file)
    assert p.status("default") == "current" and p.stale_results() == []
    renamed = dataclasses.replace(p.robot, name="another name")
    assert fingerprint(renamed, p.trajectories["default"]) == p.results["default"].fingerprint
    p.robot = p.robot.with_param(1, "l1", 0.55)
    assert p.is_stale("default") and p.status("default") == "stale"
    h5file.save_project(p, t3_file)                      # stale results are kept, and stay stale
    q = h5file.load_project(t3_file)
    assert q.stale_results() == ["default"]
    q.robot = q.robot.with_param(1, "l1", 0.6)           # back to the original value
    assert q.status("default") == "current"
    spec = q.trajectories["default"]
    q.trajectories["default"] = TrajectorySpec(spec.kind, spec.params, rate=101.0)
    assert q.is_stale("default")
    del q.trajectories["default"]
    assert q.status("default") == "orphan" and q.is_stale("default")


def test_save_as_carries_results_and_removed_results_go(t3_file, tmp_path):
    p = h5file.load_project(t3_file)
    other = tmp_path / "copy.h5"
    h5file.save_project(p, other)
    assert np.array_equal(h5file.read_result(other, "default")["effort"],
                          h5file.read_result(t3_file, "default")["effort"])
    p.results = {}
    h5file.save_project(p, other)
    with pytest.raises(ProjectFileError, match="no result named 'default'.*none"):
        h5file.read_result(other, "default")


def test_in_memory_results_saved(tmp_path):
    p = small_project(RobotSpec.from_sequence("2 3 5"))
    model = p.robot.build()
    traj = p.trajectories["default"].generate(model)
    res = evaluate(model, traj.t, traj.q, traj.qd, traj.qdd, jacobian=True)
    path = tmp_path / "m.h5"
    h5file.save_project(p, path, results={"default": res})
    back = h5file.read_result(path, "default", fields=["jacobian", "time"])
    assert set(back.arrays) == {"jacobian", "time"} and np.array_equal(back["jacobian"], res["jacobian"])
    assert h5file.load_project(path).results["default"].has_jacobian


def _fail_after(n, exc):
    """A replacement for h5py.Dataset.__setitem__ that raises `exc` on the n-th call."""
    original = h5py.Dataset.__setitem__
    calls = {"n": 0}

    def setitem(self, key, value):
        calls["n"] += 1
        if calls["n"] >= n:
            raise exc
        return original(self, key, value)
    return setitem


@pytest.mark.parametrize("exc", [OSError(errno.ENOSPC, "No space left on device"),
                                 KeyboardInterrupt(), RuntimeError("power cut")])
def test_failed_save_leaves_previous_file(t3_file, monkeypatch, exc):
    p = small_project(t3_776())
    model = p.robot.build()
    traj = p.trajectories["default"].generate(model)
    res = evaluate(model, traj.t, traj.q, traj.qd, traj.qdd)
    before = file_hashes(t3_file.parent)
    monkeypatch.setattr(h5py.Dataset, "__setitem__", _fail_after(5, exc))   # midway through the arrays
    with pytest.raises(ProjectFileError if isinstance(exc, OSError) else type(exc)) as info:
        h5file.save_project(p, t3_file, results={"default": res})
    monkeypatch.undo()
    assert file_hashes(t3_file.parent) == before           # byte-identical, no temporary left
    if isinstance(exc, OSError):
        assert "disk is full" in str(info.value) and "previous file is unchanged" in str(info.value)
    assert p.path is None
    h5file.load_project(t3_file)


def test_crash_before_rename_leaves_previous_file(t3_file, monkeypatch):
    """os.replace never happens (process killed just before): the target is untouched; a
    temporary beside it is the only trace, and it is not a project anyone opens."""
    before = file_hashes(t3_file.parent)
    import mbmap.projects.atomic as atomic

    def die(tmp, path):
        raise SystemExit("killed")
    monkeypatch.setattr(atomic, "commit", die)
    with pytest.raises(SystemExit):
        h5file.save_project(h5file.load_project(t3_file), t3_file)
    assert file_hashes(t3_file.parent) == before
    assert not any(TMP_MARK in n for n in os.listdir(t3_file.parent))


def test_permissions_kept(t3_file):
    os.chmod(t3_file, 0o640)
    h5file.save_project(h5file.load_project(t3_file), t3_file)
    assert os.stat(t3_file).st_mode & 0o777 == 0o640


def _edit(path, fn):
    with h5py.File(path, "r+") as f:
        fn(f)


@pytest.mark.parametrize("edit, match", [
    (lambda f: f.attrs.__setitem__("format_version", 7), "format version 7 is newer than this MBMAP"),
    (lambda f: f.attrs.__setitem__("format_version", 0), "format version 0 is older than any"),
    (lambda f: f.attrs.__setitem__("format_version", "one"), "must be an integer"),
    (lambda f: f.attrs.__setitem__("format", "hdf5-other"), "format is 'hdf5-other'"),
    (lambda f: f.attrs.__delitem__("format"), "not an MBMAP file"),
    (lambda f: f.__delitem__("trajectories"), "missing group '/trajectories'"),
    (lambda f: f.__delitem__("robot"), "missing dataset '/robot'"),
    (lambda f: f["results/default"].attrs.__delitem__("fingerprint"), "results/default: missing attribute 'fingerprint'"),
    (lambda f: f["results/default"].attrs.__setitem__("complete", 0), "incomplete"),
    (lambda f: f["trajectories/default"].attrs.__setitem__("spec", '{"kind": "cubic"}'), "checksum mismatch"),
])
def test_bad_files(t3_file, edit, match):
    _edit(t3_file, edit)
    with pytest.raises(ProjectFileError, match=match) as info:
        h5file.load_project(t3_file)
    assert str(info.value).startswith(str(t3_file))


def test_reader_for_an_older_version(t3_file, monkeypatch):
    """Older versions are read by their own reader into a current Project (the hook; version
    1 is the first, so the version-0 reader here is a stand-in)."""
    _edit(t3_file, lambda f: f.attrs.__setitem__("format_version", 0))
    monkeypatch.setitem(h5file._READERS, 0, h5file._read_v1)
    assert h5file.load_project(t3_file).results["default"].n_samples == 201


def test_results_export(t3_file, tmp_path):
    out = tmp_path / "results.h5"
    assert h5file.export_results(t3_file, out) == ["default"]
    with h5py.File(out) as f:
        assert f.attrs["format"] == "mbmap-results" and "trajectories" not in f
        assert np.array_equal(f["results/default/effort"][()], h5file.read_result(t3_file, "default")["effort"])
    with pytest.raises(ProjectFileError, match="expected 'mbmap-project'.*results export"):
        h5file.load_project(out)


def test_bad_trajectory_names(tmp_path):
    p = small_project(t3_776())
    for bad in ("", "a/b", ".hidden", "x" * 101, "tab\there"):
        with pytest.raises(ProjectFileError, match="not allowed"):
            p.add_trajectory(bad, p.trajectories["default"])
