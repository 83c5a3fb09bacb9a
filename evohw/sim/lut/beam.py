"""Beam lookup-table controllers: the thesis' ch. 7 fitness, the ch. 9 fitness, traces.

Plant: the integer ball-beam model (docs/beam.md; :func:`evohw.sim.beam.fast.next_state_moved`) with
:class:`evohw.params.beam.BeamParams` edges, end-stops and beam limit. One step = 1 ms; the move
used for a step is the table's answer to the state *before* the step (as in the hardware); a
step is taken while the ball is within the end-stops and the cap is not reached, and every
step taken counts one ms of fitness (so the step that carries the ball past an end-stop counts).

A controller here is a **move table**: int64 array (..., 19, 10, 3) of beam moves per ms,
indexed ``[ball, beam, speed]`` (:mod:`evohw.params.sensors`).
:func:`evohw.sim.lut.tables.level_moves` makes one from an evolved level table,
:func:`evohw.sim.lut.tables.bit_moves` from any 1-bit motor table (such as a virtual FPGA's
equivalent table).

Two fitness definitions:

* :func:`lut_fitness_ms` - thesis ch. 7 (docs/lookup-tables.md): beam horizontal (b = 0), ball at
  rest, 7 start positions spread evenly over +-12 degrees of ball angle from the top; each run ends
  at an end-stop or after 60 s; fitness = total ms, at most 420,000. Degrees map to x through the
  plant's own scale (:data:`evohw.sim.beam.continuous.K_X` sensor spacings per radian of ball
  angle): ``x = round(radians(deg) * K_X * 10_000)``, so +-4, +-8, +-12 degrees are +-42,424,
  +-84,848, +-127,273 (0 degrees, x = 0, is the unstable top; the end-stops +-195,000 are +-18.4
  degrees).
* :func:`hardware_fitness_ms` - thesis ch. 9 (docs/beam.md): the :class:`BeamParams` reset state
  (ball at rest near the left end, beam at +limit), cap ``params.max_fitness`` (300,000 ms).
"""

import math

import numpy as np
from numba import njit

from evohw.params.beam import BeamParams, step_for_pulse
from evohw.params.sensors import TABLE_SHAPE, TABLE_SIZE
from evohw.sim.beam.continuous import K_X, SCALE
from evohw.sim.beam.fast import bin_index, cell_index, edge_arrays, next_state_moved, track_bin
from evohw.sim.lut.tables import PULSE_MS, bit_moves, level_moves

__all__ = ["RUN_MS", "START_DEGREES", "start_positions", "lut_fitness_ms", "hardware_fitness_ms",
           "evaluate_tables", "evaluate_bit_tables", "trace", "fitness_bound_ms",
           "max_recoverable_x", "BeamTask", "compare_tables"]

#: Length of one ch. 7 run (ms).
RUN_MS = 60_000
#: Ball angles (degrees from the top) of the 7 ch. 7 starts.
START_DEGREES = (-12.0, -8.0, -4.0, 0.0, 4.0, 8.0, 12.0)


def start_positions(degrees=START_DEGREES):
    """int64 start x of each ball angle (degrees from the top): ``round(rad * K_X * 10^4)``."""
    return np.array([round(math.radians(d) * K_X * SCALE) for d in degrees], np.int64)


@njit(cache=True)
def _run(table, x, v, b, cap, limit, stop_left, stop_right, ball_edges, speed_edges,
         beam_edges, xs, vs, bs, cells):
    """One run of a flat move table; returns the ms balanced. When ``cells`` is non-empty, the
    state after every step goes to ``xs, vs, bs`` (index 0 = start) and each step's flat cell
    index (``(ball * 10 + beam) * 3 + speed``, :mod:`evohw.params.sensors`) to ``cells``."""
    record = cells.size > 0
    ball, speed = bin_index(x, ball_edges), bin_index(v, speed_edges)
    beam = bin_index(b, beam_edges)
    if record:
        xs[0], vs[0], bs[0] = x, v, b
    t = 0
    while t < cap and stop_left <= x <= stop_right:
        k = cell_index(ball, beam, speed)
        x, v, b = next_state_moved(x, v, b, table[k], limit)
        ball = track_bin(x, ball, ball_edges)
        speed = track_bin(v, speed, speed_edges)
        beam = track_bin(b, beam, beam_edges)
        if record:
            cells[t] = k
            xs[t + 1], vs[t + 1], bs[t + 1] = x, v, b
        t += 1
    return t


