"""Continuous (float) reference of the ball-beam plant, with the sine (docs/beam.md,
Continuous model).

    theta'' = A sin(phi + theta),   A = 12 1/s^2 (measured on the real beam)

theta is the ball's angle from the beam centre, phi the beam angle. In sensor units
(x in sensor spacings, b in motor pulses) the small-angle form is x'' = 12 x + 2.8 b, which fixes
the unit conversions: a motor pulse is 0.22 degrees, so ``K_B`` pulses per radian, and
``K_X = K_B * 2.8 / 12`` sensor spacings per radian. The integer model is the small-angle,
1-ms-step discretisation of this; :func:`free_roll` lets the two be compared.
"""

import math

import numpy as np

__all__ = ["A", "PULSE_DEG", "K_B", "K_X", "SCALE", "accel", "free_roll"]

A = 12.0                         # 1/s^2
PULSE_DEG = 0.22                 # beam degrees per motor pulse
K_B = 180.0 / (math.pi * PULSE_DEG)   # motor pulses per radian of beam angle
K_X = K_B * 2.8 / A              # sensor spacings per radian of ball angle
SCALE = 10_000                   # integer-model units per sensor spacing / motor pulse


def accel(x, b, *, linear=False):
    """Ball acceleration in sensor spacings/s^2 at position x (spacings), beam b (pulses)."""
    if linear:
        return A * x + A * K_X / K_B * b                    # = 12 x + 2.8 b
    return K_X * A * np.sin(x / K_X + b / K_B)


def free_roll(x0, b, *, t_end=1.2, dt=1e-4, stops=None, linear=False):
    """Integrate the ball from rest at ``x0`` with the beam held at ``b`` (RK4, step ``dt`` s).

    Inputs and outputs are in integer-model units (x10^4). Integration stops early when x leaves
    ``stops = (left, right)``. Returns ``(t_ms, x, v)`` arrays sampled every millisecond.
    """
    x, v = x0 / SCALE, 0.0
    bb = b / SCALE
    per_ms = max(1, round(1e-3 / dt))
    n_ms = int(round(t_end * 1000))
    xs, vs = [x], [v]
    for _ in range(n_ms):
        for _ in range(per_ms):
            k1x, k1v = v, accel(x, bb, linear=linear)
            k2x, k2v = v + dt / 2 * k1v, accel(x + dt / 2 * k1x, bb, linear=linear)
            k3x, k3v = v + dt / 2 * k2v, accel(x + dt / 2 * k2x, bb, linear=linear)
            k4x, k4v = v + dt * k3v, accel(x + dt * k3x, bb, linear=linear)
            x += dt / 6 * (k1x + 2 * k2x + 2 * k3x + k4x)
            v += dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
        xs.append(x)
        vs.append(v)
        if stops is not None and not stops[0] <= x * SCALE <= stops[1]:
            break
    t = np.arange(len(xs))
    return t, np.array(xs) * SCALE, np.array(vs) * SCALE
