"""`mbmap analyze PROJECT --actuator-failure [--failure-mode free|locked] [--friction C,B]
[--weights W1,...] [-t TRAJECTORY]`: every single-actuator failure of the robot along a
trajectory (engine.redundant). For each failed actuator, the worst peak and the RMS effort of
every remaining actuator, or the time and pose from which the motion can no longer be carried.
Exit 0 when every failure is carried, 2 when some is not (the report names each). The
per-case report is the requested output; --quiet silences its heading line and the progress."""
from __future__ import annotations

from mbmap.engine.errors import MBMAPError
from mbmap.engine.redundant import remaining_figures, single_failures

EXIT_NOT_CARRIED = 2            # projects.cli's EXIT_BAD_INPUT: the motion cannot be carried


def add_arguments(parser) -> None:
    parser.add_argument("--actuator-failure", action="store_true",
                        help="run every single-actuator failure along the trajectory: worst "
                        "peak and RMS effort of each remaining actuator, or where the motion "
                        "can no longer be carried")
    parser.add_argument("--failure-mode", choices=("free", "locked"), default="free",
                        help="a failed actuator free-wheels with its friction (default) or is locked")
    parser.add_argument("--friction", default="0,0", metavar="C,B",
                        help="a free-wheeling actuator's Coulomb [N m or N] and viscous "
                        "[N m s or N s] friction (default 0,0)")
    parser.add_argument("--weights", metavar="W1,W2,...",
                        help="effort weights per actuator (robot's active joints, then redundant "
                        "ones) for the minimum weighted-norm sharing (default: all 1)")


def _numbers(text: str, option: str) -> list:
    try:
        return [float(x) for x in text.split(",")]
    except ValueError:
        raise MBMAPError(f"{option}: not numbers: {text!r}") from None


def run(args, progress=None, out=print) -> int:
    """`progress(done, total)` and `out(text)` (silenced by --quiet) come from projects.cli."""
    from .h5file import load_project
    friction = _numbers(args.friction, "--friction")
    if len(friction) != 2 or min(friction) < 0:
        raise MBMAPError(f"--friction: give Coulomb,viscous (two numbers >= 0), got {args.friction!r}")
    weights = _numbers(args.weights, "--weights") if args.weights else None
    project = load_project(args.project)
    if args.trajectory not in project.trajectories:
        raise MBMAPError(project.missing_message(args.trajectory))
    model = project.robot.build()
    traj = project.trajectories[args.trajectory].generate(model, args.trajectory)
    base = None if project.robot.base_motion.is_still else project.robot.base_motion
    if progress is not None:
        progress(0, 1)
    cases = single_failures(model, traj.t, traj.q, traj.qd, traj.qdd, base, weights=weights,
                            mode=args.failure_mode, friction=tuple(friction))
    if progress is not None:
        progress(1, 1)
    out(f"{args.project}: single-actuator failures ({args.failure_mode}) along trajectory "
        f"'{args.trajectory}' ({len(traj.t)} samples)")
    for case in cases:
        print(report(case, traj.t))
    return 0 if all(c.carried for c in cases) else EXIT_NOT_CARRIED


def report(case, t) -> str:
    """The lines of one failure case: remaining actuators' worst peak and RMS, or the problem."""
    failed = case.names[case.failed]
    if not case.carried:
        return f"  {failed} failed: NOT CARRIED — {case.problem}"
    lines = [f"  {failed} failed: carried by the others"]
    for name, peak, when, rms in remaining_figures(case, t):
        lines.append(f"    {name}: peak {peak:.4g} at t = {when:.4g} s, RMS {rms:.4g}")
    return "\n".join(lines)
