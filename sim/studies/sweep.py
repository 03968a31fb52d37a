"""One sweep runner for many independent runs (the sensor-error study of Section IV.3.2 through
the firmware, and later the fault campaigns): local processes by default, or the same tasks on
a Dask distributed cluster (``scheduler="tcp://host:8786"``).

    results = run_sweep(tasks, fn, out_path, scheduler=None, workers=2)

- ``tasks``: ``(key, argument)`` pairs (or a dict), keys unique strings; ``fn(argument)`` is a
  module-level (picklable) function returning a JSON-serialisable value.
- ``out_path``: a JSON-lines file; every result is appended as ``{"key": ..., "result": ...}``
  and flushed the moment its task finishes, so an interrupted sweep keeps its work; run again
  with the same ``out_path`` it skips the keys already there (a torn last line is ignored) and
  runs only the rest. A task that raises stops the sweep (after the finished ones are saved)
  with :class:`SweepError` naming the key.
- ``scheduler``: None runs ``workers`` local processes (``workers=1``: in this process, in
  order); an address (or a ``distributed.Client``) submits the tasks to that Dask cluster.
- Returns {key: result} for every task, resumed ones included, in the order of ``tasks``.
"""

from __future__ import annotations

import json
import os
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping

from alpha69.errors import UserError
from alpha69.files import check_folder
from alpha69.readers import read_text

__all__ = ["run_sweep", "load_results", "check_results_file", "connect", "SweepError",
           "CONNECT_S"]

CONNECT_S = 5.0     # s: a reachable Dask scheduler answers well within this; then: refused


class SweepError(RuntimeError):
    """A task of the sweep raised; ``key`` names it, the cause is chained."""

    def __init__(self, key: str, exc: BaseException):
        super().__init__(f"sweep task {key!r} failed: {exc.__class__.__name__}: {exc}")
        self.key = key


def check_results_file(out_path) -> Path:
    """Before any work: ``out_path`` is a results file that can be read and appended to, or
    can be made (a folder, a device, a file that is not UTF-8 text, a folder that cannot be
    made: one line naming it)."""
    p = Path(out_path)
    if p.is_dir():
        raise UserError("is a folder, not a results file", file=str(p))
    if p.exists() and not p.is_file():
        raise UserError("not a regular file: a results file is read and appended to",
                        file=str(p))
    check_folder(p.parent)
    if p.exists():
        read_text(p, "results file")
        if not os.access(p, os.W_OK):
            raise UserError("cannot append to it: permission denied", file=str(p))
    return p


def load_results(out_path) -> dict[str, Any]:
    """The results already in ``out_path`` (missing file: none). A line that does not parse
    (the one being written when a sweep was killed) is skipped."""
    out: dict[str, Any] = {}
    p = check_results_file(out_path)
    if not p.exists():
        return out
    for line in read_text(p, "results file").splitlines():
        try:
            row = json.loads(line)
            out[str(row["key"])] = row["result"]
        except (ValueError, KeyError, TypeError):
            continue
    return out


def connect(scheduler):
    """(a ``distributed.Client`` of ``scheduler``, whether this call opened it): a bad address
    or a scheduler that does not answer within ``CONNECT_S`` is one line naming it."""
    try:
        # deferred: Dask is the optional extra of --scheduler (pip install 'alpha69[sweep]')
        from distributed import Client
    except ImportError:
        raise UserError("--scheduler needs Dask: pip install 'dask[distributed]' (or "
                        "pip install -e '.[sweep]')") from None
    if isinstance(scheduler, Client):
        return scheduler, False
    try:
        return Client(scheduler, timeout=CONNECT_S), True
    except (OSError, TimeoutError, ValueError, TypeError) as exc:
        raise UserError(f"--scheduler {scheduler!r}: no Dask scheduler answered within "
                        f"{CONNECT_S:g} s ({exc.__class__.__name__}: {exc})"
                        if isinstance(exc, (OSError, TimeoutError)) else
                        f"--scheduler {scheduler!r}: not a scheduler address ({exc})") from None


