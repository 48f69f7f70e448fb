"""`mbmap completion SHELL`: a shell completion script for the command line, generated from
its own argument parser by shtab (an optional dependency: `pip install 'mbmap[completion]'`),
so it never falls behind the commands and options.

    mbmap completion bash > ~/.local/share/bash-completion/completions/mbmap
    mbmap completion zsh > "${fpath[1]}/_mbmap"
"""
from __future__ import annotations

from mbmap.engine.errors import MBMAPError

SHELLS = ("bash", "zsh", "tcsh")


def add_command(sub) -> None:
    """Add `completion` to the command line's subparsers `sub`."""
    s = sub.add_parser("completion", help="print a shell completion script (bash, zsh, tcsh)")
    s.add_argument("shell", choices=SHELLS)
    s.set_defaults(func=cmd_completion)


def cmd_completion(args) -> int:
    try:
        import shtab
    except ImportError:
        raise MBMAPError("mbmap completion: shell completion needs shtab; install it with "
                         "pip install 'mbmap[completion]'") from None
    from .cli import _parser
    print(shtab.complete(_parser(), shell=args.shell))
    return 0
