"""A design sweep: which candidate robots to evaluate, on which task, for which figures.

The definition is plain JSON (format "mbmap-sweep"), stored in the project file and readable
from a file of its own:

    {"format": "mbmap-sweep", "version": 1, "name": "forearm",
     "sequences": ["2 8 5", "2 3 3 5"],                    # optional: candidate structures
     "grid": {"2.l1": [0.5, 0.6, 0.7],                     # optional: every combination
              "2.r6": {"from": 0.5, "to": 0.7, "count": 3}},
     "samples": {"method": "lhs", "count": 1000, "seed": 0, # optional: "lhs" or "random"
                 "bounds": {"payload.mass": [0, 5]}},
     "task": {"trajectories": ["default"]},                # or {"tool_points": [[x, y, z], ...]},
                                                           # or a list of such objects
     "figures": ["peak_effort", "reach"],                  # optional, default: all
     "effort_limits": [200, 300, 200, 20, 20, 10],         # optional, joint side
     "rank_by": "peak_effort", "keep_best": 5, "batch_size": 20}

The candidates are every combination of sequence × grid point × sample, numbered from 0 in
that order (sequences outermost), so a candidate's number alone rebuilds it: the definition
and the base robot are all a worker needs.

Parameter targets: "<k>.<param>" (module k, counted from 1), "<type>.<param>" (every module of
that type), "payload.mass", "payload.com_x|y|z", "actuators.<field>" (every actuator) or
"actuator<j>.<field>" (active joint j from 1), with <field> one of gear_ratio, rotor_inertia,
viscous, coulomb (projects.sweep_targets). Values are SI (m, rad, kg).
"""
from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, replace

import numpy as np

from mbmap.engine.errors import MBMAPError
from mbmap.module_library.registry import lookup
from mbmap.module_library.robot import RobotSpec

from . import json_text, robot_json
from .atomic import atomic_path
from .project import check_name
from .memory import check_memory
from .sweep_targets import MAX_COUNT, SweepError, Target, count, fail, number
from .trajectory_spec import KINDS, TrajectorySpec

FORMAT, VERSION = "mbmap-sweep", 1
MAX_REACH_SAMPLES = 10**6        # poses of one candidate's reach estimate
_KEYS = {"format", "version", "name", "robot", "sequences", "grid", "samples", "task", "figures",
         "effort_limits", "speed_limits", "rank_by", "keep_best", "batch_size", "reach_samples"}
_SAMPLE_KEYS = {"method", "count", "seed", "bounds"}
_TASK_KEYS = {"trajectories", "tool_points", "tool_euler", "duration", "rate"}

# name -> (unit, description, better: "min" or "max")
FIGURES = {
    "peak_effort": ("N m", "largest peak actuator effort (joint side)", "min"),
    "rms_effort": ("N m", "largest RMS actuator effort", "min"),
    "peak_speed": ("rad/s", "largest peak joint speed", "min"),
    "peak_power": ("W", "largest peak actuator power", "min"),
    "energy_drawn": ("J", "energy drawn by all actuators, summed over the task", "min"),
    "peak_pin_force": ("N", "largest linkage cut (pin) force", "min"),
    "peak_joint_force": ("N", "largest joint reaction force, linkage pins included", "min"),
    "peak_interface_force": ("N", "largest force at a module interface", "min"),
    "peak_interface_moment": ("N m", "largest moment at a module interface", "min"),
    "reach": ("m", "farthest tool point from the base origin over the joint ranges", "max"),
    "mass": ("kg", "total mass of the robot's bodies (payload excluded)", "min"),
    "min_manipulability": ("m^3", "smallest translational manipulability along the task", "max"),
}


@dataclass(frozen=True)
class Task:
    """Part of what every candidate does: joint-space trajectories (name -> TrajectorySpec), or
    a tool point set `tool_name`: points (K, 3) [m] in W (optional X-Y-Z Euler orientations
    (K, 3) [rad]) reached by inverse kinematics and visited over `duration` [s] at `rate` [Hz]."""

    trajectories: dict
    tool_points: np.ndarray | None = None
    tool_euler: np.ndarray | None = None
    duration: float = 2.0
    rate: float = 500.0
    tool_name: str = "tool_task"

    @property
    def names(self) -> list:
        return list(self.trajectories) if self.tool_points is None else [self.tool_name]


@dataclass(frozen=True)
class Candidate:
    """Candidate `index`: its robot, the sequence label (module numbers, e.g. "2 8 5") and the
    varied values (target -> SI)."""

    index: int
    robot: RobotSpec
    sequence: str
    values: dict


