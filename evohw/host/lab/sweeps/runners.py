"""The runners of `evohw sweep` and what a worker process does with them
(:mod:`evohw.host.lab.sweeps.sweep` has the interface in its documentation).

A runner is one function, registered by name in :data:`RUNNERS` with :func:`register_runner`::

    runner(variant_options: dict, seed: int, run_dir: Path, should_stop) -> dict

It makes (or, when ``run_dir`` holds a stopped run, resumes) one run of ``variant_options`` from
``seed`` in ``run_dir`` and returns its result (``generations``, ``evaluations``, ``success``,
``best_fitness_ms``, ``wall_s``, ...), or a dict with ``interrupted: True`` when ``should_stop``
ended it early. A new runner is one more :func:`register_runner` call at the end of this module
(the workers import it, so they know every runner).
"""

import json
import os
import signal
import socket
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from evohw.host.lab.peers.registry import PEERS, sweep_runner
from evohw.host.lab.sweeps import random_search
from evohw.host.lab.swga import chromosome as swga
from evohw.host.engines.registry import make_engine
from evohw.host.engines.run_options import CHECKPOINT_EVERY, RUN_OPTIONS
from evohw.host.engines.recorded_run import resume_or_create, run_recorded
from evohw.host.records.record import RunRecord
from evohw.host.lab.sweeps import lifetime
from evohw.params.beam import STEPS
from evohw.params.systems import SPEC_OPTIONS, SpecOptionError, SystemSpec, system_spec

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
    "calibration": "the named beam constants (evohw.params.beam.CALIBRATIONS; default: the "
                   "default calibration)",
    "generations": "stop after this many generations after generation 0 (counts as failed)",
    "replay": "also replay and record the final controller (default false: slow)",
    "checkpoint_every": f"checkpoint every N generations (default {CHECKPOINT_EVERY:,})",
    "plots": "draw each run's evolution.png (default true; false: evohw plot DIR draws it later)",
    "control_quality": "also score the best controller on the ch. 7 task (7 starts, 60 s each) "
                       "as lut_7_starts_s (default false; evohw experiment sets it)",
}


def evolve_spec(options):
    """The :class:`evohw.params.systems.SystemSpec` an "evolve" variant's options describe; a
    ValueError names the key that is wrong."""
    unknown = sorted(set(options) - set(EVOLVE_OPTIONS))
    if unknown:
        raise ValueError(f"unknown key {unknown[0]!r} (the evolve runner takes: "
                         f"{', '.join(EVOLVE_OPTIONS)})")
    try:
        spec = system_spec(**{k: options[k] for k in SPEC_OPTIONS if k in options})
    except SpecOptionError as exc:
        raise ValueError(exc.worded(f"key {exc.option!r}")) from None
    for key in ("generations", "checkpoint_every", "replay"):     # as every run checks them
        if key in options:
            RUN_OPTIONS[key].check(options[key], f"key {key!r}")
    for key in ("plots", "control_quality"):
        if not isinstance(options.get(key, False), bool):
            raise ValueError(f"key {key!r}: expected true or false, got {options[key]!r}")
    return spec


def run_evolve(options, seed, run_dir, should_stop):
    """The "evolve" runner: one hardware-GA run on the fast engine, recorded in ``run_dir``
    exactly as :func:`evohw.evolve` records it (the same host functions); a stopped run there
    goes on from its checkpoint, a finished one is returned as it is."""
    run_dir = Path(run_dir)
    engine = make_engine("fast", checkpoint_every=options.get("checkpoint_every"))
    done, run = resume_or_create(run_dir, evolve_spec(options), seed, engine,
                                 generations=options.get("generations"),
                                 replay=options.get("replay", False))
    if done is not None:
        return _with_quality(done, options, run_dir)
    record, spec, seed, engine, generations, replay, resume = run
    summary, _ = run_recorded(record, spec, seed, engine, generations=generations, replay=replay,
                        should_stop=should_stop, resume=resume,
                        plots=options.get("plots", True))
    return _with_quality(summary, options, run_dir)


def _with_quality(summary, options, run_dir):
    """The summary with the best controller's control quality when the variant asks for it."""
    if not options.get("control_quality") or summary.get("interrupted"):
        return summary
    from evohw.sim.engine.quality import control_quality
    record = RunRecord.open(run_dir)
    spec = SystemSpec.from_dict(record.config["config"]["spec"])
    units = np.load(record.path("units.npy"))
    return dict(summary, lut_7_starts_s=control_quality(spec, units))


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


def local_worker_init(items, parent=None):
    """Worker initialiser: Ctrl-C reaches the whole process group; the parent alone takes it
    and asks the workers to stop through the stop file. The worker stops (at its run's next
    safe point) and exits on SIGTERM or when its parent, the sweep (PID ``parent``), dies
    (:mod:`evohw.host.lab.sweeps.lifetime`). Then the kernels are warmed."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    lifetime.bind_to_parent(parent)
    warm_worker(items)


def run_task(runner, options, seed, run_dir, stop_file):
    """One run in a worker: the runner's result, with the task's seconds and the worker."""
    def should_stop():
        return lifetime.stopping() or os.path.exists(stop_file)

    if should_stop():
        return dict(interrupted=True, started=False)
    t0 = time.perf_counter()
    with lifetime.task():
        result = dict(RUNNERS[runner].run(dict(options), seed, Path(run_dir), should_stop))
    result["task_s"] = round(time.perf_counter() - t0, 3)
    result["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    return result


#: The runners (a new one is one more line).
register_runner("evolve", run_evolve, check=evolve_spec, warm=warm_evolve)
register_runner("software-ga", swga.sweep_run, check=swga.check_sweep_options,
                warm=swga.sweep_warm)
register_runner("random-search", random_search.sweep_run,
                check=random_search.check_sweep_options)
# The peers on the same plant, each through its own library (docs/peers.md).
for _peer in PEERS:
    _run, _check = sweep_runner(_peer)
    register_runner(_peer, _run, check=_check)
