"""Plots of the lookup-table experiments: fitness curves, tables as heat maps, motions."""

import matplotlib.colors as mcolors
import numpy as np

from evohw.host.plots.figures import plt, save
from evohw.params.sensors import TABLE_SHAPE
from evohw.sim.lut.tables import (
    PENDULUM_ANGLE_STEP_DEG,
    PENDULUM_OMEGA_STEP_DEG,
    PENDULUM_SHAPE,
    level_fraction,
    pendulum_axes_deg,
)

__all__ = ["plot_fitness", "plot_pendulum_table", "plot_pendulum_motion", "plot_beam_table",
           "plot_beam_motion"]

_CMAP = "coolwarm"


def plot_fitness(path, runs, *, max_s, goal_s=None, title="Fitness vs generation"):
    """Best (solid) and mean (dashed) fitness of every run. ``runs``: list of
    ``(label, history)`` with the GA's per-generation entries; ``goal_s`` (when below
    ``max_s``) is drawn as the best possible fitness."""
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for k, (label, history) in enumerate(runs):
        g = [e["generation"] for e in history]
        color = f"C{k % 10}"
        ax.plot(g, [e["best_s"] for e in history], color=color, lw=1.5, label=f"{label} best")
        ax.plot(g, [e["mean_s"] for e in history], color=color, lw=1, ls="--", alpha=0.7,
                label=f"{label} mean")
    ax.axhline(max_s, color="0.4", lw=0.8, ls=":", label=f"maximum {max_s:g} s")
    if goal_s is not None and goal_s != max_s:
        ax.axhline(goal_s, color="tab:red", lw=0.8, ls=":",
                   label=f"best possible {goal_s:g} s")
    ax.set_xlabel("generation")
    ax.set_ylabel("fitness (s)")
    ax.set_title(title)
    ax.set_ylim(0, max_s * 1.05)
    ax.legend(fontsize="small", ncol=2 if len(runs) > 2 else 1, loc="lower right")
    return save(fig, path)


def _heat(ax, values, extent, vmin=-1, vmax=1, norm=None, cmap=_CMAP):
    if norm is not None:
        vmin = vmax = None
    return ax.imshow(values, origin="lower", cmap=cmap, vmin=vmin, vmax=vmax, norm=norm,
                     aspect="auto", extent=extent, interpolation="nearest")


def _discrete(levels):
    """A colour map and norm with one colour per value in ``levels`` (sorted), spread over
    the map's range by value, for a table that takes only these values."""
    levels = np.asarray(levels, float)
    if levels.size == 1:
        levels = np.array([levels[0] - 1, levels[0]]) if levels[0] > 0 else \
            np.array([levels[0], levels[0] + 1])
    mids = (levels[1:] + levels[:-1]) / 2
    bounds = np.concatenate([[levels[0] - (mids[0] - levels[0])], mids,
                             [levels[-1] + (levels[-1] - mids[-1])]])
    base = plt.get_cmap(_CMAP)
    colours = base((levels - min(levels.min(), -1)) / (max(levels.max(), 1) - min(levels.min(),
                                                                                -1)))
    cmap = mcolors.ListedColormap(colours)
    return cmap, mcolors.BoundaryNorm(bounds, cmap.N), levels


def plot_pendulum_table(path, table, traces, *, seconds=3.0, title="Evolved pendulum table"):
    """The (13, 13) table as a heat map of the command u = (level - 5) / 5 over (omega, angle),
    with the path of each ``(label, trace)`` over its first ``seconds`` drawn in table
    coordinates (saturated at the table's edge, as the lookup sees it)."""
    angles, omegas = pendulum_axes_deg()
    da, dw = PENDULUM_ANGLE_STEP_DEG / 2, PENDULUM_OMEGA_STEP_DEG / 2
    fig, ax = plt.subplots(figsize=(7.5, 6))
    im = _heat(ax, level_fraction(table), (omegas[0] - dw, omegas[-1] + dw,
                                           angles[0] - da, angles[-1] + da))
    for k in range(PENDULUM_SHAPE[0]):
        for j in range(PENDULUM_SHAPE[1]):
            ax.text(omegas[j], angles[k], str(int(table[k, j])), ha="center", va="center",
                    fontsize=6, color="0.25")
    for n, (label, tr) in enumerate(traces):
        early = tr["t"] <= seconds
        w = np.clip(np.degrees(tr["omega"][early]), omegas[0] - dw * 0.9, omegas[-1] + dw * 0.9)
        a = np.clip(np.degrees(tr["theta"][early]), angles[0] - da * 0.9, angles[-1] + da * 0.9)
        ax.plot(w, a, color=f"C{n + 2}", lw=0.9, alpha=0.9,
                label=f"{label}, first {min(seconds, tr['t'][-1]):g} s")
        ax.plot(w[:1], a[:1], "o", color=f"C{n + 2}", ms=5)
    fig.colorbar(im, ax=ax, label="command u (level 0 ... 10 printed)")
    ax.set_xlabel("angular velocity (deg/s; the edge columns also hold everything beyond)")
    ax.set_ylabel("angle (deg)")
    ax.set_title(title)
    if traces:
        ax.legend(fontsize="small", loc="upper left")
    return save(fig, path)


