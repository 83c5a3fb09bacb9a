"""The plants as optimisation tasks for any optimiser (docs/task.md): ``evaluate(batch)``
through the same exact fitness the engines use, the goal, and a count of evaluations.

Three tasks, by name (:func:`make_task`, ``evohw.task(name, ...)``):

* ``"ch9"``: the ch.9 hardware-simulation task (docs/systems.md): one run of the beam from its
  reset state, fitness = ms balanced, capped at the target (300,000 ms). The controller is the
  RAM table (570 bits), the reducing layer (383 bits) or the fixed layer (704 bits), as the
  hardware GA evolves them; or ``"function"`` (each individual *is* a function from the 32-bit
  sensor word to the motor bit); or any callable ``decode(individual, words)`` returning the
  motor bits of the 570 reachable sensor words (a researcher's own representation). Every
  controller becomes its 570-cell equivalent table (docs/beam.md, Sensors) and the table is
  scored by :func:`evohw.sim.beam.fast.table_fitnesses`, the fitness the fast engine's shortcuts
  are tested equal to; so a fitness here is the fitness the engines log.
* ``"ch7-beam"``: the ch.7 lookup-table beam task (:class:`evohw.sim.lut.beam.BeamTask`): a
  level table (19, 10, 3) of 0 ... 10, fitness = ms balanced summed over the starts.
* ``"pendulum"``: the ch.7 mobile inverted pendulum (:class:`evohw.sim.lut.pendulum.PendulumTask`):
  a level table (13, 13), fitness = RK4 steps (5 ms) upright summed over the starts.

A batch is always a batch (its first axis counts the individuals); ``evaluate`` returns int64
(P,) and adds P to :attr:`Task.evaluations` (a table met before costs a look-up, but counts).
"""

import numpy as np

from evohw.params.beam import BeamParams
from evohw.params.controllers import get_controller, is_vfpga
from evohw.params.sensors import TABLE_SHAPE, TABLE_SIZE, reachable_words
from evohw.params.systems import SpecOptionError, system_spec
from evohw.sim.beam.fast import table_fitnesses
from evohw.sim.lut.beam import BeamTask
from evohw.sim.lut.pendulum import PendulumTask
from evohw.sim.lut.tables import LEVELS, PENDULUM_SHAPE
from evohw.sim.vfpga.fast import equivalent_tables

__all__ = ["TASKS", "make_task", "Task", "Ch9Task", "LevelTableTask", "motor_bits",
           "TaskOptionError"]

#: The task names :func:`make_task` knows.
TASKS = ("ch9", "ch7-beam", "pendulum")
#: The 570 one-hot sensor words, in flat table order (a table's cell i answers WORDS[i]).
WORDS = reachable_words()


class TaskOptionError(ValueError):
    """An option a task does not take, or a bad value, named."""


class Task:
    """What every task has: ``name``, ``plant``, ``goal`` (the score that solves it),
    ``evaluations`` (individuals evaluated so far), :meth:`evaluate`, :meth:`solved`."""

    name = plant = None
    goal = None

    def __init__(self):
        self.evaluations = 0

    def reset_count(self):
        """Set :attr:`evaluations` back to 0."""
        self.evaluations = 0

    def solved(self, fitness):
        """Whether each fitness reaches the goal (bool array)."""
        return np.asarray(fitness) >= self.goal

    def evaluate(self, batch):
        raise NotImplementedError

    def __repr__(self):
        return f"<evohw task {self.describe()}>"


def motor_bits(values, where):
    """``values`` as uint8 motor bits; a value that is not 0 or 1 (False/True) is refused with
    the value and ``where`` (a function of its index naming what produced it)."""
    arr = np.asarray(values)
    if arr.shape != (TABLE_SIZE,):
        raise ValueError(f"{where(None)}: expected {TABLE_SIZE} motor bits (one per reachable "
                         f"sensor word), got shape {arr.shape}")
    if arr.dtype == bool:
        return arr.astype(np.uint8)
    bad = np.flatnonzero(~np.isin(arr, (0, 1)))
    if len(bad):
        i = int(bad[0])
        value = arr[i].item() if isinstance(arr[i], np.generic) else arr[i]
        raise ValueError(f"{where(i)} returned {value!r}; a motor bit is 0 or 1")
    return arr.astype(np.uint8)


