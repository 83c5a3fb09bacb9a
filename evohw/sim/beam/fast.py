"""numba model of many independent ball-beam simulators, tested equal to
:mod:`evohw.sim.beam.model`.

The kernels here (:func:`next_state`, :func:`bin_index`, :func:`sensor_word`) are the building
blocks of every compiled loop in the project (calibration search, fast evolution engine). They
compute in int64, where no product can wrap; the 32-bit state registers never wrap either in the
reachable range (see :func:`evohw.params.beam.reachable_bounds`), so int64 without wrapping is
bit-exact with the 32-bit hardware.
"""

import numpy as np
from numba import njit

from evohw.params.beam import EQ, BeamParams
from evohw.params.sensors import TABLE_SIZE, flat_index, one_hot_word

__all__ = ["next_state", "next_state_moved", "bin_index", "track_bin", "cell_index", "sensor_word",
           "BeamBatch", "table_fitness", "table_fitnesses", "edge_arrays", "params_tuple",
           "step_and_bins", "bins_of"]

#: :func:`evohw.params.sensors.flat_index` compiled: the table cell [ball, beam, speed] of a state.
cell_index = njit(cache=True, inline="always")(flat_index)
_one_hot_word = njit(cache=True, inline="always")(one_hot_word)

# Equation constants as module globals: numba freezes them into the compiled code.
_C_XV, _S_XV, _C_XX, _C_XB, _S_XA = EQ.c_xv, EQ.s_xv, EQ.c_xx, EQ.c_xb, EQ.s_xa
_C_VX, _C_VB, _S_VA = EQ.c_vx, EQ.c_vb, EQ.s_va


@njit(cache=True, inline="always")
def next_state_moved(x, v, b, move, limit):
    """One 1-ms step with the beam moved by ``move`` (signed, any speed), saturating at
    +-limit. The ball equations are those of :func:`evohw.sim.beam.model.next_state`."""
    nx = x + ((_C_XV * v) >> _S_XV) + ((_C_XX * x + _C_XB * b) >> _S_XA)
    nv = v + ((_C_VX * x + _C_VB * b) >> _S_VA)
    nb = min(max(b + move, -limit), limit)
    return nx, nv, nb


@njit(cache=True, inline="always")
def next_state(x, v, b, motor, step, limit):
    """One 1-ms step from a 1-bit motor direction (the hardware's), bit-exact with
    :func:`evohw.sim.beam.model.next_state`."""
    return next_state_moved(x, v, b, step if motor else -step, limit)


@njit(cache=True, inline="always")
def bin_index(value, edges):
    """How many edges the value is greater than or equal to."""
    n = 0
    for e in edges:
        if value >= e:
            n += 1
    return n


@njit(cache=True, inline="always")
def track_bin(value, index, edges):
    """The bin of ``value`` given its bin ``index`` before the last step: values move little
    per step, so only the neighbouring edges are compared (exact for any jump)."""
    while index < edges.shape[0] and value >= edges[index]:
        index += 1
    while index > 0 and value < edges[index - 1]:
        index -= 1
    return index


@njit(cache=True, inline="always")
def sensor_word(x, v, b, ball_edges, speed_edges, beam_edges):
    """The 32-bit one-hot sensor word (docs/beam.md, Sensors)."""
    return _one_hot_word(bin_index(x, ball_edges), bin_index(b, beam_edges),
                         bin_index(v, speed_edges))


@njit(cache=True)
def bins_of(x, v, b, ball_edges, speed_edges, beam_edges):
    """The (ball, speed, beam) bins of a state."""
    return bin_index(x, ball_edges), bin_index(v, speed_edges), bin_index(b, beam_edges)


@njit(cache=True)
def step_and_bins(x, v, b, motor, step, limit, ball_edges, speed_edges, beam_edges):
    """One 1-ms step (:func:`next_state`) and the new state's bins, in one compiled call (the
    Gymnasium environment steps the plant with it): ``(x, v, b, ball, speed, beam)``."""
    x, v, b = next_state(x, v, b, motor, step, limit)
    return (x, v, b, bin_index(x, ball_edges), bin_index(v, speed_edges),
            bin_index(b, beam_edges))


@njit(cache=True)
def _run(x, v, b, fitness, motors, step, limit, stop_left, stop_right, max_fitness,
         ball_edges, speed_edges, beam_edges, trace_x, trace_v, trace_b, trace_word):
    n_beams, n_steps = motors.shape
    for i in range(n_beams):
        xi, vi, bi, fi = x[i], v[i], b[i], fitness[i]
        for t in range(n_steps):
            if stop_left <= xi <= stop_right and fi < max_fitness:
                xi, vi, bi = next_state(xi, vi, bi, motors[i, t], step, limit)
                fi += 1
            trace_x[i, t] = xi
            trace_v[i, t] = vi
            trace_b[i, t] = bi
            trace_word[i, t] = sensor_word(xi, vi, bi, ball_edges, speed_edges, beam_edges)
        x[i], v[i], b[i], fitness[i] = xi, vi, bi, fi


