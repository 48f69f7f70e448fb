"""Inverse dynamics throughput: MBMAP against Pinocchio in the same run.

- PUMA 560 built from modules (2 3 3 5), 10,000 samples: MBMAP batched; `pin.rnea` called in a
  Python loop; Pinocchio's C++ batch `pin.rneaInParallel` with 1 thread.
- T3-776-like arm (2 8 5, closed-chain seven-bar), 10,000 samples, beside the PUMA figure.
- Five-bar: MBMAP against the Pinocchio route (per sample in Python: closure Newton on frame
  placements, frame Jacobians, tree RNEA, virtual-work projection).
- Memory: peak working memory (beyond inputs and outputs) for 1,000,000 PUMA samples.

Run: python benchmarks/bench_inverse_dynamics.py [--samples N] [--json]
"""
from __future__ import annotations

import argparse
import json
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from mbmap.engine.dynamics import inverse_dynamics, evaluate_chunk  # noqa: E402
from mbmap.module_library import ModuleSpec, RobotSpec  # noqa: E402
from mbmap.module_library.catalog import puma560_from_dh, t3_776  # noqa: E402
from benchmarks.timing import best_of  # noqa: E402


def motion(n, k, seed=0):
    rng = np.random.default_rng(seed)
    t = np.linspace(0, 10, n)[:, None]
    A, w, ph = rng.uniform(0.2, 0.5, k), rng.uniform(1, 3, k), rng.uniform(0, 6, k)
    return (A * np.sin(w * t + ph), A * w * np.cos(w * t + ph), -A * w * w * np.sin(w * t + ph))


def bench_puma(n):
    import pinocchio as pin
    from tests.pinocchio_models import to_pinocchio
    model = puma560_from_dh().build()
    q, qd, qdd = motion(n, 6)
    t_mbmap = best_of(lambda: inverse_dynamics(model, q, qd, qdd))
    pm, _, _, perm = to_pinocchio(model)
    pd = pm.createData()
    inv = np.argsort(perm)
    qp, vp, ap = (np.ascontiguousarray(x[:, perm]) for x in (q, qd, qdd))

    def loop():
        out = np.empty((n, 6))
        for i in range(n):
            out[i] = pin.rnea(pm, pd, qp[i], vp[i], ap[i])
        return out

    t_loop = best_of(loop, 3)
    tau_pin = loop()[:, inv]
    err = np.abs(tau_pin - inverse_dynamics(model, q, qd, qdd)).max() / np.abs(tau_pin).max()
    pool = pin.ModelPool(pm, 1)
    qT, vT, aT = (np.asfortranarray(x.T) for x in (qp, vp, ap))
    res = np.zeros((6, n), order="F")
    t_cpp = best_of(lambda: pin.rneaInParallel(1, pool, qT, vT, aT, res))
    return {"mbmap_us": 1e6 * t_mbmap / n, "pin_loop_us": 1e6 * t_loop / n,
            "pin_cpp_batch_us": 1e6 * t_cpp / n, "pin_vs_mbmap_rel_err": float(err)}


def bench_t3(n):
    model = t3_776().build()
    q, qd, qdd = motion(n, 6, 1)
    q *= 0.5
    qd *= 0.5
    qdd *= 0.5
    return {"t3_776_us": 1e6 * best_of(lambda: inverse_dynamics(model, q, qd, qdd)) / n}


def bench_fivebar(n):
    from tests.pinocchio_models import closed_route
    model = RobotSpec((ModuleSpec("five_bar"),)).build()
    q, qd, qdd = (0.5 * x for x in motion(n, 2, 2))
    t_mbmap = best_of(lambda: inverse_dynamics(model, q, qd, qdd))
    q_start = evaluate_chunk(model, q[:1], qd[:1], qdd[:1], None, reactions=False)["q_tree"][0]
    t0 = time.perf_counter()
    tau_route = closed_route(model, q, qd, qdd, q_start)
    t_route = time.perf_counter() - t0
    err = np.abs(tau_route - inverse_dynamics(model, q, qd, qdd)).max() / np.abs(tau_route).max()
    return {"fivebar_mbmap_us": 1e6 * t_mbmap / n, "fivebar_pin_route_us": 1e6 * t_route / n,
            "fivebar_route_vs_mbmap_rel_err": float(err)}


def bench_memory(n=1_000_000):
    model = puma560_from_dh().build()
    q, qd, qdd = motion(n, 6)
    io_bytes = 4 * q.nbytes
    tracemalloc.start()
    t0 = time.perf_counter()
    inverse_dynamics(model, q, qd, qdd)
    dt = time.perf_counter() - t0
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return {"million_samples_s": dt, "million_working_MB": (peak - q.nbytes) / 2**20,
            "million_io_MB": io_bytes / 2**20}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=10_000)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    fig = {"samples": args.samples}
    fig.update(bench_puma(args.samples))
    fig.update(bench_t3(args.samples))
    fig.update(bench_fivebar(min(args.samples, 2000)))
    fig.update(bench_memory())
    fig["mbmap_vs_pin_loop_speedup"] = fig["pin_loop_us"] / fig["mbmap_us"]
    fig["mbmap_vs_pin_cpp_batch_speedup"] = fig["pin_cpp_batch_us"] / fig["mbmap_us"]
    fig["t3_776_per_puma"] = fig["t3_776_us"] / fig["mbmap_us"]
    fig["fivebar_speedup_vs_pin_route"] = fig["fivebar_pin_route_us"] / fig["fivebar_mbmap_us"]
    for k, v in fig.items():
        print(f"{k:34s} {v:.4g}" if isinstance(v, float) else f"{k:34s} {v}")
    if args.json:
        print(json.dumps(fig))


if __name__ == "__main__":
    main()
