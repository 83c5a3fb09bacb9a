"""``evohw view RUN_DIR --gif OUT.gif``: an animated GIF of a run's motion, for a README or a
slide (matplotlib draws the frames, Pillow writes the GIF; no ffmpeg).

The frames are taken at fixed simulated times: frame f shows the state at
``start + f * speed * 1000 / fps`` ms, so a GIF of ``duration`` seconds at ``fps`` frames per
second has ``round(duration * fps)`` frames and plays ``speed`` times real time. GIF delays are
counted in hundredths of a second, so ``fps`` must divide 100 for the timing to be exact.
The drawing is the page's (:mod:`evohw.host.view.geometry`).
"""

import math
from pathlib import Path

import numpy as np
from PIL import Image

from evohw.host.plots.figures import plt
from evohw.host.view.geometry import ball_centre, pendulum_points
from evohw.host.view.page import load_run

__all__ = ["FPS_CHOICES", "write_gif", "default_speed"]

#: frame rates whose delay is a whole number of hundredths of a second
FPS_CHOICES = (1, 2, 4, 5, 10, 20, 25, 50)
_MAX_DEFAULT_S = 10.0


def default_speed(span_s):
    """The slowest of 1, 2, 5, 10, 20, 50, ... times real time that shows ``span_s`` simulated
    seconds in at most 10 s."""
    decade = 1
    while True:
        for speed in (decade, 2 * decade, 5 * decade):
            if span_s / speed <= _MAX_DEFAULT_S:
                return speed
        decade *= 10


def _frames_plan(motion, *, start_ms, speed, fps, duration_s):
    if fps not in FPS_CHOICES:
        raise ValueError(f"--fps must be one of {', '.join(map(str, FPS_CHOICES))} (GIF delays "
                         f"are whole hundredths of a second), got {fps}")
    dt = motion.dt_ms
    end_ms = motion.t0 + (motion.length - 1) * dt
    if not motion.t0 <= start_ms <= end_ms:
        raise ValueError(f"--start-ms must be within the motion's {motion.t0} ... {end_ms:g} ms, "
                         f"got {start_ms}")
    span_s = (end_ms - start_ms) / 1000
    speed = default_speed(span_s) if speed is None else speed
    if speed <= 0:
        raise ValueError(f"--speed must be positive, got {speed}")
    step_ms = speed * 1000 / fps
    if step_ms < dt:
        raise ValueError(f"at {fps} frames/s, {speed}x real time moves {step_ms:g} ms per frame, "
                         f"less than one state ({dt:g} ms): raise --speed or lower --fps")
    if duration_s is None:
        duration_s = min(_MAX_DEFAULT_S, span_s / speed)
        frames = max(1, math.floor(duration_s * fps + 1e-9))
    else:
        frames = round(duration_s * fps)
        if frames < 1:
            raise ValueError(f"--duration {duration_s} s at {fps} frames/s is no frame")
    last_ms = start_ms + (frames - 1) * step_ms
    if last_ms > end_ms + 1e-9:
        raise ValueError(f"{frames} frames at {speed}x real time need {last_ms / 1000:g} s of "
                         f"motion, but {motion.label} ends at {end_ms / 1000:g} s: shorten "
                         f"--duration or lower --speed")
    times = start_ms + np.arange(frames) * step_ms
    states = np.round((times - motion.t0) / dt).astype(np.int64)
    return states, speed


def _beam_axes(ax, geometry):
    r_m = geometry["radius_m"]
    half = geometry["half_angle"] + geometry["limit"] / geometry["SCALE"] / geometry["K_B"]
    ax.set_xlim(-r_m * math.sin(half) * 1.05, r_m * math.sin(half) * 1.05)
    ax.set_ylim(-r_m * (1 - math.cos(half)) - 0.02, 0.05)
    ax.set_aspect("equal")
    ax.axis("off")


def _draw_beam(ax, motion, k, geometry):
    c, g = motion.columns, geometry
    x, b = int(c["x"][k]), int(c["b"][k])
    phi = b / g["SCALE"] / g["K_B"]
    radius, r = g["radius_m"], g["ball_radius_m"]
    cx, cy = -radius * math.sin(phi), -radius * math.cos(phi)
    arc = np.linspace(-g["half_angle"], g["half_angle"], 120) + phi
    ax.plot(cx + (radius - 0.006) * np.sin(arc), cy + (radius - 0.006) * np.cos(arc),
            color=(0.35, 0.38, 0.44), lw=7, solid_capstyle="butt")
    bounds = [-g["half_angle"], *(e / g["SCALE"] / g["K_X"] for e in g["ball_edges"]),
              g["half_angle"]]
    lit = int(c["ball"][k])
    a0, a1 = bounds[lit] + phi, bounds[lit + 1] + phi
    seg = np.linspace(a0, a1, 20)
    ax.plot(cx + (radius - 0.006) * np.sin(seg), cy + (radius - 0.006) * np.cos(seg),
            color=(1.0, 0.77, 0.0), lw=3.5, solid_capstyle="butt")
    for stop in g["stops"]:
        a = phi + stop / g["SCALE"] / g["K_X"]
        ax.plot([cx + radius * math.sin(a), cx + (radius + 2.4 * r) * math.sin(a)],
                [cy + radius * math.cos(a), cy + (radius + 2.4 * r) * math.cos(a)],
                color=(0.78, 0.12, 0.12), lw=2)
    bx, by = ball_centre(x, b, g)
    ax.add_patch(plt.Circle((bx, by), r, color=(0.9, 0.47, 0.08)))
    ax.plot([0, -0.015, 0.015, 0], [-0.006, -0.07, -0.07, -0.006], color=(0.8, 0.83, 0.87))
    motor = int(c["motor"][k])
    if motion.motor_kind == "bit":
        turn = "left side up" if motor else "right side up"
    else:
        turn = "stop" if motor == 0 else ("left side up" if motor > 0 else "right side up")
    return (f"t = {(motion.t0 + k) / 1000:.3f} s    ball bin {lit}  speed bin {int(c['speed'][k])}"
            f"  beam bin {int(c['beam'][k])}    motor: {turn}")


