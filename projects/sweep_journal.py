"""The sweep journal: an append-only JSON-lines file beside the project,
`<project>.sweep-<name>.jsonl`, that receives every candidate record the moment its batch
comes back (flushed and fsynced per batch). The project file itself is only ever rewritten
atomically (at checkpoints and at the end); the journal is what makes an interrupted sweep —
Ctrl-C, a killed process, a power cut — resumable without recomputing what was done.

Line 1: {"journal": "mbmap-sweep", "sha256": <definition sha256>}; then one record per line.
A torn last line (the process died mid-write, the disk filled up) is cut off on reading, with a
warning; an empty journal is started afresh.
"""
from __future__ import annotations

import json
import os
import warnings

from mbmap.engine.errors import ProjectFileError

from .atomic import describe_os_error
from .h5guard import check_regular

MARK = "mbmap-sweep"


def journal_path(project_path, name: str) -> str:
    return f"{os.fspath(project_path)}.sweep-{name}.jsonl"


class Journal:
    """Records of one sweep definition (sha256) in the file `path`."""

    def __init__(self, path: str, sha256: str):
        self.path, self.sha256 = path, sha256

    def read(self) -> dict:
        """index -> record of what the journal holds ({} if there is no journal). A journal
        left empty or cut short (a full disk, a killed process) is recovered: the records up
        to its last whole line are kept, the torn rest dropped, with a warning. A journal of
        another definition, or a file that is not a journal, is an error naming the file (it
        is never silently discarded)."""
        if not os.path.lexists(self.path):
            return {}
        check_regular(self.path, "sweep journal")
        try:
            with open(self.path, "rb") as f:
                raw = f.read()
        except OSError as exc:
            raise ProjectFileError(f"{self.path}: cannot read the sweep journal "
                                   f"({describe_os_error(exc)})") from None
        whole = raw[:raw.rfind(b"\n") + 1]
        if len(whole) < len(raw) or not raw:
            self._recover(whole, len(raw) - len(whole))
        lines = whole.decode("utf-8", "replace").split("\n")
        if not whole:
            return {}
        try:
            head = json.loads(lines[0])
        except (json.JSONDecodeError, RecursionError, ValueError):
            head = None
        if not isinstance(head, dict) or head.get("journal") != MARK:
            raise ProjectFileError(f"{self.path}: not an MBMAP sweep journal (move it away, or "
                                   "delete it to evaluate its candidates again)")
        if head.get("sha256") != self.sha256:
            raise ProjectFileError(f"{self.path}: this journal belongs to another version of the "
                                   "sweep definition; run with --restart to discard it")
        out = {}
        for line in lines[1:]:
            if not line.strip():
                continue
            try:
                rec = json.loads(line)
                out.setdefault(int(rec["index"]), rec)
            except (json.JSONDecodeError, KeyError, TypeError, ValueError, RecursionError):
                continue                   # a damaged line: its candidate is evaluated again
        return out

    def _recover(self, whole: bytes, dropped: int) -> None:
        """Cut a torn tail off the journal (or remove a journal with no whole line)."""
        what = (f"kept the records up to its last whole line, dropped {dropped} bytes of a "
                "torn one" if whole else "it holds no whole line (it is empty) and is started "
                "afresh")
        warnings.warn(f"{self.path}: the sweep journal was cut short (an interrupted write); "
                      f"{what}", RuntimeWarning, stacklevel=3)
        try:
            if whole:
                os.truncate(self.path, len(whole))
            else:
                os.remove(self.path)
        except OSError as exc:
            raise ProjectFileError(f"{self.path}: cannot repair the sweep journal "
                                   f"({describe_os_error(exc)})") from None

    def append(self, records) -> None:
        """Append records and make them durable before returning."""
        new = not os.path.exists(self.path) or os.path.getsize(self.path) == 0
        text = "".join(json.dumps(r, allow_nan=False, separators=(",", ":")) + "\n" for r in records)
        try:
            with open(self.path, "a", encoding="utf-8") as f:
                if new:
                    f.write(json.dumps({"journal": MARK, "sha256": self.sha256}) + "\n")
                elif f.tell() and not self._ends_with_newline():
                    f.write("\n")          # close a torn line before appending
                f.write(text)
                f.flush()
                os.fsync(f.fileno())
        except OSError as exc:
            raise ProjectFileError(f"{self.path}: cannot write the sweep journal "
                                   f"({describe_os_error(exc)})") from None

    def _ends_with_newline(self) -> bool:
        with open(self.path, "rb") as f:
            f.seek(-1, os.SEEK_END)
            return f.read(1) == b"\n"

    def remove(self) -> None:
        try:
            os.remove(self.path)
        except FileNotFoundError:
            pass