@njit(cache=True)
def _run_moves(moves, x0, v0, b0, cap, limit, stop_left, stop_right, ball_edges, speed_edges,
               beam_edges, out):
    """out[i, s] = ms balanced by move table i (flat, (P, 570)) from start s."""
    none = np.empty(0, np.int64)
    for i in range(moves.shape[0]):
        for s in range(x0.size):
            out[i, s] = _run(moves[i], x0[s], v0[s], b0[s], cap, limit, stop_left, stop_right,
                             ball_edges, speed_edges, beam_edges, none, none, none, none)


def _flat_moves(moves):
    moves = np.asarray(moves)
    if moves.shape[-3:] != TABLE_SHAPE:
        raise ValueError(f"move tables must have shape (..., 19, 10, 3), got {moves.shape}")
    return np.ascontiguousarray(moves.reshape(-1, TABLE_SIZE), np.int64), moves.shape[:-3]


def _run_batch(moves, x0, v0, b0, cap, params):
    flat, batch = _flat_moves(moves)
    x0, v0, b0 = (np.ascontiguousarray(np.broadcast_to(a, np.shape(x0)), np.int64)
                  for a in (x0, v0, b0))
    out = np.empty((flat.shape[0], x0.size), np.int64)
    _run_moves(flat, x0, v0, b0, cap, params.limit, params.stop_left, params.stop_right,
               *edge_arrays(params), out)
    return out.reshape(batch + (x0.size,))


def lut_fitness_ms(moves, params=None, *, starts=None, run_ms=RUN_MS):
    """Ch. 7 fitness of move tables: ms balanced per start, int64 array (..., 7).

    ``moves``: (..., 19, 10, 3) beam moves per ms. ``starts``: start x values (default
    :func:`start_positions`); ball at rest, beam horizontal. Sum over the last axis for the
    fitness (max 420,000 ms).
    """
    params = BeamParams() if params is None else params
    x0 = start_positions() if starts is None else np.asarray(starts, np.int64)
    return _run_batch(moves, x0, 0, 0, run_ms, params)


def hardware_fitness_ms(moves, params=None):
    """Ch. 9 fitness of move tables: ms balanced from the ``params`` reset state, capped at
    ``params.max_fitness``; int64 array of the batch shape. For a 1-bit table use
    ``bit_moves(bits, params.step)`` (what :func:`evaluate_bit_tables` does); for one such table
    this equals :func:`evohw.sim.beam.fast.table_fitness`."""
    params = BeamParams() if params is None else params
    out = _run_batch(moves, np.array([params.start_x]), params.start_v, params.start_b,
                     params.max_fitness, params)
    return out[..., 0]


def evaluate_tables(levels, speeds, step, params=None):
    """Ch. 7 fitness in seconds (float, batch shape) of level tables (..., 19, 10, 3) quantised
    to ``speeds`` motor speeds with full speed ``step`` per ms."""
    moves = level_moves(speeds, step)[np.asarray(levels)]
    return lut_fitness_ms(moves, params).sum(axis=-1) / 1000.0


def evaluate_bit_tables(bits, params=None, *, step=None):
    """Both fitness definitions of 1-bit motor tables (..., 19, 10, 3), e.g. virtual FPGAs'
    equivalent tables (1 = beam up, the hardware's motor bit).

    The beam moves ``step`` per ms (default ``params.step``). Returns a dict of arrays (batch
    shape): ``lut_ms`` (ch. 7, 7 starts, max 420,000), ``lut_per_start_ms`` (..., 7) and
    ``hardware_ms`` (ch. 9 reset state, max ``params.max_fitness``).
    """
    params = BeamParams() if params is None else params
    step = params.step if step is None else step
    moves = bit_moves(bits, step)
    per_start = lut_fitness_ms(moves, params)
    return dict(lut_ms=per_start.sum(axis=-1), lut_per_start_ms=per_start,
                hardware_ms=hardware_fitness_ms(moves, params))