def plot_pendulum_motion(path, traces, *, title="Pendulum motion, best table"):
    """Angle and command over the first seconds and position over the whole run, every start.
    ``traces``: list of ``(label, trace)``."""
    fig, (ax_t, ax_u, ax_x) = plt.subplots(3, 1, figsize=(9, 8.5))
    for n, (label, tr) in enumerate(traces):
        c = f"C{n % 10}"
        early = tr["t"] <= 3.0
        ax_t.plot(tr["t"][early], np.degrees(tr["theta"][early]), color=c, lw=1, label=label)
        first = tr["t"] <= 0.5
        ax_u.step(tr["t"][first], tr["u"][first], where="pre", color=c, lw=0.9)
        ax_x.plot(tr["t"], tr["x"], color=c, lw=0.8)
    ax_t.set_ylabel("angle (deg)")
    ax_t.set_xlabel("time (s), first 3 s")
    ax_t.set_title(title)
    ax_t.legend(fontsize="x-small", ncol=6, loc="upper right")
    ax_u.set_ylabel("command u")
    ax_u.set_xlabel("time (s), first 0.5 s")
    ax_x.set_ylabel("position x (m)")
    ax_x.set_xlabel("time (s)")
    for limit in (-0.5, 0.5):
        ax_x.axhline(limit, color="tab:red", lw=0.8, ls="--")
    for limit in (-18, 18):
        ax_t.axhline(limit, color="tab:red", lw=0.8, ls="--")
    fig.tight_layout()
    return save(fig, path)


def _bin_coordinate(values, edges, lo, hi):
    """Fractional bin coordinate: bin k spans k - 0.5 ... k + 0.5 (outer bins end at lo, hi)."""
    knots = np.concatenate([[lo], edges, [hi]])
    return np.interp(values, knots, np.arange(len(knots)) - 0.5)


def plot_beam_table(path, moves, step, trace, params, *, title="Evolved beam table"):
    """The 19 x 10 x 3 table as three heat maps (one per ball-speed bin) of the beam move as a
    fraction of full speed, with the path of one ``trace`` (:func:`evohw.sim.lut.beam.trace`) drawn
    in the panel of its speed bin, coloured by time."""
    fig, axes = plt.subplots(1, 3, figsize=(16, 4.8), sharey=True, layout="constrained")
    nb, nm, _ = TABLE_SHAPE
    speed_names = ("ball moving left", "ball slow", "ball moving right")
    ball = _bin_coordinate(trace["x"][:-1], params.ball_edges, params.stop_left,
                           params.stop_right)
    beam = _bin_coordinate(trace["b"][:-1], params.beam_edges, -params.limit, params.limit)
    speed_bin = np.asarray(trace["cell"]) % 3
    t = trace["t_ms"][:-1] / 1000.0
    fractions = moves / step
    cmap, norm, levels = _discrete(np.unique(fractions))
    for s, ax in enumerate(axes):
        im = _heat(ax, fractions[:, :, s].T, (-0.5, nb - 0.5, -0.5, nm - 0.5), norm=norm,
                   cmap=cmap)
        here = speed_bin == s
        if here.any():
            pts = ax.scatter(ball[here], beam[here], c=t[here], s=2, cmap="viridis",
                             vmin=0, vmax=max(t[-1], 1e-3) if t.size else 1)
        ax.set_title(speed_names[s])
        ax.set_xlabel("ball bin (0 = far left)")
    axes[0].set_ylabel("beam bin (0 = right side up ... 9 = left side up)")
    bar = fig.colorbar(im, ax=axes, label="beam move / full speed (+ = left side up)",
                       shrink=0.9, ticks=levels)
    bar.ax.set_yticklabels([f"{v:+g}" for v in levels])
    if trace["cell"].size:
        fig.colorbar(pts, ax=axes, label="time (s) along the path", shrink=0.9)
    fig.suptitle(title)
    return save(fig, path)


def plot_beam_motion(path, traces, params, *, seconds=10.0, title="Beam motion, best table"):
    """Ball position and beam position over the first ``seconds`` of every start.
    ``traces``: list of ``(label, trace)``."""
    fig, (ax_x, ax_b) = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    for n, (label, tr) in enumerate(traces):
        keep = tr["t_ms"] <= seconds * 1000
        t = tr["t_ms"][keep] / 1000.0
        ax_x.plot(t, tr["x"][keep] / 1e4, color=f"C{n % 10}", lw=0.9, label=label)
        ax_b.plot(t, tr["b"][keep] / 1e4, color=f"C{n % 10}", lw=0.9)
    for stop in (params.stop_left, params.stop_right):
        ax_x.axhline(stop / 1e4, color="tab:red", lw=0.8, ls="--")
    ax_x.set_ylabel("ball x (sensor spacings)")
    ax_x.set_title(title)
    ax_x.legend(fontsize="x-small", ncol=4, loc="upper right")
    ax_b.set_ylabel("beam b (motor pulses)")
    ax_b.set_xlabel(f"time (s), first {seconds:g} s")
    return save(fig, path)
