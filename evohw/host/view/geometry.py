"""How the beam and the pendulum are drawn to scale: the numbers the page and the GIF share.

**Beam** (docs/beam.md, Continuous model). The ball's angle on the beam from the beam's centre
is ``theta = x / (10^4 K_X)`` rad and the beam's angle ``phi = b / (10^4 K_B)`` rad (a motor
pulse is 0.22 degrees), both exact from the integer state. The beam is a convex arc of radius
``R`` pivoting at its top centre; positive ``b`` turns it clockwise (left side up) and positive
``x`` is to the right. With the pivot at the origin (metres, y up)::

    C    = (-R sin(phi), -R cos(phi))                        the arc's centre of curvature
    ball = C + (R + r) (sin(theta + phi), cos(theta + phi))  the ball's centre

so the ball's angle from the vertical is ``theta + phi``, the angle the model's
``A sin(phi + theta)`` acts on. The thesis gives neither R nor the ball: ``R`` is what
``A = g / (R (1 + I / (m r^2))) = 12 1/s^2`` implies for a solid ball (``I / (m r^2) = 2/5``),
0.584 m; the ball is drawn with a radius of one sensor spacing (``R / K_X``, 9.6 mm). Sensor
bin edges and end-stops sit at their ball angles ``edge / (10^4 K_X)`` on the arc.

**Pendulum** (docs/lookup-tables.md, Pendulum): the axle at ``(x, r_w)``, the body a box of
height ``2 l`` (its centre of mass at ``l``) and width ``sqrt(12 I / m - (2 l)^2)`` (the box
whose inertia is I), tilted by ``theta`` (positive leans towards +x), its top centre at
``axle + 2 l (sin(theta), cos(theta))``.
"""

import math

from evohw.sim.beam.continuous import K_B, K_X, PULSE_DEG, SCALE, A

__all__ = ["G", "SOLID_BALL", "beam_geometry", "ball_centre", "pendulum_geometry",
           "pendulum_points"]

G = 9.81
#: I / (m r^2) of a solid ball
SOLID_BALL = 2 / 5


def beam_geometry(params, *, full_step=None):
    """JSON-ready drawing constants of a beam with :class:`evohw.params.beam.BeamParams` ``params``;
    ``full_step`` is the beam move per ms at full motor speed when it is not ``params.step``
    (a lookup-table task's own)."""
    radius = G / (A * (1 + SOLID_BALL))
    stop = max(-params.stop_left, params.stop_right)
    return dict(K_X=K_X, K_B=K_B, SCALE=SCALE, pulse_deg=PULSE_DEG, A=A, radius_m=radius,
                ball_radius_m=radius / K_X,
                # the arc reaches half a spacing past the end-stops (where the ball leaves)
                half_angle=(stop / SCALE + 0.5) / K_X,
                stops=[params.stop_left, params.stop_right], limit=params.limit,
                step=params.step if full_step is None else full_step,
                ball_edges=list(params.ball_edges),
                speed_edges=list(params.speed_edges), beam_edges=list(params.beam_edges))


def ball_centre(x, b, geometry):
    """The ball's centre (metres, pivot at the origin, y up) for the state ``x``, ``b``."""
    theta = x / geometry["SCALE"] / geometry["K_X"]
    phi = b / geometry["SCALE"] / geometry["K_B"]
    radius, r = geometry["radius_m"], geometry["ball_radius_m"]
    cx, cy = -radius * math.sin(phi), -radius * math.cos(phi)
    return cx + (radius + r) * math.sin(theta + phi), cy + (radius + r) * math.cos(theta + phi)


def pendulum_geometry(params, *, x_limit, theta_limit_deg):
    """JSON-ready drawing constants of a pendulum with :class:`evohw.sim.pendulum.PendulumParams`
    ``params`` (as a dict) and the task's limits."""
    height = 2 * params["com_height"]
    width2 = 12 * params["body_inertia"] / params["body_mass"] - height ** 2
    return dict(com_height_m=params["com_height"], body_height_m=height,
                body_width_m=math.sqrt(width2) if width2 > 0 else height / 4,
                wheel_radius_m=params["wheel_radius"], x_limit_m=x_limit,
                theta_limit_deg=theta_limit_deg, dt_s=params["dt"],
                control_steps=params["control_steps"])


def pendulum_points(x, theta, geometry):
    """``(axle, top)``: the axle and the body's top centre (metres, y up)."""
    r, h = geometry["wheel_radius_m"], geometry["body_height_m"]
    return (x, r), (x + h * math.sin(theta), r + h * math.cos(theta))
