"""The runners of `evohw sweep` and what a worker process does with them (:mod:`evohw.host.sweeps.sweep` has
the interface in its documentation).

A runner is one function, registered by name in :data:`RUNNERS` with :func:`register_runner`::

    runner(variant_options: dict, seed: int, run_dir: Path, should_stop) -> dict

It makes (or, when ``run_dir`` holds a stopped run, resumes) one run of ``variant_options`` from
``seed`` in ``run_dir`` and returns its result (``generations``, ``evaluations``, ``success``,
``best_fitness_ms``, ``wall_s``, ...), or a dict with ``interrupted: True`` when ``should_stop``
ended it early. A new runner is one more :func:`register_runner` call at the end of this module
(the workers import it, so they know every runner).
"""

import inspect
import json
import os
import shutil
import signal
import socket
import time
from dataclasses import dataclass
from pathlib import Path

from evohw.host.swga import chromosome as swga
from evohw.host.engines.registry import make_engine
from evohw.host.engines.recorded_run import create_run, evolve, finished_summary, open_run
from evohw.host.records.record import RunRecord
from evohw.params.beam import STEPS
from evohw.params.systems import CH8_PULSE_MS, SystemSpec, system_spec

__all__ = ["RUNNERS", "Runner", "register_runner", "EVOLVE_OPTIONS", "evolve_spec",
           "run_evolve", "warm_evolve", "warm_worker", "run_task", "local_worker_init"]


@dataclass(frozen=True)
class Runner:
    """A registered runner: ``run(options, seed, run_dir, should_stop) -> result``, and the
    optional ``check(options)`` and ``warm(options_list)``."""
    run: object
    check: object = None
    warm: object = None


#: runner name -> :class:`Runner`
RUNNERS = {}


def register_runner(name, run, *, check=None, warm=None):
    """Make ``run`` the runner of variants with ``runner = name`` (see the module's doc)."""
    RUNNERS[name] = Runner(run, check, warm)
    return run


#: The options of the "evolve" runner: a hardware-GA run on the fast engine.
EVOLVE_OPTIONS = {
    "system": "ch9 or ch8 (default ch9)",
    "controller": "the controller architecture, passed to evohw.params.systems.system_spec",
    "vfpga": "ch9: pipelined (default) or combinational",
    "pulse_ms": "ch8: motor pulse period, 1 (default) or 2",
    "step": f"beam movement per ms at full motor speed, one of {', '.join(map(str, STEPS))}",
    "target_ms": "fitness cap and target in ms (at most the system's)",
    "generations": "stop after this many generations after generation 0 (counts as failed)",
    "replay": "also replay and record the final controller (default false: slow)",
    "checkpoint_every": "checkpoint every N generations (default 100,000)",
    "plots": "draw each run's evolution.png (default true; false: evohw plot DIR draws it later)",
}


def _int_option(options, key, *, positive=True):
    value = options[key]
    if isinstance(value, bool) or not isinstance(value, int) or (positive and value < 1):
        raise ValueError(f"key {key!r}: expected a positive integer, got {value!r}")
    return value


def evolve_spec(options):
    """The :class:`evohw.params.systems.SystemSpec` an "evolve" variant's options describe; a
    ValueError names the key that is wrong."""
    unknown = sorted(set(options) - set(EVOLVE_OPTIONS))
    if unknown:
        raise ValueError(f"unknown key {unknown[0]!r} (the evolve runner takes: "
                         f"{', '.join(EVOLVE_OPTIONS)})")
    system = options.get("system", "ch9")
    if system not in ("ch9", "ch8"):
        raise ValueError(f"key 'system': expected ch9 or ch8, got {system!r}")
    kwargs = {}
    if "vfpga" in options:
        if system != "ch9":
            raise ValueError(f"key 'vfpga': applies to system ch9, not {system}")
        if options["vfpga"] not in ("pipelined", "combinational"):
            raise ValueError(f"key 'vfpga': expected pipelined or combinational, got "
                             f"{options['vfpga']!r}")
        kwargs["pipelined"] = options["vfpga"] == "pipelined"
    if "pulse_ms" in options:
        if system != "ch8":
            raise ValueError(f"key 'pulse_ms': applies to system ch8, not {system}")
        if options["pulse_ms"] not in CH8_PULSE_MS:
            raise ValueError(f"key 'pulse_ms': expected one of "
                             f"{', '.join(map(str, CH8_PULSE_MS))}, got {options['pulse_ms']!r}")
        kwargs["pulse_ms"] = options["pulse_ms"]
    if "controller" in options:
        if "controller" not in inspect.signature(system_spec).parameters:
            raise ValueError("key 'controller': this version of evohw has one controller per "
                             "system and does not take a controller option yet")
        kwargs["controller"] = options["controller"]
    try:
        spec = system_spec(system, **kwargs)
    except (TypeError, ValueError) as exc:
        key = "controller" if "controller" in kwargs else "system"
        raise ValueError(f"key {key!r}: {exc}") from None
    if "step" in options:
        if "pulse_ms" in options:
            raise ValueError("key 'step': give step or pulse_ms, not both (pulse_ms sets the "
                             "step of ch8)")
        if options["step"] not in STEPS:
            raise ValueError(f"key 'step': expected one of {', '.join(map(str, STEPS))}, got "
                             f"{options['step']!r}")
        spec = spec.with_(beam=spec.beam.with_(step=options["step"]))
    if "target_ms" in options:
        target = _int_option(options, "target_ms")
        if target > spec.target_ms:
            raise ValueError(f"key 'target_ms': at most {spec.target_ms} for {spec.name}, got "
                             f"{target}")
        spec = spec.with_(beam=spec.beam.with_(max_fitness=target))
    for key in ("generations", "checkpoint_every"):
        if key in options:
            _int_option(options, key)
    for key in ("replay", "plots"):
        if not isinstance(options.get(key, False), bool):
            raise ValueError(f"key {key!r}: expected true or false, got {options[key]!r}")
    return spec


