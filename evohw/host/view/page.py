"""The page data of a run directory: one JSON-ready dict with everything the page shows.

``page_data(path)`` returns (docs/viewer.md, Page data)::

    format      "evohw-view 1"
    title, kind ("system", "lut", "set", "experiment"), plant ("beam", "pendulum"),
    config_kind (config.json's kind, None for an experiment), dir (absolute)
    config, summary          the run's config.json and summary.json (None while running)
    summaries                the summary.json files under the directory when it was read
    notes                    what the page cannot show and why (nothing is made up instead)
    curve                    evohw.host.view.curve.fitness_curve of the log (None for sets)
    children                 sets and experiments: per run label, path (relative to this
                             directory), summary, curve
    geometry                 {"beam": ...} or {"pendulum": ...} (evohw.host.view.geometry)
    motions                  per motion: label, kind, source, length, dt_ms, t0, motor_kind,
                             data (the encoded columns, or None until asked for)
    table                    kind ("bits", "levels"), shape, values (the colour, -1 ... +1,
                             flat), labels (bits or levels, flat), source; None if there is none
    circuit                  evohw.host.view.circuit.circuit_data's circuit, or None

Everything is read from the run's files through :mod:`evohw.host.records.record` (the log only
through ``read_log_columns``, the replay only through ``read_replay``); motions of lookup-table runs
are traced from the recorded best table. A damaged file raises
:class:`evohw.host.records.record.RunFileError` naming it.
"""

import numpy as np

from evohw.host.records.record import RunFileError
from evohw.host.view.circuit import circuit_data, read_circuit
from evohw.host.view.curve import fitness_curve
from evohw.host.view.encode import encode_columns
from evohw.host.view.follow import summary_files
from evohw.host.view.geometry import beam_geometry, pendulum_geometry
from evohw.host.view.motion import (
    beam_table_motions,
    beam_task,
    pendulum_table_motions,
    pendulum_task,
    read_table,
    replay_motion,
)
from evohw.host.view.rundir import open_run_dir
from evohw.params.sensors import TABLE_SHAPE
from evohw.params.systems import SystemSpec
from evohw.sim.lut.pendulum import THETA_LIMIT_DEG, X_LIMIT_M
from evohw.sim.lut.tables import PENDULUM_SHAPE, level_fraction, pendulum_axes_deg

__all__ = ["FORMAT", "page_data", "motion_data", "load_run", "LoadedRun", "curve_reader"]

FORMAT = "evohw-view 1"


class LoadedRun:
    """A run directory read once: the page data without motion columns, and the motions."""

    def __init__(self, data, motions):
        self.data, self.motions = data, motions

    def page(self, *, embed=False):
        """The page data; with ``embed`` every motion's columns are included."""
        data = dict(self.data)
        data["motions"] = [_motion_entry(m, embed) for m in self.motions]
        return data

    def motion(self, k):
        """The encoded columns of motion ``k`` (IndexError when there is none)."""
        return encode_columns(self.motions[k].columns)


def _motion_entry(m, embed):
    return dict(label=m.label, kind=m.kind, source=m.source, length=m.length, dt_ms=m.dt_ms,
                t0=m.t0, motor_kind=m.motor_kind,
                data=encode_columns(m.columns) if embed else None)


def _spec(record):
    try:
        return SystemSpec.from_dict(record.config["config"]["spec"])
    except (KeyError, TypeError, ValueError) as exc:
        raise RunFileError(f"{record.path('config.json')}: the system (config.spec) is "
                           f"damaged: {exc}") from None


def _table(kind, values, labels, source, shape):
    return dict(kind=kind, shape=list(shape), values=np.round(values, 4).ravel().tolist(),
                labels=np.asarray(labels).ravel().tolist(), source=source)


def _note_curve(curve, notes):
    if curve is None:
        notes.append("the log's entries have no fitness field (best or best_s): no chart")
    elif curve["entries"] == 0:
        notes.append("no generation logged yet")


def _system(run, summary, notes):
    record, spec = run.record, _spec(run.record)
    config = record.config["config"]
    curve = fitness_curve(record.read_log_columns(), target=spec.target_ms,
                          maximum=spec.beam.max_fitness)
    _note_curve(curve, notes)
    circuit = table = eq = None
    chromosome = read_circuit(record, spec)
    if chromosome is None:
        notes.append("no best.chrom yet: the circuit and its table appear when the run ends")
    else:
        circuit, eq = circuit_data(*chromosome)
        table = _table("bits", eq.astype(np.float64) * 2 - 1, eq,
                       "equivalent table of best.chrom (motor bit per sensor state)",
                       TABLE_SHAPE)
    motion = replay_motion(record, spec, summary=summary, table=eq)
    if motion is None:
        if summary is None:
            notes.append("the run is still going (no summary.json yet); its replay is "
                         "written at the end")
        elif config.get("replay") is False or run.config_kind == "experiment" \
                and not config.get("replay"):
            notes.append("no replay: the run was recorded without one")
        else:
            notes.append("no replay: the last offspring was not accepted, so the best "
                         "controller was not in the vFPGA to replay (docs/systems.md, "
                         "Single-step replay)")
    seed = record.config.get("seed")
    title = f"{spec.name}, seed {seed}" + (f", {config['engine']} engine"
                                           if config.get("engine") else "")
    return dict(title=title, curve=curve, geometry=dict(beam=beam_geometry(spec.beam)),
                table=table, circuit=circuit), [motion] if motion else []


