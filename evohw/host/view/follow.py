"""Following a run directory while it is written, for the page's server-sent events.

One :class:`Follower` per directory polls it (every :data:`INTERVAL` s) and hands events to
every subscribed page:

* ``curve`` - the fitness curve, when the log changed (read through
  :meth:`evohw.host.records.record.RunRecord.read_log_columns`; a slow read is not repeated sooner
  than twice its own duration, so a long log costs at most a third of a core);
* ``changed`` - the ``summary.json`` files in the directory (and its sub-runs), sent first to
  every new page and again whenever one appears or changes: when the run finished, the page
  reloads its data (replay, circuit, table);
* ``beam`` - the beam states added to ``live_beam.jsonl`` (:mod:`evohw.host.view.live_beam`):
  ``rows`` (value lists in replay-field order), ``restart`` (they begin a new evaluation);
* ``problem`` - something the page should say: a log that stays unreadable, a line of
  ``live_beam.jsonl`` that is not a beam state.

Changes are seen from the files' sizes and times, not their names, so the log's format can
change without this module knowing.
"""

import asyncio
import os
import time
from pathlib import Path

from evohw.host.records.record import RunFileError
from evohw.host.view.live_beam import LIVE_BEAM, LiveBeamReader

__all__ = ["Follower", "INTERVAL", "directory_signature", "summary_files"]

INTERVAL = 0.3
_DEPTH = 2                       # an experiment's runs are two levels down


def directory_signature(path, depth=_DEPTH):
    """``{relative path: (size, mtime_ns)}`` of the files under ``path`` (``depth`` levels of
    subdirectories), without temporary files and the live beam states."""
    found, todo = {}, [(Path(path), "", 0)]
    while todo:
        directory, prefix, level = todo.pop()
        try:
            entries = list(os.scandir(directory))
        except OSError:
            continue
        for entry in entries:
            name = prefix + entry.name
            try:
                if entry.is_dir(follow_symlinks=False):
                    if level < depth:
                        todo.append((Path(entry.path), name + "/", level + 1))
                elif not entry.name.endswith(".tmp") and entry.name != LIVE_BEAM:
                    st = entry.stat()
                    found[name] = (st.st_size, st.st_mtime_ns)
            except OSError:                 # removed while we looked
                continue
    return found


def _summaries(signature):
    return {k: v for k, v in signature.items() if k.rsplit("/", 1)[-1] == "summary.json"}


def summary_files(path):
    """The ``summary.json`` files under ``path`` now (relative paths, sorted): what a page's
    data was made with, to compare with the ``changed`` events."""
    return sorted(_summaries(directory_signature(path)))


class Follower:
    """Polls one run directory and broadcasts events to subscriber queues.

    Parameters
    ----------
    path : Path
    curve_of : callable or None
        ``curve_of()`` -> the fitness curve of the run's log now (blocking; run in a thread);
        None for directories without a log of their own (sets, experiments).
    signature, curve : optional
        The directory's signature (:func:`directory_signature`) when ``curve`` was read: the
        log is read again only once the directory has changed since.
    """

    def __init__(self, path, curve_of, *, interval=INTERVAL, signature=None, curve=None):
        self.path, self.curve_of, self.interval = Path(path), curve_of, interval
        self.subscribers = set()
        self.live = LiveBeamReader(self.path / LIVE_BEAM)
        self._task = None
        self._signature, self._curve = (signature, curve) if curve is not None else (None, None)
        self._summaries = _summaries(directory_signature(self.path))
        self._next_read, self._failed, self._told = 0.0, None, False

    def subscribe(self):
        """A queue of ``(event, data)`` for one page; the summaries, the latest curve and the
        current evaluation's beam states come first."""
        queue = asyncio.Queue()
        queue.put_nowait(("changed", dict(summaries=sorted(self._summaries))))
        if self._curve is not None:
            queue.put_nowait(("curve", self._curve))
        if self.live.rows:
            queue.put_nowait(("beam", dict(rows=[list(r) for r in self.live.rows],
                                           restart=True)))
        self.subscribers.add(queue)
        if self._task is None:
            self._task = asyncio.get_running_loop().create_task(self._run())
        return queue

    def unsubscribe(self, queue):
        self.subscribers.discard(queue)

    def close(self):
        """Wake every subscriber with ``(None, None)`` and stop polling."""
        for queue in self.subscribers:
            queue.put_nowait((None, None))
        if self._task is not None:
            self._task.cancel()

    def _broadcast(self, event, data):
        for queue in self.subscribers:
            queue.put_nowait((event, data))

    async def _run(self):
        while True:
            try:
                await self.poll()
            except asyncio.CancelledError:
                raise
            except Exception as exc:       # a follower must not die silently: say it
                self._broadcast("problem", dict(message=f"{self.path}: {exc}"))
            await asyncio.sleep(self.interval)

    async def poll(self):
        """One look at the directory (the follower's loop calls this)."""
        signature = directory_signature(self.path)
        if signature != self._signature and self.curve_of is not None \
                and time.monotonic() >= self._next_read:
            await self._read_curve(signature)
        summaries = _summaries(signature)
        if summaries != self._summaries:
            self._summaries = summaries
            self._broadcast("changed", dict(summaries=sorted(summaries)))
        new, restarted, problems = self.live.read_new()
        if new or restarted:
            self._broadcast("beam", dict(rows=[list(r) for r in new], restart=restarted))
        for message in problems:
            self._broadcast("problem", dict(message=message))

    async def _read_curve(self, signature):
        t0 = time.monotonic()
        try:
            curve = await asyncio.get_running_loop().run_in_executor(None, self.curve_of)
        except RunFileError as exc:
            # A line being written is normal while the run goes (the next poll reads it); a log
            # that stays unreadable while nothing changes is a problem worth telling, once.
            failed = (signature, str(exc))
            if failed == self._failed and not self._told:
                self._broadcast("problem", dict(message=str(exc)))
                self._told = True
            elif failed != self._failed:
                self._failed, self._told = failed, False
            return
        finally:
            self._next_read = time.monotonic() + 2 * (time.monotonic() - t0)
        self._signature, self._failed, self._told = signature, None, False
        if curve != self._curve:
            self._curve = curve
            self._broadcast("curve", curve)
