"""Project files as untrusted input: what is checked before MBMAP reads a byte of their data.

A project file can at worst be refused. `check_regular` runs before any open (a FIFO or a
device would block or stream without end); `audit` runs on every opened file, before any
object is read, and refuses (ProjectFileError naming the file and the object):

- links that leave the file or point elsewhere in it: external links, soft links (MBMAP
  writes only hard links);
- datasets whose data live outside the file: external raw storage (`Dataset.external`),
  virtual datasets (`is_virtual`);
- filters other than those MBMAP writes (gzip, shuffle, Fletcher-32): a user-defined filter
  would load a plugin;
- data types MBMAP never writes (references, compound, opaque types);
- declared sizes the stored bytes cannot hold: a chunked dataset must have all its chunks
  and at most `MAX_RATIO` times its stored bytes once decompressed; a contiguous one must
  store all its bytes;
- datasets with a `data_sha256` attribute (sizing figures, analyses, sweep tables, sampled
  trajectories: everything without a Fletcher-32 checksum) whose data no longer match it.

Result arrays carry a Fletcher-32 checksum per chunk, which HDF5 checks on every read; every
read of stored results also refuses NaN and infinity (`check_finite`).
"""
from __future__ import annotations

import hashlib
import os
import stat

import h5py
import numpy as np

from mbmap.engine.errors import ProjectFileError

from .memory import size_text as _size
from .safe_text import printable

ALLOWED_FILTERS = {h5py.h5z.FILTER_DEFLATE: "gzip", h5py.h5z.FILTER_SHUFFLE: "shuffle",
                   h5py.h5z.FILTER_FLETCHER32: "fletcher32"}
MAX_RATIO = 1100                 # deflate cannot expand data by more than ~1032 : 1
SLACK_BYTES = 1 << 20            # small datasets: metadata and fill values
SHA_ATTR = "data_sha256"
# what h5py raises for damaged bytes, besides ProjectFileError's own checks
H5_ERRORS = (KeyError, OSError, ValueError, TypeError, RuntimeError, SystemError, IndexError,
             UnicodeDecodeError, OverflowError)


def check_regular(path, what: str = "project file") -> os.stat_result:
    """os.stat of `path`, which must be an existing regular file (not a directory, FIFO,
    device or socket): checked before any open, so a read never blocks."""
    path = os.fspath(path)
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise ProjectFileError(f"{path}: no such file") from None
    except OSError as exc:
        raise ProjectFileError(f"{path}: cannot read the {what}: {exc.strerror or exc}") from None
    if stat.S_ISDIR(st.st_mode):
        raise ProjectFileError(f"{path}: is a directory, not a {what}")
    if not stat.S_ISREG(st.st_mode):
        raise ProjectFileError(f"{path}: is not a regular file ({_kind(st.st_mode)}), not a {what}")
    return st


