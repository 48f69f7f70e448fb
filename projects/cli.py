"""The `mbmap` command line: new, run, info, export, import-csv, compare, simulate, analyze,
size, sweep, gui, modules, schema.

Exit codes (docs/cli.md): 0 ok; 2 bad input (any MBMAPError, an unreadable or unwritable
file, a value out of range), with one line on stderr naming what is wrong and where; 64 a usage
error (an unknown option, a missing argument: the command line itself is malformed); 1
internal failure (a bug: the traceback is printed); 3 the desktop app is not available; 130
interrupted; 141 standard output closed (a pipe reader such as `head` stopped), silently. A
failed command leaves every existing file as it was. Every command takes -q/--quiet; an
output file given as `-` is written to standard output.
"""
from __future__ import annotations

import argparse
import dataclasses
import importlib
import os
import sys
import logging
import traceback

import numpy as np

from mbmap.engine.errors import MBMAPError, ProjectFileError

from . import cli_catalog, cli_completion, cli_failure, cli_size, cli_sweep
from .cli_logging import command_output
from .cli_output import (EXIT_BAD_INPUT, EXIT_INTERNAL, EXIT_INTERRUPTED, EXIT_NO_GUI,  # noqa: F401
                         EXIT_OK, EXIT_USAGE, output_path, progress_bar, say, silence_closed_pipe,
                         writes_to_stdout)
from .safe_text import printable
from .version import MBMAP_VERSION


