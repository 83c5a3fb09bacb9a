"""Pendulum lookup-table controllers: the thesis' ch. 7 fitness and traces, population-wide.

A table is (13, 13) levels indexed ``[angle, omega]`` (:mod:`evohw.sim.lut.tables`). Every control
period (10 ms) the controller looks up the cell of the current (theta, omega) and holds
``u = (level - 5) / 5`` for the next ``control_steps`` RK4 steps of :mod:`evohw.sim.pendulum`.

Fitness (docs/lookup-tables.md, Pendulum): from each start angle at rest (omega = 0, x = 0, v = 0)
the robot runs until it leaves ``|theta| <= 18 deg`` or ``|x| <= 0.5 m`` or 300 s pass; a start's
score is the number of RK4 steps taken (the step that leaves the bounds counts, as in the beam), the
fitness the mean over the starts in seconds (``steps * dt``), at most 300 s. Start angles: +-3, +-6,
... +-18 degrees (12 starts, ``angles=18``) or +-3 ... +-12 (8, ``angles=12``).
"""

import math

import numpy as np
from numba import njit

from evohw.sim.lut.tables import PENDULUM_SHAPE, STOP_LEVEL, pendulum_cell
from evohw.sim.pendulum import PendulumParams, rk4_step

__all__ = ["RUN_S", "THETA_LIMIT_DEG", "X_LIMIT_M", "ANGLE_CHOICES", "start_angles_deg",
           "fitness_steps", "trace", "PendulumTask"]

RUN_S = 300.0
THETA_LIMIT_DEG = 18.0
X_LIMIT_M = 0.5
#: ``--angles``: the largest start angle (degrees) of the two start sets.
ANGLE_CHOICES = (18, 12)


def start_angles_deg(angles=18):
    """The start angles (degrees): -angles ... -3, 3 ... angles in 3-degree steps (no 0)."""
    if angles not in ANGLE_CHOICES:
        raise ValueError(f"angles must be one of {ANGLE_CHOICES}, got {angles!r}")
    pos = np.arange(3, angles + 1, 3, dtype=np.float64)
    return np.concatenate([-pos[::-1], pos])


