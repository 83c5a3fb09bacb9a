"""Plots of the beam and of evolutions: free roll, replay, best fitness over generations and
over wall time (PNG files)."""

from host.plots.figures import plt, save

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


def plot_replay(path, rows, *, title="Replay of the evolved controller", stops=()):
    """Ball and beam position over time of a replayed run (rows with ms, x, b, motor)."""
    t = [r["ms"] for r in rows]
    fig, (ax, bax) = plt.subplots(2, 1, figsize=(9, 6), sharex=True,
                                  gridspec_kw=dict(height_ratios=(2, 1)))
    ax.plot(t, [r["x"] / 1e4 for r in rows], lw=0.8, color="tab:blue")
    for s in stops:
        ax.axhline(s / 1e4, color="tab:red", lw=0.8, ls="--")
    ax.set_ylabel("ball x (sensor spacings)")
    ax.set_title(title)
    bax.plot(t, [r["b"] / 1e4 for r in rows], lw=0.8, color="tab:green")
    bax.set_ylabel("beam b (motor pulses)")
    bax.set_xlabel("time (ms)")
    return save(fig, path)


def plot_evolution(path, runs, *, target_ms=None, title="Best fitness vs generation",
                   log_x=False):
    """Best fitness over generations for one or more runs: ``runs`` is a list of
    ``(label, log entries)``."""
    return _plot_best(path, runs, "generation", "generation", target_ms, title, log_x, floor=1)


def plot_fitness_vs_time(path, runs, *, target_ms=None, title="Best fitness vs wall time"):
    """Best fitness over wall-clock time (the log's ``wall_s``) for one or more runs."""
    return _plot_best(path, runs, "wall_s", "wall time (s)", target_ms, title, True,
                      floor=1e-3)


def _plot_best(path, runs, key, xlabel, target_ms, title, log_x, floor):
    # (on a log axis, generation 0 and the first milliseconds are drawn at ``floor``)
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for label, log in runs:
        # A step plot of the best fitness only needs the entries where it changes.
        log = [e for i, e in enumerate(log)
               if i == 0 or i == len(log) - 1 or e["best"] != log[i - 1]["best"]]
        xs = [max(e[key], floor) if log_x else e[key] for e in log]
        ax.step(xs, [e["best"] / 1000 for e in log], where="post", lw=1.0, label=label)
    if target_ms:
        ax.axhline(target_ms / 1000, color="tab:red", lw=0.8, ls="--", label="target")
    if log_x:
        ax.set_xscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("best fitness (s)")
    ax.set_title(title)
    if len(runs) <= 12:
        ax.legend(loc="upper left", fontsize="small")
    return save(fig, path)
