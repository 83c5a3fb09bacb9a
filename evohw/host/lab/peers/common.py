"""What every peer shares: its options (the plant's, the budget, its own settings, each checked
and refused by name), the scorer that counts evaluations against the budget and stops at the
first individual that reaches the target, the result, and the sweep runner around it.

A peer is ``run(scorer, rng_seed, settings) -> dict`` (its method's extra result fields); it
calls ``scorer(tables)`` with 570-cell tables and stops when the scorer raises
:class:`Finished`. A sweep run keeps its result in ``run_dir/summary.json``; a stopped run holds
nothing worth keeping and starts again from its seed, which gives the same run (a peer is
reproducible from its seed)."""

import importlib
import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from evohw.host.records.files import write_json_atomic
from evohw.host.tasks import Ch9Task, TaskOptionError

__all__ = ["Peer", "PEERS", "Finished", "Scorer", "PLANT_OPTIONS", "BUDGET", "check_options",
           "run_peer", "sweep_runner", "library"]

#: The plant's options every peer takes (the ch.9 task's) and the budget.
PLANT_OPTIONS = ("calibration", "target_ms", "step", "budget")
#: The study's budget: evaluations per run.
BUDGET = 200_100
EXTRA = "pip install -e '.[peers]'"


class Finished(Exception):
    """The run is over: an individual reached the target, the budget is spent, or a stop was
    asked for."""


def library(module, peer):
    """Import the peer's library, or say which extra installs it."""
    try:
        return importlib.import_module(module)
    except ImportError:
        raise ImportError(f"the {peer} peer needs {module.split('.')[0]}, which is not "
                          f"installed: {EXTRA} (the 'peers' extra)") from None


@dataclass(frozen=True)
class Peer:
    """A registered peer: ``name``, the ``library`` module it needs, the ``representation`` it
    searches, its settings with defaults (``settings``: name -> (default, check, help)), and
    ``run``."""
    name: str
    library: str
    method: str
    representation: str
    run: object
    settings: dict = field(default_factory=dict)


#: name -> :class:`Peer`
PEERS = {}


def register(peer):
    PEERS[peer.name] = peer
    return peer


class Scorer:
    """Scores 570-cell tables through the task, counts every evaluation, and raises
    :class:`Finished` at the first table that reaches the target (counted up to and including
    it), when the budget is spent, or when ``should_stop()`` says so."""

    def __init__(self, task, budget, should_stop=None):
        self.task, self.budget, self.should_stop = task, budget, should_stop
        self.evaluations, self.best, self.success, self.stopped = 0, 0, False, False
        self.calls = 0

    def __call__(self, tables):
        if self.should_stop is not None and self.should_stop():
            self.stopped = True
            raise Finished
        tables = np.asarray(tables, np.uint8).reshape(-1, 570)
        n = min(len(tables), self.budget - self.evaluations)
        fitness = self.task.evaluate_tables(tables[:n])
        self.calls += 1
        hits = np.flatnonzero(fitness >= self.task.goal)
        if hits.size:
            self.evaluations += int(hits[0]) + 1
            self.best, self.success = int(fitness[hits[0]]), True
            raise Finished
        self.evaluations += n
        self.best = max(self.best, int(fitness.max(initial=0)))
        if self.evaluations >= self.budget:
            raise Finished
        return fitness


def _is_int(value, lo=1):
    return not isinstance(value, bool) and isinstance(value, int) and value >= lo


def check_options(name, options):
    """The peer's settings with defaults filled in; a ValueError names a key the peer does not
    take or a bad value. The plant's options are checked by the task."""
    peer = PEERS[name]
    unknown = sorted(set(options) - set(PLANT_OPTIONS) - set(peer.settings))
    if unknown:
        raise ValueError(f"unknown key {unknown[0]!r} (the {name} runner takes: "
                         f"{', '.join((*PLANT_OPTIONS, *peer.settings))})")
    if "budget" in options and not _is_int(options["budget"]):
        raise ValueError(f"key 'budget': expected a positive integer, got {options['budget']!r}")
    try:
        Ch9Task(calibration=options.get("calibration"), target_ms=options.get("target_ms"),
                step=options.get("step"))
    except TaskOptionError as exc:
        raise ValueError(f"{name}: key {exc}") from None
    settings = {}
    for key, (default, check, what) in peer.settings.items():
        value = options.get(key, default)
        if not check(value):
            raise ValueError(f"key {key!r}: expected {what}, got {value!r}")
        settings[key] = value
    library(peer.library, name)
    return settings


def run_peer(name, seed, *, should_stop=None, **options):
    """One run of peer ``name`` from ``seed`` with ``options`` (the plant's, ``budget`` and the
    peer's settings). Returns the result: ``success``, ``evaluations`` (up to and including the
    first table that reached the target), ``best_fitness_ms``, ``wall_s``, ... or
    ``interrupted: True``."""
    settings = check_options(name, options)
    peer = PEERS[name]
    task = Ch9Task(calibration=options.get("calibration"), target_ms=options.get("target_ms"),
                   step=options.get("step"))
    scorer = Scorer(task, options.get("budget", BUDGET), should_stop)
    t0 = time.perf_counter()
    threadpoolctl = library("threadpoolctl", name)
    try:
        # one BLAS thread: pycma's eigendecompositions of small matrices are many times slower
        # on threads that compete with the sweep's other workers
        with threadpoolctl.threadpool_limits(1):
            peer.run(scorer, seed, settings)
    except Finished:
        pass
    extra = getattr(scorer, "result_extra", {})
    if scorer.stopped:
        return dict(interrupted=True, seed=seed, evaluations=scorer.evaluations)
    mod = importlib.import_module(peer.library.split(".")[0])
    return dict(method=peer.method, peer=name, library=peer.library.split(".")[0],
                library_version=getattr(mod, "__version__", None),
                representation=peer.representation, seed=seed, system="ch9",
                calibration=task.params.calibration, target_ms=task.goal,
                success=scorer.success, evaluations=scorer.evaluations,
                generations=scorer.evaluations, batches=scorer.calls,
                best_fitness_ms=scorer.best, wall_s=round(time.perf_counter() - t0, 4),
                settings=settings, **extra)


def sweep_runner(name):
    """The sweep runner of peer ``name``: ``(run, check)`` for
    :func:`evohw.host.lab.sweeps.runners.register_runner`."""
    def run(options, seed, run_dir, should_stop):
        path = Path(run_dir) / "summary.json"
        if path.exists():
            return json.loads(path.read_text())
        result = run_peer(name, seed, should_stop=should_stop, **options)
        if not result.get("interrupted"):
            path.parent.mkdir(parents=True, exist_ok=True)
            write_json_atomic(path, result)
        return result

    def check(options):
        check_options(name, options)

    return run, check


def positive_int(value):
    return _is_int(value)


def probability(value):
    return not isinstance(value, bool) and isinstance(value, (int, float)) and 0 <= value <= 1


def positive_number(value):
    return not isinstance(value, bool) and isinstance(value, (int, float)) and value > 0
