"""Random search, the baseline every search method must beat: controllers drawn uniformly (a
RAM table's 570 bits, or a vFPGA chromosome's 383 / 704) and scored by the task's own exact
fitness until one reaches the target or the budget is spent.

With a share ``p`` of random controllers that already reach the target, random search needs
about ``1 / p`` evaluations; where ``p`` is not small, a method that needs more than that has
learnt nothing the plant did not give away (docs/study.md). The sweep runner ``random-search``
records one run per seed; ``share_reaching`` of a set of runs is their successes over all their
evaluations (the maximum-likelihood estimate of ``p`` for a geometric count).
"""

import json
import time
from pathlib import Path

import numpy as np

from evohw.host.records.files import write_json_atomic
from evohw.params.systems import system_spec
from evohw.sim.engine.chromosome_task import ChromosomeTask

__all__ = ["random_search", "SWEEP_OPTIONS", "check_sweep_options", "sweep_run", "BATCH"]

#: Controllers drawn and scored at a time (checked against the stop request between batches).
BATCH = 1000
#: The options of the sweep's "random-search" runner.
SWEEP_OPTIONS = ("controller", "step", "target_ms", "calibration", "budget")


def _spec(options):
    return system_spec("ch9", **{k: options[k] for k in SWEEP_OPTIONS[:-1] if k in options})


def random_search(seed, *, budget=200_100, should_stop=None, **spec_options):
    """Draw uniformly random chromosomes of the ch.9 controller (``spec_options``: controller,
    step, target_ms, calibration) from ``seed`` until one reaches the target or ``budget``
    evaluations are spent. Returns the run's result (``evaluations`` counts every draw up to
    and including the first that reaches the target)."""
    if isinstance(budget, bool) or not isinstance(budget, int) or budget < 1:
        raise ValueError(f"budget: expected a positive integer, got {budget!r}")
    spec = system_spec("ch9", **spec_options)
    task = ChromosomeTask(spec)
    rng = np.random.default_rng(seed)
    t0 = time.perf_counter()
    evaluations, best, success = 0, 0, False
    while evaluations < budget and not success:
        if should_stop is not None and should_stop():
            return dict(interrupted=True, seed=seed, evaluations=evaluations)
        n = min(BATCH, budget - evaluations)
        fitness = task.evaluate(rng.integers(0, 2, (n, task.shape[0]), dtype=np.uint8))[:, 0]
        hits = np.flatnonzero(fitness >= spec.target_ms)
        if hits.size:
            success = True
            evaluations += int(hits[0]) + 1
            best = int(fitness[hits[0]])
        else:
            evaluations += n
            best = max(best, int(fitness.max()))
    return dict(method="random search", seed=seed, system=spec.name,
                controller=spec.controller, calibration=spec.beam.calibration,
                target_ms=spec.target_ms, success=success, evaluations=evaluations,
                generations=evaluations, best_fitness_ms=best,
                wall_s=round(time.perf_counter() - t0, 4))


def check_sweep_options(options):
    """Refuse a "random-search" variant's options this runner does not take, naming the key."""
    unknown = sorted(set(options) - set(SWEEP_OPTIONS))
    if unknown:
        raise ValueError(f"unknown key {unknown[0]!r} (the random-search runner takes: "
                         f"{', '.join(SWEEP_OPTIONS)})")
    try:
        _spec(options)
    except ValueError as exc:
        raise ValueError(f"random-search: {exc}") from None
    budget = options.get("budget", 1)
    if isinstance(budget, bool) or not isinstance(budget, int) or budget < 1:
        raise ValueError(f"key 'budget': expected a positive integer, got {budget!r}")


def sweep_run(options, seed, run_dir, should_stop):
    """The sweep runner: one search, its result kept in ``run_dir/summary.json`` (a finished
    one is returned as it is; a stopped one starts again: it holds nothing worth keeping)."""
    path = Path(run_dir) / "summary.json"
    if path.exists():
        return json.loads(path.read_text())
    result = random_search(seed, should_stop=should_stop, **options)
    if not result.get("interrupted"):
        write_json_atomic(path, result)
    return result