def _kind(mode) -> str:
    for test, name in ((stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "not a regular file"


def data_sha256(data) -> str:
    """sha256 of a dataset's content: numbers as C-order little-endian bytes with dtype and
    shape, strings as UTF-8 joined by NUL."""
    a = np.asarray(data)
    h = hashlib.sha256()
    if a.dtype.kind in "OSU":
        h.update(b"str" + repr(a.shape).encode())
        h.update("\x00".join(x.decode("utf-8", "replace") if isinstance(x, bytes) else str(x)
                             for x in a.ravel().tolist()).encode("utf-8"))
    else:
        a = np.ascontiguousarray(a, dtype=a.dtype.newbyteorder("<"))
        h.update(f"{a.dtype.str}{a.shape}".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def create_checked(group: h5py.Group, name: str, data, **opts) -> h5py.Dataset:
    """group.create_dataset(name, data=data, **opts) with the `data_sha256` of its content."""
    d = group.create_dataset(name, data=data, **opts)
    d.attrs[SHA_ATTR] = data_sha256(d.asstr()[()] if h5py.check_string_dtype(d.dtype) else d[()])
    return d


def check_finite(a: np.ndarray, where: str, time=None, labels=None, offset: int = 0) -> None:
    """ProjectFileError when a stored array holds NaN or infinity: names the first element
    (sample number counted from `offset`, its time when `time` (len(a),) is given, and the
    label of axis 1 when given)."""
    if a.dtype.kind != "f" or np.isfinite(a).all():
        return
    idx = np.argwhere(~np.isfinite(a))[0]
    at = f"sample {offset + int(idx[0])}" + (f" (t = {float(time[idx[0]]):.6g} s)" if time is not None
                                            and a.ndim and idx[0] < len(time) else "")
    if labels is not None and len(idx) > 1 and idx[1] < len(labels):
        at += f", {labels[idx[1]]}"
    raise ProjectFileError(f"{where}: stored value {a[tuple(idx)]} at {at} is not finite: "
                           "the file is damaged (results never hold NaN or infinity)")


# ---------------------------------------------------------------- the audit
def audit(f: h5py.File, path) -> None:
    """Refuse `f` (opened from `path`) if any link or dataset would make MBMAP read outside
    the file, run a plugin or allocate more than the file holds; verify every data_sha256."""
    path = os.fspath(path)
    bad = []

    def link(name, lk):
        if isinstance(lk, h5py.ExternalLink):
            bad.append(f"/{name}: refused: an external link to {lk.filename}:{lk.path}")
        elif isinstance(lk, h5py.SoftLink):
            bad.append(f"/{name}: refused: a soft link to {lk.path}")
        return bad[0] if bad else None        # stop at the first problem

    f.visititems_links(link)
    if bad:
        raise ProjectFileError(f"{path}:{printable(bad[0], newlines=False)} (MBMAP files hold only their own "
                               "objects)")

    def obj(name, o):
        if isinstance(o, h5py.Dataset):
            problem = _dataset_problem(o)
            if problem:
                bad.append(f"/{name}: {problem}")
                return bad[0]
        return None

    f.visititems(obj)
    if bad:
        raise ProjectFileError(f"{path}:{printable(bad[0], newlines=False)}")


def _dataset_problem(d: h5py.Dataset) -> str | None:
    if d.is_virtual:
        return "refused: a virtual dataset (its data would come from other files)"
    if d.external:
        return f"refused: external raw storage in {', '.join(str(e[0]) for e in d.external)}"
    plist = d.id.get_create_plist()
    for k in range(plist.get_nfilters()):
        code = plist.get_filter(k)[0]
        if code not in ALLOWED_FILTERS:
            return f"refused: filter {code} is not one MBMAP writes (gzip, shuffle, fletcher32)"
    kind = d.dtype.kind
    if not (kind in "fiub" or h5py.check_string_dtype(d.dtype)) or d.dtype.names:
        return f"refused: data type {d.dtype} is not one MBMAP writes"
    return _size_problem(d) or _checksum_problem(d)


def _size_problem(d: h5py.Dataset) -> str | None:
    declared = int(np.prod(d.shape, dtype=np.float64) * d.dtype.itemsize) if d.shape else d.dtype.itemsize
    if declared <= SLACK_BYTES:
        return None
    stored = d.id.get_storage_size()
    if d.chunks is None:
        if stored < declared:
            return (f"damaged or crafted: declares {_size(declared)} but stores {_size(stored)}")
        return None
    expected = int(np.prod([-(-n // c) for n, c in zip(d.shape, d.chunks)], dtype=np.float64))
    have = d.id.get_num_chunks()
    if have < expected or declared > MAX_RATIO * stored + SLACK_BYTES:
        return (f"damaged or crafted: declares {_size(declared)} in {expected} chunks but "
                f"stores {have} chunks, {_size(stored)}")
    return None


def _checksum_problem(d: h5py.Dataset) -> str | None:
    want = d.attrs.get(SHA_ATTR)
    if want is None:
        return None
    try:
        data = d.asstr()[()] if h5py.check_string_dtype(d.dtype) else d[()]
    except (OSError, ValueError, UnicodeDecodeError) as exc:
        return f"damaged: cannot read the data ({str(exc).split('(')[0].strip()})"
    if data_sha256(data) != (want.decode() if isinstance(want, bytes) else str(want)):
        return "damaged: the data do not match their checksum"
    return None


def verify_stored(group: h5py.Group, where: str, block_bytes: int = 1 << 25) -> None:
    """Read every dataset under `group` block by block (HDF5 checks each chunk's Fletcher-32)
    and refuse non-finite values in result arrays: run before stored results are copied into
    a new file, since HDF5 copies chunks without checking them."""
    datasets = []
    group.visititems(lambda name, o: datasets.append((name, o)) if isinstance(o, h5py.Dataset)
                     and o.shape and o.size and o.dtype.kind == "f" else None)
    for name, d in datasets:
        results = "fields" in d.parent.attrs          # a result group: never NaN or infinity
        time = d.parent["time"] if results and "time" in d.parent else None
        row = max(1, d.size // d.shape[0] * d.dtype.itemsize)
        step = max(1, block_bytes // row)
        for start in range(0, d.shape[0], step):
            stop = min(d.shape[0], start + step)
            try:
                a = d[start:stop]
            except (OSError, ValueError) as exc:
                raise ProjectFileError(f"{where}/{name}: samples {start}-{stop - 1} cannot be "
                                       f"read, the file is damaged "
                                       f"({str(exc).split('(')[0].strip()})") from None
            if results:
                check_finite(a, f"{where}/{name}", None if time is None else time[start:stop],
                             offset=start)