def _pendulum_axes(ax, geometry):
    ax.set_xlim(-geometry["x_limit_m"] - 0.08, geometry["x_limit_m"] + 0.08)
    ax.set_ylim(-0.04, geometry["body_height_m"] + 0.08)
    ax.set_aspect("equal")
    ax.axis("off")


def _draw_pendulum(ax, motion, k, geometry):
    c, g = motion.columns, geometry
    x, theta = float(c["x"][k]), float(c["theta"][k])
    (ax_x, ax_y), (tx, ty) = pendulum_points(x, theta, g)
    lim = g["x_limit_m"]
    ax.plot([-lim - 0.06, lim + 0.06], [0, 0], color=(0.6, 0.64, 0.7), lw=1.5)
    for s in (-lim, lim):
        ax.plot([s, s], [0, 0.03], color=(0.78, 0.12, 0.12), lw=2)
    ax.plot([ax_x, tx], [ax_y, ty], color=(0.27, 0.43, 0.63), lw=9, solid_capstyle="butt")
    ax.add_patch(plt.Circle((ax_x, ax_y), g["wheel_radius_m"], color=(0.16, 0.16, 0.19)))
    return (f"t = {k * motion.dt_ms / 1000:.3f} s    angle {math.degrees(theta):+.2f} deg"
            f"    x {x:+.3f} m    u {float(c['u'][k]):+.2f}")


def write_gif(run_dir, out, *, motion=None, start_ms=0, speed=None, fps=20, duration_s=None,
              width_px=640):
    """Write an animated GIF of one of the run's motions (default: the longest).

    Returns a dict: ``path``, ``frames``, ``fps``, ``speed``, ``motion`` (its label),
    ``bytes``. ValueError when the run has no motion or the timing does not fit it.
    """
    loaded = load_run(run_dir)
    data = loaded.data
    if not loaded.motions:
        why = "; ".join(data["notes"]) or "it has no replay or table"
        raise ValueError(f"{data['dir']}: nothing to animate ({why})")
    k = (max(range(len(loaded.motions)), key=lambda i: loaded.motions[i].length)
         if motion is None else motion)
    if not 0 <= k < len(loaded.motions):
        raise ValueError(f"--motion must be 0 ... {len(loaded.motions) - 1}, got {motion}")
    m = loaded.motions[k]
    states, speed = _frames_plan(m, start_ms=start_ms, speed=speed, fps=fps,
                                 duration_s=duration_s)
    beam = m.kind == "beam"
    geometry = data["geometry"]["beam" if beam else "pendulum"]
    fig = plt.figure(figsize=(width_px / 100, width_px * 0.5 / 100), dpi=100)
    ax = fig.add_axes((0.02, 0.1, 0.96, 0.86))
    images = []
    try:
        for state in states:
            ax.clear()
            (_beam_axes if beam else _pendulum_axes)(ax, geometry)
            text = (_draw_beam if beam else _draw_pendulum)(ax, m, int(state), geometry)
            fig.texts.clear()
            fig.text(0.02, 0.03, f"{data['title']} - {m.label}, {speed:g}x real time",
                     fontsize=7, color="0.4")
            ax.set_title(text, fontsize=9, loc="left")
            fig.canvas.draw()
            rgb = np.asarray(fig.canvas.buffer_rgba())[..., :3]
            images.append(Image.fromarray(rgb).convert("P", palette=Image.Palette.ADAPTIVE,
                                                       colors=64))
    finally:
        plt.close(fig)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    images[0].save(out, save_all=True, append_images=images[1:], duration=1000 // fps, loop=0)
    with Image.open(out) as check:            # Pillow merges identical frames: never here
        if check.n_frames != len(images):
            raise RuntimeError(f"{out}: wrote {check.n_frames} frames, expected {len(images)}")
    return dict(path=str(out), frames=len(images), fps=fps, speed=speed, motion=m.label,
                bytes=out.stat().st_size)
