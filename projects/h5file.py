"""The MBMAP project file (HDF5), format "mbmap-project" version 1 (docs/file-format.md).

    /                         attrs: format, format_version, mbmap_version, units = "SI", created_by
    /robot                    UTF-8 string: the robot description JSON (projects.robot_json);
                              attr sha256 of the text
    /trajectories/<name>      attrs: kind, spec (JSON of TrajectorySpec.to_json()), sha256;
                              kind "samples": datasets t (N,), q (N, n) [, qd, qdd]
    /results/<name>           one group per result (projects.h5results)
    /analysis/<name>          stored design analyses (projects.analysis_store)
    /sweeps/<name>            design sweeps: definition, results table, best candidates
                              (projects.sweep_store)

Files are written with HDF5 1.8 object formats (libver v108: checksummed metadata, readable by
any HDF5 >= 1.8, h5py, MATLAB, pandas via h5py). Every save is atomic (projects.atomic). Reading
never uses pickle or eval; every problem is a ProjectFileError naming the file and the object.
"""
from __future__ import annotations

import errno
import hashlib
import json
import logging
import os
from contextlib import contextmanager

import h5py
import numpy as np

from mbmap.engine.errors import MBMAPError, ProjectFileError
from mbmap.engine.evaluate import Result

from . import h5scales, json_text, robot_json
from .atomic import (as_os_error, atomic_path, describe_os_error, is_write_failure,
                     remove_stale_temps, resolve_target)
from .h5guard import H5_ERRORS, audit, check_regular, create_checked, verify_stored
from .h5results import read_group, read_info, write_result
from .project import Project, check_name
from .trajectory_spec import KINDS, TrajectorySpec
from .version import MBMAP_VERSION

log = logging.getLogger(__name__)

FORMAT = "mbmap-project"
RESULTS_FORMAT = "mbmap-results"        # `mbmap export --h5`: results only
FORMAT_VERSION = 1
LIBVER = ("v108", "v108")
_STR = h5py.string_dtype("utf-8")
_SPEC_KEYS = {"kind", "params", "rate", "n_samples"}
CARRIED_GROUPS = ("analysis", "sweeps")    # copied as stored on every rewrite of the file


def _sha(text: str) -> str:
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


# ---------------------------------------------------------------- opening and checking
def open_h5(path, what: str = "project file") -> h5py.File:
    """An HDF5 file opened read-only and audited (projects.h5guard: nothing outside the file is
    ever read); ProjectFileError for a missing, unreadable, non-regular, non-HDF5 or refused
    file. Temporary files of writers of `path` that no longer run are removed first."""
    path = os.fspath(path)
    st = check_regular(path, what)
    if st.st_size == 0:
        raise ProjectFileError(f"{path}: the file is empty, not a {what}")
    remove_stale_temps(path)
    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        text = str(exc)
        if "truncated" in text:
            why = "the file is truncated (incomplete copy or interrupted download?)"
        elif "signature" in text:
            why = "not an HDF5 file"
        elif "ermission" in text or getattr(exc, "errno", None) is not None:
            why = describe_os_error(exc)
        else:
            why = f"damaged or not an HDF5 file ({text.split('(')[-1].rstrip(')')})"
        raise ProjectFileError(f"{path}: cannot open as a {what}: {why}") from None
    try:
        audit(f, path)
    except ProjectFileError:
        f.close()
        raise
    except H5_ERRORS as exc:
        f.close()
        raise ProjectFileError(f"{path}: damaged {what}: "
                               f"{str(exc).split('(')[0].strip() or type(exc).__name__}") from None
    return f


@contextmanager
def open_file(path, what: str = "project file"):
    """open_h5 as a context for reading: h5py errors inside the block (damaged objects) become
    ProjectFileError naming the file."""
    f = open_h5(path, what)
    try:
        yield f
    except H5_ERRORS as exc:
        raise ProjectFileError(f"{os.fspath(path)}: damaged {what}: "
                               f"{str(exc).split('(')[0].strip() or type(exc).__name__}") from None
    finally:
        f.close()