class _ArgError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message):          # one line instead of usage + message + exit
        raise _ArgError(f"{self.prog}: {message} (see '{self.prog} --help')")


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="mbmap", description="MBMAP, the Module Based Manipulator Analysis Package: "
                "project files, headless runs and exports.")
    p.add_argument("--version", action="version", version=f"mbmap {MBMAP_VERSION}")
    p.add_argument("--verbose", "-v", action="count", default=0,
                   help="log what runs, files and sweeps do (-vv: in detail)")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    s = sub.add_parser("new", help="create a project file with a default trajectory")
    s.add_argument("out", metavar="OUT.h5")
    src = s.add_mutually_exclusive_group(required=True)
    src.add_argument("--modules", metavar="SEQ", help='module numbers or names, e.g. "2 8 5"')
    src.add_argument("--robot", metavar="ROBOT.json", help="a robot description (JSON)")
    src.add_argument("--urdf", metavar="ROBOT.urdf",
                     help="a serial URDF, imported as a chain of modules")
    src.add_argument("--example", metavar="NAME",
                     help="an example robot (t3_776, puma560, scara, five_bar_arm)")
    s.add_argument("--name", help="the robot's name")
    s.add_argument("--force", action="store_true", help="overwrite OUT.h5 if it exists")
    s.add_argument("--run", action="store_true", help="compute the default trajectory's results too")
    s.add_argument("--quiet", "-q", action="store_true", help="print nothing on success")
    s.set_defaults(func=_cmd_new)

    s = sub.add_parser("run", help="compute every (or one) trajectory's results into the project")
    s.add_argument("project", metavar="PROJECT")
    s.add_argument("--trajectory", "-t", action="append", metavar="NAME",
                   help="only this trajectory (may be repeated)")
    s.add_argument("--jacobian", action="store_true", help="also store the tool Jacobian")
    s.add_argument("--quiet", "-q", action="store_true", help="no progress bar, no summary")
    s.set_defaults(func=_cmd_run)

    s = sub.add_parser("info", help="robot, trajectories, results and whether they are stale")
    s.add_argument("project", metavar="PROJECT")
    s.set_defaults(func=_cmd_info)

    s = sub.add_parser("export", help="results to CSV or HDF5, robot to JSON, URDF or MJCF")
    s.add_argument("project", metavar="PROJECT")
    dst = s.add_mutually_exclusive_group(required=True)
    dst.add_argument("--csv", metavar="OUT.csv", help="one result as CSV")
    dst.add_argument("--h5", metavar="OUT.h5", help="results only, as a standalone HDF5 file")
    dst.add_argument("--robot-json", metavar="OUT.json", help="the robot description")
    dst.add_argument("--mjcf", metavar="OUT.xml",
                     help="the robot as MJCF (MuJoCo), loops closed by equality constraints")
    dst.add_argument("--urdf", metavar="OUT.urdf",
                     help="the robot as URDF (closed loops: the open tree, cut frames and "
                     "OUT.urdf.loops.json)")
    s.add_argument("--result", "-r", metavar="NAME",
                   help="which result (default: 'default' or the only one)")
    s.add_argument("--fields", metavar="A,B,...", help="CSV: only these arrays (time is always first)")
    s.add_argument("--ros", action="store_true", help="URDF: the ROS flavour (base_link, tool0, "
                   "materials, names with single underscores)")
    s.set_defaults(func=_cmd_export)

    s = sub.add_parser("import-csv", help="add a trajectory from a CSV of sampled joint positions")
    s.add_argument("project", metavar="PROJECT")
    s.add_argument("csv", metavar="SAMPLES.csv")
    s.add_argument("--name", default=None, help="trajectory name (default: the CSV file's stem)")
    s.add_argument("--force", action="store_true", help="replace a trajectory of that name")
    s.set_defaults(func=_cmd_import_csv)

    s = sub.add_parser("compare", help="the same task on several candidate robots, sizing "
                       "figures side by side")
    s.add_argument("candidates", nargs="+", metavar="CANDIDATE",
                   help='a module sequence ("2 8 5"), an example name, a robot .json or a '
                   'project .h5')
    s.add_argument("--points", metavar="POINTS.csv",
                   help="tool points x, y, z [m] to visit in order (default: the first "
                   "candidate's default tool path)")
    s.add_argument("--duration", type=float, default=None, metavar="S",
                   help="time to visit the tool points [s] (default 2)")
    s.add_argument("--csv", metavar="OUT.csv", help="also write the figures as CSV")
    s.set_defaults(func=_cmd_compare)

    s = sub.add_parser("simulate", help="forward dynamics: free motion, or a computed-torque "
                       "controller tracking a trajectory; stored as a trajectory with its results")
    s.add_argument("project", metavar="PROJECT")
    s.add_argument("--duration", type=float, default=2.0, metavar="S",
                   help="simulated time [s] (default: 2); the run stops earlier at a joint "
                   "limit or a loop's near-singular pose, keeping what was simulated")
    s.add_argument("--track", metavar="TRAJECTORY", help="follow this trajectory with a "
                   "computed-torque controller (default, without --track: free motion under "
                   "gravity, no efforts, from the default trajectory's first pose at rest)")
    s.add_argument("--quiet", "-q", action="store_true", help="no progress bar")
    s.add_argument("--name", default="simulation", help="the stored trajectory's name")
    s.set_defaults(func=_cmd_simulate)

    s = sub.add_parser("analyze", help="store design analyses in the project: reach map, "
                       "payload capacity")
    s.add_argument("project", metavar="PROJECT")
    s.add_argument("--reach", type=int, metavar="N", help="sample N poses for a reach map")
    s.add_argument("--payload-limits", metavar="E1,E2,...",
                   help="effort limits per active joint [N m or N]: the payload capacity over "
                   "the trajectory's poses")
    s.add_argument("--trajectory", "-t", default="default", metavar="NAME")
    cli_failure.add_arguments(s)        # --actuator-failure (projects.cli_failure)
    s.set_defaults(func=_cmd_analyze)

    cli_size.add_parser(sub)            # mbmap size: actuator selection (projects.cli_size)

    cli_sweep.add_command(sub)

    s = sub.add_parser("gui", help="open the desktop app")
    s.add_argument("project", nargs="?", metavar="PROJECT")
    s.add_argument("--screenshot", metavar="OUT.png", help="render the window to OUT.png and exit")
    s.add_argument("--dock", metavar="NAME", help="bring this panel to the front, e.g. sweeps")
    s.set_defaults(func=_cmd_gui)
    cli_catalog.add_commands(sub)
    cli_completion.add_command(sub)
    for command in sub.choices.values():
        if not any("--quiet" in a.option_strings for a in command._actions):
            command.add_argument("--quiet", "-q", action="store_true",
                                 help="print nothing but errors (and requested output)")
        command.add_argument("--verbose", "-v", action="count", default=argparse.SUPPRESS,
                             help="log what runs, files and sweeps do (-vv: in detail)")
    return p


# ---------------------------------------------------------------- commands
def _robot_from(args):
    from mbmap.module_library.catalog import EXAMPLES
    from mbmap.module_library.robot import RobotSpec

    from . import robot_json
    if args.modules is not None:
        try:
            return RobotSpec.from_sequence(args.modules), f"--modules {args.modules!r}"
        except MBMAPError as exc:
            raise type(exc)(f"--modules {args.modules!r}: {exc}") from None
    if args.robot is not None:
        return robot_json.load(args.robot), args.robot
    if getattr(args, "urdf", None) is not None:
        from .urdf_import import robot_from_urdf
        return robot_from_urdf(args.urdf), args.urdf
    if args.example not in EXAMPLES:
        raise ProjectFileError(f"--example: no example robot {args.example!r} "
                               f"(examples: {', '.join(EXAMPLES)})")
    return EXAMPLES[args.example](), f"example {args.example}"


