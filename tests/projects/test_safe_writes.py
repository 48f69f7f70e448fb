"""Every write safe: paths as meant (symlinks, read-only files, FIFOs), no litter after kill -9,
no lost update between two processes, a full disk answered cleanly, non-finite numbers and
oversized definitions refused with the quantity and where, control characters escaped."""
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from mbmap.module_library.robot import RobotSpec
from mbmap.projects import analysis_store, h5file, h5results, memory, runner, simulation, sweep_run
from mbmap.projects.project import TrajectorySpec

from .conftest import file_hashes
from .test_sweep import forearm

MBMAP = [sys.executable, "-m", "mbmap"]


def _csv(d, n=5):
    names = h5file.load_project(d / "t3.h5").robot.build().active_names
    path = d / "extra.csv"
    path.write_text("time," + ",".join(names) + "\n"
                    + "".join(f"{0.01 * i},{','.join(['0.01'] * len(names))}\n" for i in range(n)))
    return path


# ---------------------------------------------------------------- paths
def test_saving_through_a_symlink_writes_its_target(t3_file, cli):
    link = t3_file.parent / "link.json"
    target = t3_file.parent / "real.json"
    target.write_text("{}")
    link.symlink_to(target)
    code, _, err = cli("export", t3_file, "--robot-json", link)
    assert code == 0, err
    assert link.is_symlink() and json.loads(target.read_text())["format"] == "mbmap-robot"


def test_read_only_and_non_regular_targets_are_refused(t3_file, cli):
    ro = t3_file.parent / "ro.json"
    ro.write_text("keep")
    ro.chmod(0o444)
    code, _, err = cli("export", t3_file, "--robot-json", ro)
    assert code == 2 and "read-only (mode 0444)" in err and ro.read_text() == "keep"
    fifo = t3_file.parent / "fifo.csv"
    os.mkfifo(fifo)
    code, _, err = cli("export", t3_file, "--csv", fifo)
    assert code == 2 and "not a regular file" in err and "'-'" in err


