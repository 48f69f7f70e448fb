"""Build the example project files of resources/examples from module_library.catalog.EXAMPLES:

    t3_776.h5  puma560.h5  scara.h5  five_bar_arm.h5  arm_with_hexapod.h5
    fault_tolerant_arm.h5

Each holds the robot, its default trajectory "default" (a sinusoidal swing of every active joint
between 30 % and 70 % of its range and back, 2 s) sampled at 100 Hz to keep the file small, a
rest-to-rest quintic "reach" over the same span, and the results of both; t3_776.h5 also holds
the finished design sweep of t3_776_sweep.json (evaluated serially). Run from anywhere:

    python resources/examples/make_examples.py [--out DIR] [--rate HZ] [NAME ...]

Re-runnable: every file is rebuilt and replaced atomically; the output is deterministic but for
the creation times recorded in the files.
"""
from __future__ import annotations

import argparse
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))

from mbmap.module_library.catalog import EXAMPLES  
from mbmap.projects import h5file, runner  
from mbmap.projects.project import Project, TrajectorySpec  
from mbmap.projects.sweep_run import define_sweep, run_sweep  
from mbmap.projects.trajectory_spec import default_ranges  

RATE = 100.0            # Hz: 201 samples per 2 s trajectory (each file ~0.5 MB or less)


def build(name: str, out_dir: str, rate: float = RATE) -> str:
    """Write example `name` to out_dir/name.h5 with results; returns the path."""
    robot = EXAMPLES[name]()
    project = Project.new(robot)
    d = project.trajectories["default"]
    project.trajectories["default"] = TrajectorySpec(d.kind, d.params, rate=rate)
    lower, upper = default_ranges(robot.build())
    span = upper - lower
    project.add_trajectory("reach", TrajectorySpec(
        "quintic", {"q0": lower + 0.3 * span, "q1": lower + 0.7 * span, "duration": 1.5}, rate=rate))
    path = os.path.join(out_dir, f"{name}.h5")
    h5file.save_project(project, path)
    runner.run_project(path)
    sweep = os.path.join(HERE, f"{name}_sweep.json")
    if os.path.exists(sweep):
        with open(sweep, encoding="utf-8") as f:
            define_sweep(path, f.read(), restart=True, source=sweep)
        run_sweep(path, serial=True)
    return path


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="Build the example project files.")
    ap.add_argument("--out", default=HERE, help="output directory (default: this script's)")
    ap.add_argument("--rate", type=float, default=RATE, help="sample rate [Hz]")
    ap.add_argument("names", nargs="*", help="examples to build (default: all)")
    args = ap.parse_args(argv)
    for name in args.names or EXAMPLES:
        path = build(name, args.out, args.rate)
        print(f"{path}: {os.path.getsize(path) / 1e6:.2f} MB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
