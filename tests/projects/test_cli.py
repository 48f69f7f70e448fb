"""The `mbmap` command line end to end, through projects.cli.main and through a subprocess."""
import subprocess
import sys
import types

import h5py
import numpy as np

from mbmap.projects import h5file, robot_json
from mbmap.projects.progress import Progress


def test_new_run_info_export_import(cli, tmp_path):
    p = tmp_path / "arm.h5"
    code, out, err = cli("new", p, "--modules", "2 8 5", "--name", "my arm")
    assert (code, err) == (0, "") and "trajectory 'default'" in out
    project = h5file.load_project(p)
    assert project.robot.name == "my arm" and [m.type for m in project.robot.modules] == \
        ["base_revolute", "seven_bar", "wrist"]

    code, out, err = cli("info", p)
    assert code == 0 and "none (compute them with: mbmap run" in out and "2_seven_bar/A [-80.0°, 80.0°]" in out

    code, out, err = cli("run", p)          # not a terminal: progress as log lines
    assert code == 0 and "'default': 1001 samples" in out
    assert err.splitlines()[-1].startswith("run: 100% 1001/1001") and "\r" not in err
    code, out, err = cli("run", p, "--quiet")
    assert (code, out, err) == (0, "", "")
    code, out, _ = cli("info", p)
    assert "default: 1001 samples, 29 arrays, current" in out

    code, out, err = cli("export", p, "--csv", tmp_path / "r.csv", "--fields", "effort")
    assert code == 0 and (tmp_path / "r.csv").read_text().startswith("time [s],effort:1_base_revolute/turn [N m]")
    code, _, _ = cli("export", p, "--h5", tmp_path / "r.h5")
    assert code == 0 and h5py.File(tmp_path / "r.h5").attrs["format"] == "mbmap-results"
    code, _, _ = cli("export", p, "--robot-json", tmp_path / "arm.json")
    assert code == 0 and robot_json.load(tmp_path / "arm.json") == project.robot

    code, out, _ = cli("new", tmp_path / "again.h5", "--robot", tmp_path / "arm.json", "--quiet")
    assert (code, out) == (0, "")
    assert h5file.load_project(tmp_path / "again.h5").robot == project.robot

    t = np.linspace(0, 1, 51)
    q = np.outer(0.1 * np.sin(np.pi * t), np.ones(6))
    names = list(project.robot.build().active_names)
    np.savetxt(tmp_path / "wave.csv", np.column_stack([t, q]), delimiter=",",
               header=",".join(["time"] + names), comments="")
    code, out, err = cli("import-csv", p, tmp_path / "wave.csv")
    assert code == 0 and "trajectory 'wave'" in out
    code, out, _ = cli("run", p, "--trajectory", "wave", "--quiet")
    assert (code, out) == (0, "")
    code, out, _ = cli("info", p)
    assert "wave: samples, 51 samples over 1 s" in out and "wave: 51 samples" in out
    code, _, err = cli("export", p, "--csv", tmp_path / "x.csv")     # 'default' picked
    assert code == 0


def test_stale_shown_by_info(cli, t3_file):
    p = h5file.load_project(t3_file)
    p.robot = p.robot.with_param(2, "h_w", 0.2)
    h5file.save_project(p, t3_file)
    code, out, _ = cli("info", t3_file)
    assert code == 0 and "default: 201 samples, 29 arrays, STALE (robot or trajectory changed" in out


def test_new_with_example_and_run_flag(cli, tmp_path):
    code, out, err = cli("new", tmp_path / "s.h5", "--example", "scara", "--run")
    assert code == 0 and "computed 'default'" in out
    assert err.startswith("new --run: ") and "100%" in err and "Traceback" not in err
    assert h5file.load_project(tmp_path / "s.h5").status("default") == "current"


def test_help_exits_zero(cli):
    code, out, _ = cli("--help")
    assert code == 0 and "new" in out and "export" in out


def test_gui_missing_app(cli, monkeypatch, t3_file):
    monkeypatch.setitem(sys.modules, "mbmap.app.main", None)       # import mbmap.app.main -> ImportError
    code, _, err = cli("gui", t3_file)
    assert code == 3 and "desktop app is not available" in err


def test_gui_calls_run_gui(cli, monkeypatch, t3_file, tmp_path):
    calls = []
    fake = types.ModuleType("mbmap.app.main")
    fake.run_gui = lambda path, screenshot=None, dock=None: calls.append((path, screenshot, dock)) or 0
    monkeypatch.setitem(sys.modules, "mbmap.app.main", fake)
    monkeypatch.setitem(sys.modules, "mbmap.app", types.ModuleType("mbmap.app"))
    sys.modules["mbmap.app"].main = fake
    code, _, err = cli("gui", t3_file, "--screenshot", tmp_path / "s.png", "--dock", "sweeps")
    assert code == 0 and calls == [(str(t3_file), str(tmp_path / "s.png"), "sweeps")]


class _Stream:
    def __init__(self, tty):
        self.text, self.tty = "", tty

    def isatty(self):
        return self.tty

    def write(self, s):
        self.text += s

    def flush(self):
        pass


def test_progress_on_a_terminal_shows_rate_and_eta():
    on = _Stream(True)
    bar = Progress("run", stream=on)
    for done in (10, 500, 1000):
        bar(done, 1000)
    bar.close()
    assert "100%" in on.text and "1000/1000" in on.text and "sample/s" in on.text
    assert "\r" in on.text and on.text.endswith("\n")
    half = _Stream(True)
    bar = Progress("run", stream=half)
    bar(500, 1000)
    bar.close()
    assert "500/1000" in half.text and "<00:" in half.text.split("\r")[-1]   # the ETA


def test_progress_in_a_log_every_tenth_and_every_10_s(monkeypatch):
    """Piped: a line at each tenth (11 for 1000 small steps), and one after 10 s of silence."""
    import mbmap.projects.progress as progress
    clock = [0.0]
    monkeypatch.setattr(progress.time, "perf_counter", lambda: clock[0])
    log = _Stream(False)
    bar = Progress("sweep", "candidate", stream=log)
    for done in range(0, 1001):
        bar(done, 1000)
    assert len(log.text.splitlines()) == 11 and "\r" not in log.text
    assert log.text.splitlines()[5].startswith("sweep:  50%")
    slow = _Stream(False)
    bar = Progress("run", stream=slow)
    for k in range(5):
        clock[0] += 5.0                                        # 25 s inside one tenth
        bar(k, 1000)
    assert len(slow.text.splitlines()) == 3                    # t = 5 (first), 15, 25 s
    quiet = _Stream(False)
    bar = Progress("run", stream=quiet, enabled=False)
    bar(500, 1000)
    bar.close()
    assert quiet.text == ""


def test_subprocess_end_to_end(tmp_path):
    p = tmp_path / "sub.h5"
    run = lambda *a: subprocess.run([sys.executable, "-m", "mbmap", *map(str, a)],  # noqa: E731
                                    capture_output=True, text=True, timeout=120)
    r = run("new", p, "--example", "five_bar_arm", "--run")
    assert r.returncode == 0, r.stderr
    r = run("info", p)
    assert r.returncode == 0 and "current" in r.stdout
    r = run("run", p, "--trajectory", "missing")
    assert r.returncode == 2 and r.stdout == ""
    assert r.stderr.strip() == f"mbmap run: error: no trajectory named 'missing' in {p} (trajectories: 'default')"
    r = run("info", tmp_path / "nothing.h5")
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "Traceback" not in r.stderr
