"""The catalogue commands of the command line: `mbmap modules` (the module types: number,
name, active DOF and parameters with units) and `mbmap schema` (the robot JSON Schema)."""
from __future__ import annotations

import math
import textwrap


def add_commands(sub) -> None:
    """Add `modules` and `schema` to the command line's subparsers `sub`."""
    s = sub.add_parser("modules", help="list the module types: number, name, DOF, parameters "
                       "with units (plugins' included)")
    s.add_argument("type", nargs="?", metavar="TYPE",
                   help="one module type (name or number): every parameter with its unit, "
                   "default, bounds and meaning")
    s.set_defaults(func=cmd_modules)

    s = sub.add_parser("schema", help="the JSON Schema (draft 2020-12) of robot descriptions")
    s.add_argument("--output", "-o", metavar="OUT.json", default="-",
                   help="write it to this file (default: standard output)")
    s.set_defaults(func=cmd_schema)


def _bounds(p) -> str:
    if p.choices is not None:
        return "one of " + ", ".join(f"{c:g}" for c in p.choices)
    lo = "-inf" if not math.isfinite(p.lower) else f"{p.lower:g}"
    hi = "inf" if not math.isfinite(p.upper) else f"{p.upper:g}"
    return f"[{lo}, {hi}]"


def modules_table(types) -> str:
    """One block per type: `  8  seven_bar  2 DOF  title`, then its parameters `name [unit]`."""
    lines = []
    for cls in types:
        lines.append(f"{cls.number:3d}  {cls.name:<20} {cls.dof} DOF  {cls.title}")
        params = ", ".join(f"{p.name} [{p.unit or '-'}]" for p in cls.parameters)
        lines += textwrap.wrap(params, 96, initial_indent=" " * 5, subsequent_indent=" " * 5)
    return "\n".join(lines)


def module_details(cls) -> str:
    rows = [(p.name, p.unit or "-", f"{p.default:g}", _bounds(p), p.description)
            for p in cls.parameters]
    head = ("parameter", "unit", "default", "bounds", "meaning")
    widths = [max(len(r[k]) for r in [head, *rows]) for k in range(4)]
    fmt = lambda r: "  ".join(v.ljust(w) for v, w in zip(r, widths)) + "  " + r[4]  # noqa: E731
    text = [f"{cls.number} {cls.name}: {cls.title} ({cls.dof} active DOF; SI units)"]
    if cls.description:
        text += textwrap.wrap(cls.description, 96)
    return "\n".join([*text, fmt(head), *map(fmt, rows)])


def cmd_modules(args) -> int:
    from mbmap.module_library.registry import all_types, lookup
    text = (module_details(lookup(args.type)) if args.type is not None
            else modules_table(all_types().values()))
    if not args.quiet:
        print(text)
    return 0


def cmd_schema(args) -> int:
    from .atomic import atomic_path
    from .cli_output import output_path, writes_to_stdout
    from .robot_schema import schema_text
    text = schema_text()
    with output_path(args.output, ".json") as path:
        with atomic_path(path, "robot schema") as tmp:
            with open(tmp, "w", encoding="utf-8", newline="\n") as fh:
                fh.write(text)
    if not args.quiet and not writes_to_stdout(args.output):
        print(f"{args.output}: robot JSON Schema (draft 2020-12)")
    return 0
