"""Property-based attack on every input kind: structured mutations (a key path set to an odd
value or removed) and byte flips of valid robot descriptions, trajectory specs, CSV files,
sweep definitions, module presets and project files. Every case must either be accepted or
raise an MBMAPError (which the command line prints as one line, exit 2): never another
exception, never a hang.

Seeded and derandomized, so a run is repeatable: 2,100 cases in the normal run. Set
MBMAP_SOAK=N for N times as many (a soak run, e.g. MBMAP_SOAK=50 overnight).
"""
from __future__ import annotations

import collections
import copy
import json
import os
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from mbmap.engine.errors import MBMAPError
from mbmap.module_library import presets
from mbmap.module_library.robot import RobotSpec
from mbmap.projects import csv_io, h5file, info, memory, robot_json, runner, sweep_spec
from mbmap.projects.project import TrajectorySpec

from .conftest import small_project

SOAK = max(1, int(os.environ.get("MBMAP_SOAK", "1") or 1))
CASES = {"robot": 500, "trajectory": 400, "csv": 400, "sweep": 300, "preset": 200, "project": 300}


def _settings(kind):
    return settings(max_examples=CASES[kind] * SOAK, derandomize=True, deadline=None,
                    database=None, suppress_health_check=list(HealthCheck))


@pytest.fixture(autouse=True)
def small_memory(monkeypatch):
    """200 MB of 'available memory': the size checks refuse what would take long to make."""
    monkeypatch.setattr(memory, "available_memory", lambda: 200 * 10**6)


ODD = st.one_of(
    st.none(), st.booleans(), st.integers(-10**6, 10**6), st.just(10**400), st.just(-1),
    st.just(0), st.floats(allow_nan=True, allow_infinity=True), st.just(1e308), st.just(1e-320),
    st.text(max_size=8), st.just("²"), st.just("\x1b]0;x\x07"),
    st.lists(st.integers(-3, 3), max_size=4), st.lists(st.floats(-1e3, 1e3), max_size=7),
    st.dictionaries(st.text(max_size=4), st.integers(), max_size=2), st.just([[[[[[]]]]]]))


def _paths(node, prefix=()):
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, prefix + (i,))


def mutate(data, doc):
    """A copy of `doc` with a few key paths set to odd values, removed, or given new keys."""
    doc = copy.deepcopy(doc)
    for _ in range(data.draw(st.integers(1, 3))):
        paths = [p for p in _paths(doc) if p]
        if not paths:
            return copy.deepcopy(data.draw(ODD))
        path = data.draw(st.sampled_from(paths))
        parent = doc
        for k in path[:-1]:
            parent = parent[k]
        action = data.draw(st.sampled_from(["set", "set", "set", "delete", "add"]))
        if action == "delete":
            del parent[path[-1]]
        elif action == "add" and isinstance(parent, dict):
            parent[data.draw(st.text(max_size=6))] = copy.deepcopy(data.draw(ODD))
        else:
            parent[path[-1]] = copy.deepcopy(data.draw(ODD))     # st.just values are shared
    return doc


def flip(data, raw: bytes) -> bytes:
    """`raw` with 1-8 bytes replaced, removed or the file cut short."""
    b = bytearray(raw)
    for _ in range(data.draw(st.integers(1, 8))):
        i = data.draw(st.integers(0, max(len(b) - 1, 0)))
        how = data.draw(st.sampled_from(["xor", "xor", "delete", "cut"]))
        if not b:
            break
        if how == "xor":
            b[i] ^= 1 << data.draw(st.integers(0, 7))
        elif how == "delete":
            del b[i]
        else:
            del b[i:]
    return bytes(b)


OUTCOMES = collections.defaultdict(collections.Counter)    # kind -> accepted / refused


@pytest.fixture(scope="module", autouse=True)
def report():
    """With MBMAP_FUZZ_REPORT=FILE, the cases per input kind and their outcomes as JSON."""
    yield
    if os.environ.get("MBMAP_FUZZ_REPORT"):
        with open(os.environ["MBMAP_FUZZ_REPORT"], "w", encoding="utf-8") as f:
            json.dump(OUTCOMES, f, indent=1, sort_keys=True)