class SweepDefinition:
    """A parsed, checked sweep definition over a base robot (see the module docstring).

    Attributes: name, base (RobotSpec), sequences [(label, RobotSpec)], targets [Target],
    grid [(Target, values (k,))], sample_targets [Target], samples (n_samples, d) SI values,
    tasks [Task], figures [names], effort_limits / speed_limits (n_a,) or None, rank_by,
    keep_best, batch_size, reach_samples, n_candidates, text (canonical JSON), sha256 (of the
    canonical JSON without batch_size: a new batch size keeps the records)."""

    def __init__(self, data: dict, base: RobotSpec, project_trajectories: dict | None = None,
                 source: str = "sweep definition"):
        if not isinstance(data, dict):
            raise SweepError(f"{source}: expected a JSON object, got {type(data).__name__}")
        unknown = sorted(set(data) - _KEYS)
        if unknown:
            raise SweepError(f"{source}: unknown key(s) {', '.join(unknown)} (known: "
                             f"{', '.join(sorted(_KEYS))})")
        if data.get("format", FORMAT) != FORMAT:
            fail(source, "format", f"expected {FORMAT!r}, got {data.get('format')!r}")
        if data.get("version", VERSION) != VERSION:
            fail(source, "version", f"this MBMAP reads version {VERSION}, got {data.get('version')!r}")
        self.source = source
        self.name = data.get("name", "sweep")
        try:
            check_name(self.name, "sweep")
        except MBMAPError as exc:
            fail(source, "name", str(exc))
        if data.get("robot") is not None:
            base = robot_json.from_dict(data["robot"], f"{source}: robot")
        if base is None:
            fail(source, "robot", "no base robot: give one, or define the sweep in a project")
        self.base = base
        self._parse_sequences(data.get("sequences"))
        self._parse_grid(data.get("grid", {}))
        self._parse_samples(data.get("samples"))
        self.targets = [t for t, _ in self.grid] + self.sample_targets
        names = [t.text for t in self.targets]
        if len(set(names)) != len(names):
            fail(source, "grid/samples", "a parameter is varied twice: "
                  + ", ".join(sorted({n for n in names if names.count(n) > 1})))
        for label, robot in self.sequences:
            for t in self.targets:
                t.check_robot(robot, source)
        for t in self.targets:
            if not any(t.check_robot(r, source) for _, r in self.sequences):
                fail(source, f"parameter {t.text!r}", "no candidate structure has that module type")
        self._check_values()
        self.tasks = self._parse_task(data.get("task"), project_trajectories or {})
        self._parse_figures(data)
        self.n_candidates = len(self.sequences) * self.n_grid * max(len(self.samples), 1)
        if self.n_candidates > MAX_COUNT:
            fail(source, "grid/samples/sequences", f"{self.n_candidates:,} candidates is more "
                 f"than this MBMAP handles ({MAX_COUNT:,})")
        columns = len(self.targets) + len(self.figures) + 16      # table columns and records
        check_memory(self.n_candidates * columns * 8.0 * 4, f"{source}: the table of "
                     f"{self.n_candidates:,} candidates", SweepError)
        canonical = dict(data, format=FORMAT, version=VERSION, name=self.name,
                         robot=robot_json.to_dict(self.base, full=True), task=self._task_json())
        try:
            self.text = json.dumps(canonical, sort_keys=True, allow_nan=False)
        except ValueError:
            raise SweepError(f"{source}: a value is not a finite number (NaN or infinity)") from None
        # what the records depend on: everything but how the candidates are batched
        what = {k: v for k, v in canonical.items() if k != "batch_size"}
        self.sha256 = hashlib.sha256(json.dumps(what, sort_keys=True).encode("utf-8")).hexdigest()

    # parsing ---------------------------------------------------------------------------
    def _parse_sequences(self, seqs):
        if seqs is None:
            self.sequences = [(_numbers(self.base), self.base)]
            return
        if not isinstance(seqs, list) or not seqs:
            fail(self.source, "sequences", "expected a non-empty list of module sequences")
        self.sequences = []
        for k, s in enumerate(seqs):
            if not isinstance(s, (str, list)) or (isinstance(s, list) and not all(
                    isinstance(x, (str, int)) and not isinstance(x, bool) for x in s)):
                fail(self.source, f"sequences[{k}]", "expected module numbers or names, e.g. "
                     f"\"2 8 5\", got {s!r}"[:200])
            try:
                spec = RobotSpec.from_sequence(s)
            except MBMAPError as exc:
                fail(self.source, f"sequences[{k}]", str(exc))
            robot = replace(self.base, modules=spec.modules, connections=spec.connections,
                            actuators=None, name=_numbers(spec))
            self.sequences.append((robot.name, robot))

    def _parse_grid(self, grid):
        if not isinstance(grid, dict):
            fail(self.source, "grid", "expected an object: parameter -> values")
        self.grid = []
        for text, spec in grid.items():
            key = f"grid[{text!r}]"
            if isinstance(spec, dict):
                if set(spec) != {"from", "to", "count"}:
                    fail(self.source, key, "a range is {\"from\": a, \"to\": b, \"count\": n}")
                values = np.linspace(number(spec["from"], self.source, key + ".from"),
                                     number(spec["to"], self.source, key + ".to"),
                                     count(spec["count"], self.source, key + ".count"))
            elif isinstance(spec, list) and spec:
                values = np.array([number(v, self.source, f"{key}[{i}]") for i, v in enumerate(spec)])
            else:
                fail(self.source, key, "expected a non-empty list of values or a range object")
            self.grid.append((Target.parse(text, self.source), values))
        self.n_grid = math.prod(len(v) for _, v in self.grid)
        if self.n_grid > MAX_COUNT:
            fail(self.source, "grid", f"{self.n_grid:,} grid points is more than this MBMAP "
                 f"handles ({MAX_COUNT:,})")

    def _parse_samples(self, spec):
        self.sample_targets, self.samples = [], np.zeros((0, 0))
        self.sample_bounds = np.zeros((0, 2))
        if spec is None:
            return
        if not isinstance(spec, dict) or set(spec) - _SAMPLE_KEYS or "bounds" not in spec:
            fail(self.source, "samples", "expected {\"method\": \"lhs\" or \"random\", "
                  "\"count\": n, \"seed\": s, \"bounds\": {parameter: [low, high]}}")
        method = spec.get("method", "lhs")
        if method not in ("lhs", "random"):
            fail(self.source, "samples.method", f"expected 'lhs' or 'random', got {method!r}")
        n = count(spec.get("count"), self.source, "samples.count")
        seed = count(spec.get("seed", 0), self.source, "samples.seed", 0)
        bounds = spec["bounds"]
        if not isinstance(bounds, dict) or not bounds:
            fail(self.source, "samples.bounds", "expected a non-empty object: parameter -> [low, high]")
        lo_hi = []
        for text, b in bounds.items():
            key = f"samples.bounds[{text!r}]"
            if not isinstance(b, list) or len(b) != 2:
                fail(self.source, key, "expected [low, high]")
            lo, hi = (number(x, self.source, key) for x in b)
            if not lo <= hi:
                fail(self.source, key, f"low {lo:g} is above high {hi:g}")
            self.sample_targets.append(Target.parse(text, self.source))
            lo_hi.append((lo, hi))
        self.sample_bounds = np.array(lo_hi)
        d = len(lo_hi)
        if method == "lhs":
            from scipy.stats import qmc
            unit = qmc.LatinHypercube(d=d, seed=seed).random(n)
        else:
            unit = np.random.default_rng(seed).random((n, d))
        self.samples = self.sample_bounds[:, 0] + unit * np.diff(self.sample_bounds, axis=1)[:, 0]

    def _check_values(self):
        for target, values in self.grid + [(t, self.sample_bounds[i])
                                           for i, t in enumerate(self.sample_targets)]:
            for _, robot in self.sequences:
                if not target.check_robot(robot, self.source):
                    continue
                lo, hi, unit = target.bounds(robot)
                bad = values[(values < lo) | (values > hi)]
                if bad.size:
                    fail(self.source, f"parameter {target.text!r}", f"value {bad[0]:g} {unit} is "
                          f"outside its bounds [{lo:g}, {hi:g}] {unit}")
                if target.kind == "actuator" and target.name == "gear_ratio" and np.any(values == 0):
                    fail(self.source, f"parameter {target.text!r}", "a gear ratio must not be zero")

    def _parse_task(self, task, project_trajectories) -> list:
        """[Task]: one per task object (the key "task" holds one object or a list of them)."""
        if task is None:
            task = {"trajectories": ["default"]}
        items = task if isinstance(task, list) and task else [task]
        out = []
        for k, item in enumerate(items):
            key = "task" if len(items) == 1 and not isinstance(task, list) else f"task[{k}]"
            n_tool = sum(t.tool_points is not None for t in out)
            out.append(self._parse_one_task(item, key, project_trajectories,
                                            "tool_task" if n_tool == 0 else f"tool_task_{n_tool + 1}"))
        names = [n for t in out for n in t.names]
        if len(set(names)) != len(names):
            fail(self.source, "task", "a trajectory appears twice in the task")
        return out

    def _parse_one_task(self, task, key, project_trajectories, tool_name) -> Task:
        if not isinstance(task, dict) or set(task) - _TASK_KEYS:
            fail(self.source, key, "expected {\"trajectories\": [names] or {name: spec}} or "
                  "{\"tool_points\": [[x, y, z], ...], \"duration\": s, \"rate\": Hz}, or a list of them")
        if ("trajectories" in task) == ("tool_points" in task):
            fail(self.source, key, "give either 'trajectories' or 'tool_points'")
        if "trajectories" in task:
            trajs = task["trajectories"]
            out = {}
            if isinstance(trajs, list) and trajs:
                for name in trajs:
                    if name not in project_trajectories:
                        fail(self.source, f"{key}.trajectories", f"the project has no trajectory "
                              f"{name!r} (has: {', '.join(map(repr, project_trajectories)) or 'none'})")
                    out[name] = project_trajectories[name]
            elif isinstance(trajs, dict) and trajs:
                for name, spec in trajs.items():
                    out[str(name)] = _trajectory_from_json(spec, f"{self.source}: {key}.trajectories[{name!r}]")
            else:
                fail(self.source, f"{key}.trajectories", "expected a non-empty list of project "
                      "trajectory names or an object name -> trajectory spec")
            return Task(out)
        try:
            pts = np.array(task["tool_points"], dtype=float)
        except (TypeError, ValueError):
            pts = None
        if pts is None or pts.ndim != 2 or pts.shape[1] != 3 or len(pts) < 2 or not np.all(np.isfinite(pts)):
            fail(self.source, f"{key}.tool_points", "expected at least two points [x, y, z] [m]")
        euler = None
        if task.get("tool_euler") is not None:
            try:
                euler = np.array(task["tool_euler"], dtype=float)
            except (TypeError, ValueError):
                euler = None
            if euler is None or euler.shape != pts.shape or not np.all(np.isfinite(euler)):
                fail(self.source, f"{key}.tool_euler", "expected one X-Y-Z Euler triple [rad] per tool point")
        duration = number(task.get("duration", 2.0), self.source, f"{key}.duration")
        rate = number(task.get("rate", 500.0), self.source, f"{key}.rate")
        if duration <= 0 or rate <= 0:
            fail(self.source, key, "duration and rate must be positive")
        return Task({}, pts, euler, duration, rate, tool_name)

    def _task_json(self) -> list:
        out = []
        for t in self.tasks:
            if t.tool_points is None:
                out.append({"trajectories": {n: _trajectory_to_json(s) for n, s in t.trajectories.items()}})
                continue
            d = {"tool_points": t.tool_points.tolist(), "duration": t.duration, "rate": t.rate}
            if t.tool_euler is not None:
                d["tool_euler"] = t.tool_euler.tolist()
            out.append(d)
        return out

    def _parse_figures(self, data):
        figs = data.get("figures", list(FIGURES))
        if not isinstance(figs, list) or not figs:
            fail(self.source, "figures", "expected a non-empty list of figure names")
        for f in figs:
            if not isinstance(f, str) or f not in FIGURES:
                fail(self.source, "figures", f"unknown figure {f!r} (known: {', '.join(FIGURES)})")
        self.figures = list(dict.fromkeys(figs))
        self.rank_by = data.get("rank_by", self.figures[0])
        if not isinstance(self.rank_by, str) or self.rank_by not in self.figures:
            fail(self.source, "rank_by", f"{self.rank_by!r} is not among the figures computed")
        self.keep_best = count(data.get("keep_best", 5), self.source, "keep_best", 0)
        self.batch_size = count(data.get("batch_size", 20), self.source, "batch_size")
        self.reach_samples = count(data.get("reach_samples", 500), self.source, "reach_samples",
                                   highest=MAX_REACH_SAMPLES)
        for key in ("effort_limits", "speed_limits"):
            v = data.get(key)
            if v is not None:
                if not isinstance(v, list) or not v:
                    fail(self.source, key, "expected a list of positive numbers, one per active joint")
                v = np.array([number(x, self.source, key) for x in v])
                if np.any(v <= 0):
                    fail(self.source, key, "limits must be positive")
            setattr(self, key, v)

    # candidates ------------------------------------------------------------------------
    def candidate(self, index: int) -> Candidate:
        """Candidate `index` (0 ≤ index < n_candidates): its RobotSpec (ModelError if a value
        does not apply), sequence label and varied values."""
        if not 0 <= index < self.n_candidates:
            raise SweepError(f"{self.source}: candidate {index} does not exist "
                             f"(0 to {self.n_candidates - 1})")
        n_samples = max(len(self.samples), 1)
        seq, rest = divmod(index, self.n_grid * n_samples)
        g, s = divmod(rest, n_samples)
        label, robot = self.sequences[seq]
        values = {}
        sizes = [len(v) for _, v in self.grid]
        for (target, vals), i in zip(self.grid, np.unravel_index(g, sizes) if sizes else ()):
            values[target.text] = float(vals[i])
        for k, target in enumerate(self.sample_targets):
            values[target.text] = float(self.samples[s, k])
        for target in self.targets:
            if target.check_robot(robot, self.source):
                robot = target.apply(robot, values[target.text])
        return Candidate(index, replace(robot, name=f"{self.name} #{index}"), label, values)

    def table_values(self):
        """Every candidate's sequence label (n_candidates,) and varied values (n_candidates,
        n_targets) [SI], in candidate order; NaN where a target's module type is not in the
        candidate's structure."""
        n_samples = max(len(self.samples), 1)
        idx = np.arange(self.n_candidates)
        seq, rest = np.divmod(idx, self.n_grid * n_samples)
        g, s = np.divmod(rest, n_samples)
        columns = []
        if self.grid:
            for (target, vals), i in zip(self.grid, np.unravel_index(g, [len(v) for _, v in self.grid])):
                columns.append(vals[i])
        for k in range(len(self.sample_targets)):
            columns.append(self.samples[s, k])
        values = np.column_stack(columns) if columns else np.zeros((self.n_candidates, 0))
        for k, target in enumerate(self.targets):
            for j, (_, robot) in enumerate(self.sequences):
                if not target.check_robot(robot, self.source):
                    values[seq == j, k] = np.nan
        labels = np.array([label for label, _ in self.sequences], dtype=object)[seq]
        return labels, values

    def batches(self, indices):
        """`indices` in runs of batch_size (lists)."""
        indices = list(indices)
        return [indices[k:k + self.batch_size] for k in range(0, len(indices), self.batch_size)]


