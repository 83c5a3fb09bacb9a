"""The clear model of a visit log and of incremental evaluation (docs/incremental.md): the
golden reference of :class:`evohw.hdl.systems.incremental.IncrementalEvaluation`, written for
reading, not speed (the fast engine does the same in compiled loops).

A run's **record** lists each cell (one of the 570 reachable sensor states) the run took a step
from, once, in the order of its first visit: the sensor word, the step it was entered at, the
beam state then and the motor bit the controller gave. An offspring's run equals its parent's
up to the first recorded cell it answers differently (the **divergence**); with none, it is
the parent's run.
"""

from dataclasses import dataclass

from evohw.params.sensors import flat_index
from evohw.sim.beam.model import BeamState, next_state, sensor_fields, sensor_word

__all__ = ["Visit", "Run", "Evaluation", "record_run", "evaluate_offspring"]


@dataclass(frozen=True)
class Visit:
    """One first visit: the cell's sensor word, the step (ms) at which the run entered it, the
    beam state then and the controller's motor bit there."""
    word: int
    step: int
    x: int
    v: int
    b: int
    motor: int

    @property
    def state(self):
        return BeamState(self.x, self.v, self.b)


@dataclass(frozen=True)
class Run:
    """A run's result: its record, its fitness (steps taken) and the state it ended in."""
    visits: tuple
    fitness: int
    final: BeamState


@dataclass(frozen=True)
class Evaluation:
    """How an offspring was evaluated against its parent's record.

    kind : "identical" (the same controller), "neutral" (every recorded cell answered as the
        parent did: the parent's run), or "resumed" (simulated from the divergence)
    divergence : index in the parent's record of the first cell answered differently, or None
    run : the offspring's run (its record: the parent's entries before the divergence, then
        its own)
    simulated : steps simulated (0 unless resumed)
    """
    kind: str
    divergence: int | None
    run: Run
    simulated: int


def _cell(state, params):
    ball, speed, beam = sensor_fields(state, params)
    return flat_index(ball, beam, speed)


def record_run(table, params, *, start=None, step=0, visits=()):
    """Run the beam with the controller ``table`` (570 motor bits by flat cell) from ``start``
    after ``step`` steps (default: the start state, from reset) to the end of the evaluation,
    recording first visits after ``visits`` (a record prefix: cells already visited)."""
    state = BeamState(params.start_x, params.start_v, params.start_b) if start is None \
        else start
    record = list(visits)
    seen = {_cell(v.state, params) for v in record}
    fitness = step
    while params.stop_left <= state.x <= params.stop_right and fitness < params.max_fitness:
        cell = _cell(state, params)
        motor = int(table[cell])
        if cell not in seen:
            seen.add(cell)
            record.append(Visit(sensor_word(state, params), fitness, state.x, state.v,
                                state.b, motor))
        state = next_state(state, motor, params)
        fitness += 1
    return Run(tuple(record), fitness, state)


def evaluate_offspring(parent, parent_table, table, params):
    """The offspring ``table``'s run, found from the parent's run (``parent``, a :class:`Run`
    of ``parent_table``) as the incremental evaluation finds it."""
    if list(table) == list(parent_table):
        return Evaluation("identical", None, parent, 0)
    for n, visit in enumerate(parent.visits):
        if int(table[_cell(visit.state, params)]) != visit.motor:
            run = record_run(table, params, start=visit.state, step=visit.step,
                             visits=parent.visits[:n])
            return Evaluation("resumed", n, run, run.fitness - visit.step)
    return Evaluation("neutral", None, parent, 0)
