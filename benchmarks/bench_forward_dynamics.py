"""Forward dynamics: simulate the T3-776-like arm (closed-chain seven-bar) for 10 s of robot
time at 1 kHz output under a PD controller tracking a slow sinusoid, wall time; beside the same
simulation of the PUMA 560 from modules with Pinocchio's `aba` as the right-hand side (a Python
loop over integrator steps, same scipy integrator and tolerances), and MBMAP on the PUMA.

Run: python benchmarks/bench_forward_dynamics.py [--duration S] [--json]
"""
from __future__ import annotations

import argparse
import json
import sys
import time
import warnings
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from mbmap.engine.simulate import ActiveDynamics, pd_controller, simulate  # noqa: E402
from mbmap.module_library.catalog import puma560_from_dh, t3_776  # noqa: E402

RTOL, ATOL, BANDWIDTH = 1e-6, 1e-8, 10.0


def reference_for(k):
    A, w = 0.2 * np.ones(k), 2 * np.pi * 0.25 * (1 + 0.1 * np.arange(k))

    def ref(t):
        return A * np.sin(w * t), A * w * np.cos(w * t), -A * w * w * np.sin(w * t)
    return ref


def run_mbmap(spec, duration):
    model = spec.build()
    k = model.n_active
    dyn = ActiveDynamics(model)
    inertia = np.diag(dyn.terms(np.zeros(k), np.zeros(k))[0])
    ctrl = pd_controller(reference_for(k), BANDWIDTH ** 2 * inertia, 2 * BANDWIDTH * inertia,
                         gravity_compensation=dyn)
    t0 = time.perf_counter()
    sim = simulate(model, duration, np.zeros(k), reference_for(k)(0.0)[1], effort=ctrl,
                   rate=1000, rtol=RTOL, atol=ATOL)
    return time.perf_counter() - t0, sim


def run_pinocchio(spec, duration):
    import pinocchio as pin
    from tests.pinocchio_models import to_pinocchio
    model = spec.build()
    pm, _, _, perm = to_pinocchio(model)
    pd = pm.createData()
    inv = np.argsort(perm)
    k = model.n_active
    ref = reference_for(k)
    z = np.zeros(k)
    inertia = np.diag(pin.crba(pm, pd, z))[inv]
    kp, kd = BANDWIDTH ** 2 * inertia, 2 * BANDWIDTH * inertia

    def rhs(t, x):
        q, qd = x[:k], x[k:]
        qr, qdr, _ = ref(t)
        g = pin.rnea(pm, pd, q[perm], z, z)[inv]
        tau = kp * (qr - q) + kd * (qdr - qd) + g
        return np.concatenate([qd, pin.aba(pm, pd, q[perm], qd[perm], tau[perm])[inv]])

    t_out = np.linspace(0, duration, int(duration * 1000) + 1)
    t0 = time.perf_counter()
    sol = solve_ivp(rhs, (0, duration), np.concatenate([z, ref(0.0)[1]]), t_eval=t_out,
                    rtol=RTOL, atol=ATOL)
    return time.perf_counter() - t0, sol


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    warnings.simplefilter("ignore")
    fig = {"duration_s": args.duration}
    wall, sim = run_mbmap(t3_776(), args.duration)
    fig.update(t3_776_wall_s=wall, t3_776_evaluations=sim.n_evaluations,
               t3_776_max_closure_residual_m=float(sim.closure_residual.max()),
               t3_776_tracking_error_rad=float(np.abs(sim.q - np.array(
                   [reference_for(6)(t)[0] for t in sim.t])).max()))
    wall_p, sim_p = run_mbmap(puma560_from_dh(), args.duration)
    fig.update(puma_mbmap_wall_s=wall_p, puma_mbmap_evaluations=sim_p.n_evaluations)
    wall_pin, sol = run_pinocchio(puma560_from_dh(), args.duration)
    fig.update(puma_pin_aba_wall_s=wall_pin, puma_pin_aba_evaluations=int(sol.nfev),
               puma_mbmap_vs_pin_max_q_diff_rad=float(np.abs(sol.y[:6].T - sim_p.q).max()))
    fig["t3_776_per_evaluation_ms"] = 1e3 * wall / sim.n_evaluations
    fig["puma_pin_per_evaluation_ms"] = 1e3 * wall_pin / sol.nfev
    for k, v in fig.items():
        print(f"{k:36s} {v:.4g}" if isinstance(v, float) else f"{k:36s} {v}")
    if args.json:
        print(json.dumps(fig))


if __name__ == "__main__":
    main()
