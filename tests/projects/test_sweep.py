"""Design sweeps: definitions, candidates, serial and Dask runs (a LocalCluster of processes on
loopback), a worker killed mid-sweep, resume after an interruption (a cancelled run and a
killed process), failures recorded with their reasons, and the table in the project file."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from dataclasses import replace

import h5py
import numpy as np
import pytest

from mbmap.engine.errors import AssemblyError, ProjectFileError
from mbmap.engine.evaluate import evaluate
from mbmap.engine.measures import reach
from mbmap.engine.sizing import sizing_figures
from mbmap.projects import h5file
from mbmap.projects.sweep_journal import Journal, journal_path
from mbmap.projects.sweep_run import define_sweep, run_sweep
from mbmap.projects.sweep_spec import SweepError, parse
from mbmap.projects.sweep_store import pareto_front, read_sweep

from .conftest import file_hashes

distributed = pytest.importorskip("distributed")

LIMITS = [200, 300, 200, 20, 20, 10]


def forearm(**extra) -> dict:
    """3 × 3 grid over the seven-bar's l1 and r6 (the loop only closes where they are equal)
    times 2 payload samples: 18 candidates, some failing, some over the effort limits."""
    return {"name": "forearm", "grid": {"2.l1": [0.5, 0.6, 0.7],
                                        "2.r6": {"from": 0.5, "to": 0.7, "count": 3}},
            "samples": {"method": "lhs", "count": 2, "seed": 3, "bounds": {"payload.mass": [0, 12]}},
            "effort_limits": LIMITS, "batch_size": 2, "keep_best": 2,
            "figures": ["peak_effort", "rms_effort", "energy_drawn", "peak_pin_force", "reach", "mass"],
            **extra}


@pytest.fixture(scope="module")
def client():
    """Two worker processes on loopback, one thread each."""
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       host="127.0.0.1", dashboard_address=None,
                                       silence_logs=40)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


@pytest.fixture
def serial_table(t3_fresh):
    define_sweep(t3_fresh, forearm())
    run_sweep(t3_fresh, serial=True)
    return read_sweep(t3_fresh)


# ---------------------------------------------------------------- definitions
def test_candidates_cover_the_product_in_order(t3_fresh):
    project = h5file.load_project(t3_fresh)
    d = parse(forearm(sequences=["2 8 5", "base_revolute seven_bar wrist"]), project.robot,
              project.trajectories)
    assert d.n_candidates == 2 * 3 * 3 * 2
    labels, values = d.table_values()
    assert values.shape == (36, 3)
    for i in (0, 5, 17, 18, 35):
        c = d.candidate(i)
        assert c.sequence == labels[i]
        assert [c.values[t.text] for t in d.targets] == list(values[i])
        m = c.robot.modules[1].params
        assert (m["l1"], m["r6"]) == (values[i, 0], values[i, 1])
        assert c.robot.payload.mass == values[i, 2]
    grid = {tuple(v) for v in values[:18, :2]}
    assert len(grid) == 9                                   # every grid point appears


def test_latin_hypercube_has_one_sample_per_stratum(t3_fresh):
    project = h5file.load_project(t3_fresh)
    d = parse({"samples": {"count": 50, "seed": 7, "bounds": {"2.l1": [0.5, 0.7],
                                                              "payload.mass": [0, 10]}}},
              project.robot, project.trajectories)
    lo, hi = d.sample_bounds.T
    strata = np.floor((d.samples - lo) / (hi - lo) * 50).astype(int)
    for k in range(2):
        assert sorted(strata[:, k]) == list(range(50))


@pytest.mark.parametrize("change, words", [
    ({"colour": 1}, "unknown key(s) colour"),
    ({"grid": {"2.nonsense": [1]}}, "no parameter 'nonsense'"),
    ({"grid": {"9.l1": [1]}}, "only 3 modules"),
    ({"grid": {"2.l1": [0.5, 99.0]}}, "outside its bounds"),
    ({"grid": {"2.l1": []}}, "non-empty list"),
    ({"grid": {"2.l1": {"from": 0.5, "to": 0.6}}}, "a range is"),
    ({"grid": {"elbow_revolute.L_out": [0.5]}}, "no candidate structure has that module type"),
    ({"samples": {"count": 5, "bounds": {"payload.mass": [5, 1]}}}, "above high"),
    ({"samples": {"count": 0, "bounds": {"payload.mass": [0, 1]}}}, "samples.count"),
    ({"samples": {"method": "sobol", "count": 4, "bounds": {"payload.mass": [0, 1]}}}, "'lhs' or 'random'"),
    ({"figures": ["peak_effort", "beauty"]}, "unknown figure 'beauty'"),
    ({"rank_by": "reach", "figures": ["peak_effort"]}, "not among the figures"),
    ({"task": {"trajectories": ["fast"]}}, "no trajectory 'fast'"),
    ({"task": {"tool_points": [[0, 0, 1]]}}, "at least two points"),
    ({"effort_limits": [1, -2]}, "positive"),
    ({"sequences": ["2 8 99"]}, "sequences[0]"),
    ({"grid": {"actuator0.gear_ratio": [1]}}, "counted from 1"),
    ({"grid": {"actuator9.gear_ratio": [2]}}, "has only 6 active joints"),
    ({"grid": {"actuators.gear_ratio": [0, 5]}}, "must not be zero"),
    ({"keep_best": float("nan")}, "keep_best"),
    ({"name": "a/b"}, "sweep name 'a/b' is not allowed"),
    ({"name": 7}, "sweep name 7 is not allowed"),
])
def test_bad_definitions_say_what_is_wrong(t3_fresh, change, words):
    project = h5file.load_project(t3_fresh)
    with pytest.raises(SweepError) as info:
        parse({**forearm(), **change}, project.robot, project.trajectories, "sw.json")
    assert words in str(info.value) and "sw.json" in str(info.value)


def test_bad_definition_on_the_command_line_changes_no_file(t3_fresh, tmp_path, cli):
    bad = tmp_path / "bad.json"
    bad.write_text('{"name": "x", "grid": {"2.l1": [0.5,')
    before = file_hashes(tmp_path)
    code, _, err = cli("sweep", t3_fresh, "--define", bad, "--serial")
    assert code == 2 and "not valid JSON" in err and "bad.json" in err
    assert file_hashes(tmp_path) == before
    out_of_bounds = tmp_path / "far.json"
    out_of_bounds.write_text(json.dumps(forearm(grid={"2.l1": [0.5, 99.0]})))
    before = file_hashes(tmp_path)
    code, _, err = cli("sweep", t3_fresh, "--define", out_of_bounds, "--serial")
    assert code == 2 and "far.json: parameter '2.l1': value 99 m is outside its bounds" in err
    assert file_hashes(tmp_path) == before
    code, _, err = cli("sweep", t3_fresh, "--serial")
    assert code == 2 and "no sweep is defined" in err


def test_changed_definition_needs_restart(t3_fresh):
    define_sweep(t3_fresh, forearm())
    run_sweep(t3_fresh, serial=True, cancel=lambda: True)      # one batch recorded
    with pytest.raises(SweepError, match="--restart"):
        define_sweep(t3_fresh, forearm(keep_best=3))
    assert read_sweep(t3_fresh).n_evaluated == 2                # nothing lost
    define_sweep(t3_fresh, forearm(keep_best=3), restart=True)
    assert read_sweep(t3_fresh).n_evaluated == 0


# ---------------------------------------------------------------- figures
def test_figures_match_a_direct_evaluation(t3_fresh, serial_table):
    """A candidate's stored figures equal the engine's on the same robot, built by hand."""
    project = h5file.load_project(t3_fresh)
    i = int(np.nonzero(serial_table.status == "ok")[0][0])
    l1, r6, mass = serial_table.parameters[i]
    robot = project.robot.with_param(1, "l1", l1).with_param(1, "r6", r6)
    robot = replace(robot, payload=replace(robot.payload, mass=mass))
    model = robot.build()
    traj = project.trajectories["default"].generate(model)
    fig = sizing_figures(evaluate(model, traj.t, traj.q, traj.qd, traj.qdd))
    expect = {"peak_effort": fig["peak_effort"].max(), "rms_effort": fig["rms_effort"].max(),
              "energy_drawn": fig["energy_drawn"].sum(), "peak_pin_force": fig["peak_pin_force"].max(),
              "reach": reach(model, 500), "mass": model.mass.sum()}
    for name, value in expect.items():
        assert serial_table.figure(name)[i] == pytest.approx(value, rel=1e-12), name
    np.testing.assert_allclose(serial_table.peak_effort[i], fig["peak_effort"], rtol=1e-12)


def test_failures_and_limits_are_recorded_with_reasons(t3_fresh, serial_table):
    """The failed candidates are exactly those whose robot cannot follow the trajectory when
    evaluated directly, and each says why."""
    t = serial_table
    assert t.complete and t.evaluated.all()
    failed = t.status == "failed"
    project = h5file.load_project(t3_fresh)
    direct = []
    for l1, r6, _ in t.parameters:
        model = project.robot.with_param(1, "l1", l1).with_param(1, "r6", r6).build()
        traj = project.trajectories["default"].generate(model)
        try:
            evaluate(model, traj.t, traj.q, traj.qd, traj.qdd)
            direct.append(False)
        except AssemblyError:
            direct.append(True)
    assert np.array_equal(failed, direct) and failed.any()
    for i in np.nonzero(failed)[0]:
        assert "2_seven_bar" in t.reason[i] and "cannot close" in t.reason[i] and "t = " in t.reason[i]
        assert np.all(np.isnan(t.figures[i]))
    over = np.nonzero(t.status == "over_limit")[0]
    assert len(over)
    for i in over:
        assert "> limit" in t.reason[i] and "at t = " in t.reason[i]
        assert np.any(t.peak_effort[i] > LIMITS)


def test_joint_limit_breach_is_a_recorded_failure(t3_fresh):
    define_sweep(t3_fresh, {"name": "limits", "grid": {"2.q1_max": [0.3, 1.3]}})
    run_sweep(t3_fresh, serial=True)
    t = read_sweep(t3_fresh, "limits")
    assert list(t.status) == ["failed", "ok"]
    assert "trajectory 'default'" in t.reason[0] and "t = " in t.reason[0]


def test_best_candidates_keep_their_full_arrays(t3_fresh, serial_table):
    ok = np.isin(serial_table.status, ["ok", "over_limit"])
    order = np.argsort(np.where(ok, serial_table.figure("peak_effort"), np.inf))
    assert [i for _, i, _ in serial_table.best] == list(order[:2])
    with h5py.File(t3_fresh, "r") as f:
        g = f[serial_table.best[0][2]]
        stored = g["default/effort"][()]
        assert json.loads(g.attrs["robot"])["modules"][1]["params"]["l1"] == serial_table.parameters[order[0], 0]
    assert np.max(np.abs(stored), axis=0).max() == pytest.approx(serial_table.figure("peak_effort")[order[0]],
                                                                  rel=1e-12)


def test_tool_point_task_across_structures(t3_fresh):
    """Different module sequences on one tool task, each reaching it by inverse kinematics."""
    pts = [[0.9, 0.2, 0.9], [0.8, -0.3, 1.0], [0.7, 0.0, 1.2]]
    define_sweep(t3_fresh, {"name": "structures", "sequences": ["2 8 5", "2 3 3 5", "2 3 3"],
                            "task": {"tool_points": pts, "duration": 1.0, "rate": 100},
                            "figures": ["peak_effort", "mass"]})
    run_sweep(t3_fresh, serial=True)
    t = read_sweep(t3_fresh, "structures")
    assert list(t.sequence) == ["2 8 5", "2 3 3 5", "2 3 3"]
    assert t.evaluated.all()
    for i in range(3):
        assert t.status[i] != "failed" or "out of reach" in t.reason[i], t.reason[i]
    assert t.status[0] != "failed" and t.status[1] != "failed"


def test_pareto_front_against_brute_force():
    rng = np.random.default_rng(0)
    x, y = rng.random(300), rng.random(300)
    x[:5] = np.nan
    x[10], y[10] = x[11], y[11]                       # a duplicate
    for better in (("min", "min"), ("min", "max"), ("max", "max")):
        s = np.array([1 if b == "min" else -1 for b in better])
        p = np.column_stack([x, y]) * s
        brute = np.array([np.all(np.isfinite(a)) and not np.any(
            np.all(p <= a, axis=1) & np.any(p < a, axis=1)) for a in p])
        assert np.array_equal(pareto_front(x, y, better), brute)


# ---------------------------------------------------------------- Dask
def test_dask_gives_the_serial_figures(t3_fresh, serial_table, client):
    define_sweep(t3_fresh, forearm(), restart=True)
    s = run_sweep(t3_fresh, client=client)
    assert s.complete and s.n_this_run == 18 and s.workers.startswith("dask")
    t = read_sweep(t3_fresh)
    assert np.array_equal(t.status, serial_table.status)
    np.testing.assert_array_equal(t.figures, serial_table.figures)       # NaN where failed
    assert [b[1] for b in t.best] == [b[1] for b in serial_table.best]


def test_stored_sweep_survives_runs_and_saves(t3_fresh, serial_table, cli, tmp_path):
    code, _, _ = cli("run", t3_fresh, "-q")
    assert code == 0
    assert read_sweep(t3_fresh).n_evaluated == 18
    project = h5file.load_project(t3_fresh)
    h5file.save_project(project, tmp_path / "copy.h5")
    assert read_sweep(tmp_path / "copy.h5").n_evaluated == 18
    code, out, _ = cli("info", t3_fresh)
    assert code == 0 and "forearm: 18/18 candidates, complete" in out


def test_resume_after_cancel_evaluates_only_the_rest(t3_fresh, serial_table):
    define_sweep(t3_fresh, forearm(), restart=True)
    calls = []
    s = run_sweep(t3_fresh, serial=True, cancel=lambda: calls.append(1) or len(calls) >= 3)
    assert not s.complete and s.n_evaluated == 6
    assert read_sweep(t3_fresh).n_evaluated == 6
    s = run_sweep(t3_fresh, serial=True)
    assert s.complete and s.n_resumed == 6 and s.n_this_run == 12
    np.testing.assert_array_equal(read_sweep(t3_fresh).figures, serial_table.figures)


def test_resume_after_the_process_is_killed(t3_fresh, serial_table, tmp_path):
    """SIGKILL the command mid-sweep: the project file is intact, the journal holds what was
    done, and the next run evaluates only the rest."""
    definition = tmp_path / "sw.json"
    definition.write_text(json.dumps(forearm(batch_size=1)))
    journal = journal_path(t3_fresh, "forearm")
    proc = subprocess.Popen([sys.executable, "-m", "mbmap", "sweep", str(t3_fresh), "--define",
                             str(definition), "--restart", "--serial", "-q"],
                            cwd=os.path.dirname(os.path.dirname(os.path.dirname(__file__))))
    deadline = time.time() + 60
    while time.time() < deadline and proc.poll() is None:
        if os.path.exists(journal) and len(Journal(journal, read_sweep(t3_fresh).sha256).read()) >= 3:
            break
        time.sleep(0.02)
    assert proc.poll() is None, "the sweep finished before it could be interrupted"
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert h5file.load_project(t3_fresh).robot is not None
    journalled = len(Journal(journal, read_sweep(t3_fresh).sha256).read())
    assert 3 <= journalled < 18
    s = run_sweep(t3_fresh, serial=True)
    assert s.complete and s.n_resumed >= journalled and s.n_this_run == 18 - s.n_resumed
    np.testing.assert_array_equal(read_sweep(t3_fresh).figures, serial_table.figures)
    assert not os.path.exists(journal)


def test_a_killed_worker_still_yields_every_result_once(t3_fresh, serial_table, client):
    define_sweep(t3_fresh, forearm(batch_size=1), restart=True)
    pids = client.run(os.getpid)
    before = set(pids)
    killed = []

    def kill_one(progress):
        if not killed:
            victim, tasks = max(client.processing().items(), key=lambda kv: len(kv[1]))
            os.kill(pids[victim], signal.SIGKILL)
            killed.append(len(tasks))
            time.sleep(0.2)

    s = run_sweep(t3_fresh, client=client, progress=kill_one)
    assert killed and killed[0] >= 1, "the killed worker held no task"
    assert s.complete and not s.errors
    t = read_sweep(t3_fresh)
    assert t.evaluated.all() and s.n_this_run == 18          # each candidate recorded once
    np.testing.assert_array_equal(t.figures, serial_table.figures)
    client.wait_for_workers(2, timeout=30)
    assert set(client.run(os.getpid)) != before              # the nanny replaced the worker



def test_checkpoints_store_the_table_while_running(t3_fresh):
    define_sweep(t3_fresh, forearm())
    seen, checkpoints = [], []
    run_sweep(t3_fresh, serial=True, checkpoint_seconds=0.0,
              progress=lambda p: seen.append((p.done, read_sweep(t3_fresh).n_evaluated)),
              on_checkpoint=lambda: checkpoints.append(read_sweep(t3_fresh).n_evaluated))
    assert checkpoints and checkpoints == sorted(checkpoints) and checkpoints[0] == 2
    stored = [s for _, s in seen]
    assert stored == sorted(stored) and 0 < stored[-1] < 18     # the file filled in as it ran
    assert all(s <= done - 2 for done, s in seen)              # stored after the callback


def test_command_line_define_run_list_delete(t3_fresh, tmp_path, cli):
    definition = tmp_path / "sw.json"
    definition.write_text(json.dumps(forearm()))
    code, out, _ = cli("sweep", t3_fresh, "--define", definition, "--serial")
    assert code == 0 and "18/18 candidates (18 now, 0 resumed" in out and "best 1: candidate" in out
    code, out, _ = cli("sweep", t3_fresh, "--serial")
    assert code == 0 and "already complete" in out
    code, out, _ = cli("sweep", t3_fresh, "--list")
    assert code == 0 and out.strip() == "forearm: 18/18 candidates evaluated"
    exported = tmp_path / "exported.json"
    code, _, _ = cli("sweep", t3_fresh, "--export-definition", exported)
    assert code == 0
    again = parse(exported.read_text(), None, source=str(exported))
    assert again.sha256 == read_sweep(t3_fresh).sha256 and again.n_candidates == 18
    code, _, err = cli("sweep", t3_fresh, "--delete")
    assert code == 2 and "--name" in err
    code, _, _ = cli("sweep", t3_fresh, "--delete", "--name", "forearm")
    assert code == 0
    code, out, _ = cli("sweep", t3_fresh, "--list")
    assert code == 0 and out == ""


def test_a_task_of_several_parts_combines_their_figures(t3_fresh):
    """Peaks over a trajectory and a tool point set together are the larger of the two
    parts' peaks; energies add up."""
    pts = {"tool_points": [[0.9, 0.2, 0.9], [0.8, -0.3, 1.0]], "duration": 1.0, "rate": 100}
    parts = {"traj": {"trajectories": ["default"]}, "tool": pts, "both": [{"trajectories": ["default"]}, pts]}
    tables = {}
    for name, task in parts.items():
        define_sweep(t3_fresh, {"name": name, "grid": {"payload.mass": [0.0, 4.0]}, "task": task,
                                "figures": ["peak_effort", "energy_drawn", "peak_pin_force"]})
        run_sweep(t3_fresh, serial=True, name=name)
        tables[name] = read_sweep(t3_fresh, name)
        assert tables[name].evaluated.all() and not (tables[name].status == "failed").any()
    t, o, b = (tables[k] for k in ("traj", "tool", "both"))
    for fig in ("peak_effort", "peak_pin_force"):
        np.testing.assert_allclose(b.figure(fig), np.maximum(t.figure(fig), o.figure(fig)), rtol=1e-12)
    np.testing.assert_allclose(b.figure("energy_drawn"), t.figure("energy_drawn") + o.figure("energy_drawn"),
                               rtol=1e-12)
    with h5py.File(t3_fresh, "r") as f:
        assert set(f["sweeps/both/best/1"]) == {"default", "tool_task"}


