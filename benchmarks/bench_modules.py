"""Per-sample inverse-dynamics cost of every library module, each in the small chain the
engine tests use (tests/engine/robots.py: e.g. `2 9`, `2 11`), beside one another.

Run: python benchmarks/bench_modules.py [--samples N] [--json]
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from mbmap.engine.dynamics import inverse_dynamics  # noqa: E402
from benchmarks.timing import best_of  # noqa: E402
from tests.engine.robots import CHAINS, robot, smooth_motion  # noqa: E402


def bench_module(name: str, n: int) -> dict:
    model = robot(name).build()
    t = np.linspace(0.0, 1.0, n)            # the span the engine tests check every module over
    q, qd, qdd = smooth_motion(model, t, np.random.default_rng(0), amplitude=0.15)
    inverse_dynamics(model, q, qd, qdd)          # warm the caches (kernels, structures)
    seconds = best_of(lambda: inverse_dynamics(model, q, qd, qdd))
    return {"chain": CHAINS[name], "moving_bodies": int(np.count_nonzero(model.kind)),
            "us_per_sample": 1e6 * seconds / n}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=10_000)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    fig = {name: bench_module(name, args.samples) for name in CHAINS}
    for name, f in fig.items():
        print(f"{name:20s} {f['chain']:6s} {f['moving_bodies']:3d} bodies {f['us_per_sample']:8.3f} µs/sample")
    if args.json:
        print(json.dumps(fig))


if __name__ == "__main__":
    main()
