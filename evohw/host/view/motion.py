"""The motions a page replays, taken only from what a run recorded, and checked against it.

* A system run's motion is its replay (:func:`evohw.host.records.record.read_replay`), checked row
  by row: the fields are there and are integers, ``ms`` counts 0, 1, 2, ..., the first row is the
  system's reset state, every row's sensor bins are those of its ``x``, ``v``, ``b`` under the run's
  edges, only the last row is ``done``, the length matches the summary's best fitness and,
  when the run's circuit is known, every motor bit is the circuit's answer to the row's bins.
  A replay that fails a check belongs to another run (or was cut short): it is refused with a
  message naming the file, the row and the check.
* A lookup-table run's motions are the traces of its recorded ``best_table.npy`` under its
  recorded task (:meth:`evohw.sim.lut.beam.BeamTask.traces`,
  :meth:`evohw.sim.lut.pendulum.PendulumTask.traces`), one per start; the task rebuilt from
  ``config.json`` must describe itself exactly as recorded, and each trace must last as long
  as the summary says that start was held.

A motion is a :class:`Motion`: named numpy columns, one element per state.
"""

import math
from dataclasses import dataclass

import numpy as np

from evohw.host.records.record import REPLAY, RunFileError, read_replay
from evohw.params.beam import BeamParams
from evohw.params.sensors import TABLE_SHAPE
from evohw.sim.lut.beam import BeamTask
from evohw.sim.lut.pendulum import PendulumTask
from evohw.sim.pendulum import PendulumParams

__all__ = ["Motion", "REPLAY_FIELDS", "replay_motion", "beam_task", "pendulum_task",
           "read_table", "beam_table_motions", "pendulum_table_motions", "bins"]

#: The fields of a replay row (docs/systems.md, Run records).
REPLAY_FIELDS = ("ms", "x", "v", "b", "ball", "speed", "beam", "motor", "done")


@dataclass
class Motion:
    """One motion: ``columns`` maps a name to a numpy array with one element per state.

    Beam (``kind == "beam"``): ``x, v, b, ball, speed, beam, motor, done``; state k is ms
    ``t0 + k``; ``motor`` is the motor bit (``motor_kind == "bit"``) or the beam move per ms
    (``"move"``, lookup tables). Pendulum: ``theta, omega, x, v, u, cell_angle, cell_omega``
    (255: no cell is read at that state); state k is ``k * dt_ms`` ms.
    """

    label: str
    kind: str
    source: str
    columns: dict
    dt_ms: float = 1.0
    t0: int = 0
    motor_kind: str = "bit"

    @property
    def length(self):
        return int(next(iter(self.columns.values())).size)


def bins(values, edges):
    """Sensor bins: the number of edges each value is >= (docs/beam.md, Sensors)."""
    return np.searchsorted(np.asarray(edges), values, side="right").astype(np.uint8)


def _columns(data, where):
    """int64 array (n, 9) of the replay fields (from the replay's columns); RunFileError when a
    field is missing."""
    missing = [f for f in REPLAY_FIELDS if f not in data]
    if missing:
        raise RunFileError(f"{where}: no {', '.join(missing)}: not a beam replay (fields "
                           f"{', '.join(REPLAY_FIELDS)})")
    for f in REPLAY_FIELDS:
        if np.asarray(data[f]).dtype.kind not in "iu" or np.asarray(data[f]).ndim != 1:
            raise RunFileError(f"{where}: {f} is not a column of integers")
    return np.stack([np.asarray(data[f], np.int64) for f in REPLAY_FIELDS], axis=1)


def _first_bad(mask):
    return int(np.flatnonzero(mask)[0])


