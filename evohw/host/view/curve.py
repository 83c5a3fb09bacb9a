"""The fitness curve of a log, downsampled in numpy so that millions of generations draw at once
without losing a step.

Two parts, both exact where it matters:

* ``steps`` - the first entry, every entry whose best fitness differs from the entry before, and
  the last entry. Drawn as a step line this *is* the best-fitness curve: nothing between two
  kept entries changes it. The (1+1) GA's best never falls, so there are at most as many steps
  as distinct fitness values.
* ``buckets`` - the log cut into about :data:`BUCKETS` runs of consecutive entries, evenly
  spaced on a log axis of the entry number (the first entries one per bucket): per bucket the
  lowest and highest offspring fitness (lookup-table runs: the population's mean fitness), the
  accepted offspring and the mean mutation rate (ch.8: per GA unit). Generation 0 has no rate
  and is its own bucket.

Two kinds of log are known: the systems' (``generation, fitness, accepted, best, rate``, ms;
docs/systems.md, Run records) and the lookup-table GA's (``generation, best_s, mean_s``, s;
docs/lookup-tables.md). The columns come from
:meth:`evohw.host.records.record.RunRecord.read_log_columns`.
"""

import numpy as np

__all__ = ["BUCKETS", "fitness_curve", "step_indices", "bucket_starts"]

#: Buckets of the downsampled offspring fitness, acceptance and rate.
BUCKETS = 1000


def step_indices(best):
    """Indices of the first entry, of every entry whose value differs from the one before, and of
    the last entry (int64, ascending)."""
    best = np.asarray(best)
    if best.size == 0:
        return np.zeros(0, np.int64)
    changes = np.flatnonzero(best[1:] != best[:-1]) + 1
    return np.unique(np.concatenate([[0], changes, [best.size - 1]])).astype(np.int64)


def bucket_starts(n, buckets=BUCKETS):
    """First entry of each bucket of ``n`` entries: every entry when ``n <= buckets``, else
    about ``buckets`` starts spaced evenly in log(entry + 1), entries 0 and 1 on their own."""
    if n <= buckets:
        return np.arange(n, dtype=np.int64)
    starts = np.floor(np.geomspace(1, n + 1, buckets + 1)[:-1]).astype(np.int64) - 1
    return np.unique(np.concatenate([[0, 1], starts[(starts >= 0) & (starts < n)]]))


def _reduce(op, values, starts):
    return op.reduceat(values, starts, axis=0) if values.size else values


def _log_fields(columns):
    if "best" in columns:
        return dict(best="best", band="fitness", unit="ms", band_label="offspring fitness")
    if "best_s" in columns:
        return dict(best="best_s", band="mean_s", unit="s", band_label="mean fitness")
    return None


def fitness_curve(columns, *, buckets=BUCKETS, target=None, maximum=None):
    """The JSON-ready curve of a log's columns (``{field: array}``), or None when the log has no
    fitness fields. ``target`` and ``maximum`` (in the log's unit) are passed through for the
    chart's reference lines.

    Returns a dict: ``entries`` (log entries), ``unit`` ("ms" or "s"), ``band_label``, ``steps``
    (``generation``, ``best``: see the module docstring), ``buckets`` (``first``, ``last``: the
    generations a bucket spans; ``size``, ``band_min``, ``band_max``, and for system logs
    ``accepted`` (count) and ``rate`` (mean, None for generation 0; a list per unit on ch.8)),
    ``accepted_total``, ``last`` (the last entry's fields), ``target``, ``maximum``.
    """
    if not columns:
        return dict(entries=0, unit=None, band_label=None, steps=dict(generation=[], best=[]),
                    buckets=None, accepted_total=None, last=None, target=target,
                    maximum=maximum)
    names = _log_fields(columns)
    if names is None:
        return None
    generation = np.asarray(columns["generation"], np.int64)
    best = np.asarray(columns[names["best"]])
    n = generation.size
    keep = step_indices(best)
    starts = bucket_starts(n, buckets)
    ends = np.append(starts[1:], n) - 1
    band = np.asarray(columns[names["band"]], np.float64)
    out = dict(first=generation[starts].tolist(), last=generation[ends].tolist(),
               size=(ends - starts + 1).tolist(),
               band_min=_reduce(np.minimum, band, starts).tolist(),
               band_max=_reduce(np.maximum, band, starts).tolist())
    accepted_total = None
    if "accepted" in columns:
        accepted = np.asarray(columns["accepted"], np.int64)
        out["accepted"] = _reduce(np.add, accepted, starts).tolist()
        accepted_total = int(accepted.sum())
    if "rate" in columns:
        rate = np.asarray(columns["rate"], np.float64)
        mean = _reduce(np.add, rate, starts) / (ends - starts + 1).reshape((-1,) + (1,) *
                                                                       (rate.ndim - 1))
        mean = np.round(mean, 4).tolist()
        if generation[0] == 0:
            mean[0] = None                    # generation 0 has no rate (logged as null)
        out["rate"] = mean
    last = {k: (v[-1].tolist() if hasattr(v[-1], "tolist") else v[-1])
            for k, v in columns.items()}
    return dict(entries=n, unit=names["unit"], band_label=names["band_label"],
                steps=dict(generation=generation[keep].tolist(), best=best[keep].tolist()),
                buckets=out, accepted_total=accepted_total, last=last, target=target,
                maximum=maximum)
