"""Design sweep throughput: N T3-776-like candidates (Latin-hypercube samples of forearm
length, payload, gear ratio and rotor inertia) on the default trajectory (2 s at 500 Hz),
every sizing figure, evaluated serially and on a 2-worker Dask LocalCluster in the same run.

Also measured, to say what a large cluster would do: the scheduler's throughput for trivial
tasks (its per-task overhead), the round trip of one sweep task beside calling it directly,
and the cost on the client of recording one batch (journal append with fsync).

    python benchmarks/bench_sweep.py [--candidates N] [--batch B] [--workers W] [--json]

Not part of the test suite; the 10,000-candidate default takes several minutes on 2 cores.
"""
from __future__ import annotations

import argparse
import json
import logging
import os
import shutil
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # the repo root

from mbmap.module_library.catalog import t3_776  # noqa: E402
from mbmap.projects import h5file  # noqa: E402
from mbmap.projects.project import Project  # noqa: E402
from mbmap.projects.sweep_eval import evaluate_batch  # noqa: E402
from mbmap.projects.sweep_journal import Journal  # noqa: E402
from mbmap.projects.sweep_run import define_sweep, run_sweep  # noqa: E402
from mbmap.projects.sweep_store import read_sweep  # noqa: E402


def definition(n: int, batch: int) -> dict:
    return {"name": "bench", "batch_size": batch, "keep_best": 3,
            "samples": {"method": "lhs", "count": n, "seed": 0, "bounds": {
                "2.L_out": [0.45, 0.8], "payload.mass": [0.0, 8.0],
                "actuators.gear_ratio": [50.0, 150.0], "actuators.rotor_inertia": [0.0, 3e-4]}}}


def _noop(x):
    return x


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--candidates", type=int, default=10_000)
    ap.add_argument("--batch", type=int, default=20)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    args = ap.parse_args(argv)
    from dask.distributed import Client, LocalCluster

    tmp = tempfile.mkdtemp(prefix="mbmap-bench-sweep-")
    try:
        base = os.path.join(tmp, "base.h5")
        h5file.save_project(Project.new(t3_776()), base)
        define_sweep(base, definition(args.candidates, args.batch))
        serial_path, dask_path = (os.path.join(tmp, f"{k}.h5") for k in ("serial", "dask"))
        for p in (serial_path, dask_path):
            shutil.copyfile(base, p)

        t0 = time.perf_counter()
        s = run_sweep(serial_path, serial=True)
        serial_s = time.perf_counter() - t0

        t0 = time.perf_counter()
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                               host="127.0.0.1", dashboard_address=None, silence_logs=logging.ERROR)
        client = Client(cluster)
        startup_s = time.perf_counter() - t0
        t0 = time.perf_counter()
        d = run_sweep(dask_path, client=client)
        dask_s = time.perf_counter() - t0

        table, serial_table = read_sweep(dask_path), read_sweep(serial_path)
        same = bool((serial_table.status == table.status).all()
                    and np.array_equal(serial_table.figures, table.figures, equal_nan=True))
        defn = table.definition()

        # the scheduler's own per-task cost: trivial tasks, many at once
        m = 2000
        t0 = time.perf_counter()
        client.gather(client.map(_noop, range(m), pure=False))
        trivial_per_task = (time.perf_counter() - t0) / m
        # one sweep task through Dask beside the same call in this process
        one = defn.batches(range(args.batch))[0]
        evaluate_batch(defn.text, one)
        t0 = time.perf_counter()
        evaluate_batch(defn.text, one)
        direct = time.perf_counter() - t0
        client.submit(evaluate_batch, defn.text, one, pure=False).result()
        t0 = time.perf_counter()
        client.submit(evaluate_batch, defn.text, one, pure=False).result()
        round_trip = time.perf_counter() - t0
        client.close()
        cluster.close()

        recs = evaluate_batch(defn.text, one)
        journal = Journal(os.path.join(tmp, "j.jsonl"), "x")
        t0 = time.perf_counter()
        for _ in range(50):
            journal.append(recs)
        record_batch = (time.perf_counter() - t0) / 50
    finally:
        shutil.rmtree(tmp, ignore_errors=True)

    n = args.candidates
    serial_rate, dask_rate = n / serial_s, n / dask_s
    per_candidate = serial_s / n
    task_s = per_candidate * args.batch
    # a cluster of W single-threaded workers: workers give W / task_s tasks per second; the
    # scheduler serves at most 1 / trivial_per_task; the client records 1 / record_batch batches
    nodes_cores = 100 * 2
    limits = {"workers": nodes_cores / task_s, "scheduler": 1 / trivial_per_task,
              "client_recording": 1 / record_batch}
    bound = min(limits, key=limits.get)
    out = {"candidates": n, "batch": args.batch, "workers": args.workers,
           "serial_s": serial_s, "serial_per_s": serial_rate, "dask_s": dask_s,
           "dask_per_s": dask_rate, "cluster_startup_s": startup_s,
           "scaling_efficiency": dask_rate / serial_rate / args.workers,
           "same_results": same, "failed": s.n_failed, "over_limit": s.n_over_limit,
           "per_candidate_ms": 1e3 * per_candidate, "task_direct_ms": 1e3 * direct,
           "task_round_trip_ms": 1e3 * round_trip, "trivial_task_ms": 1e3 * trivial_per_task,
           "record_batch_ms": 1e3 * record_batch,
           "cluster_200_tasks_per_s": {k: v for k, v in limits.items()},
           "cluster_200_bound": bound,
           "cluster_200_candidates_per_s": limits[bound] * args.batch,
           "dask_seconds_reported": d.seconds}
    print(f"{n} candidates, batches of {args.batch}, every figure")
    print(f"  serial               {serial_s:8.1f} s   {serial_rate:7.1f} candidates/s "
          f"({1e3 * per_candidate:.1f} ms each; {s.n_failed} failed, {s.n_over_limit} over a limit)")
    print(f"  dask, {args.workers} workers      {dask_s:8.1f} s   {dask_rate:7.1f} candidates/s "
          f"(cluster start {startup_s:.1f} s, not included)")
    print(f"  scaling efficiency   {out['scaling_efficiency']:.2f}; same statuses and figures: {same}")
    print(f"  one task of {args.batch}: {1e3 * direct:.1f} ms direct, {1e3 * round_trip:.1f} ms "
          f"through Dask; trivial task {1e3 * trivial_per_task:.2f} ms; recording a batch "
          f"{1e3 * record_batch:.2f} ms")
    print(f"  100 nodes x 2 cores: workers allow {limits['workers']:.0f} tasks/s, the scheduler "
          f"{limits['scheduler']:.0f}, the client {limits['client_recording']:.0f}; bound by "
          f"{bound}: about {out['cluster_200_candidates_per_s']:.0f} candidates/s")
    if args.json:
        print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
