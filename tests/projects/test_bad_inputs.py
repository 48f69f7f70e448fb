"""Bad input through the command line: each case gives exit code 2, exactly one line on stderr
that names what is wrong and where (file, key, module, parameter, joint, line, time), no
traceback, and leaves every file in the directory byte-identical (no temporary left over).

Every case is a function (directory, templates, monkeypatch) -> argv, with the fragments its
message must contain."""
import errno
import json
import os
import shutil

import h5py
import pytest

from mbmap.module_library.robot import ModuleSpec, RobotSpec
from mbmap.projects import h5file, robot_json
from mbmap.projects.project import TrajectorySpec

from .conftest import file_hashes, small_project

CASES = {}


def case(*fragments):
    def register(fn):
        CASES[fn.__name__] = (fn, fragments)
        return fn
    return register


def _copy(templates, d, key="t3", name="p.h5"):
    shutil.copyfile(templates[key], d / name)
    return d / name


def _robot_file(d, edit=None, name="robot.json"):
    """A robot description of "2 7 5" with `edit(dict)` applied."""
    data = robot_json.to_dict(RobotSpec.from_sequence("2 7 5"))
    if edit:
        edit(data)
    (d / name).write_text(json.dumps(data, indent=2))
    return d / name


def _set(path, value):
    """edit function setting data[path...] = value."""
    def edit(data):
        *head, last = path
        node = data
        for k in head:
            node = node[k]
        node[last] = value
    return edit


def _bytes_at(path, find: bytes, replace: bytes):
    raw = bytearray(path.read_bytes())
    i = raw.index(find)
    raw[i:i + len(replace)] = replace
    path.write_bytes(bytes(raw))


def _save(d, robot, name="p.h5", extra=None):
    p = small_project(robot)
    for n, spec in (extra or {}).items():
        p.add_trajectory(n, spec)
    h5file.save_project(p, d / name)
    return d / name