def replay_motion(record, spec, *, summary=None, table=None):
    """The run's replay as a beam :class:`Motion` checked against ``spec`` (a
    :class:`evohw.params.systems.SystemSpec`), ``summary`` (when the run has finished) and ``table``
    (the circuit's equivalent table, when known); None when the run has no replay."""
    replay = read_replay(record, columns=True)
    if replay is None:
        return None
    where = record.path(REPLAY)
    if not replay:
        raise RunFileError(f"{where}: empty")
    data = _columns(replay, where)
    col = {f: data[:, k] for k, f in enumerate(REPLAY_FIELDS)}
    n, p = len(data), spec.beam
    if (col["ms"] != np.arange(n)).any():
        k = _first_bad(col["ms"] != np.arange(n))
        raise RunFileError(f"{where}: row {k + 1} has ms {col['ms'][k]}, expected {k} (a replay "
                           f"counts the ms from 0)")
    start = (p.start_x, p.start_v, p.start_b)
    if (int(col["x"][0]), int(col["v"][0]), int(col["b"][0])) != start:
        raise RunFileError(f"{where}: row 1 is (x, v, b) = ({col['x'][0]}, {col['v'][0]}, "
                           f"{col['b'][0]}), not the {spec.name} reset state {start}: the "
                           f"replay is not this run's")
    for name, value, edges in (("ball", "x", p.ball_edges), ("speed", "v", p.speed_edges),
                               ("beam", "b", p.beam_edges)):
        wrong = col[name] != bins(col[value], edges)
        if wrong.any():
            k = _first_bad(wrong)
            raise RunFileError(f"{where}: row {k + 1} (ms {k}): {name} bin {col[name][k]} is "
                               f"not the bin of {value} = {col[value][k]} under this run's "
                               f"edges ({bins(col[value][k:k + 1], edges)[0]}): the replay is "
                               f"not this run's")
    done = col["done"]
    if done[-1] != 1 or done[:-1].any():
        k = _first_bad(done[:-1] != 0) if done[:-1].any() else n - 1
        raise RunFileError(f"{where}: row {k + 1} (ms {k}): done = {done[k]}; a complete replay "
                           f"is done at its last row only (cut short?)")
    if summary is not None and summary.get("best_fitness_ms") is not None \
            and n != summary["best_fitness_ms"] + 1:
        raise RunFileError(f"{where}: {n} rows, but the summary's best fitness is "
                           f"{summary['best_fitness_ms']} ms ({summary['best_fitness_ms'] + 1} "
                           f"rows expected): the replay is not this run's")
    if table is not None:
        answer = np.asarray(table)[col["ball"], col["beam"], col["speed"]]
        wrong = col["motor"] != answer
        if wrong.any():
            k = _first_bad(wrong)
            raise RunFileError(f"{where}: row {k + 1} (ms {k}): motor {col['motor'][k]}, but "
                               f"best.chrom answers {answer[k]} to its bins: the replay is not "
                               f"this run's")
    columns = dict(x=col["x"].astype(np.int32), v=col["v"].astype(np.int32),
                   b=col["b"].astype(np.int32), ball=col["ball"].astype(np.uint8),
                   speed=col["speed"].astype(np.uint8), beam=col["beam"].astype(np.uint8),
                   motor=col["motor"].astype(np.int32), done=done.astype(np.uint8))
    return Motion("replay of the best controller", "beam", REPLAY, columns)


def _check_task(task, recorded, where):
    described = task.describe()
    if _jsonish(described) != _jsonish(recorded):
        diff = sorted(k for k in set(described) | set(recorded)
                      if _jsonish(described.get(k)) != _jsonish(recorded.get(k)))
        raise RunFileError(f"{where}: the recorded task differs from the one evohw rebuilds "
                           f"from it in {', '.join(diff)} (made by another evohw version?)")
    return task


