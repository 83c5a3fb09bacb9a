"""Empirical cumulative distributions of many runs (PNG files): the fraction of runs that had
succeeded by a given number of generations or wall seconds, one line per variant."""

import numpy as np

from evohw.host.plots.figures import plt, save

__all__ = ["plot_ecdf"]


def plot_ecdf(path, series, *, xlabel, title, log_x=True, styles=None, legend_outside=False):
    """One step line per variant: after ``x`` (generations, seconds), the fraction of *all* of
    the variant's runs that had succeeded, so a variant whose runs do not all succeed ends
    below 1.

    ``series`` maps a label to ``(values, runs)``: the values of the successful runs and the
    number of runs (successful or not). A variant with no success is listed in the legend at 0.
    ``styles`` maps a label to matplotlib line properties (``color``, ``ls``) where the default
    cycle is not enough; ``legend_outside`` puts the legend right of the axes, clear of the
    curves, for many variants. Returns the path written."""
    styles = styles or {}
    fig, ax = plt.subplots(figsize=(8, 5))
    positive = [v for values, _ in series.values() for v in values if v > 0]
    left = min(positive) if positive else 1.0
    right = max(positive) if positive else 10.0
    # a margin either side, so the first and the last step show
    left, right = (left / 1.5, right * 1.5) if log_x else (0.0, right * 1.05)
    for label, (values, runs) in series.items():
        xs = np.sort(np.asarray(values, dtype=float))
        if log_x:
            xs = np.maximum(xs, left)        # a zero (generation 0, no time) at the left edge
        successes = len(xs)
        text = f"{label} ({successes}/{runs})"
        style = styles.get(label, {})
        if not successes:
            ax.plot([], [], label=text, **style)
            continue
        ys = np.arange(1, successes + 1) / runs
        # a step up at each run's value, flat to the right edge after the last one
        ax.step(np.concatenate(([xs[0]], xs, [right])), np.concatenate(([0.0], ys, [ys[-1]])),
                where="post", label=text, **{"lw": 1.6, **style})
    if log_x:
        ax.set_xscale("log")
    ax.set_xlim(left, right)
    ax.set_ylim(0, 1.02)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("fraction of runs succeeded")
    ax.set_title(title)
    ax.grid(True, which="both", color="0.9", lw=0.6)
    if legend_outside:
        ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)
    else:
        ax.legend(loc="lower right")
    return save(fig, path)
