"""One recorded evolution from start to finish: the run directory, the engine's run, the plots
and the summary. ``evohw evolve`` is this module behind a command line."""

from host.engines import make_engine
from host.plots.evolution import plot_evolution, plot_replay
from host.runs import RunRecord
from params.systems import SystemSpec

__all__ = ["create_run", "open_run", "evolve"]


def create_run(spec, seed, engine, *, generations=None, replay=True, out=None):
    """A new run directory for an evolution of ``spec`` from ``seed`` on ``engine`` (a
    :class:`host.engines.Engine`), its configuration written."""
    config = dict(system=spec.name, engine=engine.name,
                  **{k: getattr(engine, k) for k in engine.options},
                  generations=generations, replay=replay, spec=spec.to_dict())
    return RunRecord.create("evolve", config, seed=seed, out=out)


def open_run(run_dir):
    """``(record, spec, seed, engine, generations, replay)`` of an interrupted run, to resume
    it with the options it was started with; ValueError if its engine cannot resume."""
    record = RunRecord.open(run_dir)
    config = record.config["config"]
    engine = make_engine(config.get("engine"),
                         **{k: v for k, v in config.items() if v is not None})
    if not engine.resumable:
        raise ValueError(f"{run_dir}: only fast-engine runs can be resumed (this one ran on "
                         f"{config.get('engine')!r})")
    return (record, SystemSpec.from_dict(config["spec"]), record.config["seed"], engine,
            config.get("generations"), config.get("replay", True))


def evolve(record, spec, seed, engine, *, generations=None, replay=True, on_generation=None,
           should_stop=None, resume=False):
    """Run the evolution into ``record`` and draw its plots (``evolution.png`` and, when the
    final controller was replayed, ``replay.png``). Returns ``(summary, replay rows)``, or
    ``(None, None)`` when the run was stopped by ``should_stop`` before it finished."""
    summary, rows = engine.run(spec, seed, record, max_generations=generations, replay=replay,
                               on_generation=on_generation, should_stop=should_stop,
                               resume=resume)
    if summary is None:
        return None, None
    summary["engine"] = engine.name
    plot_evolution(record.path("evolution.png"),
                   [(f"seed {seed}", record.read_log_columns())], target_ms=spec.target_ms, title=f"{spec.name}: best fitness vs generation")
    if rows:
        plot_replay(record.path("replay.png"), rows,
                    title=f"{spec.name}, seed {seed}: replay of the final controller "
                          f"({summary['best_fitness_ms']:,} ms)",
                    stops=(spec.beam.stop_left, spec.beam.stop_right))
    record.finish(summary)
    return summary, rows
