"""gzip against lzf for result arrays: 100,000 samples of the T3-776 (every result array, 27
datasets, about 300 numbers a sample) written with each filter (both with shuffle and
Fletcher-32, as MBMAP writes), then read back whole. Prints write and read seconds (best of
3) and file size.

    python benchmarks/bench_h5_compression.py [--samples N]
"""
from __future__ import annotations

import argparse
import os
import tempfile
import time

import h5py
import numpy as np

from mbmap.engine.evaluate import evaluate
from mbmap.module_library.catalog import t3_776
from mbmap.projects import h5results

FILTERS = {
    "none": {"fletcher32": True},
    "gzip-1": {"compression": "gzip", "compression_opts": 1, "shuffle": True, "fletcher32": True},
    "gzip-4": {"compression": "gzip", "compression_opts": 4, "shuffle": True, "fletcher32": True},
    "lzf": {"compression": "lzf", "shuffle": True, "fletcher32": True},
}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--samples", type=int, default=100_000)
    args = ap.parse_args(argv)
    model = t3_776().build()
    n = args.samples
    t = np.linspace(0.0, 20.0, n)
    w = 2 * np.pi / 10
    q = 0.4 * np.sin(w * t)[:, None] * np.ones(model.n_active)
    qd = 0.4 * w * np.cos(w * t)[:, None] * np.ones(model.n_active)
    qdd = -0.4 * w * w * np.sin(w * t)[:, None] * np.ones(model.n_active)
    result = evaluate(model, t, q, qd, qdd)
    print(f"{n} samples, {sum(a.size for a in result.arrays.values()) / n:.0f} numbers a sample")
    print(f"{'filter':8} {'write s':>8} {'read s':>8} {'MB':>8}")
    with tempfile.TemporaryDirectory() as folder:
        for label, opts in FILTERS.items():
            h5results.COMPRESSION = opts
            path = os.path.join(folder, f"{label}.h5")
            writes, reads = [], []
            for _ in range(3):
                t0 = time.perf_counter()
                with h5py.File(path, "w") as f:
                    h5results.write_result(f.create_group("results"), "r", result, model,
                                           fingerprint="")
                writes.append(time.perf_counter() - t0)
                t0 = time.perf_counter()
                with h5py.File(path, "r") as f:
                    h5results.read_group(f["results/r"], path)
                reads.append(time.perf_counter() - t0)
            print(f"{label:8} {min(writes):8.2f} {min(reads):8.2f} {os.path.getsize(path) / 1e6:8.1f}")


if __name__ == "__main__":
    main()
