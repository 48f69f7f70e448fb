"""`mbmap sweep`: evaluate a design sweep's candidates on Dask (or serially) into the project;
run again to resume (docs/sweeps.md)."""
from __future__ import annotations

import sys

from mbmap.engine.errors import MBMAPError

from .cli_output import (EXIT_BAD_INPUT, EXIT_INTERRUPTED, EXIT_OK, output_path, progress_bar,
                         say, writes_to_stdout)
from .safe_text import printable


def add_command(sub) -> None:
    """Add `sweep` to the command line's subparsers `sub`."""
    s = sub.add_parser("sweep", help="evaluate a design sweep's candidates on Dask (or serially) "
                       "into the project; run again to resume")
    s.add_argument("project", metavar="PROJECT")
    s.add_argument("--define", metavar="SWEEP.json", help="store this sweep definition first")
    s.add_argument("--name", help="which stored sweep (default: the only one)")
    s.add_argument("--scheduler", metavar="ADDRESS", help="a running Dask scheduler, e.g. "
                   "tcp://10.0.0.5:8786 (default: a local cluster)")
    s.add_argument("--workers", type=int, metavar="N", help="local cluster worker processes "
                   "(default: the CPU count, at most 8)")
    s.add_argument("--serial", action="store_true", help="evaluate in this process, without Dask")
    s.add_argument("--restart", action="store_true", help="discard the stored records of the "
                   "sweep and start over")
    s.add_argument("--list", action="store_true", help="list the stored sweeps and stop")
    s.add_argument("--export-definition", metavar="OUT.json", help="write the stored sweep's "
                   "definition (base robot and task inline) as JSON and stop")
    s.add_argument("--delete", action="store_true", help="delete the sweep named by --name")
    s.add_argument("--quiet", "-q", action="store_true", help="no progress, no summary")
    s.set_defaults(func=run)


def run(args) -> int:
    from .sweep_run import define_sweep, remove_sweep, run_sweep
    from .sweep_spec import write_definition
    from .sweep_store import read_sweep, sweep_names
    if args.list:
        for name in sweep_names(args.project):
            tab = read_sweep(args.project, name)
            say(args, f"{name}: {tab.n_evaluated}/{tab.n_candidates} candidates evaluated"
                       f"{'' if tab.complete else ' (incomplete: run again to resume)'}")
        return EXIT_OK
    if args.export_definition:
        tab = read_sweep(args.project, args.name)
        args.stdout_taken = writes_to_stdout(args.export_definition)
        with output_path(args.export_definition, ".json") as path:
            write_definition(tab.definition_text, path)
        say(args, f"{args.export_definition}: definition of sweep {tab.name!r}")
        return EXIT_OK
    if args.delete:
        if not args.name:
            raise MBMAPError("mbmap sweep --delete: name the sweep with --name")
        remove_sweep(args.project, args.name)
        say(args, f"{args.project}: sweep {args.name!r} deleted")
        return EXIT_OK
    if args.workers is not None and args.workers < 1:
        raise MBMAPError(f"--workers: needs at least 1 worker, got {args.workers}")
    name = args.name
    if args.define:
        try:
            with open(args.define, encoding="utf-8") as f:
                text = f.read()
        except OSError as exc:
            raise MBMAPError(f"{args.define}: cannot read the sweep definition ({exc.strerror})") from None
        name = define_sweep(args.project, text, restart=args.restart, source=args.define).name
    elif args.restart:
        raise MBMAPError("mbmap sweep --restart: give the definition again with --define")
    line = progress_bar(args, f"sweep {name or ''}".strip(), "candidate")
    try:
        s = run_sweep(args.project, name, scheduler=args.scheduler, workers=args.workers,
                      serial=args.serial, progress=line.sweep)
    except KeyboardInterrupt:
        line.close()
        print("mbmap sweep: interrupted; the candidates evaluated so far are kept (run again "
              "to resume)", file=sys.stderr)
        return EXIT_INTERRUPTED
    finally:
        line.close()
    say(args, f"{args.project}: sweep {s.name!r}: {s.n_evaluated}/{s.n_candidates} candidates "
               f"({s.n_this_run} now, {s.n_resumed} resumed; {s.n_failed} failed, "
               f"{s.n_over_limit} over a limit) in {s.seconds:.1f} s"
               + (f" on {s.workers}" if s.workers else "; already complete"))
    for k, (index, value) in enumerate(s.best, start=1):
        say(args, f"  best {k}: candidate {index} ({value:.4g})")
    for e in s.errors:
        print(printable(f"mbmap sweep: warning: a task failed, its candidates stay to do: {e}",
                        newlines=False), file=sys.stderr)
    if not s.complete:
        print(f"mbmap sweep: {s.n_candidates - s.n_evaluated} candidates still to do; run "
              "again to resume", file=sys.stderr)
        return EXIT_BAD_INPUT
    return EXIT_OK
