"""Running a design sweep stored in a project file, on Dask (`dask.distributed`) or serially.

Every task evaluates one batch of candidates (`projects.sweep_eval.evaluate_batch`) with the
batched engine; a task carries only the definition's JSON text and the candidate numbers. The
runner keeps a bounded window of tasks in flight, and as each batch returns it appends the
records to the sweep journal (durable at once), reports progress, and at checkpoints rewrites
the project file atomically with the table so far (every `checkpoint_seconds`, or ten times as
long as the last rewrite took, whichever is longer). A worker that dies takes its task with it;
Dask runs the task again on another worker, and the runner keeps the first record of every
candidate, so each candidate is recorded exactly once. Run again after an interruption and
only the candidates without a record are evaluated. At the end the best few candidates are
evaluated once more in this process and stored with their full result arrays.
"""
from __future__ import annotations

import logging
import os
import time
import warnings
from dataclasses import dataclass, field

from .h5file import load_project, open_file
from .sweep_eval import evaluate_batch, full_results
from .sweep_journal import Journal, journal_path
from .sweep_spec import FIGURES, SweepDefinition, SweepError, parse
from .sweep_targets import SweepConflict

log = logging.getLogger(__name__)
from .sweep_store import GROUP, delete, read_records, store

CHECKPOINT_SECONDS = 60.0


@dataclass
class SweepProgress:
    """done/total candidates (resumed ones included), failed so far, rate [candidates/s] over
    this run, eta [s] (None until known)."""

    done: int
    total: int
    failed: int
    rate: float
    eta: float | None


@dataclass
class SweepSummary:
    name: str
    n_candidates: int
    n_evaluated: int
    n_this_run: int
    n_resumed: int
    n_failed: int
    n_over_limit: int
    seconds: float
    complete: bool
    workers: str
    best: list = field(default_factory=list)      # [(index, value of rank_by)]
    errors: list = field(default_factory=list)    # task errors (their candidates stay to do)


def _stored(path, name):
    """(definition text, records, elapsed, complete) of the stored sweep, or None."""
    with open_file(path) as f:
        if GROUP not in f or name not in f[GROUP]:
            return None
        g = f[GROUP][name]
        return (g.attrs["definition"], read_records(g), float(g.attrs.get("elapsed_seconds", 0.0)),
                bool(g.attrs.get("complete", 0)))


def stored_names(path) -> list:
    with open_file(path) as f:
        return list(f[GROUP]) if GROUP in f else []


def define_sweep(project_path, data, *, restart: bool = False,
                 source: str = "sweep definition") -> SweepDefinition:
    """Check the definition `data` (dict or JSON text) against the project and store it. The
    same definition again (or one with another batch_size) keeps its records (a resume); a
    changed one replaces the stored sweep of that name only with restart=True, else
    SweepConflict."""
    path = os.fspath(project_path)
    project = load_project(path)
    defn = parse(data, project.robot, project.trajectories, source)
    old = _stored(path, defn.name)
    journal = Journal(journal_path(path, defn.name), defn.sha256)
    if restart:
        Journal(journal.path, "").remove()
    elif old is not None and parse(old[0], None).sha256 == defn.sha256:
        if old[0] != defn.text and not old[3]:   # a new batch size for the rest: keep the records
            store(path, defn, old[1], complete=False, elapsed=old[2])
        return defn
    elif old is not None and old[1]:
        raise SweepConflict(f"{path}: sweep {defn.name!r} already has {len(old[1])} evaluated "
                            "candidates of a different definition; use --restart to discard "
                            "them, or give the new sweep another name", defn.name)
    else:
        journal.read()                      # a journal of another definition: refuse
    store(path, defn, {}, complete=False, elapsed=0.0)
    return defn


def _serial(defn, batches):
    for batch in batches:
        yield batch, evaluate_batch(defn.text, batch), None


