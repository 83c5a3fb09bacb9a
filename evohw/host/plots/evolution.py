"""Plots of the beam and of evolutions: free roll, replay, best fitness over generations and
over wall time (PNG files)."""

import numpy as np
from matplotlib import ticker

from evohw.host.plots.figures import plt, save

__all__ = ["plot_free_roll", "plot_replay", "plot_evolution", "plot_fitness_vs_time"]


def plot_free_roll(path, curves, *, edges=(), stops=(), title="Free roll from reset"):
    """Ball position over time for several models, and each one's difference from the first.

    ``curves`` is a list of ``(label, t_ms, x)``; ``edges`` (ball-bin edges) and ``stops``
    (end-stops) are drawn as horizontal lines. Positions are plotted in sensor spacings.
    """
    fig, (ax, dax) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True,
                                  gridspec_kw=dict(height_ratios=(3, 1.3)))
    for e in edges:
        ax.axhline(e / 1e4, color="0.85", lw=0.7, zorder=0)
    for s in stops:
        ax.axhline(s / 1e4, color="tab:red", lw=0.8, ls="--", zorder=0)
    ref_label, _, ref_x = curves[0]
    for label, t, x in curves:
        ax.plot(t, [v / 1e4 for v in x], label=label, lw=1.4)
    for label, t, x in curves[1:]:
        n = min(len(ref_x), len(x))
        dax.plot(list(t)[:n], [(a - b) / 1e4 for a, b in zip(ref_x[:n], x[:n])],
                 label=f"{ref_label} - {label}", lw=1.2)
    ax.set_ylabel("ball position x (sensor spacings)")
    ax.set_title(title)
    ax.legend(loc="upper left")
    dax.axhline(0, color="0.6", lw=0.7)
    dax.set_xlabel("time (ms)")
    dax.set_ylabel("difference (spacings)")
    dax.legend(loc="upper left", fontsize="small")
    return save(fig, path)


def plot_replay(path, rows, *, title="Replay of the evolved controller", stops=(),
                detail_ms=5_000):
    """Ball and beam position over time of a replayed run (rows with ms, x, b, motor).

    The first ``detail_ms`` are drawn in full on the left; a longer run is drawn whole on the
    right as the range each pixel column covers (a line per step would fill the plot)."""
    ms = np.array([r["ms"] for r in rows])
    x = np.array([r["x"] for r in rows]) / 1e4
    b = np.array([r["b"] for r in rows]) / 1e4
    whole = ms[-1] > detail_ms
    fig, axes = plt.subplots(2, 2 if whole else 1, figsize=(12 if whole else 9, 6),
                             sharex="col", squeeze=False,
                             gridspec_kw=dict(height_ratios=(2, 1)))
    near = ms <= detail_ms
    panels = [(axes[:, 0], slice(None) if not whole else near, False)]
    if whole:
        panels.append((axes[:, 1], slice(None), True))
    for (ax, bax), part, envelope in panels:
        for values, axis, colour in ((x, ax, "tab:blue"), (b, bax, "tab:green")):
            if envelope:
                edges, low, high = _envelope(ms, values, 600)
                axis.fill_between(edges, low, high, color=colour, lw=0, step="post")
            else:
                axis.plot(ms[part], values[part], lw=0.8, color=colour)
        for k, s in enumerate(stops):
            ax.axhline(s / 1e4, color="tab:red", lw=0.8, ls="--",
                       label="end-stops" if k == 0 else None)
        bax.set_xlabel("time (ms)")
    axes[0, 0].set_ylabel("ball x (sensor spacings)")
    axes[1, 0].set_ylabel("beam b (motor pulses)")
    axes[0, 0].set_title(f"the first {detail_ms:,} ms" if whole else title)
    if whole:
        axes[0, 1].set_title(f"all {ms[-1]:,} ms (the range of each pixel column)")
        fig.suptitle(title)
    if stops:
        axes[0, 0].legend(loc="upper right", fontsize="small")
    return save(fig, path)


def _envelope(t, values, bins):
    """Bin edges and the min and max of ``values`` in each of ``bins`` equal spans of ``t``."""
    edges = np.linspace(t[0], t[-1], bins + 1)
    which = np.clip(np.searchsorted(edges, t, side="right") - 1, 0, bins - 1)
    low = np.full(bins, np.inf)
    high = np.full(bins, -np.inf)
    np.minimum.at(low, which, values)
    np.maximum.at(high, which, values)
    filled = np.isfinite(low)
    low, high = np.where(filled, low, np.nan), np.where(filled, high, np.nan)
    return edges, np.append(low, low[-1]), np.append(high, high[-1])


def plot_evolution(path, runs, *, target_ms=None, title="Best fitness vs generation",
                   log_x=False):
    """Best fitness over generations for one or more runs: ``runs`` is a list of
    ``(label, log columns)`` (:meth:`evohw.host.records.record.RunRecord.read_log_columns`)."""
    return _plot_best(path, runs, "generation", "generation", target_ms, title, log_x, floor=1)


def plot_fitness_vs_time(path, runs, *, target_ms=None, title="Best fitness vs wall time"):
    """Best fitness over wall-clock time (the log's ``wall_s``) for one or more runs."""
    return _plot_best(path, runs, "wall_s", "wall time (s)", target_ms, title, True,
                      floor=1e-3)


def _steps(columns, key):
    """x and best at the entries where the best changes (a step plot needs no others)."""
    best = np.asarray(columns["best"])
    keep = np.flatnonzero(np.diff(best, prepend=best[0] - 1) != 0)
    keep = np.union1d(keep, [len(best) - 1])
    return np.asarray(columns[key])[keep], best[keep]


def _plot_best(path, runs, key, xlabel, target_ms, title, log_x, floor):
    # (on a log axis, generation 0 and the first milliseconds are drawn at ``floor``)
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for label, columns in runs:
        xs, best = _steps(columns, key)
        if log_x:
            xs = np.maximum(xs, floor)
        ax.step(xs, best / 1000, where="post", lw=1.0, label=label)
    if target_ms:
        ax.axhline(target_ms / 1000, color="tab:red", lw=0.8, ls="--", label="target")
    if log_x:
        ax.set_xscale("log")
        # plain numbers at the decades (and at 2 and 5 within a span of few decades)
        ax.xaxis.set_major_formatter(ticker.FuncFormatter(lambda v, _: f"{v:g}"))
        low, high = ax.get_xlim()
        if high / max(low, 1e-12) < 1e3:
            ax.xaxis.set_minor_locator(ticker.LogLocator(subs=(2, 5)))
            ax.xaxis.set_minor_formatter(ticker.FuncFormatter(lambda v, _: f"{v:g}"))
        else:
            ax.xaxis.set_minor_formatter(ticker.NullFormatter())
    ax.set_xlabel(xlabel)
    ax.set_ylabel("best fitness (s)")
    ax.set_title(title)
    if len(runs) <= 12:
        ax.legend(loc="upper left", fontsize="small")
    return save(fig, path)