def check_format(f: h5py.File, path, expect=FORMAT) -> int:
    """The format version of an open file, after checking its format name."""
    fmt = f.attrs.get("format")
    if fmt is None:
        raise ProjectFileError(f"{path}: not an MBMAP file (HDF5 without a 'format' attribute on /)")
    fmt = fmt.decode() if isinstance(fmt, bytes) else str(fmt)
    if fmt != expect:
        hint = (" (a results export: open the project it came from)" if fmt == RESULTS_FORMAT else "")
        raise ProjectFileError(f"{path}: format is '{fmt}', expected '{expect}'{hint}")
    v = f.attrs.get("format_version")
    if not isinstance(v, (int, np.integer)):
        raise ProjectFileError(f"{path}: attribute 'format_version' must be an integer, got {v!r}")
    if v > FORMAT_VERSION:
        raise ProjectFileError(f"{path}: format version {int(v)} is newer than this MBMAP "
                               f"({MBMAP_VERSION}) reads (up to {FORMAT_VERSION}): upgrade MBMAP")
    if int(v) not in _READERS:
        raise ProjectFileError(f"{path}: format version {int(v)} is older than any this MBMAP reads "
                               f"({min(_READERS)} to {FORMAT_VERSION}); no migration exists")
    return int(v)


def _member(parent, key, path, kind=h5py.Group):
    if key not in parent or not isinstance(parent[key], kind):
        what = "group" if kind is h5py.Group else "dataset"
        raise ProjectFileError(f"{path}: missing {what} '{parent.name.rstrip('/')}/{key}' "
                               "(damaged or not a complete MBMAP project)")
    return parent[key]


# ---------------------------------------------------------------- reading
def _read_robot(f, path):
    d = _member(f, "robot", path, h5py.Dataset)
    try:
        text = d.asstr()[()]
    except (TypeError, ValueError, OSError, UnicodeDecodeError):
        raise ProjectFileError(f"{path}:/robot: not a UTF-8 text dataset (damaged file)") from None
    if d.attrs.get("sha256") != _sha(text):
        raise ProjectFileError(f"{path}:/robot: checksum mismatch: the robot description is damaged")
    return robot_json.loads(text, f"{path}:/robot")


def _read_trajectory(g, where) -> TrajectorySpec:
    text = g.attrs.get("spec")
    if not isinstance(text, str):
        raise ProjectFileError(f"{where}: missing attribute 'spec'")
    if g.attrs.get("sha256") != _sha(text):
        raise ProjectFileError(f"{where}: checksum mismatch: the trajectory spec is damaged")
    d = json_text.loads(text, f"{where}: spec")
    if not isinstance(d, dict) or set(d) - _SPEC_KEYS:
        raise ProjectFileError(f"{where}: spec has unknown keys {sorted(set(d) - _SPEC_KEYS)}"
                               if isinstance(d, dict) else f"{where}: spec is not a JSON object")
    params = d.get("params", {})
    if d.get("kind") == "samples":
        params = {}
        for k in KINDS["samples"][0] + KINDS["samples"][1]:
            if k in g:
                params[k] = g[k][()]
    try:
        return TrajectorySpec(d.get("kind"), params, d.get("rate"), d.get("n_samples"))
    except MBMAPError as exc:
        raise ProjectFileError(f"{where}: {exc}") from None


def _read_v1(f, path) -> Project:
    robot = _read_robot(f, path)
    trajs = {name: _read_trajectory(g, f"{path}:/trajectories/{name}")
             for name, g in _member(f, "trajectories", path).items()}
    results = {name: read_info(g, f"{path}:/results/{name}")
               for name, g in _member(f, "results", path).items()}
    return Project(robot, trajs, results, path)


# format version -> reader returning a current Project (older versions are migrated on read)
_READERS = {1: _read_v1}


def load_project(path) -> Project:
    """The Project stored in `path` (robot, trajectory specs, result metadata)."""
    path = os.fspath(path)
    log.debug("reading project %s", path)
    stamp = file_stamp(path)
    with open_file(path) as f:
        project = _READERS[check_format(f, path)](f, path)
    project.stamp = (stamp, content_signature(project))
    return project


def content_signature(project: Project) -> str:
    """sha256 of what a save of `project` replaces: the robot, the trajectories and the
    stored results (by name, fingerprint and time). Analyses and sweeps are not in it: every
    save carries them over from the file as it is then."""
    results = sorted((n, i.fingerprint, i.created, i.n_samples) for n, i in project.results.items())
    text = json.dumps([robot_json.canonical(robot_json.to_dict(project.robot, full=True)),
                       [(n, s.canonical()) for n, s in project.trajectories.items()], results],
                      sort_keys=True, default=str)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def read_result(path, name, fields=None) -> Result:
    """Result `name` of the project file `path` as an engine Result (all stored arrays, or the
    names in `fields`)."""
    path = os.fspath(path)
    with open_file(path) as f:
        check_format(f, path)
        res = _member(f, "results", path)
        if name not in res:
            raise ProjectFileError(f"{path}: no result named {name!r} (results: "
                                   f"{', '.join(repr(n) for n in res) or 'none; run the project first'})")
        return read_group(res[name], f"{path}:/results/{name}", fields)