# ---------------------------------------------------------------- litter
def test_temporaries_of_a_killed_writer_are_removed_by_the_next_command(t3_file):
    p = h5file.load_project(t3_file)
    d = p.trajectories["default"]
    p.trajectories["default"] = TrajectorySpec(d.kind, d.params, n_samples=150_000)
    p.results = {}
    h5file.save_project(p, t3_file)
    proc = subprocess.Popen(MBMAP + ["run", str(t3_file), "-q"], stderr=subprocess.DEVNULL)
    deadline = time.time() + 60
    while time.time() < deadline and not [n for n in os.listdir(t3_file.parent) if ".tmp-" in n]:
        time.sleep(0.05)
    time.sleep(0.5)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    left = [n for n in os.listdir(t3_file.parent) if ".tmp-" in n]
    assert left and str(proc.pid) in left[0]                  # the killed writer's litter
    out = subprocess.run(MBMAP + ["info", str(t3_file)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert not [n for n in os.listdir(t3_file.parent) if ".tmp-" in n]


# ---------------------------------------------------------------- lost updates
def _other_program_imports(path):
    """A second process changes the project: mbmap import-csv adds trajectory 'theirs'."""
    out = subprocess.run(MBMAP + ["import-csv", str(path), str(path.parent / "extra.csv"),
                                  "--name", "theirs"], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr


@pytest.mark.parametrize("command", ["run", "import-csv", "simulate", "analyze", "sweep-define",
                                     "sweep-delete", "window-save"])
def test_a_concurrent_change_is_never_overwritten(t3_file, monkeypatch, cli, command):
    from mbmap.app import bridge
    csv = _csv(t3_file.parent)
    if command == "sweep-delete":
        sweep_run.define_sweep(t3_file, forearm())
    original = h5file.load_project
    calls = []

    def load_then_other_saves(path):
        project = original(path)
        if not calls:                         # after this command read the file
            calls.append(1)
            _other_program_imports(t3_file)
        return project
    from mbmap.projects import sweep_store
    for module in (h5file, runner, simulation, analysis_store, sweep_run, sweep_store):
        monkeypatch.setattr(module, "load_project", load_then_other_saves)
    definition = t3_file.parent / "sweep.json"
    definition.write_text(json.dumps(forearm(name="other")))
    argv = {"run": ["run", t3_file], "import-csv": ["import-csv", t3_file, csv],
            "simulate": ["simulate", t3_file, "--duration", "0.05"],
            "analyze": ["analyze", t3_file, "--reach", "50"],
            "sweep-define": ["sweep", t3_file, "--define", definition, "--serial"],
            "sweep-delete": ["sweep", t3_file, "--delete", "--name", "forearm"]}.get(command)
    if argv is None:                          # the window's save
        doc = h5file.load_project(t3_file)
        with pytest.raises(Exception, match="changed on disk by another program"):
            bridge.save(doc.robot, doc.trajectories, doc, str(t3_file), {})
    else:
        code, _, err = cli(*argv)
        if command == "sweep-define":      # it rereads the file right before each rewrite
            assert code == 0, err
        else:
            assert code == 2 and "changed on disk by another program" in err, err
            assert "keeps the other program's version" in err
    assert "theirs" in original(t3_file).trajectories        # the other program's change stays


# ---------------------------------------------------------------- a full disk
@pytest.fixture
def small_disk(tmp_path):
    mnt = tmp_path / "disk"
    mnt.mkdir()
    try:
        out = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=3m", "tmpfs", str(mnt)],
                             capture_output=True)
    except OSError:
        out = None
    if out is None or out.returncode != 0:
        pytest.skip("cannot mount a tmpfs here (needs root): the full-disk test needs one")
    yield mnt
    subprocess.run(["umount", "-l", str(mnt)])


def test_a_full_disk_is_a_clean_error_on_every_command(small_disk, templates):
    import shutil
    project = small_disk / "p.h5"
    failures = []
    for free_kb in (8, 64, 400, 1200):
        for argv in (["run", project], ["analyze", project, "--reach", "20000"],
                     ["export", project, "--h5", small_disk / "o.h5"],
                     ["export", project, "--csv", small_disk / "o.csv"],
                     ["import-csv", project, templates["t3"].parent / "none.csv"]):
            for f in os.listdir(small_disk):
                os.remove(small_disk / f)
            shutil.copyfile(templates["t3"], project)
            st = os.statvfs(small_disk)
            with open(small_disk / "fill", "wb") as fh:
                fh.write(bytes(max(st.f_bavail * st.f_frsize - free_kb * 1024, 0)))
            before = project.read_bytes()
            out = subprocess.run(MBMAP + [str(a) for a in argv], capture_output=True, text=True)
            if out.returncode not in (0, 2) or "Traceback" in out.stderr or \
                    project.read_bytes() != before and out.returncode != 0 or \
                    [n for n in os.listdir(small_disk) if ".tmp-" in n]:
                failures.append((free_kb, argv[0], out.returncode, out.stderr[-300:]))
    assert not failures, failures


# ---------------------------------------------------------------- numbers and sizes
@pytest.mark.parametrize("spec, fragment", [
    (TrajectorySpec("samples", {"t": np.linspace(0, 1, 20), "q": np.zeros((20, 6)),
                                "qd": np.full((20, 6), 1e155), "qdd": np.zeros((20, 6))}),
     "qd of joint 1_base_revolute/turn is 1e+155 at t = 0 s"),
    (TrajectorySpec("sinusoid", {"q0": [0] * 6, "amplitude": 0.01, "frequency": 1e150,
                                 "duration": 1.0}, rate=100), "beyond ±1e+06"),
    (TrajectorySpec("quintic", {"q0": [0] * 6, "q1": [0.01] * 6, "duration": 1e-150},
                    n_samples=3), "time step 5e-151 s"),
])
def test_non_finite_or_overflowing_inputs_are_refused(t3_file, cli, spec, fragment):
    p = h5file.load_project(t3_file)
    p.add_trajectory("odd", spec)
    h5file.save_project(p, t3_file)
    before = file_hashes(t3_file.parent)
    code, _, err = cli("run", t3_file)
    assert code == 2 and "trajectory 'odd'" in err and fragment in err, err
    assert file_hashes(t3_file.parent) == before


def test_an_evaluation_giving_nan_stops_naming_quantity_module_and_time(t3_file, monkeypatch):
    original = runner.iter_evaluate

    def poisoned(*args, **kw):
        for sl, arrays in original(*args, **kw):
            if sl.start <= 37 < sl.stop:
                arrays = dict(arrays, effort=arrays["effort"].copy())
                arrays["effort"][37 - sl.start, 1] = np.inf
            yield sl, arrays
    monkeypatch.setattr(runner, "iter_evaluate", poisoned)
    before = t3_file.read_bytes()
    with pytest.raises(h5results.NonFiniteResult, match=r"gave inf for effort of 2_seven_bar/A at "
                                                        r"t = 0\.37 s"):
        runner.run_project(t3_file)
    assert t3_file.read_bytes() == before


def test_sizes_are_checked_before_allocating(t3_file, cli, monkeypatch):
    monkeypatch.setattr(memory, "available_memory", lambda: 10**9)
    p = h5file.load_project(t3_file)
    p.add_trajectory("long", TrajectorySpec("quintic", {"q0": [0] * 6, "q1": [0.01] * 6,
                                                        "duration": 3600.0}, rate=10_000))
    h5file.save_project(p, t3_file)
    before = file_hashes(t3_file.parent)
    t0 = time.perf_counter()
    code, _, err = cli("run", t3_file)
    assert code == 2 and "trajectory 'long'" in err and "3.6e+07 samples" in err and "GB of memory" in err
    assert time.perf_counter() - t0 < 5
    for bad in ({"grid": {"2.l1": {"from": 0.5, "to": 0.7, "count": 10**12}}},
                {"reach_samples": 10**9}):
        definition = t3_file.parent / "big.json"
        definition.write_text(json.dumps(forearm(**bad)))
        code, _, err = cli("sweep", t3_file, "--define", definition, "--serial")
        assert code == 2 and "more than this MBMAP handles" in err, err
        definition.unlink()
    assert file_hashes(t3_file.parent) == before            # a refused definition changes nothing
    code, _, err = cli("analyze", t3_file, "--reach", str(10**9))
    assert code == 2 and "--reach" in err and "of memory" in err


# ---------------------------------------------------------------- journals, clusters, text
def test_an_empty_or_torn_journal_is_recovered(t3_fresh, cli):
    from mbmap.projects.sweep_journal import journal_path
    sweep_run.define_sweep(t3_fresh, forearm())
    journal = journal_path(t3_fresh, "forearm")
    open(journal, "w").close()                                 # a full disk left 0 bytes
    code, _, err = cli("sweep", t3_fresh, "--serial", "-q")
    assert code == 0 and "cut short" in err, err
    sweep_run.define_sweep(t3_fresh, forearm(), restart=True)
    sweep_run.run_sweep(t3_fresh, serial=True, cancel=lambda: True)
    from mbmap.projects.sweep_journal import Journal
    defn = sweep_run.parse(sweep_run._stored(t3_fresh, "forearm")[0], None)
    j = Journal(journal, defn.sha256)
    j.append([{"index": 17, "status": "ok", "reason": "", "figures": {}, "peak_effort": [],
               "seconds": 0.0}])
    with open(journal, "ab") as f:
        f.write(b'{"index": 16, "stat')                     # torn mid-record
    with pytest.warns(RuntimeWarning, match="kept the records up to its last whole line"):
        assert 17 in j.read()
    assert open(journal, "rb").read().endswith(b"}\n")


def test_a_local_sweep_cluster_admits_no_stranger_and_no_dashboard():
    import socket

    from distributed import Client
    from distributed.security import Security
    def listening(port):
        with socket.socket() as s:
            return s.connect_ex(("127.0.0.1", port)) == 0
    busy = listening(8787)                  # another cluster of this session or machine
    client, cluster = sweep_run._client(None, 1)
    try:
        assert cluster.scheduler_address.startswith("tls://127.0.0.1:")
        http_ports = {sock.getsockname()[1] for sock in cluster.scheduler.http_server._sockets.values()}
        assert 8787 not in http_ports and (busy or not listening(8787))
        for security in (None, Security.temporary()):           # no TLS, or other credentials
            with pytest.raises((OSError, TimeoutError, TypeError, ValueError)):
                Client(cluster.scheduler_address, security=security, timeout="3s")
        assert client.submit(sum, [1, 2]).result() == 3
    finally:
        client.close()
        cluster.close()


def test_names_from_files_are_printed_with_control_characters_escaped(tmp_path, cli):
    import dataclasses
    robot = dataclasses.replace(RobotSpec.from_sequence("2 3 5"), name="arm\x1b]0;owned\x07\x1b[2J")
    from .conftest import small_project
    h5file.save_project(small_project(robot), tmp_path / "p.h5")
    code, out, _ = cli("info", tmp_path / "p.h5")
    assert code == 0 and "\x1b" not in out and "\x07" not in out
    assert "arm\\x1b]0;owned\\x07\\x1b[2J" in out
