"""Benchmarks of the fast engine: stepping rate, time to success over seeds, and what each of
its shortcuts contributes (they are exact, so every variant evolves the same runs)."""

import statistics
import time

import numpy as np

from evohw.host.lab.benchmarks.figure import Figure
from evohw.params.systems import get_system
from evohw.sim.beam.reference import linear_table
from evohw.sim.engine.compiled import (  # the inner loop, timed alone
    CompiledEvolution,
    _clear,
    _simulate,
)
from evohw.sim.engine.planes import ARCH_CODES, decoded_buffers, input_planes, motor_plane

THESIS_SECONDS = 110          # the thesis' ch.9 evolution to 300 s on its 50 MHz FPGA


def _stepping_rate(repeats):
    """Steps per second of the engine's inner loop on a controller that balances for 300 s."""
    spec = get_system("ch9")
    engine = CompiledEvolution(spec, 1)
    args = engine._beam_args
    motor, count, cells, steps, states, order = engine._runs
    table = linear_table(spec.beam).reshape(-1)
    for c in np.flatnonzero(table):
        motor[0, c >> 6] |= np.uint64(1) << np.uint64(c & 63)
    stats = np.zeros(3, np.int64)

    def once():
        _clear(0, count, cells, order)
        return _simulate(0, args[0], args[1], args[2], 0, args, motor, count, cells, steps,
                         states, order, stats)

    once()
    t0 = time.perf_counter()
    for _ in range(repeats):
        assert once() == spec.target_ms
    return repeats * spec.target_ms / (time.perf_counter() - t0)


def _table_rate(n):
    planes = input_planes()
    sel, func, work = decoded_buffers()
    out = np.zeros(9, np.uint64)
    bits = np.random.default_rng(0).integers(0, 2, 383).astype(np.uint8)
    motor_plane(ARCH_CODES["reducing"], bits, planes, sel, func, work, out)
    t0 = time.perf_counter()
    for _ in range(n):
        motor_plane(ARCH_CODES["reducing"], bits, planes, sel, func, work, out)
    return (time.perf_counter() - t0) / n


def _runs(system, seeds, **flags):
    walls, gens, simulated, stepped = [], [], 0, 0
    spec = get_system(system)
    CompiledEvolution(spec, 0, **flags).run(20)                        # compiled outside the timing
    for seed in seeds:
        engine = CompiledEvolution(spec, seed, **flags)
        t0 = time.perf_counter()
        engine.run()
        walls.append(time.perf_counter() - t0)
        gens.append(engine.generation)
        simulated += engine.simulated_ms
        stepped += engine.stats.steps_simulated
    return walls, gens, simulated, stepped


def run(quick):
    seeds = range(1, 6 if quick else 11)
    walls, gens, simulated, stepped = _runs("ch9", seeds)
    median = statistics.median(walls)
    figures = [
        Figure("inner loop", _stepping_rate(3 if quick else 20), "steps/s",
               "one core, a controller balancing 300 s (linear_table)"),
        Figure("controller table", _table_rate(20_000) * 1e6, "us",
               "bit-sliced 570-state motor plane, reducing layer"),
        Figure(f"ch9 median time to 300 s ({len(seeds)} seeds)", median, "s",
               "one core; per seed: " + " ".join(f"{w:.2f}" for w in walls)),
        Figure("ch9 median generations", statistics.median(gens), "generations",
               "per seed: " + " ".join(f"{g:,}" for g in gens)),
        Figure("thesis 50 MHz FPGA / engine", THESIS_SECONDS / median, "x",
               f"thesis: ~{THESIS_SECONDS} s to 300 s"),
        Figure("simulated ms per second", simulated / sum(walls), "ms/s",
               "sum of all fitnesses / wall time (what the evolution accounts for)"),
        Figure("steps actually simulated per second", stepped / sum(walls), "steps/s",
               "the rest are skipped exactly (neutral offspring, resumed runs)"),
    ]
    few = seeds[:3]
    base = sum(_runs("ch9", few, neutral=False, resume=False)[0])
    for label, flags in (("neutral offspring only", dict(resume=False)),
                         ("both shortcuts", {})):
        t = sum(_runs("ch9", few, **flags)[0])
        figures.append(Figure(f"speed-up: {label}", base / t, "x",
                              f"vs no shortcut, seeds {few.start}-{few.stop - 1}: "
                              f"{base:.1f} s -> {t:.1f} s"))
    for system in ("ch8-1ms", "ch8-2ms"):
        w, g, _, _ = _runs(system, seeds)
        figures.append(Figure(f"{system} median time to 500 s", statistics.median(w), "s",
                              f"median {statistics.median(g):,.0f} generations"))
    return figures