def _jsonish(value):
    """Lists for tuples, floats for ints where JSON would not tell them apart."""
    if isinstance(value, dict):
        return {k: _jsonish(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonish(v) for v in value]
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    return value


def _task_config(record):
    task = record.config["config"].get("task")
    if not isinstance(task, dict):
        raise RunFileError(f"{record.path('config.json')}: no task (config.task)")
    return task


def beam_task(record):
    """The :class:`evohw.sim.lut.beam.BeamTask` of a lookup-table run, checked against its
    record."""
    task = _task_config(record)
    where = record.path("config.json")
    try:
        built = BeamTask(task["speeds"], task["pulse_ms"], BeamParams.from_dict(task["params"]),
                         task["starts_deg"] or (), start=task["start"])
    except (KeyError, TypeError) as exc:
        raise RunFileError(f"{where}: the beam task lacks {exc}") from None
    return _check_task(built, task, where)


def pendulum_task(record):
    """The :class:`evohw.sim.lut.pendulum.PendulumTask` of a lookup-table run, checked likewise."""
    task = _task_config(record)
    where = record.path("config.json")
    try:
        built = PendulumTask(task["angles"], PendulumParams(**task["params"]))
    except (KeyError, TypeError) as exc:
        raise RunFileError(f"{where}: the pendulum task lacks {exc}") from None
    return _check_task(built, task, where)


def read_table(record, shape):
    """The run's ``best_table.npy`` (uint8 levels 0 ... 10 of ``shape``), or None while the run
    has not written it."""
    path = record.path("best_table.npy")
    if not path.exists():
        return None
    try:
        table = np.load(path, allow_pickle=False)
    except (OSError, ValueError) as exc:
        raise RunFileError(f"{path}: not a numpy table: {exc}") from None
    if table.shape != tuple(shape) or table.dtype != np.uint8 or table.max(initial=0) > 10:
        raise RunFileError(f"{path}: expected uint8 levels 0 ... 10 of shape {tuple(shape)}, "
                           f"got {table.dtype} {table.shape}")
    return table


def _check_held(traces, steps, summary, dt_s, where):
    """Each start's trace must be as long as the summary says the start was held."""
    held = None if summary is None else summary.get("best_per_start_s")
    if held is None:
        return
    if len(held) != len(traces):
        raise RunFileError(f"{where}: the summary has {len(held)} starts, the task "
                           f"{len(traces)}")
    for k, (tr, s) in enumerate(zip(traces, held)):
        if not math.isclose(steps(tr) * dt_s, s, rel_tol=0, abs_tol=1e-9):
            raise RunFileError(f"{where}: best_table.npy holds start {k + 1} for "
                               f"{steps(tr) * dt_s:g} s, the summary says {s:g} s: the table is "
                               f"not this run's")


def beam_table_motions(record, task, table, summary=None):
    """One beam :class:`Motion` per start of a lookup-table run's best table."""
    traces = task.traces(table)
    _check_held(traces, lambda tr: tr["cell"].size, summary, 1e-3, record.dir)
    p, motions = task.params, []
    for label, tr in zip(task.start_labels, traces):
        n = tr["cell"].size
        columns = dict(x=tr["x"].astype(np.int32), v=tr["v"].astype(np.int32),
                       b=tr["b"].astype(np.int32), ball=bins(tr["x"], p.ball_edges),
                       speed=bins(tr["v"], p.speed_edges), beam=bins(tr["b"], p.beam_edges),
                       motor=np.append(tr["move"], 0).astype(np.int32),
                       done=np.append(np.zeros(n, np.uint8), 1).astype(np.uint8))
        cell = (columns["ball"][:n].astype(np.int64) * TABLE_SHAPE[1]
                + columns["beam"][:n]) * TABLE_SHAPE[2] + columns["speed"][:n]
        assert (cell == tr["cell"]).all(), "the trace's cells are its states' bins"
        motions.append(Motion(f"start {label}", "beam", "best_table.npy, traced by "
                              "evohw.sim.lut.beam", columns, motor_kind="move"))
    return motions


def pendulum_table_motions(record, task, table, summary=None):
    """One pendulum :class:`Motion` per start of a lookup-table run's best table."""
    traces = task.traces(table)
    dt = task.params.dt
    _check_held(traces, lambda tr: tr["t"].size - 1, summary, dt, record.dir)
    cs, motions = task.params.control_steps, []
    for label, tr in zip(task.start_labels, traces):
        n = tr["t"].size
        period = np.arange(n) // cs
        ok = period < len(tr["cells"])
        cells = np.full((n, 2), 255, np.uint8)
        cells[ok] = tr["cells"][period[ok]]
        columns = dict(theta=tr["theta"].astype(np.float32), omega=tr["omega"].astype(np.float32),
                       x=tr["x"].astype(np.float32), v=tr["v"].astype(np.float32),
                       u=tr["u"].astype(np.float32), cell_angle=cells[:, 0].copy(),
                       cell_omega=cells[:, 1].copy())
        motions.append(Motion(f"start {label}", "pendulum", "best_table.npy, traced by "
                              "evohw.sim.lut.pendulum", columns, dt_ms=dt * 1000, motor_kind="u"))
    return motions

