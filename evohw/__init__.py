"""evohw from Python (notebooks, scripts): the same runs as the command line, as functions.

    import evohw
    summary, run_dir = evohw.evolve(system="ch9", seed=3, engine="fast")
    log = evohw.load_run(run_dir).read_log_columns()      # numpy columns

    task = evohw.task("ch9", controller="ram-table")     # the plant for any optimiser
    fitness_ms = task.evaluate(batch)                     # (P, 570) bits -> int64 (P,)

    env = gymnasium.make("evohw/BallBeam-v0")             # the plant one ms at a time

Every run is recorded in a run directory exactly as ``evohw evolve`` records it, so ``evohw
view``, ``evohw plot`` and ``--resume`` work on it too.

Everything evohw has is importable under this one name: :mod:`evohw.params` (the parameters of
the hardware), :mod:`evohw.hdl` (the gateware), :mod:`evohw.sim` (the bit-exact models and the
simulator glue) and :mod:`evohw.host` (the control program, engines, runs, sweeps, viewer, CLI).
Importing ``evohw`` itself loads none of them: the functions below import what they use. The
Gymnasium environments (docs/task.md) are registered as soon as both ``evohw`` and
``gymnasium`` are imported, in either order, without importing Gymnasium here.
"""

import sys
from pathlib import Path

__all__ = ["evolve", "resume", "load_run", "task", "ENGINES", "ENVIRONMENTS"]

#: The Gymnasium environments of the package: id -> entry point (docs/task.md).
ENVIRONMENTS = {
    "evohw/BallBeam-v0": "evohw.host.envs.beam:BallBeamEnv",
    "evohw/MobilePendulum-v0": "evohw.host.envs.pendulum:MobilePendulumEnv",
}


def _register_environments():
    from gymnasium.envs.registration import register, registry
    for env_id, entry_point in ENVIRONMENTS.items():
        if env_id not in registry:
            register(id=env_id, entry_point=entry_point)


class _RegisterWhenGymnasiumLoads:
    """A meta-path finder that lets Gymnasium load as usual, then registers the environments
    (so ``import evohw`` stays as cheap as it was, and ``gymnasium.make("evohw/...")`` works
    whichever of the two was imported first). It removes itself after its one use."""

    def find_spec(self, name, path=None, target=None):
        if name != "gymnasium":
            return None
        import importlib.util
        if self in sys.meta_path:
            sys.meta_path.remove(self)
        spec = importlib.util.find_spec(name)
        if spec is None or spec.loader is None or not hasattr(spec.loader, "exec_module"):
            return spec
        exec_module = spec.loader.exec_module

        def exec_and_register(module):
            exec_module(module)
            _register_environments()

        spec.loader.exec_module = exec_and_register
        return spec


if "gymnasium" in sys.modules:
    _register_environments()
elif not any(isinstance(f, _RegisterWhenGymnasiumLoads) for f in sys.meta_path):
    sys.meta_path.insert(0, _RegisterWhenGymnasiumLoads())


def task(name="ch9", **options):
    """One of the plants as an optimisation task (docs/task.md): ``evaluate(batch)`` (int64
    fitness per individual, the engines' exact fitness), ``goal`` (the score that solves it)
    and ``evaluations`` (a counter).

    ``name``: "ch9" (``controller`` "ram-table" (default), "reducing", "fixed", "function"
    (individuals are functions from the 32-bit sensor word to the motor bit) or a callable
    ``decode(individual, words) -> 570 motor bits``; ``calibration``, ``target_ms``, ``step``),
    "ch7-beam" (level tables (19, 10, 3); ``speeds``, ``pulse_ms``, ``start``,
    ``calibration``) or "pendulum" (level tables (13, 13); ``angles``). Options a task does not
    take are refused by name (:func:`evohw.host.tasks.make_task`)."""
    from evohw.host.tasks import make_task
    return make_task(name, **options)


def evolve(*, seed, system="ch9", engine="fast", generations=None, target_ms=None,
           vfpga=None, pulse_ms=None, controller=None, step=None, calibration=None, out=None,
           replay=True, on_generation=None, should_stop=None, **engine_options):
    """Evolve a controller for ``system`` ("ch9" or "ch8") from ``seed`` on ``engine`` (one of
    :data:`ENGINES`: model, rtl, verilator, fast, board) and record the run.

    ``generations`` limits the mutate-and-evaluate generations after generation 0;
    ``target_ms`` lowers the target; ``controller`` ("reducing", the default, "fixed" or
    "ram-table") picks what ch9 evolves (docs/systems.md); ``vfpga``
    (a :class:`~evohw.params.vfpga.VfpgaVariant` or its word: "pipelined", the default,
    "two-stage" or "combinational") applies to ch9's reducing layer,
    ``pulse_ms`` (1, the default, or 2) to ch8; ``step`` replaces the system's STEP;
    ``calibration`` names the beam constants ("evolution" or "trace"; docs/beam.md) (the
    options are checked by :func:`evohw.params.systems.system_spec`, as on the command line);
    ``out`` names the run directory (default ``runs/evolve-<time>-s<seed>``).
    ``on_generation(entry)`` sees log entries as they come, ``should_stop()`` ends the run
    early (its summary then says ``interrupted``).
    ``engine_options`` go to the engine (``simulator`` for rtl, ``checkpoint_every`` for fast,
    ``sim``/``port`` for board).

    Returns ``(summary dict, run directory Path)``."""
    from evohw.host.engines.recorded_run import create_run, run_recorded
    from evohw.host.engines.registry import make_engine
    from evohw.host.engines.run_options import check_run_options
    from evohw.params.systems import system_spec

    check_run_options(seed=seed, generations=generations, replay=replay)
    spec = system_spec(system, controller=controller, vfpga=vfpga, pulse_ms=pulse_ms,
                       step=step, target_ms=target_ms, calibration=calibration)
    runner = make_engine(engine, **engine_options)
    record = create_run(spec, seed, runner, generations=generations, replay=replay, out=out)
    summary, _ = run_recorded(record, spec, seed, runner, generations=generations, replay=replay,
                         on_generation=on_generation, should_stop=should_stop)
    return summary, record.dir


def resume(run_dir, *, on_generation=None, should_stop=None):
    """Continue an interrupted run (model or fast engine) to its end; a finished run's summary
    is returned as it is. Returns ``(summary, run directory Path)``."""
    from evohw.host.engines.recorded_run import finished_summary, open_run, run_recorded

    done = finished_summary(run_dir)
    if done is not None:
        return done, Path(run_dir).resolve()
    record, spec, seed, runner, generations, replay = open_run(run_dir)
    summary, _ = run_recorded(record, spec, seed, runner, generations=generations, replay=replay,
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
