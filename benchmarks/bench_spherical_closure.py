"""Loop closure per sample: the spherical shoulder (module 9, batched start: platform orientation
by Newton on 3 unknowns, legs in closed form) on a trajectory that does not start at home,
against the seven-bar (closed-form start), the same motion shape; best of 5 wall times of
engine.loops.solve_all, and the ratio of the two per-sample costs.

Run: python benchmarks/bench_spherical_closure.py [--json]
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.timing import best_of  # noqa: E402
from mbmap.engine import loops  # noqa: E402
from mbmap.engine import trajectory as tr  # noqa: E402
from mbmap.module_library import RobotSpec  # noqa: E402


def per_sample(sequence: str, n: int) -> float:
    model = RobotSpec.from_sequence(sequence).build()
    k = model.n_active
    t = tr.sinusoid(q0=np.full(k, 0.3), amplitude=0.2, frequency=1.0, duration=1.0,
                    n_samples=n, phase=np.linspace(0.0, 1.0, k))
    q, qd, qdd = t.q.T, t.qd.T, t.qdd.T
    return best_of(lambda: loops.solve_all(model, q, qd, qdd)) / n


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    rows = {f"{name} ({seq}), {n} samples": per_sample(seq, n) * 1e6
            for name, seq in (("spherical", "9"), ("seven-bar", "8")) for n in (90, 1000)}
    ratios = {f"spherical / seven-bar, {n} samples": rows[f"spherical (9), {n} samples"]
              / rows[f"seven-bar (8), {n} samples"] for n in (90, 1000)}
    if args.json:
        print(json.dumps({**{k: round(v, 2) for k, v in rows.items()},
                          **{k: round(v, 1) for k, v in ratios.items()}}, indent=2))
    else:
        for k, v in rows.items():
            print(f"{k:>36}: {v:8.1f} µs per sample")
        for k, v in ratios.items():
            print(f"{k:>36}: {v:8.1f} x")


if __name__ == "__main__":
    main()
