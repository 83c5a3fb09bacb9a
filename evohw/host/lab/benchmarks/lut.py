"""Benchmarks of the lookup-table experiments (thesis ch. 7): evaluation speed, GA time to solve.

Figures: population evaluations per second (beam, pendulum; random tables as in generation 0,
and tables that balance, the expensive case); the beam GA's generations and wall time until a
table holds every catchable start (median over seeds; a run that never solves counts as
infinitely slow), at the thesis' +-12 degree spread, at a +-6 degree spread where every start
can be caught (the thesis' 420 s), and on the virtual FPGAs' ch. 9 task (300 s); the pendulum
GA's best fitness after 200 generations.
"""

import statistics
import time

import numpy as np

from evohw.host.lab.benchmarks.figure import Figure
from evohw.host.lab.swga.ga import PENDULUM_GA, evolve, random_population
from evohw.host.lab.swga.lut_runs import make_task
from evohw.sim.beam.reference import linear_table
from evohw.sim.lut.beam import BeamTask
from evohw.sim.lut.pendulum import PendulumTask

__all__ = ["run"]

_SEEDS = (1, 2, 3, 4, 5)
#: (speeds, pulse ms, start): the thesis' spread, a spread where every start can be caught,
#: and the virtual FPGAs' ch. 9 task (1-bit motor, 8 ms, one start).
_BEAM_CASES = ((2, 4, dict(spread=12.0)), (11, 8, dict(spread=12.0)),
               (2, 4, dict(spread=6.0)), (11, 8, dict(spread=6.0)),
               (2, 8, dict(start="hardware")))
_PENDULUM_GENERATIONS = 200
#: --quick: the two cases every seed solves within a few dozen generations, two seeds, a cap
#: of 100 generations (a case the thesis' spread leaves unsolved costs the full 500 each).
_QUICK_CASES = ((2, 4, dict(spread=6.0)), (2, 8, dict(start="hardware")))
_QUICK_GENERATIONS = 100


def _evaluations_per_s(task, population):
    """Whole-population evaluations per second, and the simulated steps per table."""
    task.evaluate(population[:2])                          # compile outside the timing
    t0 = time.perf_counter()
    per_start = task.evaluate(population)
    return 1 / (time.perf_counter() - t0), per_start.sum() / len(population)


def _throughput(pendulum_best):
    rng = np.random.default_rng(0)
    beam, pend = BeamTask(2, 4), PendulumTask(18)
    figures = []
    cases = [("beam, 100 random tables", beam, random_population(rng, 100, beam.shape)),
             ("beam, 100 balancing tables", beam,
              np.repeat(linear_table()[None] * 10, 100, axis=0)),
             ("pendulum, 100 random tables", pend, random_population(rng, 100, pend.shape)),
             ("pendulum, 100 copies of the evolved best", pend,
              np.repeat(pendulum_best[None], 100, axis=0))]
    for name, task, pop in cases:
        rate, steps = _evaluations_per_s(task, pop)
        unit = "ms" if task is beam else "RK4 steps"
        figures.append(Figure(f"evaluations: {name}", rate, "populations/s",
                              f"{steps:,.0f} simulated {unit} per table, one core"))
    return figures


def _beam_figures(seeds, speeds, pulse_ms, generations=None, **start):
    task, ga = make_task("beam", speeds=speeds, pulse_ms=pulse_ms, **start)
    if generations is not None:
        ga = ga.with_(generations=generations)
    runs = [evolve(task, ga, seed) for seed in seeds]
    solved = sum(r["success"] for r in runs)
    wall = [r["wall_s"] if r["success"] else float("inf") for r in runs]
    gens = [r["generations"] if r["success"] else float("inf") for r in runs]
    where = ("ch. 9 reset" if task.start == "hardware"
             else f"+-{task.starts_deg[-1]:g} deg")
    goal = ("every catchable start" if task.best_possible_s < task.max_s
            else f"{task.max_s:g} s")
    what = f"beam {speeds} speeds / {pulse_ms} ms, {where}: {goal}"
    note = (f"median over seeds {seeds[0]}-{seeds[-1]} (unsolved = inf), solved "
            f"{solved}/{len(seeds)} within {ga.generations} generations; best "
            f"{max(r['best_s'] for r in runs):.3f} of {task.best_possible_s:.3f} s possible")
    return [Figure(f"{what}, wall time", statistics.median(wall), "s", note),
            Figure(f"{what}, generations", statistics.median(gens), "generations", note)]


def _pendulum_figures(generations):
    figures, best = [], None
    for angles in (18, 12):
        task = PendulumTask(angles)
        r = evolve(task, PENDULUM_GA.with_(generations=generations), 1)
        start = r["history"][0]["best_s"]
        figures.append(Figure(f"pendulum +-{angles} deg, best after {r['generations']} "
                              "generations", r["best_s"], "s",
                              f"seed 1, mean over {len(task.goal)} starts (max 300 s); "
                              f"generation 0 best {start:.2f} s; {r['wall_s']:.0f} s wall"))
        if best is None:
            best = r["best"]
    return figures, best


def run(quick):
    seeds = _SEEDS[:2] if quick else _SEEDS
    pendulum, best = _pendulum_figures(15 if quick else _PENDULUM_GENERATIONS)
    cap = _QUICK_GENERATIONS if quick else None
    beam = [f for speeds, pulse_ms, start in (_QUICK_CASES if quick else _BEAM_CASES)
            for f in _beam_figures(seeds, speeds, pulse_ms, generations=cap, **start)]
    return _throughput(best) + beam + pendulum