def trace(moves, x0, *, v0=0, b0=0, cap=RUN_MS, params=None):
    """One run of one move table (19, 10, 3) from (x0, v0, b0).

    Returns a dict: ``t_ms`` (n+1,), ``x``, ``v``, ``b`` (n+1,) - the state after each step,
    starting with the start state - and ``cell`` (n,) (flat cell index used for each step) and
    ``move`` (n,); ``n`` is the fitness in ms.
    """
    params = BeamParams() if params is None else params
    flat, batch = _flat_moves(moves)
    if batch != ():
        raise ValueError(f"trace takes one table of shape (19, 10, 3), got {np.shape(moves)}")
    xs, vs, bs = (np.empty(cap + 1, np.int64) for _ in range(3))
    cells = np.empty(max(cap, 1), np.int64)
    n = _run(flat[0], int(x0), int(v0), int(b0), cap, params.limit, params.stop_left,
             params.stop_right, *edge_arrays(params), xs, vs, bs, cells)
    return dict(t_ms=np.arange(n + 1), x=xs[:n + 1], v=vs[:n + 1], b=bs[:n + 1],
                cell=cells[:n], move=flat[0][cells[:n]])


def _fastest_correction(x0, step, params, cap):
    """Trace of the fastest correction from ``x0`` (at rest, beam horizontal): the beam moved
    away from the ball at full speed from the first ms."""
    away = np.full(TABLE_SHAPE, -step if x0 > 0 else step, np.int64)
    return trace(away, x0, cap=cap, params=params)


def fitness_bound_ms(step, starts=None, params=None, *, run_ms=RUN_MS):
    """Upper bound on any controller's ch. 7 fitness per start (int64 array), full speed
    ``step`` per ms.

    Argument: every term of the integer equations is a floor of a non-decreasing function of
    (x, v, b), so the step map is monotone, and a lower beam history gives a lower ball at
    every later ms. For a ball right of the top the lowest possible beam history is the fastest
    correction (full speed down from the first ms; the left side is the mirror image). If that
    ball still reaches the right end-stop at ms T, every controller's ball is there by ms T:
    that start is worth at most T. Otherwise it is worth at most ``run_ms``.
    """
    params = BeamParams() if params is None else params
    starts = start_positions() if starts is None else np.asarray(starts, np.int64)
    bound = np.full(starts.size, run_ms, np.int64)
    for k, x0 in enumerate(starts):
        if x0 != 0:
            r = _fastest_correction(int(x0), step, params, run_ms)
            lost = r["x"][-1] > params.stop_right if x0 > 0 else r["x"][-1] < params.stop_left
            if lost:
                bound[k] = len(r["move"])
    return bound


def max_recoverable_x(step, params=None):
    """Largest start x (ball at rest, beam horizontal) from which the fastest correction turns
    the ball back before the right end-stop: no controller catches a ball started further out
    (see :func:`fitness_bound_ms`)."""
    params = BeamParams() if params is None else params
    lo, hi = 0, params.stop_right
    while hi - lo > 1:
        mid = (lo + hi) // 2
        r = _fastest_correction(mid, step, params, 5_000)
        lo, hi = (mid, hi) if r["x"][-1] <= params.stop_right else (lo, mid)
    return lo


