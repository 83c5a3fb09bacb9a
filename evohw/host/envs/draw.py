"""Plain numpy drawing for the environments' ``render_mode="rgb_array"``: discs and thick lines
on an RGB canvas, the beam and the pendulum to the scale the viewer draws them
(:mod:`evohw.host.view.geometry`)."""

import math

import numpy as np

from evohw.host.view.geometry import ball_centre, pendulum_points

__all__ = ["Canvas", "draw_beam", "draw_pendulum"]

BACKGROUND = (250, 250, 247)
BEAM = (60, 60, 70)
BALL = (200, 60, 40)
STOP = (150, 150, 150)
EDGE = (190, 190, 200)
BODY = (40, 90, 170)


class Canvas:
    """An RGB image (height, width, 3) uint8 with a metres -> pixels map (y up)."""

    def __init__(self, width, height, *, centre, scale):
        self.image = np.empty((height, width, 3), np.uint8)
        self.image[:] = BACKGROUND
        self.centre, self.scale = centre, scale
        self._yy, self._xx = np.mgrid[0:height, 0:width]

    def px(self, x, y):
        return (self.image.shape[1] / 2 + (x - self.centre[0]) * self.scale,
                self.image.shape[0] / 2 - (y - self.centre[1]) * self.scale)

    def disc(self, x, y, radius_px, colour):
        cx, cy = self.px(x, y)
        mask = (self._xx - cx) ** 2 + (self._yy - cy) ** 2 <= radius_px ** 2
        self.image[mask] = colour

    def line(self, a, b, width_px, colour):
        (ax, ay), (bx, by) = self.px(*a), self.px(*b)
        dx, dy = bx - ax, by - ay
        length2 = max(dx * dx + dy * dy, 1e-9)
        t = np.clip(((self._xx - ax) * dx + (self._yy - ay) * dy) / length2, 0, 1)
        d2 = (self._xx - ax - t * dx) ** 2 + (self._yy - ay - t * dy) ** 2
        self.image[d2 <= (width_px / 2) ** 2] = colour


def _on_arc(angle, phi, geometry, lift=0.0):
    """The point of the beam's arc at ball angle ``angle`` (beam turned by ``phi``)."""
    radius = geometry["radius_m"]
    cx, cy = -radius * math.sin(phi), -radius * math.cos(phi)
    return (cx + (radius + lift) * math.sin(angle + phi),
            cy + (radius + lift) * math.cos(angle + phi))


def draw_beam(x, b, geometry, *, width=480, height=240):
    """The beam (a convex arc pivoting at its top centre), its sensor edges and end-stops, and
    the ball, for the state ``x``, ``b`` (docs/viewer.md draws it the same way)."""
    half = geometry["half_angle"]
    span = 2 * geometry["radius_m"] * math.sin(half)
    canvas = Canvas(width, height, centre=(0.0, -0.02), scale=0.9 * width / span)
    phi = b / geometry["SCALE"] / geometry["K_B"]
    k = geometry["SCALE"] * geometry["K_X"]
    angles = np.linspace(-half, half, 48)
    points = [_on_arc(a, phi, geometry) for a in angles]
    for p, q in zip(points, points[1:]):
        canvas.line(p, q, 5, BEAM)
    for edge in geometry["ball_edges"]:
        canvas.line(_on_arc(edge / k, phi, geometry), _on_arc(edge / k, phi, geometry, -0.012),
                    2, EDGE)
    for stop in geometry["stops"]:
        canvas.line(_on_arc(stop / k, phi, geometry), _on_arc(stop / k, phi, geometry, 0.03),
                    3, STOP)
    canvas.line((0.0, 0.0), (0.0, -0.08), 4, STOP)             # the pivot's post
    bx, by = ball_centre(x, b, geometry)
    canvas.disc(bx, by, max(geometry["ball_radius_m"] * canvas.scale, 3), BALL)
    return canvas.image


def draw_pendulum(x, theta, geometry, *, width=480, height=240):
    """The robot: its wheel at ``x`` on the floor and its body tilted by ``theta``, with the
    track's limits."""
    limit = geometry["x_limit_m"]
    canvas = Canvas(width, height, centre=(0.0, 0.1), scale=0.9 * width / (2 * limit + 0.1))
    canvas.line((-limit - 0.05, 0.0), (limit + 0.05, 0.0), 2, BEAM)
    for side in (-limit, limit):
        canvas.line((side, 0.0), (side, 0.05), 3, STOP)
    axle, top = pendulum_points(x, theta, geometry)
    canvas.line(axle, top, max(geometry["body_width_m"] * canvas.scale, 4), BODY)
    canvas.disc(*axle, geometry["wheel_radius_m"] * canvas.scale, BEAM)
    return canvas.image
