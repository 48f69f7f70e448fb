"""Atomic file replacement: write a temporary file beside the target, flush and fsync it, then
`os.replace` it onto the target and fsync the directory. The previous file survives any failed
or interrupted save (an exception, KeyboardInterrupt, disk full, a crash before the rename);
the temporary file is removed on every failure path that Python sees.

OSErrors become ProjectFileError naming the target and the cause (disk full, permission
denied, missing directory, ...).
"""
from __future__ import annotations

import errno
import os
import secrets
from contextlib import contextmanager

from mbmap.engine.errors import ProjectFileError

TMP_MARK = ".tmp-"        # temporary files: .<name>.tmp-<random hex> (matches *.h5.tmp*)


def describe_os_error(exc: BaseException) -> str:
    """A short cause for an OSError, including h5py's OSErrors that carry the errno in text."""
    text = str(exc)
    code = getattr(exc, "errno", None)
    if code == errno.ENOSPC or "No space left" in text or "errno = 28" in text:
        return "the disk is full (no space left on device)"
    if code in (errno.EACCES, errno.EPERM) or "Permission denied" in text:
        return "permission denied"
    if code == errno.EROFS:
        return "read-only file system"
    if code == errno.EDQUOT:
        return "disk quota exceeded"
    return getattr(exc, "strerror", None) or text or type(exc).__name__


def _check_directory(path: str, what: str) -> str:
    directory = os.path.dirname(os.path.abspath(path))
    if os.path.isdir(path):
        raise ProjectFileError(f"{path}: cannot write the {what}: it is a directory")
    if not os.path.exists(directory):
        raise ProjectFileError(f"{path}: cannot write the {what}: directory {directory} does not exist")
    if not os.path.isdir(directory):
        raise ProjectFileError(f"{path}: cannot write the {what}: {directory} is not a directory")
    return directory


def _fsync_path(path: str, directory=False) -> None:
    fd = os.open(path, os.O_RDONLY | (getattr(os, "O_DIRECTORY", 0) if directory else 0))
    try:
        os.fsync(fd)
    except OSError:
        if not directory:             # some file systems refuse fsync on directories
            raise
    finally:
        os.close(fd)


def new_temp_path(path, what: str = "file") -> str:
    """Create an empty temporary file beside `path` (mode 0666 less the umask) and return its
    name: `.<name>.tmp-<random hex>` in the same directory, so os.replace stays atomic."""
    path = os.fspath(path)
    directory = _check_directory(path, what)
    base = os.path.basename(path)
    for _ in range(100):
        tmp = os.path.join(directory, f".{base}{TMP_MARK}{secrets.token_hex(4)}")
        try:
            os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
            return tmp
        except FileExistsError:
            continue
        except OSError as exc:
            raise ProjectFileError(f"{path}: cannot write the {what}: "
                                   f"{describe_os_error(exc)} (in {directory})") from None
    raise ProjectFileError(f"{path}: cannot create a temporary file in {directory}")


def commit(tmp: str, path) -> None:
    """fsync `tmp`, rename it onto `path`, fsync the directory."""
    path = os.fspath(path)
    _fsync_path(tmp)
    if os.path.exists(path):
        try:
            os.chmod(tmp, os.stat(path).st_mode & 0o7777)   # keep the target's permissions
        except OSError:
            pass
    os.replace(tmp, path)
    _fsync_path(os.path.dirname(os.path.abspath(path)), directory=True)


def discard(tmp: str) -> None:
    try:
        os.remove(tmp)
    except FileNotFoundError:
        pass


@contextmanager
def atomic_path(path, what: str = "file"):
    """Yield a temporary path beside `path`; the caller writes and closes it inside the block.
    On normal exit it replaces `path` atomically; on any exception it is removed and `path` is
    untouched. OSErrors are re-raised as ProjectFileError naming `path`."""
    tmp = new_temp_path(path, what)
    try:
        yield tmp
        commit(tmp, path)
    except OSError as exc:
        discard(tmp)
        raise ProjectFileError(f"{os.fspath(path)}: cannot save the {what}: "
                               f"{describe_os_error(exc)}; the previous file is unchanged") from exc
    except BaseException:
        discard(tmp)
        raise