# ---------------------------------------------------------------- damaged or foreign files
@case("p.h5", "truncated")
def truncated_file(d, t, mp):
    p = _copy(t, d)
    raw = p.read_bytes()
    p.write_bytes(raw[: len(raw) // 2])
    return ["info", p]


@case("p.h5:/robot", "checksum mismatch", "damaged")
def corrupt_robot_bytes(d, t, mp):
    p = _copy(t, d)
    _bytes_at(p, b'"h_j": 0.35', b'"h_j": 0.95')
    return ["info", p]


@case("p.h5:/results/default/effort", "damaged")
def corrupt_result_chunk(d, t, mp):
    p = _copy(t, d)
    with h5py.File(p) as f:
        info = f["results/default/effort"].id.get_chunk_info(0)
    raw = bytearray(p.read_bytes())
    for k in range(info.byte_offset + 16, info.byte_offset + 48):
        raw[k] ^= 0x5A
    p.write_bytes(bytes(raw))
    return ["export", p, "--csv", d / "out.csv"]


@case("notes.h5", "not an HDF5 file")
def not_hdf5(d, t, mp):
    (d / "notes.h5").write_text("time,q1\n0,0\n")
    return ["info", d / "notes.h5"]


@case("empty.h5", "empty")
def empty_file(d, t, mp):
    (d / "empty.h5").write_bytes(b"")
    return ["run", d / "empty.h5"]


@case("p.h5", "format is 'matlab-v7'", "expected 'mbmap-project'")
def wrong_format_name(d, t, mp):
    p = _copy(t, d)
    with h5py.File(p, "r+") as f:
        f.attrs["format"] = "matlab-v7"
    return ["info", p]


@case("other.h5", "not an MBMAP file")
def foreign_hdf5(d, t, mp):
    with h5py.File(d / "other.h5", "w") as f:
        f["data"] = [1.0, 2.0]
    return ["run", d / "other.h5"]


@case("p.h5", "format version 3 is newer", "upgrade MBMAP")
def future_version(d, t, mp):
    p = _copy(t, d)
    with h5py.File(p, "r+") as f:
        f.attrs["format_version"] = 3
    return ["info", p]


@case("p.h5", "missing group '/trajectories'")
def missing_group(d, t, mp):
    p = _copy(t, d)
    with h5py.File(p, "r+") as f:
        del f["trajectories"]
    return ["run", p]


@case("results.h5", "mbmap-results", "open the project it came from")
def results_export_given_as_project(d, t, mp):
    h5file.export_results(_copy(t, d), d / "results.h5")
    return ["run", d / "results.h5"]


@case("nothing.h5", "no such file")
def missing_file(d, t, mp):
    return ["info", d / "nothing.h5"]


@case("folder", "is a directory")
def directory_as_project(d, t, mp):
    (d / "folder").mkdir()
    return ["info", d / "folder"]


# ---------------------------------------------------------------- bad robots
@case("--modules '2 99 5'", "no module type has number 99")
def unknown_module_number(d, t, mp):
    return ["new", d / "new.h5", "--modules", "2 99 5"]


@case("robot.json", "modules[1].type", "unknown module type 'fivebar'")
def unknown_module_type(d, t, mp):
    return ["new", d / "new.h5", "--robot", _robot_file(d, _set(["modules", 1, "type"], "fivebar"))]


@case("robot.json", "module '1_base_revolute'", "parameter 'h_j' = 99 m is outside its bounds")
def parameter_out_of_bounds(d, t, mp):
    return ["new", d / "new.h5", "--robot", _robot_file(d, _set(["modules", 0, "params", "h_j"], 99.0))]


@case("robot.json", "modules[2].params.h_w", "finite number, got nan")
def nan_parameter(d, t, mp):
    p = _robot_file(d, _set(["modules", 2, "params", "h_w"], 12345.5))
    p.write_text(p.read_text().replace("12345.5", "NaN"))
    return ["new", d / "new.h5", "--robot", p]


@case("robot.json", "module '2_five_bar'", "parameter 'arm_mass' = -3 kg")
def negative_mass(d, t, mp):
    return ["new", d / "new.h5", "--robot", _robot_file(d, _set(["modules", 1, "params", "arm_mass"], -3.0))]


@case("robot.json", "module '1_base_revolute'", "body 'rotor'", "not positive semi-definite")
def non_psd_inertia(d, t, mp):
    return ["new", d / "new.h5", "--robot", _robot_file(d, _set(["modules", 0, "params", "rotor_ixy"], 5.0))]


@case("robot.json", "payload mass", "-1")
def negative_payload_mass(d, t, mp):
    return ["new", d / "new.h5", "--robot", _robot_file(d, _set(["payload", "mass"], -1.0))]


# (the engine reports a loop that cannot close either as such or as a singular passive-joint
# Jacobian; both are AssemblyErrors naming the module and the time)
@case("robot.json", "module '2_five_bar'", "at t = ")
def loop_cannot_close_on_new(d, t, mp):
    return ["new", d / "new.h5", "--robot", _robot_file(d, _set(["modules", 1, "params", "l4"], 0.001))]


@case("p.h5", "trajectory 'default'", "module '1_five_bar'", "at t = ")
def loop_cannot_close_on_run(d, t, mp):
    return ["run", _save(d, RobotSpec((ModuleSpec("five_bar", {"l4": 0.001}),)))]


@case("robot.json", "unknown key")
def unknown_robot_key(d, t, mp):
    return ["new", d / "new.h5", "--robot", _robot_file(d, _set(["tool", "colour"], [1, 0, 0]))]


@case("robot.json", "not valid JSON", "line 2")
def bad_json(d, t, mp):
    (d / "robot.json").write_text('{"format": "mbmap-robot",\n "version": 1 "modules": []}')
    return ["new", d / "new.h5", "--robot", d / "robot.json"]


@case("robot.json", "version", "newer than this MBMAP")
def future_robot_version(d, t, mp):
    return ["new", d / "new.h5", "--robot", _robot_file(d, _set(["version"], 9))]


@case("robot.json", "connections", "3 modules need a list of 2")
def wrong_connection_count(d, t, mp):
    return ["new", d / "new.h5", "--robot", _robot_file(d, _set(["connections"], [[0, 0, 0]]))]


@case("--modules '0'", "no active joint")
def robot_without_joints(d, t, mp):
    return ["new", d / "new.h5", "--modules", "0"]


@case("--example", "'kuka'", "t3_776")
def unknown_example(d, t, mp):
    return ["new", d / "new.h5", "--example", "kuka"]


# ---------------------------------------------------------------- bad trajectories and CSV
@case("p.h5", "trajectory 'far'", "joint '2_seven_bar/A'", "exceeds the upper limit", "at t = ")
def trajectory_beyond_limits(d, t, mp):
    far = TrajectorySpec("quintic", {"q0": [0] * 6, "q1": [0, 2.0, 0, 0, 0, 0], "duration": 1}, rate=50)
    from mbmap.module_library.catalog import t3_776
    return ["run", _save(d, t3_776(), extra={"far": far})]


@case("p.h5", "trajectory 'pair'", "moves 2 joint(s) but the robot has 6")
def trajectory_wrong_joint_count(d, t, mp):
    pair = TrajectorySpec("quintic", {"q0": [0, 0], "q1": [0.1, 0.1], "duration": 1}, rate=50)
    from mbmap.module_library.catalog import t3_776
    return ["run", _save(d, t3_776(), extra={"pair": pair})]


@case("no trajectory named 'nope'", "p.h5", "'default'")
def missing_trajectory_name(d, t, mp):
    return ["run", _copy(t, d), "--trajectory", "nope"]


@case("samples.csv, line 4", "6 values, expected 7")
def csv_mismatched_lengths(d, t, mp):
    header = "time," + ",".join(f"j{k}" for k in range(6))
    (d / "samples.csv").write_text(header + "\n0,0,0,0,0,0,0\n0.1,0,0,0,0,0,0\n0.2,0,0,0,0,0\n")
    return ["import-csv", _copy(t, d), d / "samples.csv"]


@case("samples.csv", "3 position column(s) but the robot has 6 active joint(s)")
def csv_wrong_joint_count(d, t, mp):
    (d / "samples.csv").write_text("time,a,b,c\n0,0,0,0\n1,0,0,0\n2,0,0,0\n")
    return ["import-csv", _copy(t, d), d / "samples.csv"]


@case("samples.csv", "line 3", "time 0 s is not after")
def csv_time_not_increasing(d, t, mp):
    header = "time," + ",".join(f"j{k}" for k in range(6))
    (d / "samples.csv").write_text(header + "\n0,0,0,0,0,0,0\n0,0,0,0,0,0,0\n0.2,0,0,0,0,0,0\n")
    return ["import-csv", _copy(t, d), d / "samples.csv"]


@case("samples.csv", "joint '1_base_revolute/turn'", "exceeds the upper limit")
def csv_beyond_limits(d, t, mp):
    header = "time," + ",".join(f"j{k}" for k in range(6))
    (d / "samples.csv").write_text(header + "\n0,0,0,0,0,0,0\n0.1,1,0,0,0,0,0\n0.2,4,0,0,0,0,0\n")
    return ["import-csv", _copy(t, d), d / "samples.csv"]


# ---------------------------------------------------------------- targets that cannot be written
@case("missing/dir/new.h5", "does not exist")
def target_directory_missing(d, t, mp):
    return ["new", d / "missing" / "dir" / "new.h5", "--modules", "2 3"]


@case("afile/new.h5", "is not a directory")
def target_parent_is_a_file(d, t, mp):
    (d / "afile").write_text("x")
    return ["new", d / "afile" / "new.h5", "--modules", "2 3"]


@case("p.h5", "permission denied")
def target_not_writable(d, t, mp):
    import mbmap.projects.atomic as atomic
    real_open = os.open

    def deny(path, flags, *a, **k):          # the test runs as root: simulate the refusal
        if atomic.TMP_MARK in str(path):
            raise PermissionError(errno.EACCES, "Permission denied", path)
        return real_open(path, flags, *a, **k)
    mp.setattr(atomic.os, "open", deny)
    return ["new", _copy(t, d), "--modules", "2 3", "--force"]


@case("p.h5", "disk is full", "previous file is unchanged")
def disk_full_on_run(d, t, mp):
    calls = {"n": 0}
    original = h5py.Dataset.__setitem__

    def setitem(self, key, value):
        calls["n"] += 1
        if calls["n"] > 10:
            raise OSError(errno.ENOSPC, "No space left on device")
        return original(self, key, value)
    mp.setattr(h5py.Dataset, "__setitem__", setitem)
    return ["run", _copy(t, d)]


@case("p.h5", "disk is full")
def disk_full_on_new(d, t, mp):
    original = h5py.Group.create_dataset

    def create(self, name, *a, **k):
        if name == "robot":
            raise OSError(errno.ENOSPC, "No space left on device")
        return original(self, name, *a, **k)
    mp.setattr(h5py.Group, "create_dataset", create)
    return ["new", _copy(t, d), "--example", "scara", "--force"]


@case("p.h5", "already exists", "--force")
def new_over_existing_file(d, t, mp):
    return ["new", _copy(t, d), "--modules", "2 3"]


@case("p.h5", "is the project file itself")
def export_onto_the_project(d, t, mp):
    p = _copy(t, d)
    return ["export", p, "--h5", p]


@case("p.h5", "no result named 'nope'")
def export_missing_result(d, t, mp):
    return ["export", _copy(t, d), "--csv", d / "x.csv", "--result", "nope"]


@case("p.h5", "no results yet")
def export_before_running(d, t, mp):
    return ["export", _copy(t, d, "t3_fresh"), "--csv", d / "x.csv"]


@case("p.h5:/results/default", "no array 'torque'")
def export_unknown_field(d, t, mp):
    return ["export", _copy(t, d), "--csv", d / "x.csv", "--fields", "effort,torque"]


@case("mbmap run", "unrecognized arguments: --fast")
def bad_arguments(d, t, mp):
    return ["run", _copy(t, d), "--fast"]


@case("mbmap export", "one of the arguments --csv --h5 --robot-json --mjcf --urdf is required")
def export_without_target(d, t, mp):
    return ["export", _copy(t, d)]


USAGE_ERRORS = {"bad_arguments", "export_without_target"}


def test_at_least_25_distinct_cases():
    assert len(CASES) >= 25


@pytest.mark.parametrize("name", list(CASES))
def test_bad_input(name, tmp_path, templates, monkeypatch, cli):
    fn, fragments = CASES[name]
    argv = fn(tmp_path, templates, monkeypatch)
    before = file_hashes(tmp_path)
    code, out, err = cli(*argv)
    monkeypatch.undo()
    # a malformed command line is a usage error (64), anything else bad input (2)
    assert code == (64 if name in USAGE_ERRORS else 2), (code, out, err)
    assert err.endswith("\n") and err.count("\n") == 1, err          # one line
    assert "Traceback" not in err and err.startswith("mbmap ")
    for fragment in fragments:
        assert fragment in err, (fragment, err)
    assert file_hashes(tmp_path) == before                          # byte-identical, no leftovers