class BeamBatch:
    """N independent beam simulators with the semantics of :class:`evohw.sim.beam.model.BeamModel`.

    Members
    -------
    x, v, b, fitness : np.ndarray of int64, shape (n,)
    """

    def __init__(self, n, params=None):
        self.params = BeamParams() if params is None else params
        self.n = n
        p = self.params
        self._edges = edge_arrays(p)
        self.reset()

    def reset(self, start_x=None):
        """Every beam to the reset state; ``start_x`` (scalar or array) overrides the start x."""
        p = self.params
        self.x = np.full(self.n, p.start_x, np.int64)
        if start_x is not None:
            self.x[:] = start_x
        self.v = np.full(self.n, p.start_v, np.int64)
        self.b = np.full(self.n, p.start_b, np.int64)
        self.fitness = np.zeros(self.n, np.int64)

    @property
    def done(self):
        p = self.params
        return (self.x < p.stop_left) | (self.x > p.stop_right) | (self.fitness >= p.max_fitness)

    def run(self, motors):
        """Step every beam through its row of ``motors`` (shape (n, T), 0/1).

        Returns a dict of traces ``x, v, b, word`` of shape (n, T): the state after each step
        (frozen once a beam is done, as the hardware does).
        """
        motors = np.ascontiguousarray(motors, dtype=np.uint8)
        if motors.ndim != 2 or motors.shape[0] != self.n:
            raise ValueError(f"motors must have shape ({self.n}, T), got {motors.shape}")
        p = self.params
        traces = {k: np.empty(motors.shape, np.int64) for k in ("x", "v", "b", "word")}
        _run(self.x, self.v, self.b, self.fitness, motors, p.step, p.limit, p.stop_left,
             p.stop_right, p.max_fitness, *self._edges,
             traces["x"], traces["v"], traces["b"], traces["word"])
        return traces


def edge_arrays(params):
    """The ball, speed and beam edges of a BeamParams as int64 arrays (the compiled loops'
    arguments)."""
    return tuple(np.array(e, np.int64)
                 for e in (params.ball_edges, params.speed_edges, params.beam_edges))


def params_tuple(params):
    """The arguments the compiled loops take for one BeamParams (scalars, then edge arrays)."""
    p = params
    return (p.start_x, p.start_v, p.start_b, p.step, p.limit, p.stop_left, p.stop_right,
            p.max_fitness, *edge_arrays(p))


@njit(cache=True)
def _table_fitness(table, x, v, b, step, limit, stop_left, stop_right, max_fitness,
                   ball_edges, speed_edges, beam_edges):
    fitness = 0
    while stop_left <= x <= stop_right and fitness < max_fitness:
        cell = cell_index(bin_index(x, ball_edges), bin_index(b, beam_edges),
                          bin_index(v, speed_edges))
        x, v, b = next_state(x, v, b, table[cell], step, limit)
        fitness += 1
    return fitness


def table_fitness(params, table):
    """Fitness (ms) of one evaluation from reset of a controller given as its equivalent table
    (uint8 0/1, shape (19, 10, 3) or flat 570): bit-exact with stepping
    :class:`evohw.sim.beam.model.BeamModel` with the table's motor bit for each state."""
    flat = np.ascontiguousarray(table, dtype=np.uint8).reshape(-1)
    if flat.size != TABLE_SIZE:
        raise ValueError(f"a controller table has {TABLE_SIZE} cells, got {flat.size}")
    return int(_table_fitness(flat, *params_tuple(params)))


@njit(cache=True)
def _table_fitnesses(tables, out, x, v, b, step, limit, stop_left, stop_right, max_fitness,
                     ball_edges, speed_edges, beam_edges):
    for i in range(tables.shape[0]):
        out[i] = _table_fitness(tables[i], x, v, b, step, limit, stop_left, stop_right,
                                max_fitness, ball_edges, speed_edges, beam_edges)


def table_fitnesses(params, tables):
    """:func:`table_fitness` of many tables (uint8 0/1, shape (n, 570) or (n, 19, 10, 3)) in one
    compiled call: int64 (n,)."""
    flat = np.ascontiguousarray(tables, dtype=np.uint8)
    flat = flat.reshape(len(flat), -1) if flat.ndim else flat
    if flat.ndim != 2 or flat.shape[1] != TABLE_SIZE:
        raise ValueError(f"controller tables have shape (n, {TABLE_SIZE}), got "
                         f"{np.shape(tables)}")
    out = np.empty(len(flat), np.int64)
    _table_fitnesses(flat, out, *params_tuple(params))
    return out


@njit(cache=True)
def _table_trace(table, x, v, b, step, limit, stop_left, stop_right, max_fitness,
                 ball_edges, speed_edges, beam_edges, out):
    n = 0
    fitness = 0
    while True:
        ball, speed, beam = bin_index(x, ball_edges), bin_index(v, speed_edges), \
            bin_index(b, beam_edges)
        motor = table[cell_index(ball, beam, speed)]
        done = not (stop_left <= x <= stop_right) or fitness >= max_fitness
        out[n, 0], out[n, 1], out[n, 2], out[n, 3] = fitness, x, v, b
        out[n, 4], out[n, 5], out[n, 6], out[n, 7], out[n, 8] = ball, speed, beam, motor, done
        n += 1
        if done:
            return n
        x, v, b = next_state(x, v, b, motor, step, limit)
        fitness += 1


#: The columns of :func:`table_trace`, in the order of a replay row.
TRACE_COLUMNS = ("ms", "x", "v", "b", "ball", "speed", "beam", "motor", "done")


def table_trace(params, table):
    """The whole run from reset of a controller given as its equivalent table, state by state
    up to and including the first done state: columns ``ms, x, v, b, ball, speed, beam,
    motor, done`` (int64 arrays), bit-exact with stepping :class:`evohw.sim.beam.model.BeamModel`
    (the rows the control program's replay reads from the hardware)."""
    flat = np.ascontiguousarray(table, dtype=np.uint8).reshape(-1)
    if flat.size != TABLE_SIZE:
        raise ValueError(f"a controller table has {TABLE_SIZE} cells, got {flat.size}")
    out = np.empty((params.max_fitness + 1, len(TRACE_COLUMNS)), np.int64)
    n = _table_trace(flat, *params_tuple(params), out)
    return {name: out[:n, k].copy() for k, name in enumerate(TRACE_COLUMNS)}
