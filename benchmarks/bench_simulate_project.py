"""`mbmap simulate` on the T3-776 from its default project: 1 s of robot time, free motion
(the default, no --track) and tracking the default trajectory; wall time of the whole command
(simulation, storing the trajectory, computing its results), simulated time and why it
stopped.

Run: python benchmarks/bench_simulate_project.py [--duration S] [--json]
"""
from __future__ import annotations

import argparse
import contextlib
import io
import json
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from mbmap.projects.cli import main  # noqa: E402
from mbmap.projects.h5file import read_result  # noqa: E402
from mbmap.projects.simulation import stop_note  # noqa: E402


def run(duration: float, track: bool) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        path = str(Path(tmp) / "t3.h5")
        assert main(["new", path, "--example", "t3_776", "-q"]) == 0
        argv = ["simulate", path, "--duration", str(duration), "--quiet", "--name", "sim"]
        argv += ["--track", "default"] if track else []
        t0 = time.perf_counter()
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            code = main(argv)
        wall = time.perf_counter() - t0
        assert code == 0, f"mbmap simulate failed ({code})"
        return {"mode": "track default" if track else "free motion", "wall_s": round(wall, 2),
                "simulated_s": float(read_result(path, "sim")["time"][-1]),
                "stop_reason": stop_note(path, "sim")}


def main_bench():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=1.0)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    rows = [run(args.duration, track) for track in (False, True)]
    if args.json:
        print(json.dumps(rows, indent=2))
    else:
        for r in rows:
            print(f"{r['mode']:>14}: {r['wall_s']:6.2f} s wall, simulated {r['simulated_s']:.4g} s"
                  f"{'  (' + r['stop_reason'] + ')' if r['stop_reason'] else ''}")


if __name__ == "__main__":
    main_bench()
