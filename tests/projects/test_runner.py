"""The headless runner: results into the file, progress, cancellation, other results kept,
bounded memory for long runs (chunked writes; tracemalloc peak grows with the trajectory's
few arrays, not with the results)."""
import os
import tracemalloc

import numpy as np
import pytest

from mbmap.engine.dynamics import DEFAULT_CHUNK
from mbmap.engine.errors import AssemblyError, ProjectFileError, TrajectoryError
from mbmap.engine.evaluate import evaluate, result_shapes
from mbmap.module_library.catalog import t3_776
from mbmap.module_library.robot import ModuleSpec, RobotSpec
from mbmap.projects import h5file, h5results, runner
from mbmap.projects.project import TrajectorySpec

from .conftest import file_hashes, small_project


def test_run_one_then_all_keeps_other_results(t3_fresh):
    p = h5file.load_project(t3_fresh)
    p.add_trajectory("reach", TrajectorySpec("quintic", {"q0": [0] * 6, "q1": [0.3] * 6, "duration": 0.5},
                                             n_samples=60))
    h5file.save_project(p, t3_fresh)
    seen = []
    info = runner.run_trajectory(t3_fresh, "reach", progress=lambda d, t: seen.append((d, t)))
    assert info.n_samples == 60 and seen[-1] == (60, 60)
    assert list(h5file.load_project(t3_fresh).results) == ["reach"]
    seen.clear()
    out = runner.run_project(t3_fresh, progress=lambda d, t: seen.append((d, t)))
    assert list(out) == ["default", "reach"] and seen[-1] == (261, 261)
    assert all(b[0] > a[0] for a, b in zip(seen, seen[1:]))
    q = h5file.load_project(t3_fresh)
    assert all(q.status(n) == "current" for n in ("default", "reach"))
    model = q.robot.build()
    traj = q.trajectories["reach"].generate(model)
    ref = evaluate(model, traj.t, traj.q, traj.qd, traj.qdd)
    assert np.array_equal(h5file.read_result(t3_fresh, "reach")["pin_force"], ref["pin_force"])


def test_rerun_does_not_grow_the_file(t3_file):
    size = os.path.getsize(t3_file)
    for _ in range(2):
        runner.run_project(t3_file)
    assert abs(os.path.getsize(t3_file) - size) < 4096


def test_cancel_leaves_the_file_as_it_was(t3_file):
    before = file_hashes(t3_file.parent)
    p = h5file.load_project(t3_file)
    d = p.trajectories["default"]
    p.trajectories["default"] = TrajectorySpec(d.kind, d.params, n_samples=3 * DEFAULT_CHUNK)
    h5file.save_project(p, t3_file)
    before = file_hashes(t3_file.parent)
    polls = []
    out = runner.run_project(t3_file, cancel=lambda: polls.append(1) or len(polls) >= 2)
    assert out is None and len(polls) == 2
    assert file_hashes(t3_file.parent) == before


def test_errors_leave_the_file_and_name_the_place(tmp_path):
    p = small_project(RobotSpec((ModuleSpec("five_bar", {"l4": 0.001}),)))
    path = tmp_path / "bad.h5"
    h5file.save_project(p, path)
    before = file_hashes(tmp_path)
    with pytest.raises(AssemblyError, match=rf"^{path}: trajectory 'default': module '1_five_bar': "
                                            r"the loop.* at t = [0-9.]+ s"):
        runner.run_project(path)
    assert file_hashes(tmp_path) == before
    with pytest.raises(ProjectFileError, match="no trajectory named 'nope'"):
        runner.run_trajectory(path, "nope")
    p = small_project(t3_776())
    p.add_trajectory("far", TrajectorySpec("quintic", {"q0": [0] * 6, "q1": [0, 3.0, 0, 0, 0, 0],
                                                       "duration": 1.0}, rate=100))
    h5file.save_project(p, path)
    before = file_hashes(tmp_path)
    with pytest.raises(TrajectoryError, match=r"trajectory 'far': joint '2_seven_bar/A': position .* exceeds "
                                              r"the upper limit 1\.39626 rad at t = 0\.\d+ s"):
        runner.run_project(path)          # 'default' is fine, 'far' fails first: nothing written
    assert file_hashes(tmp_path) == before


def test_file_changed_during_the_run_is_not_clobbered(t3_file, monkeypatch):
    original = h5results.ResultWriter.write

    def write(self, sl, arrays):                    # another program saves meanwhile
        if sl.start == 0 and self.group.file.filename != str(t3_file):
            other = h5file.load_project(t3_file)
            other.add_trajectory("theirs", other.trajectories["default"])
            h5file.save_project(other, t3_file)
        return original(self, sl, arrays)
    monkeypatch.setattr(h5results.ResultWriter, "write", write)
    with pytest.raises(ProjectFileError, match="changed on disk by another program"):
        runner.run_project(t3_file)
    assert not [n for n in os.listdir(t3_file.parent) if ".tmp-" in n]


def _peak_run(path, n_samples):
    p = h5file.load_project(path)
    d = p.trajectories["default"]
    p.trajectories["default"] = TrajectorySpec(d.kind, d.params, n_samples=n_samples)
    p.results = {}
    h5file.save_project(p, path)
    tracemalloc.start()
    try:
        runner.run_project(path)
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def test_long_runs_write_in_chunks_with_bounded_memory(t3_fresh, monkeypatch):
    """Every write is one engine chunk, and peak traced memory grows per sample by a small
    fraction of a result's bytes per sample (what holding the results would cost): a run holds
    its trajectory (t, q, qd, qdd: 152 bytes a sample for 6 joints; about 2.7 times that while
    it is generated, which dominates only for far longer runs than these) and one chunk of
    results, never the results."""
    rows = []
    original = h5results.ResultWriter.write

    def write(self, sl, arrays):
        rows.append(sl.stop - sl.start)
        return original(self, sl, arrays)
    monkeypatch.setattr(h5results.ResultWriter, "write", write)
    n1, n2 = 2 * DEFAULT_CHUNK, 8 * DEFAULT_CHUNK
    peak1 = _peak_run(t3_fresh, n1)
    rows.clear()
    peak2 = _peak_run(t3_fresh, n2)
    assert rows == [DEFAULT_CHUNK] * 8
    model = t3_776().build()
    result_bytes = 8 * sum(int(np.prod(s)) for s in result_shapes(model).values())   # ~2.5 kB
    traj_bytes = 8 * (1 + 3 * model.n_active)
    growth = (peak2 - peak1) / (n2 - n1)                      # bytes per sample
    assert growth < 0.15 * result_bytes, (growth, result_bytes)
    assert growth < 3 * traj_bytes, (growth, traj_bytes)
    assert h5file.read_result(t3_fresh, "default", fields=["time"]).n_samples == n2
