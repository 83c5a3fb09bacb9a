"""Benchmark of ``evohw view`` on a long run: how soon the page of a 5-million-generation log is
ready, and where the time goes (reading the log, the rest of the page data, the browser).

The run directory is made here: a real fast-engine run of ch9 seed 3 (its config, best.chrom,
300 s replay and summary), whose log is then replaced through the record's own writing method
(:meth:`evohw.host.records.record.RunRecord.log_columns`) by a synthetic one of N generations in the
log's format: a best fitness that climbs in 2,000 steps from 273 ms to 300,000 ms, offspring that
are neutral half of the time, the ch.9 rate schedule. The log is only ever read back through
:meth:`evohw.host.records.record.RunRecord.read_log_columns`, so the figures follow its format; to
measure the rest of the work alone, the same method is made to answer from the columns already read.
"""

import json
import tempfile
import time
from pathlib import Path
from unittest import mock

import numpy as np

from evohw.host.lab.benchmarks.figure import Figure
from evohw.host.engines.program_run import run_fast
from evohw.host.records.record import LOG, REPLAY, RunRecord, read_replay
from evohw.host.view.browser import chromium_page, find_chromium, wait_ready
from evohw.host.view.curve import fitness_curve
from evohw.host.view.live import open_view
from evohw.host.view.page import load_run
from evohw.params.ga import RATE_THRESHOLDS_MS
from evohw.params.systems import get_system

__all__ = ["run", "make_long_run"]

_STEPS = 2000
_CHUNK = 250_000


def _synthetic_log(n, rng):
    """Columns of a plausible log of ``n`` generations (see the module docstring)."""
    changes = np.unique(np.concatenate([[0], np.sort(rng.choice(np.arange(1, n), _STEPS - 1,
                                                                 replace=False))]))
    levels = np.round(np.geomspace(273, 300_000, changes.size)).astype(np.int64)
    best = levels[np.searchsorted(changes, np.arange(n), side="right") - 1]
    before = np.concatenate([[0], best[:-1]])
    neutral = rng.random(n) < 0.5
    fitness = np.where(neutral, before, (before * rng.random(n)).astype(np.int64))
    fitness[changes] = best[changes]
    fitness[0] = best[0]
    rate = 4 - np.searchsorted(np.asarray(RATE_THRESHOLDS_MS), before, side="right")
    wall = np.round(np.arange(n) * 2e-7, 6)        # wall times are whole microseconds
    return fitness, best, fitness >= before, rate, wall


def make_long_run(directory, n, seed=0):
    """A run directory with a real 300 s replay and circuit and a synthetic log of ``n``
    generations; returns its :class:`RunRecord`."""
    spec = get_system("ch9")
    record = RunRecord.create("evolve", dict(system=spec.name, engine="fast", generations=n - 1,
                                             replay=True, spec=spec.to_dict()), seed=3,
                              out=Path(directory))
    _, summary, _ = run_fast(spec, 3, record=record)
    record.truncate_log(0)
    fitness, best, accepted, rate, wall = _synthetic_log(n, np.random.default_rng(seed))
    for lo in range(0, n, _CHUNK):
        hi = min(n, lo + _CHUNK)
        record.log_columns(dict(generation=np.arange(lo, hi), fitness=fitness[lo:hi],
                                accepted=accepted[lo:hi], best=best[lo:hi],
                                rate=np.where(np.arange(lo, hi) == 0, 0, rate[lo:hi]),
                                wall_s=wall[lo:hi]), none0=["rate"])
    record.finish(dict(summary, generations=n - 1, evaluations=n, synthetic_log=True))
    return record


def _browser_ready(directory):
    """Seconds from ``evohw view`` starting (:func:`evohw.host.view.live.open_view`: the run read,
    then served) to the page being drawn in Chromium (launched before the clock starts), or
    None without Chromium."""
    if find_chromium() is None:
        return None
    with chromium_page() as page:
        page.goto("about:blank")
        t0 = time.perf_counter()
        url, stop = open_view(directory)
        try:
            page.goto(url)
            error = wait_ready(page, timeout_s=600)
            elapsed = time.perf_counter() - t0
            page.goto("about:blank")             # close the page's event stream
        finally:
            stop()
    if error:
        raise RuntimeError(f"the page of {directory} says: {error}")
    return elapsed


def _timed(function, *args):
    t0 = time.perf_counter()
    result = function(*args)
    return result, time.perf_counter() - t0


def run(quick):
    n = 500_000 if quick else 5_000_000
    label = f"{n:,}-generation log"
    figures = []
    with tempfile.TemporaryDirectory(prefix="evohw-bench-view-") as tmp:
        record, made = _timed(make_long_run, Path(tmp) / "run", n)
        columns, read = _timed(record.read_log_columns)
        curve, downsample = _timed(fitness_curve, columns)
        replay, replay_read = _timed(read_replay, record, True)
        log_bytes = record.path(LOG).stat().st_size
        replay_bytes = record.path(REPLAY).stat().st_size
        figures += [
            Figure(f"{label}: {LOG} size", log_bytes / 1e6, "MB",
                   f"{log_bytes / n:.2f} bytes a generation (target: 20 MB)"),
            Figure(f"{label}: read_log_columns", read, "s",
                   "the whole log from its file, as columns (target: 2 s)"),
            Figure(f"300 s replay: {REPLAY} size", replay_bytes / 1e6, "MB",
                   f"{len(next(iter(replay.values()))):,} states (target: 2 MB)"),
            Figure("300 s replay: read_replay", replay_read, "s", "as columns"),
            Figure(f"{label}: downsample", downsample * 1000, "ms",
                   f"numpy: {len(curve['steps']['best']):,} steps kept, "
                   f"{len(curve['buckets']['first']):,} buckets")]
        # The rest, with the log's reading taken out: read_log_columns answers from memory.
        with mock.patch.object(RunRecord, "read_log_columns", lambda self: columns):
            loaded, page = _timed(load_run, record.dir)
            size = len(json.dumps(loaded.page())) + len(json.dumps(loaded.motion(0)))
            rest = _browser_ready(record.dir)
        del loaded
        total = _browser_ready(record.dir)
    figures += [
        Figure(f"{label}: page data, log read excluded", page, "s",
               "load_run: downsampling, the 300 s replay read and checked, the circuit"),
        Figure(f"{label}: page data size", size / 1e6, "MB",
               "JSON: page + the replay's columns (base64)"),
        Figure(f"{label}: writing the run", made, "s", "fast run + log_columns (not the viewer)")]
    if rest is None:
        figures.append(Figure(f"{label}: page ready in Chromium", float("nan"), "s",
                              "skipped: no system Chromium"))
    else:
        figures += [
            Figure(f"{label}: page ready in Chromium, log read excluded", rest, "s",
                   "evohw view starts -> page drawn (data, replay, chart, circuit, table)"),
            Figure(f"{label}: page ready in Chromium, end to end", total, "s",
                   "the same, the log read from its file")]
    return figures
