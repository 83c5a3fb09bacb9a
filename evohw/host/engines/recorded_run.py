"""One recorded evolution from start to finish: the run directory, the engine's run, the plots
and the summary. ``evohw evolve`` is this module behind a command line."""

import shutil
from pathlib import Path

from evohw.host.engines.registry import engine_options_of, make_engine
from evohw.host.plots.evolution import plot_evolution, plot_replay
from evohw.host.records.record import EVOLUTION_FIELDS, RunRecord, read_replay
from evohw.params.systems import SystemSpec

__all__ = ["create_run", "open_run", "finished_summary", "resume_or_create", "run_recorded",
           "plot_run"]


def create_run(spec, seed, engine, *, generations=None, replay=True, out=None):
    """A new run directory for an evolution of ``spec`` from ``seed`` on ``engine`` (a
    :class:`evohw.host.engines.registry.Engine`), its configuration written."""
    # (the board engine's own calibration option, its bitstream's, is the spec's)
    config = dict(system=spec.name, engine=engine.name,
                  **{k: getattr(engine, k) for k in engine.options},
                  generations=generations, replay=replay, spec=spec.to_dict())
    if hasattr(engine, "evaluation_of"):       # the evaluation the run will have, checked now
        config["evaluation"] = engine.evaluation_of(spec)
    config["calibration"] = spec.beam.calibration
    return RunRecord.create("evolve", config, seed=seed, out=out)


def finished_summary(run_dir):
    """The summary of a run that finished (None for one that was interrupted or never got
    to write a summary)."""
    record = RunRecord.open(run_dir)
    if not record.path("summary.json").exists():
        return None
    summary = record.summary(EVOLUTION_FIELDS)       # a wrong-shaped one is named, as corrupt
    return None if summary.get("interrupted") else summary


def open_run(run_dir):
    """``(record, spec, seed, engine, generations, replay)`` of an interrupted run, to resume
    it with the options it was started with; ValueError if its engine cannot resume."""
    record = RunRecord.open(run_dir)
    config = record.config["config"]
    engine = make_engine(config.get("engine"),
                         **engine_options_of(config.get("engine"), config))
    if not engine.resumable:
        raise ValueError(f"{run_dir}: ran on --engine {config.get('engine')}, which cannot load "
                         f"a GA state into the hardware, so it cannot be resumed (runs on the "
                         f"model and fast engines can; the same seed repeats the run)")
    if not record.checkpoint_path.exists():
        raise ValueError(f"{run_dir}: no checkpoint to resume from ({record.checkpoint_path.name} "
                         f"is written at the first checkpoint or at Ctrl-C)")
    return (record, SystemSpec.from_dict(config["spec"]), record.config["seed"], engine,
            config.get("generations"), config.get("replay", True))


def resume_or_create(out, spec, seed, engine, *, generations=None, replay=True):
    """Where a run of ``spec`` from ``seed`` goes on in ``out``: ``(finished summary, None)``
    when ``out`` holds it finished; else ``(None, (record, spec, seed, engine, generations,
    replay, resume))`` to pass to :func:`run_recorded`: the stopped run there with its own options
    (``resume`` True) when it has a checkpoint, or a new run (one stopped before its first
    checkpoint is started again). A run of another seed in ``out`` is refused."""
    out = Path(out)
    if (out / "config.json").exists():
        done = finished_summary(out)
        if done is not None:
            return done, None
        record = RunRecord.open(out)
        if record.config.get("seed") != seed:
            raise ValueError(f"{out}: holds a run of seed {record.config.get('seed')}, not "
                             f"{seed}")
        recorded = SystemSpec.from_dict(record.config["config"]["spec"])
        if recorded != spec:
            raise ValueError(f"{out}: holds a run of another system ("
                             + _spec_difference(recorded, spec) + "); choose another directory")
        if record.checkpoint_path.exists():
            return None, (*open_run(out), True)
        shutil.rmtree(out)                     # stopped before its first checkpoint
    record = create_run(spec, seed, engine, generations=generations, replay=replay, out=out)
    return None, (record, spec, seed, engine, generations, replay, False)


def _spec_difference(before, now):
    """What differs between two specs, the calibration named when that is it."""
    if before.beam.calibration != now.beam.calibration:
        return (f"calibration {before.beam.calibration or 'of its own'} there, "
                f"{now.beam.calibration or 'of its own'} now")
    a, b = before.to_dict(), now.to_dict()
    keys = [k for k in a if a[k] != b[k]]
    return ", ".join(f"{k} {a[k]!r} there, {b[k]!r} now" for k in keys)


def run_recorded(record, spec, seed, engine, *, generations=None, replay=True, on_generation=None,
           should_stop=None, resume=False, plots=True):
    """Run the evolution into ``record`` and draw its plots (``evolution.png`` and, when the
    final controller was replayed, ``replay.png``; ``plots=False`` leaves them to ``evohw
    plot``). Returns ``(summary, replay rows)``; a run stopped by ``should_stop`` has its
    summary marked ``interrupted`` (and ``resumable`` when ``resume=True`` can go on from it),
    with the best chromosome so far written."""
    summary, rows = engine.run(spec, seed, record, max_generations=generations, replay=replay,
                               on_generation=on_generation, should_stop=should_stop,
                               resume=resume)
    summary["engine"] = engine.name
    if plots:
        plot_run(record, summary, rows)
    record.finish(summary)
    return summary, rows


def plot_run(record, summary=None, rows=None):
    """Draw a run's plots from its records (``evolve`` calls it at the end; ``evohw plot``
    redraws them later): ``evolution.png`` and, with a replay, ``replay.png``. Returns the
    paths written."""
    spec = SystemSpec.from_dict(record.config["config"]["spec"])
    seed = record.config["seed"]
    summary = summary if summary is not None else record.summary(EVOLUTION_FIELDS)
    rows = rows if rows is not None else read_replay(record)
    interrupted = " (interrupted)" if summary.get("interrupted") else ""
    written = [plot_evolution(record.path("evolution.png"),
                              [(f"seed {seed}", record.read_log_columns())],
                              target_ms=spec.target_ms,
                              title=f"{spec.name}: best fitness vs generation{interrupted}")]
    if rows:
        written.append(plot_replay(record.path("replay.png"), rows,
                                   title=f"{spec.name}, seed {seed}: replay of the final "
                                         f"controller ({summary['best_fitness_ms']:,} ms)",
                                   stops=(spec.beam.stop_left, spec.beam.stop_right)))
    return written