def _cmd_new(args) -> int:
    from .h5file import save_project
    from .project import Project
    from .runner import check_assembly, run_project
    if os.path.exists(args.out) and not args.force:
        raise ProjectFileError(f"{args.out}: already exists (use --force to overwrite it)")
    robot, source = _robot_from(args)
    if args.name:
        robot = dataclasses.replace(robot, name=args.name)
    try:
        project = Project.new(robot)
        check_assembly(robot.build(), project.trajectories["default"])
    except ProjectFileError:
        raise
    except MBMAPError as exc:
        raise type(exc)(f"{source}: {exc}") from None
    save_project(project, args.out)
    spec = project.trajectories["default"]
    say(args, f"{args.out}: new project, robot '{robot.name}' ({len(robot.modules)} modules), "
               f"trajectory 'default' ({spec.kind}, {spec.params['duration']:g} s at {spec.rate:g} Hz)")
    if args.run:
        bar = progress_bar(args, "new --run")
        try:
            infos = run_project(args.out, ["default"], progress=bar)
        finally:
            bar.close()
        say(args, f"{args.out}: computed 'default' ({infos['default'].n_samples} samples)")
    return EXIT_OK


def _cmd_run(args) -> int:
    from .runner import run_project
    bar = progress_bar(args, "run")
    try:
        infos = run_project(args.project, args.trajectory, progress=bar, jacobian=args.jacobian)
    finally:
        bar.close()
    for name, info in infos.items():
        say(args, f"{args.project}: '{name}': {info.n_samples} samples in {info.seconds:.2f} s")
    return EXIT_OK


def _cmd_info(args) -> int:
    from .info import describe
    text, problem = describe(args.project)
    say(args, text)
    if problem:
        raise problem
    return EXIT_OK


def _pick_result(project, wanted):
    if wanted is not None:
        if wanted not in project.results:
            raise ProjectFileError(f"{project.path}: no result named {wanted!r} (results: "
                                   f"{', '.join(repr(n) for n in project.results) or 'none'})")
        return wanted
    if not project.results:
        raise ProjectFileError(f"{project.path}: no results yet (run 'mbmap run {project.path}' first)")
    if "default" in project.results or len(project.results) == 1:
        return "default" if "default" in project.results else next(iter(project.results))
    raise ProjectFileError(f"{project.path}: several results ({', '.join(project.results)}): "
                           "choose one with --result")


def _same_file(a, b) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def _cmd_export(args) -> int:
    from . import h5file
    out = args.csv or args.h5 or args.robot_json or args.urdf or args.mjcf
    if _same_file(out, args.project):
        raise ProjectFileError(f"{out}: is the project file itself; choose another output file")
    if args.ros and not args.urdf:
        raise _ArgError("mbmap export: --ros applies to --urdf only (see 'mbmap export --help')")
    project = h5file.load_project(args.project)
    args.stdout_taken = writes_to_stdout(out)
    suffix = next(ext for given, ext in ((args.csv, ".csv"), (args.h5, ".h5"), (args.robot_json, ".json"),
                                         (args.urdf, ".urdf"), (args.mjcf, ".xml")) if given)
    with output_path(out, suffix) as path:
        _export_to(args, project, path, out)
    return EXIT_OK


def _export_to(args, project, path, out) -> None:
    from . import csv_io, h5file, robot_json
    if args.robot_json:
        robot_json.save(project.robot, path)
        say(args, f"{out}: robot description '{project.robot.name}'")
    elif args.mjcf:
        from .mjcf import export_mjcf
        export_mjcf(project.robot.build(), path, project.robot.name)
        say(args, f"{out}: robot '{project.robot.name}' as MJCF")
    elif args.urdf:
        from .urdf import export_urdf
        model = project.robot.build()
        limits = None
        if args.ros:
            from .drive_store import joint_limits
            limits = joint_limits(args.project, model.active_names)
        written = export_urdf(model, path, project.robot.name, ros=args.ros, limits=limits)
        shown = [out] if path != out else written
        say(args, f"{', '.join(shown)}: robot '{project.robot.name}' as URDF"
             + ("" if not args.ros else ", effort and velocity limits from the stored drive "
                "selection" if limits is not None else ", no stored drive selection (mbmap size): "
                "effort and velocity limits are placeholders"))
    elif args.h5:
        names = h5file.export_results(args.project, path, None if args.result is None else [args.result])
        say(args, f"{out}: results {', '.join(names)}")
    else:
        name = _pick_result(project, args.result)
        fields = None if not args.fields else [f.strip() for f in args.fields.split(",") if f.strip()]
        headers = csv_io.export_result_csv(args.project, name, path, fields)
        say(args, f"{out}: result '{name}', {project.results[name].n_samples} rows, "
                   f"{len(headers)} columns")