def _dask(client, defn, batches):
    from dask.distributed import as_completed
    window = 2 * max(sum(client.nthreads().values()), 1) + 2
    todo = iter(batches)
    meta = {}

    def submit():
        batch = next(todo, None)
        if batch is None:
            return None
        fut = client.submit(evaluate_batch, defn.text, batch, pure=False, retries=1,
                            key=f"mbmap-sweep-{defn.sha256[:10]}-{batch[0]}")
        meta[fut.key] = batch
        return fut

    pending = as_completed([f for f in (submit() for _ in range(window)) if f is not None])
    try:
        for fut in pending:
            batch = meta.pop(fut.key)
            try:
                records = fut.result()
            except Exception as exc:                 # noqa: BLE001 - reported, the batch stays to do
                yield batch, None, f"candidates {batch[0]}–{batch[-1]}: {type(exc).__name__}: {exc}"
            else:
                yield batch, records, None
            nxt = submit()
            if nxt is not None:
                pending.add(nxt)
    finally:
        for fut in list(pending.futures):
            fut.cancel()


def _client(scheduler, workers):
    """(Client, LocalCluster or None). A local cluster listens on 127.0.0.1 only, over TLS with
    credentials made for this run (Security.temporary()): a process without them cannot
    connect, let alone submit work. It starts no dashboard; its scheduler's plain HTTP
    endpoints (health, metrics) listen on a random local port, not 8787. A remote scheduler is
    reached with the Dask configuration's security settings (docs/sweeps.md)."""
    try:
        from dask.distributed import Client, LocalCluster
        from distributed.security import Security
    except ImportError:
        raise SweepError("sweeps run on Dask, which is not installed: "
                         "python3 -m pip install 'dask[distributed]'") from None
    if scheduler:
        if str(scheduler).startswith(("tcp://", "ws://")) or "://" not in str(scheduler):
            warnings.warn(f"the Dask scheduler at {scheduler} is reached without TLS: anyone who "
                          "can reach it can run code on its workers (docs/sweeps.md: securing a "
                          "remote scheduler)", RuntimeWarning, stacklevel=3)
        try:
            return Client(scheduler, timeout="10s"), None
        except (OSError, TimeoutError, ValueError) as exc:
            raise SweepError(f"cannot reach the Dask scheduler at {scheduler} ({exc})") from None
    try:
        security = Security.temporary()
    except ImportError:
        raise SweepError("a local sweep cluster needs the 'cryptography' package for its TLS "
                         "credentials: python3 -m pip install cryptography") from None
    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                           host="127.0.0.1", protocol="tls://", security=security,
                           dashboard_address=None, silence_logs=logging.ERROR,
                           scheduler_kwargs={"dashboard_address": "127.0.0.1:0"})
    return Client(cluster, security=security), cluster


def rank(defn: SweepDefinition, records: dict) -> list:
    """[(index, value)] of the candidates that have figures, best first by rank_by."""
    sense = FIGURES[defn.rank_by][2]
    scored = [(i, r["figures"][defn.rank_by]) for i, r in records.items()
              if r["status"] != "failed" and defn.rank_by in r["figures"]]
    return sorted(scored, key=lambda iv: (iv[1] if sense == "min" else -iv[1], iv[0]))


