"""JSON text from files as untrusted input: every way `json.loads` can fail becomes one error
naming the source and the place (a syntax error's line and column, an integer of more digits
than Python converts, nesting too deep for the parser)."""
from __future__ import annotations

import json

from mbmap.engine.errors import ProjectFileError


def loads(text: str, source: str, error=ProjectFileError, **kw):
    """json.loads(text, **kw); `error` naming `source` for any malformed text."""
    try:
        return json.loads(text, **kw)
    except json.JSONDecodeError as exc:
        raise error(f"{source}: not valid JSON: {exc.msg} at line {exc.lineno}, "
                    f"column {exc.colno}") from None
    except RecursionError:
        raise error(f"{source}: not valid JSON: nested too deeply") from None
    except ValueError as exc:          # e.g. an integer of more than 4300 digits
        raise error(f"{source}: not valid JSON: {' '.join(str(exc).split()[:12])}") from None
