"""`mbmap size PROJECT --motors M.csv --gearboxes G.csv [--objective mass|price|margin]`:
choose every active joint's motor and gearbox from the catalogues on all the project's
trajectories, with the drives' masses fed back, print the choice and its margins and store it
(projects.drive_store). Where no combination fits a joint, print which rating it misses and by
how much, store nothing and exit 2. With `--check M+G,...` check those drives instead: every
violation printed with its trajectory and time, and stored."""
from __future__ import annotations

import math

from mbmap.engine.drive_selection import OBJECTIVES
from mbmap.engine.drives import CHECKS
from mbmap.engine.errors import MBMAPError

from .safe_text import printable


def add_parser(sub) -> None:
    s = sub.add_parser("size", help="choose each joint's motor and gearbox from catalogues "
                       "(drive masses fed back) and store the choice with its margins")
    s.add_argument("project", metavar="PROJECT")
    s.add_argument("--motors", required=True, metavar="M.csv", help="motor catalogue (CSV or JSON)")
    s.add_argument("--gearboxes", required=True, metavar="G.csv",
                   help="gearbox catalogue (CSV or JSON)")
    s.add_argument("--objective", choices=OBJECTIVES, default="mass",
                   help="rank the fitting drives by mass (default), price or margin")
    s.add_argument("--check", metavar="M+G,M+G,...",
                   help="check these drives (one MOTOR+GEARBOX per active joint, base first) "
                   "instead of selecting; every violation is printed with its time, and stored")
    s.add_argument("--candidates", type=int, default=0, metavar="K",
                   help="also list the K best combinations of every joint")
    s.set_defaults(func=run)


def _time(t: float) -> str:
    return "over the whole trajectory (RMS)" if math.isnan(t) else f"at t = {t:.4g} s"


def failure_text(v: dict) -> str:
    """One line: which rating a drive misses, by how much, where and when."""
    return (f"{v['what']}: {v['demand']:.4g} > {v['rating']:.4g} {v['unit']} "
            f"(+{100 * v['over']:.3g} %) on '{v['trajectory']}' {_time(v['time'])}")


def worst_check(candidate) -> str:
    """What limits a candidate most (the check with the largest utilisation)."""
    key = max(candidate.utilisation, key=lambda k: candidate.utilisation[k][0])
    return CHECKS[key][0]


def report(selection, checks) -> str:
    """The text `mbmap size` prints for a Selection and its check_drives dict."""
    names = selection.model.active_names
    head = ("given drives, their masses on the robot" if selection.objective == "given" else
            f"objective: {selection.objective}; fixed point after {selection.passes} passes "
            "(tool to base, drive masses fed back)")
    lines = [head,
             f"{'joint':<22} {'motor + gearbox':<22} {'mass kg':>8} {'margin':>8}  limited by"]
    for j, (drive, ranked) in enumerate(zip(selection.drives, selection.candidates)):
        best = ranked[0]
        lines.append(f"{names[j]:<22} {drive.name:<22} {drive.mass:>8.3g} "
                     f"{100 * best.margin:>7.3g}%  {worst_check(best)}")
    total = sum(d.mass for d in selection.drives)
    prices = [d.price for d in selection.drives]
    lines.append(f"drives' mass {total:.4g} kg" + ("" if None in prices else
                                                    f", price {sum(prices):.6g}"))
    for name, res in checks.items():
        lines.append(f"trajectory '{name}': winding losses "
                     + ", ".join(f"{e:.3g}" for e in res["loss_energy"]) + " J; electrical energy "
                     + ", ".join(f"{e:.3g}" for e in res["electrical_energy"]) + " J")
    return "\n".join(lines)


def candidates_text(selection, k: int) -> str:
    names = selection.model.active_names
    lines = []
    for j, ranked in enumerate(selection.candidates):
        lines.append(f"{names[j]}: {sum(c.feasible for c in ranked)} of {len(ranked)} "
                     "combinations fit")
        for c in ranked[:k]:
            price = "-" if c.drive.price is None else f"{c.drive.price:.6g}"
            lines.append(f"    {c.drive.name:<22} mass {c.drive.mass:.3g} kg, price {price}, "
                         f"margin {100 * c.margin:.3g}%" + ("" if c.feasible else " (does not fit)"))
    return "\n".join(lines)


def violations_text(selection, checks) -> str:
    """Every failed check of the chosen drives, per trajectory, with its time."""
    names = selection.model.active_names
    lines = []
    for trajectory, res in checks.items():
        for v in res["violations"]:
            lines.append(f"VIOLATION joint {v['joint'] + 1} ({names[v['joint']]}), "
                         + failure_text({**v, "trajectory": trajectory}))
    return "\n".join(lines)


def run(args) -> int:
    from . import drive_store
    if args.candidates < 0:
        raise MBMAPError(f"--candidates: expected K >= 0, got {args.candidates}")
    selection, checks = drive_store.size_project(args.project, args.motors, args.gearboxes,
                                                 args.objective, given=args.check)
    _say(report(selection, checks))
    if args.check is not None:
        found = violations_text(selection, checks)
        _say(found or "every drive fits on every trajectory")
        _status(args, f"{args.project}: stored as analysis 'drive_selection' (given drives)")
        return 0
    if args.candidates:
        _say(candidates_text(selection, args.candidates))
    short = selection.shortfalls()
    if short:
        names = selection.model.active_names
        for j, closest in short:
            _say(f"NO DRIVE FITS joint {j + 1} ({names[j]}); the closest, {closest.drive.name}, misses:")
            for v in closest.failures:
                _say(f"    {failure_text(v)}")
        j, closest = short[0]
        raise MBMAPError(f"no motor + gearbox of the catalogues fits joint {j + 1} "
                         f"({names[j]}): {failure_text(closest.failures[0])}; nothing stored")
    _status(args, f"{args.project}: stored as analysis 'drive_selection'")
    return 0


def _status(args, text: str) -> None:
    """A line about what was done (not the requested report): silenced by --quiet."""
    if not getattr(args, "quiet", False):
        _say(text)


def _say(text: str) -> None:
    """Print text that may hold names from files, control characters escaped."""
    print(printable(text))
