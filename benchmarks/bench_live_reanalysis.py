"""Live re-analysis latency of the GUI: an edit of a parameter or a connection -> the preview
trajectory (about 1,000 samples) re-evaluated in the worker -> plots, 3D view and summary
updated. Reports milliseconds from the edit (a spin-box change, as the designer makes it) to
the window having shown and repainted the new analysis, with the split into debounce + evaluation + display.

    python benchmarks/bench_live_reanalysis.py [--edits 30] [--robot t3_776] [--json]
    xvfb-run -a -s "-screen 0 1280x800x24" env QT_QPA_PLATFORM=xcb python benchmarks/...   # with 3D

Without a display it runs offscreen (no 3D view: its drawing is then not in the figure).
`--json` prints one JSON object with the figures as the last line.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--edits", type=int, default=30, help="number of timed edits")
    ap.add_argument("--robot", default="t3_776", help="example robot (module_library.catalog.EXAMPLES)")
    ap.add_argument("--samples", type=int, default=1001, help="samples of the previewed trajectory")
    ap.add_argument("--json", action="store_true", help="print one JSON object as the last line")
    args = ap.parse_args(argv)

    from PySide6.QtCore import QSettings
    from PySide6.QtWidgets import QApplication

    from mbmap.app import bridge
    from mbmap.app.document import Document, Snapshot
    from mbmap.app.main import ensure_app, wait_for
    from mbmap.app.window import MainWindow
    from mbmap.module_library.catalog import EXAMPLES

    app = ensure_app()
    robot = EXAMPLES[args.robot]()
    spec = bridge.spec_with(bridge.default_spec(robot.build()), rate=None, n_samples=args.samples)
    doc = Document(Snapshot(robot, ((bridge.DEFAULT_NAME, spec),), bridge.DEFAULT_NAME))
    settings = QSettings(os.devnull, QSettings.Format.IniFormat)
    w = MainWindow(doc, settings=settings, restore_layout=False)
    w.resize(1280, 800)
    w.show()
    wait_for(w)

    shown = []
    w.outcomeShown.connect(lambda out: shown.append((time.perf_counter(), out)))

    def timed(edit):
        shown.clear()
        t0 = time.perf_counter()
        edit()
        target = w.doc.snapshot
        while not (shown and shown[-1][1].snapshot == target):
            app.processEvents()
            time.sleep(0.0005)
            if time.perf_counter() - t0 > 30:
                raise RuntimeError("no analysis shown within 30 s")
        _, out = shown[-1]
        app.processEvents()              # deliver the pending paint of the changed panels
        t1 = time.perf_counter()
        return 1000 * (t1 - t0), 1000 * out.seconds, out

    # the edits a designer makes while tuning: a length and a mass of module 2, a connection
    module = 1
    w.assembly.select("module", module)
    fields = w.param_form.fields
    lengths = [n for n, f in fields.items() if getattr(f, "unit", "") == "m"]
    masses = [n for n, f in fields.items() if n.endswith("_mass")]
    name_l, name_m = lengths[0], masses[0]

    def param_edit(name, k):
        def go():
            w.assembly.select("module", module)
            spin = w.param_form.fields[name].spin
            spin.setValue(spin.value() + (1.0 if k % 2 else -1.0) * spin.singleStep())
        return go

    def conn_edit(k):
        def go():
            w.assembly.select("boundary", 0)
            spin = w.connection_form.fields[2].spin
            spin.setValue(spin.value() + (2.0 if k % 2 else -2.0))
        return go

    for k in range(3):                                   # warm-up
        timed(param_edit(name_m, k))
    totals, evals, n_samples = [], [], None
    kinds = {"parameter": [], "connection": []}
    for k in range(args.edits):
        if k % 3 == 2:
            total, ev, out = timed(conn_edit(k))
            kinds["connection"].append(total)
        else:
            total, ev, out = timed(param_edit(name_l if k % 3 == 0 else name_m, k))
            kinds["parameter"].append(total)
        if not out.ok:
            raise RuntimeError(f"edit {k} made the robot invalid: {out.problems[0].message}")
        totals.append(total)
        evals.append(ev)
        n_samples = out.result.n_samples
        QApplication.processEvents()

    def q(values, p):
        s = sorted(values)
        return s[min(len(s) - 1, max(0, math.ceil(p * len(s)) - 1))]

    figures = {
        "benchmark": "live_reanalysis", "robot": args.robot, "preview_samples": n_samples,
        "edits": len(totals), "platform": QApplication.platformName(), "view3d": w.view3d.has_gl,
        "debounce_ms": w.service._timer.interval(),
        "edit_to_plots_ms_median": round(statistics.median(totals), 1),
        "edit_to_plots_ms_p90": round(q(totals, 0.9), 1),
        "edit_to_plots_ms_max": round(max(totals), 1),
        "evaluate_ms_median": round(statistics.median(evals), 1),
        "display_ms_median": round(statistics.median(totals) - statistics.median(evals)
                                   - w.service._timer.interval(), 1),
        "parameter_edit_ms_median": round(statistics.median(kinds["parameter"]), 1),
        "connection_edit_ms_median": round(statistics.median(kinds["connection"]), 1),
        "target_ms": 100,
    }
    w.doc.undo_stack.setClean()
    w.close()
    print(f"live re-analysis, {args.robot}, {n_samples}-sample preview, {len(totals)} edits "
          f"({figures['platform']}, 3D view {'on' if figures['view3d'] else 'off'}):")
    print(f"  edit -> plots updated: median {figures['edit_to_plots_ms_median']} ms, "
          f"p90 {figures['edit_to_plots_ms_p90']} ms, max {figures['edit_to_plots_ms_max']} ms "
          f"(target ~100 ms)")
    print(f"  of which debounce {figures['debounce_ms']} ms, evaluation (worker) median "
          f"{figures['evaluate_ms_median']} ms, display ~{figures['display_ms_median']} ms")
    if args.json:
        print(json.dumps(figures))
    return 0


if __name__ == "__main__":
    sys.exit(main())