def run_sweep(project_path, name: str | None = None, *, client=None, scheduler=None,
              workers: int | None = None, serial: bool = False, progress=None, cancel=None,
              checkpoint_seconds: float = CHECKPOINT_SECONDS, on_checkpoint=None) -> SweepSummary:
    """Evaluate every candidate of the stored sweep `name` (default: the only one) that has no
    record yet. client: an existing dask.distributed Client; else one is made on `scheduler`
    (an address) or on a LocalCluster of `workers` processes; serial=True runs in this process.
    progress(SweepProgress) after every batch; cancel() -> bool polled between batches;
    on_checkpoint() after every checkpoint written to the file. The table is stored even when
    cancelled, interrupted or when some tasks failed."""
    path = os.fspath(project_path)
    names = stored_names(path)
    if name is None:
        if len(names) != 1:
            raise SweepError(f"{path}: " + ("no sweep is defined; give a definition with --define"
                             if not names else f"name the sweep (--name): {', '.join(map(repr, names))}"))
        name = names[0]
    stored = _stored(path, name)
    if stored is None:
        raise SweepError(f"{path}: no sweep named {name!r} (sweeps: {', '.join(map(repr, names)) or 'none'})")
    defn = parse(stored[0], None, source=f"{path}: sweep {name!r}")
    journal = Journal(journal_path(path, name), defn.sha256)
    records = {**journal.read(), **stored[1]}
    n_resumed, elapsed_before = len(records), stored[2]
    todo = [i for i in range(defn.n_candidates) if i not in records]
    batches = defn.batches(todo)
    own = cluster = None
    if not todo and stored[3]:                 # finished before: nothing to evaluate or store
        statuses = [r["status"] for r in records.values()]
        return SweepSummary(name, defn.n_candidates, len(records), 0, n_resumed,
                            statuses.count("failed"), statuses.count("over_limit"),
                            elapsed_before, True, "", rank(defn, records)[:defn.keep_best])
    if serial or not todo:
        results, where = _serial(defn, batches), "serial"
    else:
        if client is None:
            n = workers or max(1, min(os.cpu_count() or 1, 8))
            own, cluster = _client(scheduler, n)
            client = own
        results = _dask(client, defn, batches)
        where = f"dask ({len(client.nthreads())} workers)"
    log.info("%s: sweep %r: %d of %d candidates to evaluate (%d resumed), %s", path, name,
             len(todo), defn.n_candidates, n_resumed, where)
    t0 = time.perf_counter()
    next_store = t0 + checkpoint_seconds
    n_run, errors, cancelled = 0, [], False
    n_failed = sum(r["status"] == "failed" for r in records.values())

    def elapsed():
        return elapsed_before + time.perf_counter() - t0

    try:
        for _, recs, error in results:
            if error is not None:
                errors.append(error)
                continue
            fresh = [r for r in recs if r["index"] not in records]
            journal.append(fresh)
            records.update((r["index"], r) for r in fresh)
            n_run += len(fresh)
            n_failed += sum(r["status"] == "failed" for r in fresh)
            if progress is not None:
                rate = n_run / max(time.perf_counter() - t0, 1e-9)
                left = defn.n_candidates - len(records)
                progress(SweepProgress(len(records), defn.n_candidates, n_failed, rate,
                                       left / rate if rate > 0 else None))
            if cancel is not None and cancel():
                cancelled = True
                break
            if time.perf_counter() > next_store:
                began = time.perf_counter()
                store(path, defn, records, complete=False, elapsed=elapsed())
                journal.remove()
                if on_checkpoint is not None:
                    on_checkpoint()
                # a project with large results takes a while to rewrite: keep that a small share
                next_store = time.perf_counter() + max(checkpoint_seconds, 10 * (time.perf_counter() - began))
    finally:
        if hasattr(results, "close"):
            results.close()
        complete = len(records) == defn.n_candidates
        try:
            best = rank(defn, records)[:defn.keep_best] if complete else []
            full = [(i, *full_results(defn, i)) for i, _ in best]
            store(path, defn, records, complete=complete, elapsed=elapsed(), best=full)
            journal.remove()
        finally:
            if own is not None:
                own.close()
            if cluster is not None:
                cluster.close()
    statuses = [r["status"] for r in records.values()]
    log.info("%s: sweep %r: %d/%d candidates evaluated (%d this run, %d failed)%s", path, name,
             len(records), defn.n_candidates, n_run, statuses.count("failed"),
             "; cancelled" if cancelled else "")
    return SweepSummary(name, defn.n_candidates, len(records), n_run, n_resumed,
                        statuses.count("failed"), statuses.count("over_limit"), elapsed(),
                        complete and not cancelled, where,
                        rank(defn, records)[:defn.keep_best], errors)


def remove_sweep(project_path, name: str) -> None:
    """Delete the stored sweep `name` and its journal."""
    path = os.fspath(project_path)
    if name not in stored_names(path):
        raise SweepError(f"{path}: no sweep named {name!r}")
    delete(path, name)
    Journal(journal_path(path, name), "").remove()