def _numbers(robot: RobotSpec) -> str:
    """The robot's module numbers from the base out, e.g. "2 8 5": a sequence's label."""
    return " ".join(str(lookup(m.type).number) for m in robot.modules)


def _trajectory_to_json(spec: TrajectorySpec) -> dict:
    d = spec.to_json()
    if spec.kind == "samples":
        d["params"] = {k: np.asarray(v).tolist() for k, v in spec.params.items()}
    return d


def _trajectory_from_json(d, where) -> TrajectorySpec:
    if not isinstance(d, dict) or set(d) - {"kind", "params", "rate", "n_samples"}:
        raise SweepError(f"{where}: expected a trajectory spec {{kind, params, rate or n_samples}}")
    if not isinstance(d.get("kind"), str) or d.get("kind") not in KINDS:
        raise SweepError(f"{where}: unknown trajectory kind {d.get('kind')!r} (known: {', '.join(KINDS)})")
    if not isinstance(d.get("params", {}), dict):
        raise SweepError(f"{where}.params: expected an object of parameters")
    try:
        return TrajectorySpec(d["kind"], dict(d.get("params", {})), d.get("rate"), d.get("n_samples"))
    except MBMAPError as exc:
        raise SweepError(f"{where}: {exc}") from None


def parse(text_or_dict, base: RobotSpec, project_trajectories=None,
          source: str = "sweep definition") -> SweepDefinition:
    """A SweepDefinition from JSON text or an already parsed dict."""
    if isinstance(text_or_dict, str):
        text_or_dict = json_text.loads(text_or_dict, source, SweepError)
    try:
        return SweepDefinition(text_or_dict, base, project_trajectories, source)
    except RecursionError:
        raise SweepError(f"{source}: nested too deeply") from None


def write_definition(text: str, path) -> None:
    """Write a definition's JSON text to `path`, indented for reading (atomically)."""
    with atomic_path(path, "sweep definition") as tmp:
        with open(tmp, "w", encoding="utf-8") as f:
            json.dump(json.loads(text), f, indent=1, sort_keys=True)
            f.write("\n")


def load(path, base: RobotSpec, project_trajectories=None) -> SweepDefinition:
    """A sweep definition from a JSON file."""
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except OSError as exc:
        raise SweepError(f"{path}: cannot read the sweep definition ({exc.strerror})") from None
    return parse(text, base, project_trajectories, str(path))