@njit(cache=True)
def _run(table, th, p, control_steps, cap, theta_max, x_max, rec, cells):
    """One run; returns the steps taken. With ``rec`` non-empty, the state after every step
    goes to ``rec[n + 1] = (theta, omega, x, v, u)`` (row 0 = start) and each control
    period's cell to ``cells``."""
    record = rec.shape[0] > 0
    om, x, v, u = 0.0, 0.0, 0.0, 0.0
    if record:
        rec[0, 0], rec[0, 1], rec[0, 2], rec[0, 3], rec[0, 4] = th, om, x, v, u
    n = 0
    while n < cap:
        if n % control_steps == 0:
            i, j = pendulum_cell(th, om)
            u = (table[i, j] - STOP_LEVEL) / STOP_LEVEL
            if record:
                cells[n // control_steps, 0], cells[n // control_steps, 1] = i, j
        th, om, x, v = rk4_step(th, om, x, v, u, p)
        n += 1
        if record:
            rec[n, 0], rec[n, 1], rec[n, 2], rec[n, 3], rec[n, 4] = th, om, x, v, u
        if abs(th) > theta_max or abs(x) > x_max:
            break
    return n


@njit(cache=True)
def _evaluate(tables, starts, p, control_steps, cap, theta_max, x_max, out):
    rec = np.empty((0, 5))
    cells = np.empty((0, 2), np.int64)
    for i in range(tables.shape[0]):
        for s in range(starts.size):
            out[i, s] = _run(tables[i], starts[s], p, control_steps, cap, theta_max, x_max,
                             rec, cells)


def _setup(params):
    params = PendulumParams() if params is None else params
    cap = int(round(RUN_S / params.dt))
    return params, cap, math.radians(THETA_LIMIT_DEG)


def fitness_steps(tables, starts_deg, params=None):
    """RK4 steps upright per start, int64 (..., S), of level tables (..., 13, 13)."""
    params, cap, theta_max = _setup(params)
    tables = np.asarray(tables)
    if tables.shape[-2:] != PENDULUM_SHAPE:
        raise ValueError(f"pendulum tables must have shape (..., 13, 13), got {tables.shape}")
    flat = np.ascontiguousarray(tables.reshape(-1, *PENDULUM_SHAPE), np.uint8)
    starts = np.radians(np.asarray(starts_deg, np.float64))
    out = np.empty((flat.shape[0], starts.size), np.int64)
    _evaluate(flat, starts, params.vector(), params.control_steps, cap, theta_max, X_LIMIT_M,
              out)
    return out.reshape(tables.shape[:-2] + (starts.size,))


def trace(table, start_deg, params=None, *, t_end=RUN_S):
    """One run of one table from ``start_deg`` at rest, at most ``t_end`` seconds.

    Returns a dict: ``t`` (n+1,) s, ``theta``, ``omega`` (rad, rad/s), ``x``, ``v`` (m, m/s),
    ``u`` (n+1,: the command held during the step that led there) and ``cells`` (periods, 2):
    the (angle, omega) cell read at each control period; ``n`` is the start's score.
    """
    params, cap, theta_max = _setup(params)
    cap = min(cap, int(round(t_end / params.dt)))
    table = np.ascontiguousarray(table, np.uint8)
    if table.shape != PENDULUM_SHAPE:
        raise ValueError(f"trace takes one (13, 13) table, got {table.shape}")
    rec = np.empty((cap + 1, 5))
    cells = np.empty((cap // params.control_steps + 1, 2), np.int64)
    n = _run(table, math.radians(start_deg), params.vector(), params.control_steps, cap,
             theta_max, X_LIMIT_M, rec, cells)
    periods = (n - 1) // params.control_steps + 1 if n else 0
    return dict(t=np.arange(n + 1) * params.dt, theta=rec[:n + 1, 0], omega=rec[:n + 1, 1],
                x=rec[:n + 1, 2], v=rec[:n + 1, 3], u=rec[:n + 1, 4], cells=cells[:periods])


class PendulumTask:
    """The ch. 7 pendulum experiment as a GA task (protocol of :func:`evohw.host.lab.swga.ga.evolve`).

    Members
    -------
    shape : (13, 13)
    cut_axes : 2
        Crossover cuts both axes (angle, omega).
    starts_deg : float array (12 or 8,)
    goal : int64 (S,)
        Every start upright for the full 300 s (in RK4 steps).
    """
    cut_axes = 2
    shape = PENDULUM_SHAPE
    max_s = best_possible_s = RUN_S

    def __init__(self, angles=18, params=None):
        self.angles = angles
        self.starts_deg = start_angles_deg(angles)
        self.start_labels = [f"{d:+g} deg" for d in self.starts_deg]
        self.params, cap, _ = _setup(params)
        self.goal = np.full(self.starts_deg.size, cap, np.int64)

    def describe(self):
        return dict(plant="pendulum", angles=self.angles, starts_deg=self.starts_deg.tolist(),
                    run_s=RUN_S, theta_limit_deg=THETA_LIMIT_DEG, x_limit_m=X_LIMIT_M,
                    params=self.params.to_dict())

    def evaluate(self, tables):
        """RK4 steps upright per start, int64 (P, S), of a population (P, 13, 13)."""
        return fitness_steps(tables, self.starts_deg, self.params)

    def seconds(self, score):
        """Fitness in seconds (mean over the starts) of a summed score (steps)."""
        return np.asarray(score) * self.params.dt / self.starts_deg.size

    def start_seconds(self, per_start):
        """Seconds upright per start."""
        return np.asarray(per_start) * self.params.dt

    def traces(self, table):
        """One :func:`trace` per start for one table."""
        return [trace(table, d, self.params) for d in self.starts_deg]