# ---------------------------------------------------------------- writing
def write_root(f, fmt=FORMAT):
    f.attrs.update({"format": fmt, "format_version": np.int64(FORMAT_VERSION),
                    "mbmap_version": MBMAP_VERSION, "units": "SI",
                    "created_by": f"MBMAP {MBMAP_VERSION} (h5py {h5py.__version__}, "
                                  f"HDF5 {h5py.version.hdf5_version})"})


def write_robot(f, robot):
    text = robot_json.dumps(robot)
    d = f.create_dataset("robot", data=text, dtype=_STR)
    d.attrs["sha256"] = _sha(text)
    d.attrs["description"] = "robot description, JSON format mbmap-robot (SI units)"


def write_structure(f: h5py.File, project: Project) -> None:
    """Root attributes, robot and trajectories of `project`, and an empty /results group."""
    write_root(f)
    write_robot(f, project.robot)
    tg = f.create_group("trajectories", track_order=True)
    for name, spec in project.trajectories.items():
        check_name(name)
        if not isinstance(spec, TrajectorySpec):
            raise ProjectFileError(f"trajectory {name!r}: expected a TrajectorySpec, "
                                   f"got {type(spec).__name__}")
        g = tg.create_group(name)
        text = json.dumps(spec.to_json(), sort_keys=True, allow_nan=False)
        g.attrs.update({"kind": spec.kind, "spec": text, "sha256": _sha(text)})
        if spec.kind == "samples":
            for k, a in spec.params.items():
                opts = {"compression": "gzip", "shuffle": True} if a.size else {}
                create_checked(g, k, a, **opts)
    f.create_group("results", track_order=True)


def file_stamp(path):
    """(inode, size, mtime) of the file at `path` (a link's target), or None if there is none:
    a file replaced or rewritten by another program gets another stamp."""
    try:
        st = os.stat(path)
        return st.st_ino, st.st_size, st.st_mtime_ns
    except (OSError, TypeError, ValueError):
        return None


def _same_file(a, b) -> bool:
    try:
        return a is not None and os.path.samefile(a, b)
    except (OSError, TypeError, ValueError):
        return False


def _check_unchanged(path, stamp) -> None:
    """ProjectFileError unless the file at `path` is as `stamp` (file stamp, content
    signature or None) says it was read: the same file, or one whose robot, trajectories and
    results are the same (another program added an analysis or a sweep, which a save keeps)."""
    seen, signature = stamp
    if file_stamp(path) == seen:
        return
    if signature is not None:
        try:
            if content_signature(load_project(path)) == signature:
                return
        except MBMAPError:
            pass
    raise ProjectFileError(f"{path}: changed on disk by another program since MBMAP read it; "
                           "not overwritten: the file keeps the other program's version and "
                           "these changes are not saved (open or run it again)")


@contextmanager
def rewrite(project: Project, path, *, keep=(), source=None):
    """Atomically (re)write the project file `path`: yields the open temporary h5py.File with
    the structure written and the results `keep` copied (as stored, after checking every
    chunk) from `source`. On normal exit the file is closed and replaces `path`.

    The guard against lost updates: if `source` is `path` and the file changed on disk since
    `project` was read from it (project.stamp), or since this call began, nothing is replaced
    (ProjectFileError saying the other program's version is kept)."""
    path = resolve_target(path, "project file")
    keep = list(keep)
    src = os.fspath(source) if source is not None else None
    if keep and (src is None or not os.path.exists(src)):
        raise ProjectFileError(f"{path}: cannot keep results {keep}: the project has no file "
                               "to copy them from")
    same = _same_file(src, path)
    if same:
        read_here = project.stamp is not None and _same_file(project.path, path)
        stamp = project.stamp if read_here else (file_stamp(path), None)
        _check_unchanged(path, stamp)
    with atomic_path(path, "project file") as tmp:
        with h5_writer(tmp) as f:
            write_structure(f, project)
            if src is not None and os.path.exists(src):
                _carry(src, f, keep)
            yield f
        if same:
            _check_unchanged(path, stamp)
    project.stamp = (file_stamp(path), None)


def _carry(src, f, keep) -> None:
    """Copy the results `keep` and the carried groups of `src` into the open file `f`, each
    read through first so a damaged chunk is refused, not copied."""
    s = open_h5(src)
    try:
        check_format(s, src)
        res = _member(s, "results", src)
        for name in keep:
            if name not in res:
                raise ProjectFileError(f"{src}: no result named {name!r} to keep")
            verify_stored(res[name], f"{src}:/results/{name}")
            h5scales.copy_group(res[name], f["results"], name)
        for group in CARRIED_GROUPS:   # analyses and sweeps travel with the file
            if group in s:
                verify_stored(s[group], f"{src}:/{group}")
                h5scales.copy_group(s[group], f, group)
    except H5_ERRORS as exc:
        if is_write_failure(exc):
            raise                          # disk full, ...: atomic_path says so
        raise ProjectFileError(f"{src}: damaged project file: "
                               f"{str(exc).split('(')[0].strip() or type(exc).__name__}") from None
    finally:
        s.close()


