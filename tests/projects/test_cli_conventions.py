"""Command-line conventions: --version, `modules`, `schema`, -q/--quiet on every command, `-`
as standard output, a closed pipe ends silently, usage and data errors have distinct codes."""
import json
import subprocess
import sys

import h5py
import pytest

from mbmap.module_library.registry import all_types
from mbmap.projects.cli import EXIT_BAD_INPUT, EXIT_USAGE, _parser
from mbmap.projects.version import MBMAP_VERSION


def test_version(cli):
    code, out, _ = cli("--version")
    assert code == 0 and out.strip() == f"mbmap {MBMAP_VERSION}" and MBMAP_VERSION != "unknown"


def test_every_command_takes_quiet():
    sub = next(a for a in _parser()._actions if a.dest == "command")
    assert {"modules", "schema", "info", "compare", "gui"} <= set(sub.choices)
    for name, command in sub.choices.items():
        assert any(a.option_strings == ["--quiet", "-q"] or set(a.option_strings) == {"--quiet", "-q"}
                   for a in command._actions), name


def test_modules_lists_every_type_with_units(cli):
    code, out, _ = cli("modules")
    assert code == 0
    for cls in all_types().values():
        assert f"{cls.number:3d}  {cls.name:<20} {cls.dof} DOF" in out
    assert "l1 [m]" in out and "link_ixx [kg m^2]" in out
    code, out, _ = cli("modules", "seven_bar")
    assert code == 0 and out.startswith("8 seven_bar") and "kg m^2" in out
    assert cli("modules", "8")[1] == out
    code, _, err = cli("modules", "99")
    assert code == EXIT_BAD_INPUT and "no module type has number 99" in err


def test_quiet_silences_success_output(cli, t3_file):
    assert cli("info", t3_file, "-q")[:2] == (0, "")
    assert cli("modules", "--quiet")[:2] == (0, "")


def test_dash_writes_to_stdout(cli, t3_file, tmp_path):
    code, out, err = cli("export", t3_file, "--robot-json", "-")
    assert code == 0 and json.loads(out)["format"] == "mbmap-robot"
    assert "-: robot description" in err                     # the message moves to stderr
    code, out, _ = cli("export", t3_file, "--urdf", "-")
    assert code == 0 and out.startswith("<?xml") and "loop closure" in out
    code, out, _ = cli("schema")
    assert code == 0 and json.loads(out)["$schema"].endswith("2020-12/schema")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t3.h5"]   # nothing left behind


def test_dash_writes_binary_hdf5_to_stdout(t3_file, tmp_path):
    r = subprocess.run([sys.executable, "-m", "mbmap", "export", str(t3_file), "--h5", "-"],
                       capture_output=True, timeout=120, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    (tmp_path / "out.h5").write_bytes(r.stdout)
    with h5py.File(tmp_path / "out.h5", "r") as f:
        assert "default" in f["results"]


def test_closed_pipe_exits_silently(t3_file):
    """`mbmap export P --csv - | head -c 10`: the reader stops early; no traceback, no message."""
    p = subprocess.Popen([sys.executable, "-m", "mbmap", "export", str(t3_file), "--csv", "-"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    assert len(p.stdout.read(10)) == 10
    p.stdout.close()
    err = p.stderr.read().decode()
    assert p.wait(timeout=120) == 141
    assert "Traceback" not in err and "Broken pipe" not in err and "BrokenPipe" not in err


@pytest.mark.parametrize("argv, code", [
    (["run"], EXIT_USAGE), (["export", "x.h5", "--zip", "y"], EXIT_USAGE), (["frobnicate"], EXIT_USAGE),
    (["info", "missing.h5"], EXIT_BAD_INPUT), (["modules", "no_such_type"], EXIT_BAD_INPUT)])
def test_usage_and_data_errors_have_distinct_codes(cli, tmp_path, monkeypatch, argv, code):
    monkeypatch.chdir(tmp_path)
    got, _, err = cli(*argv)
    assert got == code and err.count("\n") == 1, err


def test_verbose_logs_runs_and_files_and_warnings_come_once(cli, tmp_path):
    path = tmp_path / "puma.h5"
    code, out, err = cli("new", path, "--example", "puma560", "--run", "-v")
    assert code == 0, err
    lines = err.splitlines()
    assert f"mbmap: info: {path}: computing trajectory 'default' (1001 samples)" in lines
    assert any(line.startswith(f"mbmap: info: saved project {path}") for line in lines)
    rotor = [line for line in lines if "body 'rotor'" in line]
    assert len(rotor) == 2
    assert rotor[0].startswith("mbmap: warning: module '1_base_revolute' (base_revolute): body 'rotor'")
    assert rotor[1].startswith("mbmap: warning: (repeated ")          # the repeats, counted
    code, out, err = cli("run", path, "-q")
    assert code == 0 and "info" not in err and out == ""