def _cmd_import_csv(args) -> int:
    from .csv_io import import_trajectory_csv
    from .h5file import load_project, save_project
    from .project import check_name
    project = load_project(args.project)
    name = check_name(args.name or os.path.splitext(os.path.basename(args.csv))[0])
    if name in project.trajectories and not args.force:
        raise ProjectFileError(f"{args.project}: already has a trajectory {name!r} "
                               "(use --force to replace it)")
    try:
        model = project.robot.build()
    except MBMAPError as exc:
        raise type(exc)(f"{args.project}: {exc}") from None
    spec = import_trajectory_csv(args.csv, model.active_names)
    try:
        traj = spec.generate(model, name)
    except MBMAPError as exc:
        raise type(exc)(f"{args.csv}: {exc}") from None
    project.add_trajectory(name, spec)
    save_project(project, args.project)
    say(args, f"{args.project}: trajectory {name!r} from {args.csv} ({traj.n_samples} samples, "
               f"{traj.duration:g} s)")
    return EXIT_OK


def _candidate(text):
    """(label, RobotSpec) from a module sequence, example name, robot JSON or project file."""
    from mbmap.module_library.catalog import EXAMPLES
    from mbmap.module_library.robot import RobotSpec

    from . import robot_json
    from .h5file import load_project
    if text.endswith(".json"):
        return text, robot_json.load(text)
    if text.endswith(".h5"):
        return text, load_project(text).robot
    if text in EXAMPLES:
        return text, EXAMPLES[text]()
    try:
        return text, RobotSpec.from_sequence(text)
    except MBMAPError as exc:
        raise type(exc)(f"candidate {text!r}: {exc}") from None


def _cmd_compare(args) -> int:
    import dataclasses as dc

    from . import compare
    candidates = [_candidate(c) for c in args.candidates]
    task = compare.read_tool_points(args.points) if args.points else None
    if task is not None and args.duration is not None:
        task = dc.replace(task, duration=args.duration)
    if args.duration is not None and not args.duration > 0:
        raise MBMAPError(f"--duration must be > 0 s, got {args.duration}")
    bar = progress_bar(args, "compare", "candidate")
    try:
        rows = compare.compare(candidates, task, progress=bar)
    finally:
        bar.close()
    args.stdout_taken = writes_to_stdout(args.csv)
    say(args, compare.table(rows))
    if args.csv:
        with output_path(args.csv, ".csv") as path:
            compare.write_csv(rows, path)
    return EXIT_OK


def _cmd_simulate(args) -> int:
    from .simulation import simulate_into_project
    integration = progress_bar(args, "simulate", unit="ms")

    def sim_progress(t, duration):
        integration(int(round(1000 * t)), int(round(1000 * duration)))    # simulated time [ms]
    bar = progress_bar(args, "simulate: results")
    try:
        sim, _ = simulate_into_project(args.project, args.name, args.duration, track=args.track,
                                       progress=bar, sim_progress=sim_progress)
    finally:
        integration.close()
        bar.close()
    say(args, f"{args.project}: simulated {sim.simulated:.6g} s of {args.duration:g} s "
         f"({sim.n_evaluations} dynamics evaluations, closure residual ≤ "
         f"{sim.closure_residual.max():.2g} m) into trajectory '{args.name}' with its results")
    if sim.stop_reason:
        say(args, f"{args.project}: the simulation stopped early: {sim.stop_reason}")
    return EXIT_OK


