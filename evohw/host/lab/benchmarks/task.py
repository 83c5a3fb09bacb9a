"""The task API's speed (docs/task.md): evaluations per second of ``evohw.task`` for a batch of
1,000 random RAM tables, against the bare compiled fitness it calls and the fast engine's own
rate of evaluations, all in one run, on both calibrations."""

import time

import numpy as np

from evohw.host.lab.benchmarks.figure import Figure
from evohw.host.tasks import make_task
from evohw.params.systems import system_spec
from evohw.sim.beam.fast import table_fitnesses
from evohw.sim.engine.compiled import CompiledEvolution

BATCH = 1000


def _rate(fn, n, repeats):
    fn()                                                   # compiled outside the timing
    t0 = time.perf_counter()
    for _ in range(repeats):
        fn()
    return n * repeats / (time.perf_counter() - t0)


def _engine_rate(spec, generations):
    engine = CompiledEvolution(spec.with_(beam=spec.beam.with_(max_fitness=spec.target_ms)), 1)
    engine.run(20)
    t0, g0 = time.perf_counter(), engine.generation
    engine.run(g0 + generations)
    return (engine.generation - g0) / (time.perf_counter() - t0)


def run(quick):
    repeats = 2 if quick else 5
    figures = []
    for cal in ("evolution", "trace"):
        tables = np.random.default_rng(0).integers(0, 2, (BATCH, 570), dtype=np.uint8)
        spec = system_spec("ch9", controller="ram-table", calibration=cal)
        fresh = lambda: make_task("ch9", calibration=cal, cache=False).evaluate(tables)  # noqa
        figures += [
            Figure(f"{cal}: task.evaluate, 1,000 tables", _rate(fresh, BATCH, repeats),
                   "evaluations/s", "evohw.task('ch9', cache=False), random RAM tables"),
            Figure(f"{cal}: bare compiled fitness", _rate(
                lambda: table_fitnesses(spec.beam, tables), BATCH, repeats), "evaluations/s",
                "evohw.sim.beam.fast.table_fitnesses on the same batch"),
            Figure(f"{cal}: fast engine's own rate", _engine_rate(
                spec, 20_000 if quick else 200_000), "evaluations/s",
                "CompiledEvolution, ram-table, generations after the 20th (shortcuts on)"),
        ]
    return figures