def _lut(run, summary, notes):
    record = run.record
    if run.plant == "beam":
        task, shape = beam_task(record), TABLE_SHAPE
        target = task.best_possible_s
        geometry = dict(beam=beam_geometry(task.params, full_step=task.step))
    else:
        task, shape = pendulum_task(record), PENDULUM_SHAPE
        target = task.max_s
        geometry = dict(pendulum=pendulum_geometry(task.params.to_dict(), x_limit=X_LIMIT_M,
                                                   theta_limit_deg=THETA_LIMIT_DEG))
    curve = fitness_curve(record.read_log_columns(), target=target, maximum=task.max_s)
    _note_curve(curve, notes)
    levels = read_table(record, shape)
    motions, table = [], None
    if levels is None:
        notes.append("no best_table.npy yet: the table and its motions appear when the run "
                      "ends")
    elif run.plant == "beam":
        motions = beam_table_motions(record, task, levels, summary)
        table = _table("levels", task.moves[levels] / task.step, levels,
                       f"best_table.npy (beam move per ms as a fraction of full speed, "
                       f"{task.speeds} speeds)", shape)
    else:
        motions = pendulum_table_motions(record, task, levels, summary)
        table = _table("levels", level_fraction(levels), levels,
                       "best_table.npy (motor command u = (level - 5) / 5)", shape)
        angles, omegas = pendulum_axes_deg()
        table.update(angles_deg=angles.tolist(), omegas_deg=omegas.tolist())
    seed = record.config.get("seed")
    return dict(title=f"lookup table, {run.plant}, seed {seed}", curve=curve,
                geometry=geometry, table=table, circuit=None), motions


def _child(label, path, root):
    child = open_run_dir(path)
    summary = child.summary()
    if isinstance(summary, dict):
        summary = {k: v for k, v in summary.items() if k not in ("best_table", "history")}
    columns = child.record.read_log_columns()
    curve = fitness_curve(columns, buckets=200)
    return dict(label=label, path=path.relative_to(root).as_posix(), summary=summary,
                curve=curve)


def _group(run, summary, notes):
    children = [_child(label, path, run.path) for label, path in run.children]
    if not children:
        notes.append("no runs in this directory yet")
    if run.kind == "experiment":
        title = f"experiment {summary['experiment']}" if summary else "experiment (running)"
    else:
        title = f"lookup-table run set, {run.plant}"
    return dict(title=title, curve=None, children=children, geometry=None, table=None,
                circuit=None), []


def _targets(run):
    """``(target, maximum)`` of the run's fitness, in its log's unit."""
    if run.kind == "system":
        spec = _spec(run.record)
        return spec.target_ms, spec.beam.max_fitness
    task = beam_task(run.record) if run.plant == "beam" else pendulum_task(run.record)
    return (task.best_possible_s if run.plant == "beam" else task.max_s), task.max_s


def curve_reader(path):
    """A callable that reads the run's fitness curve as it is now (for following a run that is
    still going), or None for a directory without a log of its own (sets, experiments)."""
    run = open_run_dir(path)
    if run.kind not in ("system", "lut"):
        return None
    target, maximum = _targets(run)
    return lambda: fitness_curve(run.record.read_log_columns(), target=target, maximum=maximum)


def load_run(path):
    """Read the run directory ``path`` once (a :class:`LoadedRun`)."""
    run = open_run_dir(path)
    summaries = summary_files(run.path)       # before the reading: a later one is news
    summary = run.summary()
    notes = []
    build = {"system": _system, "lut": _lut, "set": _group, "experiment": _group}[run.kind]
    data, motions = build(run, summary, notes)
    data.setdefault("children", [])
    data.update(format=FORMAT, kind=run.kind, plant=run.plant, config_kind=run.config_kind,
                dir=str(run.path), config=None if run.record is None else run.record.config,
                summary=summary, summaries=summaries, notes=notes)
    return LoadedRun(data, motions)


def page_data(path, *, embed=False):
    """The page data of the run directory ``path`` (see the module docstring)."""
    return load_run(path).page(embed=embed)


def motion_data(path, k):
    """The encoded columns of motion ``k`` of the run directory ``path``."""
    return load_run(path).motion(k)