def _normalise(tasks) -> list[tuple[str, Any]]:
    items = list(tasks.items()) if isinstance(tasks, Mapping) else [tuple(t) for t in tasks]
    keys = [str(k) for k, _ in items]
    if len(set(keys)) != len(keys):
        raise ValueError("sweep task keys must be unique")
    return [(str(k), a) for k, a in items]


class _Log:
    """The JSON-lines results file, one flushed and synced line per finished task."""

    def __init__(self, path):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._repair()
        try:
            self.f = open(self.path, "a", encoding="utf-8")
        except OSError as exc:
            raise UserError(f"cannot write: {exc.strerror or exc}", file=str(self.path)) from None

    def _repair(self) -> None:
        # a sweep killed mid-line leaves a line without its newline: end it, so the next
        # result starts on a line of its own (load_results skips the torn one)
        if self.path.exists() and self.path.stat().st_size:
            with open(self.path, "rb+") as f:
                f.seek(-1, os.SEEK_END)
                if f.read(1) != b"\n":
                    f.write(b"\n")

    def write(self, key: str, result) -> None:
        self.f.write(json.dumps({"key": key, "result": result}) + "\n")
        self.f.flush()
        os.fsync(self.f.fileno())

    def close(self) -> None:
        self.f.close()


def run_sweep(tasks: Iterable[tuple[str, Any]] | Mapping[str, Any], fn: Callable[[Any], Any],
              out_path, scheduler=None, workers: int = 2,
              progress: Callable[[str], None] | None = None) -> dict[str, Any]:
    """Run ``fn`` on every task not already in ``out_path``; see the module docstring."""
    items = _normalise(tasks)
    done = load_results(out_path)
    todo = [(k, a) for k, a in items if k not in done]
    # the scheduler first: an address that does not answer leaves no results file behind
    client, own = connect(scheduler) if scheduler is not None and todo else (None, False)
    try:
        log = _Log(out_path)
    except BaseException:
        if own:
            client.close()
        raise
    try:
        if not todo:
            pass
        elif client is not None:
            _run_dask(todo, fn, client, own, log, done, progress)
        elif workers <= 1:
            for k, a in todo:
                _record(k, lambda: fn(a), log, done, progress)
        else:
            pool = ProcessPoolExecutor(max_workers=workers)
            futs = {pool.submit(fn, a): k for k, a in todo}
            try:
                _collect(as_completed(futs), futs, log, done, progress)
            except BaseException:
                _stop(pool, futs)
                raise
            pool.shutdown()
    finally:
        log.close()
    return {k: done[k] for k, _ in items}


def _stop(pool, futs) -> None:
    """An interrupted or failed sweep stops at once: the tasks not started are cancelled and
    the worker processes (this sweep's own) ended, so Ctrl-C does not wait for the tasks in
    progress and those already queued (minutes for a long task); what finished is written."""
    for f in futs:
        f.cancel()
    # the executor has no public way to stop a task that runs: end its processes
    procs = list(getattr(pool, "_processes", {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in procs:
        proc.terminate()
    for proc in procs:
        proc.join(5)


def _collect(finished, futs, log, done, progress) -> None:
    """Record each future as it finishes (local processes or Dask alike): written to the log at
    once, so an interrupted sweep keeps it."""
    for fut in finished:
        _record(futs[fut], fut.result, log, done, progress)


def _record(k, result, log, done, progress) -> None:
    """Task ``k``'s ``result()`` written to the log at once and kept; its failure names it."""
    try:
        r = result()
    except Exception as exc:
        raise SweepError(k, exc) from exc
    log.write(k, r)
    done[k] = r
    if progress:
        progress(k)


def _run_dask(todo, fn, client, own, log, done, progress) -> None:
    # deferred: Dask is the optional extra of --scheduler (connect() has checked it is there)
    from distributed import as_completed as dask_completed
    try:
        # pure=False: every task runs, even two with equal arguments
        futs = {client.submit(fn, a, key=f"alpha69-{k}", pure=False): k for k, a in todo}
        try:
            _collect(dask_completed(list(futs)), futs, log, done, progress)
        except BaseException:
            client.cancel(list(futs))
            raise
    finally:
        if own:
            client.close()
