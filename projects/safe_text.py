"""Text from files printed as text: names and values read from a robot description, a project
or a CSV file may hold control characters (terminal escape sequences that retitle or clear the
terminal, carriage returns that overwrite a line, bidirectional overrides that reorder it).
`printable` shows each as a visible escape (\\x1b, \\r, \\u202e) instead."""
from __future__ import annotations

import re

# C0 controls but newline, DEL, C1 controls, bidirectional embeddings/overrides/isolates
_CONTROL = re.compile("[\x00-\x09\x0b-\x1f\x7f-\x9f\u200e\u200f\u202a-\u202e\u2066-\u2069]")


def _escape(m: re.Match) -> str:
    c = m.group()
    return {"\t": "\\t", "\r": "\\r"}.get(c) or (f"\\x{ord(c):02x}" if ord(c) < 0x100
                                                else f"\\u{ord(c):04x}")


def printable(text, newlines: bool = True) -> str:
    """`text` with every control character escaped; newlines kept when `newlines`."""
    text = str(text)
    out = _CONTROL.sub(_escape, text)
    return out if newlines else out.replace("\n", "\\n")