class Ch9Task(Task):
    """The ch.9 task of one controller (see the module's doc).

    Members
    -------
    spec : :class:`evohw.params.systems.SystemSpec`
    params : :class:`evohw.params.beam.BeamParams` (the calibration's constants, the target)
    controller : "ram-table", "reducing", "fixed", "function" or "custom"
    length : int or None
        Chromosome bits (None for functions and custom decoders).
    goal : int
        The target in ms.
    words : uint32 (570,)
        The reachable sensor words, in flat table order.
    """

    name, plant = "ch9", "beam"
    words = WORDS

    def __init__(self, controller="ram-table", *, calibration=None, target_ms=None, step=None,
                 cache=True):
        super().__init__()
        self._decode = None
        if callable(controller):
            self._decode, self.controller, self.length = controller, "custom", None
            arch = "ram-table"
        elif controller == "function":
            self.controller, self.length, arch = "function", None, "ram-table"
        else:
            try:
                arch = get_controller(controller).name
            except ValueError:
                raise TaskOptionError(f"controller: expected 'ram-table', 'reducing', 'fixed', "
                                      f"'function' or a callable, got {controller!r}") from None
            self.controller, self.length = arch, get_controller(arch).length
        try:
            self.spec = system_spec("ch9", controller=arch, calibration=calibration,
                                    target_ms=target_ms, step=step)
        except SpecOptionError as exc:
            raise TaskOptionError(exc.worded(exc.option)) from None
        self.params = self.spec.beam
        self.goal = self.spec.target_ms
        self._known = {} if cache else None

    def describe(self):
        return dict(task=self.name, plant=self.plant, controller=self.controller,
                    length=self.length, goal_ms=self.goal,
                    calibration=self.params.calibration)

    # -- individuals -> tables ---------------------------------------------------------------

    def tables(self, batch):
        """The 570-cell equivalent tables, uint8 (P, 570), of a batch of individuals."""
        if self.controller == "function":
            return np.stack([self._call(f, k) for k, f in enumerate(batch)]) \
                if len(batch) else np.zeros((0, TABLE_SIZE), np.uint8)
        if self.controller == "custom":
            out = [motor_bits(self._decode(g, self.words),
                              lambda i, k=k: f"the decoder, for individual {k}"
                              + ("" if i is None else f" and sensor word 0x{WORDS[i]:08x},"))
                   for k, g in enumerate(batch)]
            return np.stack(out) if out else np.zeros((0, TABLE_SIZE), np.uint8)
        arr = np.asarray(batch)
        if arr.ndim == 1 and arr.size == self.length:
            raise ValueError(f"evaluate takes a batch (P, {self.length}); one {self.controller} "
                             f"chromosome is a batch of one: [chromosome]")
        if arr.ndim != 2 or arr.shape[1] != self.length:
            raise ValueError(f"a {self.controller} chromosome has {self.length} bits: expected a "
                             f"batch of shape (P, {self.length}), got {arr.shape}")
        if arr.size and (arr.dtype.kind not in "biu" or ((arr != 0) & (arr != 1)).any()):
            raise ValueError(f"a {self.controller} chromosome holds only 0 and 1 (integers)")
        arr = np.ascontiguousarray(arr, np.uint8)
        if is_vfpga(self.controller):
            return equivalent_tables(self.controller, arr).reshape(-1, TABLE_SIZE)
        return arr

    @staticmethod
    def _call(f, k):
        if not callable(f):
            raise TypeError(f"a 'function' task's individuals are functions of the sensor word; "
                            f"individual {k} is {f!r}")
        return motor_bits([f(int(w)) for w in WORDS],
                          lambda i: f"individual {k}" + ("" if i is None
                                                         else f", for sensor word "
                                                              f"0x{WORDS[i]:08x},"))

    # -- fitness -----------------------------------------------------------------------------

    def evaluate(self, batch):
        """ms balanced from reset, int64 (P,), capped at :attr:`goal`; counts P evaluations."""
        return self.evaluate_tables(self.tables(batch))

    def evaluate_tables(self, tables):
        """The fitness of 570-cell motor tables (uint8 (P, 570) or (P, 19, 10, 3)), int64 (P,);
        counts P evaluations (every individual of every method, turned into a table, is
        scored here)."""
        tables = np.asarray(tables)
        if tables.ndim < 2 or tables.size != len(tables) * TABLE_SIZE:
            raise ValueError(f"tables: expected shape (P, {TABLE_SIZE}) or (P, 19, 10, 3), got "
                             f"{tables.shape}")
        flat = np.ascontiguousarray(tables.reshape(len(tables), TABLE_SIZE), np.uint8)
        if ((flat != 0) & (flat != 1)).any():
            raise ValueError("a motor table holds only 0 and 1")
        self.evaluations += len(flat)
        if self._known is None:
            return table_fitnesses(self.params, flat)
        keys = [k.tobytes() for k in np.packbits(flat, axis=1)]
        out = np.empty(len(flat), np.int64)
        todo = {}
        for i, key in enumerate(keys):
            f = self._known.get(key)
            if f is None:
                todo.setdefault(key, []).append(i)
            else:
                out[i] = f
        if todo:
            first = [rows[0] for rows in todo.values()]
            fitness = table_fitnesses(self.params, flat[first])
            for (key, rows), f in zip(todo.items(), fitness.tolist()):
                self._known[key] = f
                out[rows] = f
        return out


