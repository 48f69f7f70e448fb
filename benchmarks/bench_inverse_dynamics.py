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

from engine.dynamics import inverse_dynamics, evaluate_chunk  # noqa: E402
from module_library import ModuleSpec, RobotSpec  # noqa: E402
from module_library.catalog import puma560_from_dh, t3_776  # noqa: E402


def motion(n, k, seed=0):
    rng = np.random.default_rng(seed)
    t = np.linspace(0, 10, n)[:, None]
    A, w, ph = rng.uniform(0.2, 0.5, k), rng.uniform(1, 3, k), rng.uniform(0, 6, k)
    return (A * np.sin(w * t + ph), A * w * np.cos(w * t + ph), -A * w * w * np.sin(w * t + ph))


def best_of(fn, repeat=5):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def bench_puma(n):
    import pinocchio as pin
    from pin_models import to_pinocchio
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
    import pinocchio as pin
    from pin_models import to_pinocchio
    model = RobotSpec((ModuleSpec("five_bar"),)).build()
    q, qd, qdd = motion(n, 2, 2)
    q *= 0.5
    qd *= 0.5
    qdd *= 0.5
    t_mbmap = best_of(lambda: inverse_dynamics(model, q, qd, qdd))
    pm, jid, in_joint, perm = to_pinocchio(model)
    pd = pm.createData()
    st = model.modules[0].structure
    cut = st.cuts[0]
    ga, gb = model.modules[0].bodies[cut.body_a], model.modules[0].bodies[cut.body_b]
    fa = pm.addFrame(pin.Frame("Ca", jid[ga], 0, in_joint[ga] * pin.SE3(np.eye(3), cut.point_a), pin.FrameType.OP_FRAME))
    fb = pm.addFrame(pin.Frame("Cb", jid[gb], 0, in_joint[gb] * pin.SE3(np.eye(3), cut.point_b), pin.FrameType.OP_FRAME))
    pd = pm.createData()
    E = np.array([[1.0, 0, 0], [0, 0, 1.0]])
    act = [i for i in range(4) if perm[i] < 2]       # pin q indices of the active joints
    pas = [i for i in range(4) if perm[i] >= 2]
    out0 = evaluate_chunk(model, q[:1], qd[:1], qdd[:1], None, reactions=False)
    q_start = out0["q_tree"][0][perm]
    WORLD = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED

    def route():
        tau = np.empty((n, 2))
        qt = q_start.copy()
        for i in range(n):
            qt[act] = q[i][perm[act]]
            for _ in range(20):                      # closure Newton, warm-started
                pin.forwardKinematics(pm, pd, qt)
                pin.updateFramePlacements(pm, pd)
                r = E @ (pd.oMf[fa].translation - pd.oMf[fb].translation)
                pin.computeJointJacobians(pm, pd, qt)
                J = E @ (pin.getFrameJacobian(pm, pd, fa, WORLD)[:3] - pin.getFrameJacobian(pm, pd, fb, WORLD)[:3])
                if np.abs(r).max() < 1e-12:
                    break
                qt[pas] -= np.linalg.solve(J[:, pas], r)
            G = -np.linalg.solve(J[:, pas], J[:, act])
            v = np.zeros(4)
            v[act] = qd[i][perm[act]]
            v[pas] = G @ v[act]
            pin.forwardKinematics(pm, pd, qt, v, np.zeros(4))
            bias = E @ (pin.getFrameClassicalAcceleration(pm, pd, fa, WORLD).linear
                        - pin.getFrameClassicalAcceleration(pm, pd, fb, WORLD).linear)
            a = np.zeros(4)
            a[act] = qdd[i][perm[act]]
            a[pas] = G @ a[act] - np.linalg.solve(J[:, pas], bias)
            tt = pin.rnea(pm, pd, qt, v, a)
            ta = tt[act] + G.T @ tt[pas]
            tau[i, perm[act]] = ta
        return tau

    m = min(n, 2000)
    t_route = best_of(route, 1) * n / n
    tau_route = route()
    err = np.abs(tau_route - inverse_dynamics(model, q, qd, qdd)).max() / np.abs(tau_route).max()
    del m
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