BALLAST_BYTES = 1 << 20       # reserved beside a file being written, released on failure


@contextmanager
def h5_writer(tmp):
    """A new HDF5 file at the temporary path `tmp`, closed in a defined order. A full disk
    must not leave HDF5 unable to close the file (its closing writes failing too left
    half-closed objects that crashed the interpreter after the message), so a ballast of
    BALLAST_BYTES is reserved beside it first. On failure the ballast is released and the
    temporary truncated, then the file closed: its closing writes then have room. On normal
    exit it is flushed (a full disk shows here, the file still open) and closed. Write
    failures are raised as OSError (atomic_path turns them into the clean message)."""
    ballast = _reserve(tmp + "-ballast")
    # no chunk cache: MBMAP writes whole chunks, so each goes to disk at once and a full
    # disk fails that write, not a later flush of cached chunks
    try:
        f = h5py.File(tmp, "w", libver=LIBVER, track_order=True, rdcc_nbytes=0)
    except BaseException:
        _release(ballast)
        raise
    try:
        yield f
        f.flush()
        f.close()
    except BaseException as exc:
        _release(ballast)
        _abandon(f, tmp)
        err = as_os_error(exc)
        if err is exc:
            raise
        raise err from None
    _release(ballast)


def _reserve(path) -> str:
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    try:
        try:
            os.posix_fallocate(fd, 0, BALLAST_BYTES)
        except OSError as exc:
            if exc.errno not in (errno.EOPNOTSUPP, errno.EINVAL, errno.ENOSYS):
                raise
            os.write(fd, bytes(BALLAST_BYTES))        # no fallocate on this file system
    except OSError:
        os.close(fd)
        _release(path)
        raise
    os.close(fd)
    return path


def _release(path) -> None:
    try:
        os.remove(path)
    except OSError:
        pass


def _abandon(f: h5py.File, tmp) -> None:
    try:
        os.truncate(tmp, 0)
    except OSError:
        pass
    try:
        f.close()
    except Exception:                      # noqa: BLE001 - the original error is raised
        pass


def save_project(project: Project, path, *, results: dict | None = None) -> None:
    """Write `project` to `path` atomically. Stored results listed in project.results are
    carried over from the file project.path (dropped if that file no longer exists);
    `results` (name -> engine Result, optional) adds in-memory results, fingerprinted with the
    project's current inputs. On success project.path = path and project.results is updated."""
    path = os.fspath(path)
    results = dict(results or {})
    source_ok = project.path is not None and os.path.exists(project.path)
    # the source file gone: so are its results
    keep = [n for n in project.results if n not in results] if source_ok else []
    model = None
    for name in results:
        if name not in project.trajectories:
            raise ProjectFileError(project.missing_message(name))
        model = model or project.robot.build()
    infos = {}
    with rewrite(project, path, keep=keep, source=project.path) as f:
        for name, result in results.items():
            infos[name] = write_result(f["results"], name, result, model,
                                       fingerprint=project.fingerprint(name))
    project.results = {**{n: project.results[n] for n in keep}, **infos}
    project.path = path
    project.stamp = (file_stamp(path), content_signature(project))
    log.info("saved project %s (%d trajectories, %d results)", path, len(project.trajectories),
             len(project.results))


def export_results(project_path, out, names=None) -> list:
    """A standalone results-only HDF5 file (format "mbmap-results": /robot and /results/<name>
    exactly as in the project) with the results `names` (default all); returns the names."""
    project_path = os.fspath(project_path)
    project = load_project(project_path)
    names = list(project.results) if names is None else list(names)
    for n in names:
        if n not in project.results:
            raise ProjectFileError(f"{project_path}: no result named {n!r} (results: "
                                   f"{', '.join(repr(r) for r in project.results) or 'none'})")
    if not names:
        raise ProjectFileError(f"{project_path}: no results to export; run the project first")
    with atomic_path(out, "results file") as tmp:
        with h5_writer(tmp) as f, open_h5(project_path) as s:
            write_root(f, RESULTS_FORMAT)
            f.attrs["source"] = os.path.abspath(project_path)
            write_robot(f, project.robot)
            g = f.create_group("results", track_order=True)
            for n in names:
                h5scales.copy_group(s["results"][n], g, n)
    return names