class LevelTableTask(Task):
    """A ch.7 lookup-table task (beam or pendulum): individuals are level tables (0 ... 10) of
    ``shape``; fitness = the per-start scores summed (:meth:`evaluate_per_start` has them)."""

    def __init__(self, inner, name, plant, unit):
        super().__init__()
        self.inner, self.name, self.plant, self.unit = inner, name, plant, unit
        self.shape = tuple(inner.shape)
        self.length = int(np.prod(self.shape))
        self.levels = LEVELS
        self.goal = int(np.sum(inner.goal))
        self.starts = list(inner.start_labels)

    def describe(self):
        return dict(task=self.name, plant=self.plant, shape=list(self.shape), unit=self.unit,
                    goal=self.goal, starts=self.starts)

    def _levels(self, batch):
        arr = np.asarray(batch)
        if arr.ndim >= 1 and arr.shape[1:] == (self.length,):
            arr = arr.reshape((len(arr),) + self.shape)
        if arr.ndim != len(self.shape) + 1 or arr.shape[1:] != self.shape:
            raise ValueError(f"a {self.name} individual is a level table of shape {self.shape} "
                             f"(or {self.length} levels): expected a batch (P, "
                             f"{', '.join(map(str, self.shape))}), got {arr.shape}")
        if arr.size and (arr.dtype.kind not in "biu" or arr.min() < 0 or arr.max() >= LEVELS):
            raise ValueError(f"levels are integers 0 ... {LEVELS - 1}")
        return arr.astype(np.uint8)

    def evaluate_per_start(self, batch):
        """Scores per start, int64 (P, starts); counts P evaluations."""
        levels = self._levels(batch)
        self.evaluations += len(levels)
        return self.inner.evaluate(levels)

    def evaluate(self, batch):
        """The per-start scores summed, int64 (P,); counts P evaluations."""
        return self.evaluate_per_start(batch).sum(axis=1)

    def seconds(self, score):
        """A summed score in seconds (the thesis' fitness: summed s for the beam, mean s for
        the pendulum)."""
        return self.inner.seconds(score)


def _refuse(name, options, takes):
    unknown = sorted(set(options) - set(takes))
    if unknown:
        raise TaskOptionError(f"the {name} task does not take {unknown[0]!r} (it takes: "
                              f"{', '.join(takes) or 'no options'})")


def make_task(name="ch9", **options):
    """The task ``name`` (:data:`TASKS`) with its options.

    ``"ch9"``: ``controller`` ("ram-table" (default), "reducing", "fixed", "function" or a
    callable ``decode(individual, words) -> 570 motor bits``), ``calibration`` ("evolution"
    (default) or "trace"), ``target_ms``, ``step``, ``cache`` (look up tables met before,
    default true). ``"ch7-beam"``: ``speeds`` (2, 3, 5, 11; default 2), ``pulse_ms`` (8 or 4;
    default 4), ``start`` ("lut", the 7 starts (default), or "hardware"), ``calibration``.
    ``"pendulum"``: ``angles`` (18 (default) or 12). An option a task does not take is refused
    by name."""
    if name == "ch9":
        _refuse(name, options, ("controller", "calibration", "target_ms", "step", "cache"))
        return Ch9Task(**options)
    if name == "ch7-beam":
        _refuse(name, options, ("speeds", "pulse_ms", "start", "calibration"))
        cal = options.pop("calibration", None)
        params = BeamParams() if cal is None else _calibrated(cal)
        try:
            inner = BeamTask(params=params, **{"speeds": 2, "pulse_ms": 4, **options})
        except ValueError as exc:
            raise TaskOptionError(f"ch7-beam: {exc}") from None
        return LevelTableTask(inner, name, "beam", "ms")
    if name == "pendulum":
        _refuse(name, options, ("angles",))
        try:
            inner = PendulumTask(**options)
        except ValueError as exc:
            raise TaskOptionError(f"pendulum: {exc}") from None
        task = LevelTableTask(inner, name, "pendulum", "RK4 steps (5 ms)")
        assert task.shape == PENDULUM_SHAPE
        return task
    raise TaskOptionError(f"unknown task {name!r}; expected one of {', '.join(TASKS)}")


def _calibrated(name):
    try:
        return BeamParams().calibrated(name)
    except ValueError as exc:
        raise TaskOptionError(f"calibration: {exc}") from None


assert TABLE_SHAPE == (19, 10, 3)