def run_evolve(options, seed, run_dir, should_stop):
    """The "evolve" runner: one hardware-GA run on the fast engine, recorded in ``run_dir``
    exactly as :func:`evohw.evolve` records it (the same host functions); a stopped run there
    goes on from its checkpoint, a finished one is returned as it is."""
    run_dir = Path(run_dir)
    generations = options.get("generations")
    replay = options.get("replay", False)
    resume = False
    if (run_dir / "config.json").exists():
        done = finished_summary(run_dir)
        if done is not None:
            return done
        if RunRecord.open(run_dir).checkpoint_path.exists():
            record, spec, recorded_seed, engine, generations, replay = open_run(run_dir)
            if recorded_seed != seed:
                raise ValueError(f"{run_dir}: holds a run of seed {recorded_seed}, not {seed}")
            resume = True
        else:                                   # stopped before its first checkpoint
            shutil.rmtree(run_dir)
    if not resume:
        spec = evolve_spec(options)
        engine = make_engine("fast", checkpoint_every=options.get("checkpoint_every", 100_000))
        record = create_run(spec, seed, engine, generations=generations, replay=replay,
                            out=run_dir)
    summary, _ = evolve(record, spec, seed, engine, generations=generations, replay=replay,
                        should_stop=should_stop, resume=resume,
                        plots=options.get("plots", True))
    return summary


def warm_evolve(options_list):
    """Load (or compile) the fast engine's kernels for every spec of the sweep."""
    from evohw.sim.engine.compiled import CompiledEvolution
    from evohw.sim.warm import warm_kernels
    warm_kernels()
    for spec in {json.dumps(evolve_spec(o).to_dict(), sort_keys=True) for o in options_list}:
        CompiledEvolution(SystemSpec.from_dict(json.loads(spec)), 0).run(2)


def warm_worker(items):
    """Prepare a worker: each runner's ``warm`` with the options of its variants (``items``:
    ``[(runner, options), ...]``)."""
    by_runner = {}
    for runner, options in items:
        by_runner.setdefault(runner, []).append(options)
    for runner, options_list in by_runner.items():
        if RUNNERS[runner].warm is not None:
            RUNNERS[runner].warm(options_list)


def local_worker_init(items):
    """Worker initialiser: Ctrl-C reaches the whole process group; the parent alone takes it
    and asks the workers to stop through the stop file. Then the kernels are warmed."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    warm_worker(items)


def run_task(runner, options, seed, run_dir, stop_file):
    """One run in a worker: the runner's result, with the task's seconds and the worker."""
    def should_stop():
        return os.path.exists(stop_file)

    if should_stop():
        return dict(interrupted=True, started=False)
    t0 = time.perf_counter()
    result = dict(RUNNERS[runner].run(dict(options), seed, Path(run_dir), should_stop))
    result["task_s"] = round(time.perf_counter() - t0, 3)
    result["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    return result


#: The runners (a new one is one more line).
register_runner("evolve", run_evolve, check=evolve_spec, warm=warm_evolve)
register_runner("software-ga", swga.sweep_run, check=swga.check_sweep_options,
                warm=swga.sweep_warm)