def _cmd_analyze(args) -> int:
    from . import analysis_store
    if args.actuator_failure:
        bar = progress_bar(args, "analyze", "analysis")
        try:
            return cli_failure.run(args, progress=bar, out=lambda text: say(args, text))
        finally:
            bar.close()
    if args.reach is None and args.payload_limits is None:
        raise MBMAPError("mbmap analyze: give --reach N, --payload-limits E1,E2,... "
                         "or --actuator-failure")
    stages = [s for s in (args.reach, args.payload_limits) if s is not None]
    bar = progress_bar(args, "analyze", "analysis")
    try:
        return _analyses(args, analysis_store, bar, len(stages))
    finally:
        bar.close()


def _analyses(args, analysis_store, bar, n_stages: int) -> int:
    bar(0, n_stages)
    if args.reach is not None:
        if args.reach < 1:
            raise MBMAPError(f"--reach: needs at least 1 sample, got {args.reach}")
        ws = analysis_store.store_reach_map(args.project, args.reach)
        bar(1, n_stages)
        valid = int(ws["valid"].sum())
        say(args, f"{args.project}: reach map of {args.reach} poses ({valid} assemble), farthest "
                   f"tool point {float(np.max(np.linalg.norm(ws['points'][ws['valid']], axis=1), initial=0)):.4g} m")
    if args.payload_limits is not None:
        try:
            limits = [float(x) for x in args.payload_limits.split(",")]
        except ValueError:
            raise MBMAPError(f"--payload-limits: not numbers: {args.payload_limits!r}") from None
        cap = analysis_store.store_payload_capacity(args.project, limits, args.trajectory)
        bar(n_stages, n_stages)
        say(args, f"{args.project}: payload capacity {cap['mass']:.4g} kg over trajectory "
                   f"'{args.trajectory}' (limited by joint {cap['joint'] + 1} at t = {cap['time']:.4g} s)")
    return EXIT_OK


def _cmd_gui(args) -> int:
    if args.project is not None and not os.path.exists(args.project):
        raise ProjectFileError(f"{args.project}: no such file")
    try:
        app_main = importlib.import_module("mbmap.app.main")   # Qt only when asked for
    except ImportError as exc:
        print(f"mbmap gui: the desktop app is not available ({exc}); install MBMAP with its GUI "
              "dependencies (PySide6, pyqtgraph)", file=sys.stderr)
        return EXIT_NO_GUI
    run_gui = getattr(app_main, "run_gui", None)
    if run_gui is None:
        print("mbmap gui: the desktop app has no run_gui() yet", file=sys.stderr)
        return EXIT_NO_GUI
    return int(run_gui(args.project, screenshot=args.screenshot, dock=args.dock) or 0)


# ---------------------------------------------------------------- entry point
def _one_line(exc: BaseException) -> str:
    return printable(" ".join(str(exc).split()), newlines=False) or type(exc).__name__


def main(argv=None) -> int:
    """Run the command line with `argv` (default sys.argv[1:]); returns the exit code."""
    try:
        args, extra = _parser().parse_known_args(argv)
        if extra:
            raise _ArgError(f"mbmap {args.command}: unrecognized arguments: {' '.join(extra)} "
                            f"(see 'mbmap {args.command} --help')")
    except _ArgError as exc:
        print(_one_line(exc), file=sys.stderr)
        return EXIT_USAGE
    except SystemExit as exc:                  # --help, --version
        return exc.code if isinstance(exc.code, int) else EXIT_OK
    where = f"mbmap {args.command}"
    level = {0: logging.WARNING, 1: logging.INFO}.get(args.verbose, logging.DEBUG)
    with command_output(level):
        try:
            return args.func(args)
        except _ArgError as exc:               # options that do not go together
            print(_one_line(exc), file=sys.stderr)
            return EXIT_USAGE
        except MBMAPError as exc:
            print(f"{where}: error: {_one_line(exc)}", file=sys.stderr)
            return EXIT_BAD_INPUT
        except BrokenPipeError:                # the reader of our output went away
            return silence_closed_pipe()
        except OSError as exc:                 # a file problem no layer translated
            name = f"{exc.filename}: " if getattr(exc, "filename", None) else ""
            print(f"{where}: error: {name}{exc.strerror or _one_line(exc)}", file=sys.stderr)
            return EXIT_BAD_INPUT
        except KeyboardInterrupt:
            print(f"{where}: interrupted; existing files are unchanged", file=sys.stderr)
            return EXIT_INTERRUPTED
        except Exception as exc:               # a bug: say so, with the traceback
            traceback.print_exc()
            print(f"{where}: internal error (please report): {type(exc).__name__}: {_one_line(exc)}",
                  file=sys.stderr)
            return EXIT_INTERNAL


if __name__ == "__main__":
    sys.exit(main())
