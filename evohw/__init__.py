"""evohw from Python (notebooks, scripts): the same runs as the command line, as functions.

    import evohw
    summary, run_dir = evohw.evolve(system="ch9", seed=3, engine="fast")
    log = evohw.load_run(run_dir).read_log_columns()      # numpy columns

Every run is recorded in a run directory exactly as ``evohw evolve`` records it, so ``evohw
view``, ``evohw plot`` and ``--resume`` work on it too.

Everything evohw has is importable under this one name: :mod:`evohw.params` (the parameters of
the hardware), :mod:`evohw.hdl` (the gateware), :mod:`evohw.sim` (the bit-exact models and the
simulator glue) and :mod:`evohw.host` (the control program, engines, runs, sweeps, viewer, CLI).
Importing ``evohw`` itself loads none of them: the functions below import what they use.
"""

from pathlib import Path

# In the repository the four layers are top-level folders beside this one (an installed wheel
# has them inside this package): a source checkout on sys.path then imports as a wheel does.
_CHECKOUT = Path(__file__).resolve().parent.parent
if (_CHECKOUT / "pyproject.toml").is_file() and (_CHECKOUT / "params" / "paths.py").is_file():
    __path__.append(str(_CHECKOUT))

__all__ = ["evolve", "resume", "load_run", "ENGINES"]


def evolve(*, seed, system="ch9", engine="fast", generations=None, target_ms=None,
           vfpga=None, pulse_ms=None, controller=None, step=None, calibration=None, out=None,
           replay=True, on_generation=None, should_stop=None, **engine_options):
    """Evolve a controller for ``system`` ("ch9" or "ch8") from ``seed`` on ``engine`` (one of
    :data:`ENGINES`: model, rtl, verilator, fast, board) and record the run.

    ``generations`` limits the mutate-and-evaluate generations after generation 0;
    ``target_ms`` lowers the target; ``controller`` ("reducing", the default, "fixed" or
    "ram-table") picks what ch9 evolves (docs/systems.md); ``vfpga``
    ("pipelined", the default, or "combinational") applies to ch9's reducing layer,
    ``pulse_ms`` (1, the default, or 2) to ch8; ``step`` replaces the system's STEP;
    ``calibration`` names the beam constants ("evolution" or "trace"; docs/beam.md) (the
    options are checked by :func:`evohw.params.systems.system_spec`, as on the command line);
    ``out`` names the run directory (default ``runs/evolve-<time>-s<seed>``).
    ``on_generation(entry)`` sees log entries as they come, ``should_stop()`` ends the run
    early (its summary then says ``interrupted``).
    ``engine_options`` go to the engine (``simulator`` for rtl, ``checkpoint_every`` for fast,
    ``sim``/``port`` for board).

    Returns ``(summary dict, run directory Path)``."""
    from evohw.host.engines.recorded_run import create_run, evolve as _evolve
    from evohw.host.engines.registry import make_engine
    from evohw.params.systems import system_spec

    spec = system_spec(system, controller=controller, vfpga=vfpga, pulse_ms=pulse_ms,
                       step=step, target_ms=target_ms, calibration=calibration)
    runner = make_engine(engine, **engine_options)
    record = create_run(spec, seed, runner, generations=generations, replay=replay, out=out)
    summary, _ = _evolve(record, spec, seed, runner, generations=generations, replay=replay,
                         on_generation=on_generation, should_stop=should_stop)
    return summary, record.dir


def resume(run_dir, *, on_generation=None, should_stop=None):
    """Continue an interrupted run (model or fast engine) to its end; a finished run's summary
    is returned as it is. Returns ``(summary, run directory Path)``."""
    from evohw.host.engines.recorded_run import evolve as _evolve, finished_summary, open_run

    done = finished_summary(run_dir)
    if done is not None:
        return done, Path(run_dir).resolve()
    record, spec, seed, runner, generations, replay = open_run(run_dir)
    summary, _ = _evolve(record, spec, seed, runner, generations=generations, replay=replay,
                         on_generation=on_generation, should_stop=should_stop, resume=True)
    return summary, record.dir


def load_run(run_dir):
    """A run directory's records (:class:`evohw.host.records.record.RunRecord`: ``config``,
    ``summary()``, ``read_log()``, ``read_log_columns()``, and
    :func:`evohw.host.records.record.read_replay`)."""
    from evohw.host.records.record import RunRecord

    return RunRecord.open(run_dir)


def __getattr__(name):
    # ENGINES is the engine registry's, looked up when asked for (it loads the host's engines).
    if name == "ENGINES":
        from evohw.host.engines.registry import ENGINES
        return ENGINES
    raise AttributeError(f"module 'evohw' has no attribute {name!r}")