def attempt(kind, fn, *args):
    """Call fn: accepted, or an MBMAPError. Anything else fails the property."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            fn(*args)
            outcome = "accepted"
        except MBMAPError as exc:
            assert str(exc).strip(), "an error without a message"
            outcome = "refused"
    OUTCOMES[kind][outcome] += 1
    return outcome


def _json_text(data, doc):
    text = json.dumps(mutate(data, doc) if data.draw(st.booleans()) else doc, allow_nan=True)
    if data.draw(st.booleans()):
        text = flip(data, text.encode()).decode("utf-8", "replace")
    return text


# ---------------------------------------------------------------- robot descriptions
ROBOT = robot_json.to_dict(RobotSpec.from_sequence("2 7 5"))


@_settings("robot")
@given(data=st.data())
def test_robot_descriptions(data):
    text = _json_text(data, ROBOT)
    attempt("robot", lambda: robot_json.loads(text, "robot.json").build())


# ---------------------------------------------------------------- trajectory specs
MODEL = RobotSpec.from_sequence("2 3 5").build()
N = MODEL.n_active
SPECS = [{"kind": "quintic", "params": {"q0": [0.0] * N, "q1": [0.1] * N, "duration": 1.0},
          "rate": 50},
         {"kind": "trapezoidal", "params": {"q0": [0.0] * N, "q1": [0.3] + [0.1] * (N - 1),
                                            "v_max": 1.0, "a_max": 2.0}, "n_samples": 40},
         {"kind": "spline", "params": {"times": [0, 0.5, 1.0],
                                       "waypoints": [[0.0] * N, [0.1] * N, [0.0] * N]}, "rate": 40},
         {"kind": "sinusoid", "params": {"q0": [0.0] * N, "amplitude": 0.1, "frequency": 1.0,
                                         "duration": 1.0, "phase": 0.0}, "rate": 50}]


def _spec(d):
    if not isinstance(d, dict):
        raise MBMAPError("not an object")       # what the file readers refuse first
    return TrajectorySpec(d.get("kind"), d.get("params", {}), d.get("rate"), d.get("n_samples"))


@_settings("trajectory")
@given(data=st.data())
def test_trajectory_specs(data):
    doc = mutate(data, data.draw(st.sampled_from(SPECS)))
    attempt("trajectory", lambda: _spec(doc).generate(MODEL, "t"))


# ---------------------------------------------------------------- CSV trajectories
CSV = ("# sampled motion\ntime [s]," + ",".join(f"q:{n} [rad]" for n in MODEL.active_names) + "\n"
       + "".join(f"{0.01 * i:g}," + ",".join(f"{0.01 * i * (k + 1):g}" for k in range(N)) + "\n"
                 for i in range(8)))


@_settings("csv")
@given(data=st.data())
def test_csv_trajectories(data, tmp_path_factory):
    lines = CSV.splitlines(keepends=True)
    if data.draw(st.booleans()):
        k = data.draw(st.integers(0, len(lines) - 1))
        cells = lines[k].rstrip("\n").split(",")
        c = data.draw(st.integers(0, len(cells) - 1))
        cells[c] = data.draw(st.sampled_from(["", "nan", "inf", "1e400", "-0", "x", "1e308",
                                              "0x10", "²", " ", "1,2", '"a"', "1e-320"]))
        lines[k] = ",".join(cells) + "\n"
    raw = "".join(lines).encode()
    if data.draw(st.booleans()):
        raw = flip(data, raw)
    path = tmp_path_factory.mktemp("csv") / "m.csv"
    path.write_bytes(raw)
    attempt("csv", lambda: csv_io.import_trajectory_csv(path, MODEL.active_names).generate(MODEL))


# ---------------------------------------------------------------- sweep definitions
BASE = RobotSpec.from_sequence("2 8 5")
SWEEP = {"format": "mbmap-sweep", "version": 1, "name": "s", "sequences": ["2 8 5"],
         "grid": {"2.l1": [0.4, 0.5], "payload.mass": {"from": 0, "to": 2, "count": 3}},
         "samples": {"method": "lhs", "count": 4, "seed": 0, "bounds": {"actuators.gear_ratio": [50, 100]}},
         "task": {"trajectories": {"m": SPECS[0]}}, "figures": ["peak_effort", "mass"],
         "effort_limits": [100, 100, 100], "rank_by": "peak_effort", "keep_best": 2,
         "batch_size": 5, "reach_samples": 100}


@_settings("sweep")
@given(data=st.data())
def test_sweep_definitions(data):
    text = _json_text(data, SWEEP)
    attempt("sweep", lambda: sweep_spec.parse(text, BASE, {}, "sweep.json"))


# ---------------------------------------------------------------- module presets
PRESET = {"format": "mbmap-module-preset", "version": 1, "module": "five_bar",
          "params": {"l1": 0.3, "l4": 0.1}}


@_settings("preset")
@given(data=st.data())
def test_module_presets(data, tmp_path_factory):
    path = tmp_path_factory.mktemp("preset") / "p.json"
    path.write_bytes(_json_text(data, PRESET).encode())
    attempt("preset", lambda: presets.load_preset(path))


# ---------------------------------------------------------------- project files
@pytest.fixture(scope="module")
def project_bytes(tmp_path_factory):
    p = small_project(RobotSpec.from_sequence("2 3 5"))
    d = p.trajectories["default"]
    p.trajectories["default"] = TrajectorySpec(d.kind, d.params, n_samples=30)
    path = tmp_path_factory.mktemp("proj") / "p.h5"
    h5file.save_project(p, path)
    runner.run_project(path)
    return path.read_bytes()


def _use_project(path, out):
    project = h5file.load_project(path)
    info.describe(path)
    for name in project.results:
        h5file.read_result(path, name)
        csv_io.export_result_csv(path, name, out)


@_settings("project")
@given(data=st.data())
def test_project_files(data, project_bytes, tmp_path_factory):
    d = tmp_path_factory.mktemp("flip")
    path = d / "p.h5"
    raw = bytearray(project_bytes)
    for _ in range(data.draw(st.integers(1, 4))):      # bit flips anywhere past the superblock
        i = data.draw(st.integers(0, len(raw) - 1))
        raw[i] ^= 1 << data.draw(st.integers(0, 7))
    path.write_bytes(bytes(raw))
    outcome = attempt("project", _use_project, path, d / "out.csv")
    if outcome == "accepted" and (d / "out.csv").exists():
        values = np.loadtxt(d / "out.csv", delimiter=",", skiprows=1, ndmin=2)
        assert np.isfinite(values).all()