def test_a_damaged_table_is_refused_with_its_path(t3_fresh, serial_table):
    with h5py.File(t3_fresh, "r+") as f:
        g = f["sweeps/forearm"]
        figures = g["figures"][()]
        attrs = {k: v for k, v in g["figures"].attrs.items() if k != "data_sha256"}
        del g["figures"]
        g.create_dataset("figures", data=figures[:-3]).attrs.update(attrs)
    with pytest.raises(ProjectFileError, match=r"sweeps/forearm: damaged sweep table \(figures do not"):
        read_sweep(t3_fresh)


def test_a_new_batch_size_keeps_the_records(t3_fresh, serial_table):
    define_sweep(t3_fresh, forearm(), restart=True)
    run_sweep(t3_fresh, serial=True, cancel=lambda: True)          # 2 of 18 recorded
    define_sweep(t3_fresh, forearm(batch_size=5))
    assert read_sweep(t3_fresh).n_evaluated == 2
    assert read_sweep(t3_fresh).definition().batch_size == 5
    s = run_sweep(t3_fresh, serial=True)
    assert s.complete and s.n_resumed == 2 and s.n_this_run == 16
    np.testing.assert_array_equal(read_sweep(t3_fresh).figures, serial_table.figures)


def test_command_line_on_a_running_scheduler(t3_fresh, serial_table, client, tmp_path, cli):
    """`--scheduler ADDRESS`: the sweep runs on an existing cluster, which stays up after."""
    definition = tmp_path / "sw.json"
    definition.write_text(json.dumps(forearm()))
    address = client.scheduler.address
    code, out, err = cli("sweep", t3_fresh, "--define", definition, "--restart", "--scheduler", address)
    assert code == 0, err
    assert "18/18 candidates (18 now" in out and "on dask (2 workers)" in out
    np.testing.assert_array_equal(read_sweep(t3_fresh).figures, serial_table.figures)
    assert client.submit(sum, [1, 2]).result() == 3


def test_without_dask_the_command_says_how_to_install_it(t3_fresh, tmp_path, cli, monkeypatch):
    definition = tmp_path / "sw.json"
    definition.write_text(json.dumps(forearm()))
    monkeypatch.setitem(sys.modules, "dask.distributed", None)
    code, _, err = cli("sweep", t3_fresh, "--define", definition)
    assert code == 2 and "pip install 'dask[distributed]'" in err
    code, _, _ = cli("sweep", t3_fresh, "--serial", "-q")          # serial needs no Dask
    assert code == 0 and read_sweep(t3_fresh).complete
