"""evohw from Python (notebooks, scripts): the same runs as the command line, as functions.

    import evohw
    summary, run_dir = evohw.evolve(system="ch9", seed=3, engine="fast")
    log = evohw.load_run(run_dir).read_log_columns()      # numpy columns

Every run is recorded in a run directory exactly as ``evohw evolve`` records it, so ``evohw
view``, ``evohw plot`` and ``--resume`` work on it too.
"""

from pathlib import Path

from host.engines import ENGINES, make_engine
from host.evolve import create_run, evolve as _evolve, finished_summary, open_run
from host.runs import RunRecord
from params.systems import system_spec

__all__ = ["evolve", "resume", "load_run", "ENGINES"]


def evolve(*, seed, system="ch9", engine="fast", generations=None, target_ms=None,
           vfpga="pipelined", pulse_ms=1, controller=None, out=None, replay=True,
           on_generation=None, should_stop=None, **engine_options):
    """Evolve a controller for ``system`` ("ch9" or "ch8") from ``seed`` on ``engine`` (one of
    :data:`ENGINES`: model, rtl, verilator, fast, board) and record the run.

    ``generations`` limits the mutate-and-evaluate generations after generation 0;
    ``target_ms`` lowers the target; ``controller`` ("reducing", the default, "fixed" or
    "ram-table") picks what ch9 evolves (docs/systems.md); ``vfpga``
    ("pipelined"/"combinational") applies to ch9's reducing layer, ``pulse_ms`` (1 or 2) to
    ch8; ``out`` names the run directory (default ``runs/evolve-<time>-s<seed>``).
    ``on_generation(entry)`` sees log entries as they come, ``should_stop()`` ends the run
    early (its summary then says ``interrupted``).
    ``engine_options`` go to the engine (``simulator`` for rtl, ``checkpoint_every`` for fast,
    ``sim``/``port`` for board).

    Returns ``(summary dict, run directory Path)``."""
    spec = system_spec(system, pipelined=vfpga == "pipelined", pulse_ms=pulse_ms,
                       target_ms=target_ms, controller=controller)
    runner = make_engine(engine, **engine_options)
    record = create_run(spec, seed, runner, generations=generations, replay=replay, out=out)
    summary, _ = _evolve(record, spec, seed, runner, generations=generations, replay=replay,
                         on_generation=on_generation, should_stop=should_stop)
    return summary, record.dir


def resume(run_dir, *, on_generation=None, should_stop=None):
    """Continue an interrupted run (model or fast engine) to its end; a finished run's summary
    is returned as it is. Returns ``(summary, run directory Path)``."""
    done = finished_summary(run_dir)
    if done is not None:
        return done, Path(run_dir).resolve()
    record, spec, seed, runner, generations, replay = open_run(run_dir)
    summary, _ = _evolve(record, spec, seed, runner, generations=generations, replay=replay,
                         on_generation=on_generation, should_stop=should_stop, resume=True)
    return summary, record.dir


def load_run(run_dir):
    """A run directory's records (:class:`host.runs.RunRecord`: ``config``, ``summary()``,
    ``read_log()``, ``read_log_columns()``, and :func:`host.runs.read_replay`)."""
    return RunRecord.open(run_dir)
