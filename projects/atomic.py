"""Atomic file replacement: write a temporary file beside the target, flush and fsync it, then
`os.replace` it onto the target and fsync the directory. The previous file survives any failed
or interrupted save (an exception, KeyboardInterrupt, disk full, a crash before the rename);
the temporary file is removed on every failure path that Python sees.

OSErrors become ProjectFileError naming the target and the cause (disk full, permission
denied, missing directory, ...).

Paths as the user meant them: saving through a symbolic link writes the link's target (the
link stays); a target that exists but is not a regular file (a device node, a FIFO, a socket)
is refused, as is a read-only file (no write permission bit). A hard link is a second name of
the same file: a save replaces the file under the name it was given, so the other names keep
the previous content (docs/reliability.md).

Temporary files are named `.<name>.tmp-<pid>-<random hex>`: a writer killed outright (kill -9,
power cut) leaves its temporary behind, and the next command on that file removes the
temporaries whose process is gone (`remove_stale_temps`).
"""
from __future__ import annotations

import errno
import glob
import os
import secrets
import stat
from contextlib import contextmanager

from mbmap.engine.errors import ProjectFileError

TMP_MARK = ".tmp-"        # temporary files: .<name>.tmp-<pid>-<random hex> (matches *.h5.tmp*)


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


def is_write_failure(exc: BaseException) -> bool:
    """True for an OSError of a failing write (disk full, quota, read-only file system, I/O)."""
    if not isinstance(exc, (OSError, RuntimeError)):
        return False
    text = str(exc)
    return getattr(exc, "errno", None) in (errno.ENOSPC, errno.EDQUOT, errno.EROFS, errno.EIO) \
        or "errno = 28" in text or "No space left" in text or "errno = 5," in text


def as_os_error(exc: BaseException) -> BaseException:
    """An HDF5 error that reports a failed write in its text (h5py raises RuntimeError or
    OSError with "errno = 28" inside) as an OSError with that errno; other errors unchanged."""
    if not is_write_failure(exc) or (isinstance(exc, OSError) and exc.errno):
        return exc
    text = str(exc)
    code = errno.ENOSPC if ("errno = 28" in text or "No space left" in text) else errno.EIO
    return OSError(code, os.strerror(code))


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


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:          # another user's live process
        return True
    return True


def remove_stale_temps(path) -> list:
    """Remove the temporary files beside `path` left by writers that no longer run (their
    pid, in the name, is not a live process); returns the names removed."""
    path = os.fspath(path)
    directory = os.path.dirname(os.path.abspath(path))
    pattern = os.path.join(glob.escape(directory), f".{glob.escape(os.path.basename(path))}{TMP_MARK}*")
    removed = []
    for tmp in glob.glob(pattern):
        pid = os.path.basename(tmp).rsplit(TMP_MARK, 1)[1].split("-", 1)[0]
        if not pid.isdigit() or int(pid) == os.getpid() or _alive(int(pid)):
            continue
        try:
            os.remove(tmp)
            removed.append(tmp)
        except OSError:
            pass
    return removed


def resolve_target(path, what: str = "file") -> str:
    """The file a save to `path` writes: the target of a symbolic link, after refusing an
    existing target that is not a regular file or is read-only."""
    path = os.fspath(path)
    if os.path.islink(path):
        path = os.path.realpath(path)
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return path
    except OSError as exc:
        _check_directory(path, what)
        raise ProjectFileError(f"{path}: cannot write the {what}: {describe_os_error(exc)}") from None
    if stat.S_ISDIR(st.st_mode):
        raise ProjectFileError(f"{path}: cannot write the {what}: it is a directory")
    if not stat.S_ISREG(st.st_mode):
        raise ProjectFileError(f"{path}: cannot write the {what}: not a regular file (a device, "
                               "FIFO or socket); use '-' for standard output where a command "
                               "offers it")
    if not st.st_mode & 0o222:
        raise ProjectFileError(f"{path}: cannot write the {what}: the file is read-only "
                               f"(mode {stat.S_IMODE(st.st_mode):04o}); make it writable "
                               "(chmod u+w) to save over it")
    return path


def new_temp_path(path, what: str = "file") -> str:
    """Create an empty temporary file beside `path` (mode 0666 less the umask) and return its
    name: `.<name>.tmp-<pid>-<random hex>` in the same directory, so os.replace stays atomic.
    `path` is taken as resolved (resolve_target)."""
    path = os.fspath(path)
    directory = _check_directory(path, what)
    base = os.path.basename(path)
    remove_stale_temps(path)
    for _ in range(100):
        tmp = os.path.join(directory, f".{base}{TMP_MARK}{os.getpid()}-{secrets.token_hex(4)}")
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
    On normal exit it replaces `path` (the target, when `path` is a symbolic link) atomically;
    on any exception it is removed and `path` is untouched. OSErrors are re-raised as
    ProjectFileError naming `path`."""
    path = resolve_target(path, what)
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