class BeamTask:
    """A beam experiment as a GA task (protocol of :func:`evohw.host.lab.swga.ga.evolve`).

    Parameters
    ----------
    speeds : 2, 3, 5 or 11
    pulse_ms : 8 or 4
        Full motor speed: one pulse per 8 ms (step 1250 per ms) or per 4 ms (2500).
    params : BeamParams
    starts_deg : sequence of float
        Ball angles of the ch. 7 starts (default :data:`START_DEGREES`, +-12 degrees).
    start : "lut" or "hardware"
        ``"lut"``: the ch. 7 fitness (:func:`lut_fitness_ms`: 7 starts, 60 s each);
        ``"hardware"``: the ch. 9 fitness (:func:`hardware_fitness_ms`: the ``params`` reset
        state, cap ``params.max_fitness``) - with ``speeds=2, pulse_ms=8`` exactly the plant and
        start state the virtual FPGAs evolve on.

    Members
    -------
    shape : (19, 10, 3)
    cut_axes : 2
        Crossover cuts the ball and beam axes; the speed axis goes whole.
    bound : int64 (starts,)
        The most any controller can hold each start (:func:`fitness_bound_ms`; the cap for
        the ch. 9 start, which the linear table of :mod:`evohw.sim.beam.reference` reaches).
    goal : int64 (starts,)
        A table *solves* the task when it holds every start that can be caught for the whole
        run (the run length where ``bound`` is the run length, else 0: a start no controller
        can catch asks for nothing). With every ch. 7 start catchable that is the thesis' 420 s.
    """
    cut_axes = 2
    shape = TABLE_SHAPE

    def __init__(self, speeds=2, pulse_ms=4, params=None, starts_deg=START_DEGREES, *,
                 start="lut"):
        step = step_for_pulse(pulse_ms, PULSE_MS)
        if start not in ("lut", "hardware"):
            raise ValueError(f"start must be 'lut' or 'hardware', got {start!r}")
        self.speeds, self.pulse_ms, self.step = speeds, pulse_ms, step
        self.start = start
        p = self.params = BeamParams() if params is None else params
        self.moves = level_moves(speeds, self.step)
        if start == "lut":
            self.starts_deg = tuple(float(d) for d in starts_deg)
            self.starts, self.start_v, self.start_b = start_positions(self.starts_deg), 0, 0
            self.run_ms = RUN_MS
            self.bound = fitness_bound_ms(self.step, self.starts, p)
            self.start_labels = [f"{d:+g} deg" for d in self.starts_deg]
        else:
            self.starts_deg = ()
            self.starts, self.start_v, self.start_b = np.array([p.start_x]), p.start_v, p.start_b
            self.run_ms = p.max_fitness
            self.bound = np.array([self.run_ms], np.int64)
            self.start_labels = ["ch. 9 reset"]
        self.goal = np.where(self.bound == self.run_ms, self.run_ms, 0)

    @property
    def max_s(self):
        """The thesis' maximum fitness (420 s for the 7 ch. 7 starts, 300 s for ch. 9)."""
        return self.run_ms * len(self.starts) / 1000.0

    @property
    def best_possible_s(self):
        """:attr:`bound` summed, in seconds: no table can be fitter."""
        return float(self.bound.sum()) / 1000.0

    def describe(self):
        return dict(plant="beam", start=self.start, speeds=self.speeds, pulse_ms=self.pulse_ms,
                    step=self.step, starts_deg=list(self.starts_deg),
                    starts_x=self.starts.tolist(), start_v=self.start_v, start_b=self.start_b,
                    run_ms=self.run_ms, bound_ms=self.bound.tolist(),
                    goal_ms=self.goal.tolist(), params=self.params.to_dict())

    def evaluate(self, levels):
        """ms balanced per start, int64 (P, starts), of a population (P, 19, 10, 3) of levels."""
        return _run_batch(self.moves[np.asarray(levels)], self.starts, self.start_v,
                          self.start_b, self.run_ms, self.params)

    @staticmethod
    def seconds(score):
        """Fitness in seconds of a summed score (ms)."""
        return np.asarray(score) / 1000.0

    @staticmethod
    def start_seconds(per_start):
        """Seconds balanced per start."""
        return np.asarray(per_start) / 1000.0

    def traces(self, levels):
        """One :func:`trace` per start for one level table."""
        moves = self.moves[np.asarray(levels)]
        return [trace(moves, x0, v0=self.start_v, b0=self.start_b, cap=self.run_ms,
                      params=self.params) for x0 in self.starts]


def compare_tables(controllers, params=None):
    """Rows comparing controllers on one beam: each on the ch. 7 and the ch. 9 fitness.

    ``controllers`` maps a name to a move table (19, 10, 3) int64 (``level_moves(...)[levels]``
    or ``bit_moves(bits, step)``; the table carries the motor speed). ``params`` (default
    :class:`BeamParams`) fixes edges, end-stops, beam limit, the ch. 9 start state and cap for
    every row. Returns a list of dicts ``name, lut_s, lut_per_start_s, hardware_s``.
    """
    params = BeamParams() if params is None else params
    rows = []
    for name, moves in controllers.items():
        per_start = lut_fitness_ms(moves, params)
        rows.append(dict(name=name, lut_s=per_start.sum() / 1000.0,
                         lut_per_start_s=(per_start / 1000.0).tolist(),
                         hardware_s=float(hardware_fitness_ms(moves, params)) / 1000.0))
    return rows
