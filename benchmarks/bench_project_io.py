"""Save and load of a 100,000-sample T3-776 result through the MBMAP project file, beside
writing and reading the same arrays with plain h5py (one contiguous, uncompressed dataset per
array, and the same with gzip) in the same run.

MBMAP's save is an atomic save_project with the in-memory result (chunked, shuffle + gzip-1 +
Fletcher-32 datasets with their attributes, temporary file, fsync, rename); its load is
load_project + read_result (every array). Plain h5py reads come from the page cache, so the
load ratio against the uncompressed file mostly measures decompression.

    python benchmarks/bench_project_io.py [--samples N] [--repeat R] [--json]

Prints seconds (best of R) and file sizes; with --json the last line is one JSON object with
every figure. Not part of the test suite.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time


import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # the repo root

from mbmap.engine.evaluate import evaluate  # noqa: E402
from mbmap.module_library.catalog import t3_776  # noqa: E402
from mbmap.projects import h5file  # noqa: E402
from mbmap.projects.project import Project, TrajectorySpec  # noqa: E402
from benchmarks.timing import best_of as _best  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=100_000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    args = ap.parse_args(argv)

    robot = t3_776()
    model = robot.build()
    project = Project.new(robot)
    spec = project.trajectories["default"]
    spec = TrajectorySpec(spec.kind, spec.params, n_samples=args.samples)
    project.trajectories["default"] = spec
    traj = spec.generate(model)
    t0 = time.perf_counter()
    result = evaluate(model, traj.t, traj.q, traj.qd, traj.qdd)
    t_eval = time.perf_counter() - t0
    arrays = result.arrays
    raw_bytes = sum(a.nbytes for a in arrays.values())

    with tempfile.TemporaryDirectory() as d:
        mbmap_path = os.path.join(d, "mbmap.h5")
        plain_path = os.path.join(d, "plain.h5")
        gzip_path = os.path.join(d, "plain_gzip.h5")

        def mbmap_save():
            project.path = None
            project.results = {}
            h5file.save_project(project, mbmap_path, results={"default": result})

        def mbmap_load():
            h5file.load_project(mbmap_path)
            h5file.read_result(mbmap_path, "default")

        def plain_save(path, **opts):
            with h5py.File(path, "w") as f:
                for k, a in arrays.items():
                    f.create_dataset(k, data=a, **(opts if a.size else {}))

        def plain_load(path):
            with h5py.File(path, "r") as f:
                {k: f[k][()] for k in f}

        fig = {"samples": args.samples, "arrays": len(arrays), "raw_mb": raw_bytes / 1e6,
               "evaluate_s": t_eval}
        fig["mbmap_save_s"] = _best(mbmap_save, args.repeat)
        fig["mbmap_load_s"] = _best(mbmap_load, args.repeat)
        fig["mbmap_file_mb"] = os.path.getsize(mbmap_path) / 1e6
        fig["h5py_plain_save_s"] = _best(lambda: plain_save(plain_path), args.repeat)
        fig["h5py_plain_load_s"] = _best(lambda: plain_load(plain_path), args.repeat)
        fig["h5py_plain_file_mb"] = os.path.getsize(plain_path) / 1e6
        gz = {"compression": "gzip", "compression_opts": 4, "shuffle": True}
        fig["h5py_gzip4_save_s"] = _best(lambda: plain_save(gzip_path, **gz), args.repeat)
        fig["h5py_gzip4_load_s"] = _best(lambda: plain_load(gzip_path), args.repeat)
        fig["h5py_gzip4_file_mb"] = os.path.getsize(gzip_path) / 1e6
        # sanity: the MBMAP file holds the same numbers
        back = h5file.read_result(mbmap_path, "default")
        assert all(np.array_equal(back[k], a) for k, a in arrays.items())

    fig["save_ratio_vs_plain"] = fig["mbmap_save_s"] / fig["h5py_plain_save_s"]
    fig["load_ratio_vs_plain"] = fig["mbmap_load_s"] / fig["h5py_plain_load_s"]
    fig["save_ratio_vs_gzip4"] = fig["mbmap_save_s"] / fig["h5py_gzip4_save_s"]
    fig["load_ratio_vs_gzip4"] = fig["mbmap_load_s"] / fig["h5py_gzip4_load_s"]
    print(f"T3-776 result, {args.samples} samples, {len(arrays)} arrays, {fig['raw_mb']:.1f} MB raw "
          f"(evaluate {t_eval:.2f} s)")
    print(f"{'':24s}{'save s':>9s}{'load s':>9s}{'file MB':>10s}")
    for label, key in (("MBMAP project file", "mbmap"), ("h5py plain", "h5py_plain"),
                       ("h5py gzip-4 + shuffle", "h5py_gzip4")):
        print(f"{label:24s}{fig[key + '_save_s']:9.3f}{fig[key + '_load_s']:9.3f}"
              f"{fig[key + '_file_mb']:10.1f}")
    print(f"MBMAP / plain h5py: save x{fig['save_ratio_vs_plain']:.2f}, "
          f"load x{fig['load_ratio_vs_plain']:.2f};  MBMAP / h5py gzip-4: save "
          f"x{fig['save_ratio_vs_gzip4']:.2f}, load x{fig['load_ratio_vs_gzip4']:.2f}")
    if args.json:
        print(json.dumps({k: round(v, 4) if isinstance(v, float) else v for k, v in fig.items()}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
