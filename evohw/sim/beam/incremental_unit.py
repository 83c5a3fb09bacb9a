"""The incremental evaluation unit as the bit-exact model of a system uses it: the parent's
visit log kept as arrays, the walk done with numpy and the run from the divergence in one
compiled loop. It is tested equal to the clear model (:mod:`evohw.sim.beam.visit_log`), which
is the golden reference of the gateware unit (:mod:`evohw.hdl.systems.incremental`).

A run is evaluated from reset (:meth:`IncrementalUnitModel.run_from_reset`: generation 0, the
plain evaluation) or against the parent's record (:meth:`IncrementalUnitModel.resume`), and
:meth:`IncrementalUnitModel.accept` makes the run just evaluated the parent's, as the unit's
``start_reset``, ``start_resume`` and ``accept`` lines do.
"""

from dataclasses import dataclass

import numpy as np
from numba import njit

from evohw.params.beam import BeamParams
from evohw.params.sensors import TABLE_SIZE
from evohw.sim.beam.fast import bin_index, cell_index, next_state, params_tuple

__all__ = ["IncrementalUnitModel", "Outcome", "UnitRecord"]


@njit(cache=True)
def _record(table, x, v, b, fitness, seen, cells, steps, states, motors, count,
            step, limit, stop_left, stop_right, max_fitness, ball_edges, speed_edges,
            beam_edges):
    """Run the beam with ``table`` from state (x, v, b) after ``fitness`` steps to the end of
    the evaluation, appending each cell's first visit (``seen`` marks the cells visited) to
    the record arrays after ``count`` entries; returns (fitness, x, v, b, count)."""
    while stop_left <= x <= stop_right and fitness < max_fitness:
        cell = cell_index(bin_index(x, ball_edges), bin_index(b, beam_edges),
                          bin_index(v, speed_edges))
        motor = table[cell]
        if not seen[cell]:
            seen[cell] = 1
            cells[count] = cell
            steps[count] = fitness
            states[count, 0], states[count, 1], states[count, 2] = x, v, b
            motors[count] = motor
            count += 1
        x, v, b = next_state(x, v, b, motor, step, limit)
        fitness += 1
    return fitness, x, v, b, count


@dataclass(frozen=True)
class UnitRecord:
    """One run's record (its first visits, in order: flat cell, step, state (x, v, b) and
    motor bit) with its fitness and final state."""
    cells: np.ndarray
    steps: np.ndarray
    states: np.ndarray
    motors: np.ndarray
    fitness: int
    final: tuple

    def __len__(self):
        return len(self.cells)


@dataclass(frozen=True)
class Outcome:
    """What one evaluation gave: its fitness, the step its simulation began at (0 from reset,
    the divergence's step when resumed, the parent's fitness when nothing was simulated) and
    its kind ("reset", "identical", "neutral" or "resumed")."""
    fitness: int
    start_step: int
    kind: str

    @property
    def simulated(self):
        """Steps simulated."""
        return self.fitness - self.start_step


class IncrementalUnitModel:
    """The unit's record of the parent's run and of the run just evaluated.

    Parameters
    ----------
    params : BeamParams
    """

    def __init__(self, params=None):
        self.params = BeamParams.ensure(params)
        self._args = params_tuple(self.params)
        self.parent = None               # the parent's UnitRecord (None: no parent yet)
        self.current = None              # the run last evaluated

    def _run(self, table, start, prefix_count=0, base=None):
        """A record of ``table``'s run from ``start`` (state, step), the first
        ``prefix_count`` entries of ``base`` before it."""
        cells = np.empty(TABLE_SIZE, np.int64)
        steps = np.empty(TABLE_SIZE, np.int64)
        states = np.empty((TABLE_SIZE, 3), np.int64)
        motors = np.empty(TABLE_SIZE, np.uint8)
        seen = np.zeros(TABLE_SIZE, np.uint8)
        if prefix_count:
            cells[:prefix_count] = base.cells[:prefix_count]
            steps[:prefix_count] = base.steps[:prefix_count]
            states[:prefix_count] = base.states[:prefix_count]
            motors[:prefix_count] = base.motors[:prefix_count]
            seen[base.cells[:prefix_count]] = 1
        (x, v, b), fitness = start
        flat = np.ascontiguousarray(table, dtype=np.uint8).reshape(-1)
        if flat.size != TABLE_SIZE:
            raise ValueError(f"a controller table has {TABLE_SIZE} cells, got {flat.size}")
        fitness, x, v, b, n = _record(flat, x, v, b, fitness, seen, cells, steps, states,
                                      motors, prefix_count, *self._args[3:])
        return UnitRecord(cells[:n], steps[:n], states[:n], motors[:n], int(fitness),
                          (int(x), int(v), int(b)))

    def run_from_reset(self, table):
        """Evaluate ``table`` (570 motor bits by flat cell) from reset, recording its run."""
        p = self.params
        self.current = self._run(table, ((p.start_x, p.start_v, p.start_b), 0))
        return Outcome(self.current.fitness, 0, "reset")

    def resume(self, table, identical):
        """Evaluate ``table`` against the parent's record; ``identical``: the offspring's
        chromosome is the parent's (nothing is walked). With no parent yet it runs from
        reset."""
        parent = self.parent
        if parent is None:
            return self.run_from_reset(table)
        if identical:
            self.current = parent
            return Outcome(parent.fitness, parent.fitness, "identical")
        flat = np.asarray(table, np.uint8).reshape(-1)
        differs = np.flatnonzero(flat[parent.cells] != parent.motors)
        if differs.size == 0:
            self.current = parent
            return Outcome(parent.fitness, parent.fitness, "neutral")
        n = int(differs[0])
        start = (tuple(int(s) for s in parent.states[n]), int(parent.steps[n]))
        self.current = self._run(flat, start, n, parent)
        return Outcome(self.current.fitness, start[1], "resumed")

    def accept(self):
        """The run just evaluated becomes the parent's."""
        if self.current is None:
            raise RuntimeError("accept before any evaluation")
        self.parent = self.current
