"""Benchmark of the incremental evaluation under the control program: the clocks and wall time
of an evolution to 300 s on the Verilated ch.9 system (make sim's: the combinational vFPGA, a
step every clock), with the incremental evaluation unit and with the plain evaluation (every
offspring from reset), seeds 1-10, beside the board's (the bench-board record).

Incremental runs are simulated cycle-accurately to 300 s, each checked against the fast engine
(generations, best fitness, steps simulated and neutral offspring). A plain run of a slow seed
takes billions of clocks (hours here), so plain clocks come from the exact log (the fast
engine's, which is the control program's) by the control program's cost of a plain
generation, :func:`plain_clocks`; the benchmark checks that count against seed 1 run plain
cycle-accurately and prints both.
"""

import asyncio
import json
import statistics
import time

from evohw.host.access.verilator import VerilatedAccess
from evohw.host.engines.program_run import run_evolution
from evohw.host.lab.benchmarks.figure import Figure
from evohw.params.paths import SOURCE_CHECKOUT
from evohw.params.systems import system_spec
from evohw.sim.engine.compiled import CompiledEvolution

__all__ = ["run", "plain_clocks", "SEEDS", "SPEC", "PLAIN_START"]

SEEDS = range(1, 11)
#: make sim's system: the ch.9 system with the combinational vFPGA (a step every clock)
SPEC = system_spec("ch9", vfpga="combinational")
#: Clocks of a plain evolution besides its generations' (the seed load, the GA reset's fill of
#: the random parent, generation 0's reset and wait): measured on the Verilated system (seeds
#: 1-3, 3,000 generations each, gave 815 each).
PLAIN_START = 815


def plain_clocks(log):
    """Clocks of a plain evolution with this per-generation log on the Verilated system under
    the control program: each generation's steps, its mutation's points (the GA unit takes a
    clock a point), two clocks of commands besides and two for a replace."""
    return PLAIN_START + sum(
        e["fitness"] + (e["rate"] or 0) + (2 if e["generation"] else 0)
        + (2 if e["generation"] and e["accepted"] else 0) for e in log)


def _evolve(seed, evaluation):
    """(summary, log, wall seconds) of seed ``seed`` to 300 s on the Verilated system."""
    access = VerilatedAccess(SPEC, evaluation)
    t0 = time.perf_counter()
    program, summary, _ = asyncio.run(run_evolution(access, SPEC, seed=seed, replay=False))
    return summary, program.log, time.perf_counter() - t0


def _board_figures():
    """The board's figures to 300 s (evolution calibration) from the bench-board record,
    named with the commit they were measured at; none if there is no record."""
    if SOURCE_CHECKOUT is None:
        return []
    path = SOURCE_CHECKOUT / "docs" / "results" / "bench-board.json"
    if not path.exists():
        return []
    record = json.loads(path.read_text())
    where = f"the bench-board record, measured at {record['commit'][:7]} on " \
            f"{record['date'][:10]} (the simulated board, its log at 1 Mbaud)"
    wanted = ("evolution calibration: seed 1 to 300 s, incremental",
              "evolution calibration: seeds 1-10, incremental",
              "evolution calibration: seeds 1-10, plain")
    return [Figure(f"board, {f['name'].removeprefix('evolution calibration: ')}", f["value"],
                   f["unit"], where)
            for f in record["figures"] if f["name"] in wanted]


def run(quick):
    seeds = [1] if quick else list(SEEDS)
    rows = []
    for seed in seeds:
        engine = CompiledEvolution(SPEC, seed)
        engine.run()
        summary, log, wall = _evolve(seed, "incremental")
        got = (summary["generations"], summary["best_fitness_ms"], summary["steps_simulated"],
               summary["neutral_offspring"])
        expected = (engine.generation, engine.best, engine.stats.steps_simulated,
                    engine.stats.neutral)
        if got != expected:
            raise AssertionError(f"seed {seed}: the Verilated system gave (generations, best, "
                                 f"steps, neutral) {got}, the fast engine {expected}")
        rows.append(dict(seed=seed, generations=engine.generation, incremental=summary["cycles"],
                         wall=wall, plain=plain_clocks(log), steps=summary["steps_simulated"]))
        del log
        print(f"  seed {seed}: {engine.generation:,} generations, incremental "
              f"{summary['cycles']:,} clocks in {wall:.1f} s, plain {rows[-1]['plain']:,} "
              f"clocks (count), {rows[-1]['plain'] / summary['cycles']:.1f}x", flush=True)
    first = rows[0]
    plain, plain_log, plain_wall = _evolve(first["seed"], "plain")
    measured = plain["cycles"]
    counted = plain_clocks(plain_log)
    inc = sum(r["incremental"] for r in rows)
    plain_sum = sum(r["plain"] for r in rows)
    gens = sum(r["generations"] for r in rows)
    ratios = [r["plain"] / r["incremental"] for r in rows]
    span = f"seeds {seeds[0]}-{seeds[-1]}"
    over_seeds = [
        Figure(f"{span}, incremental", inc, "clocks",
               f"{gens:,} generations; {(inc - sum(r['steps'] for r in rows)) / gens:.0f} "
               f"clocks a generation besides the steps simulated"),
        Figure(f"{span}, plain", plain_sum, "clocks", "counted from the log"),
        Figure(f"{span}: wall time, incremental", sum(r["wall"] for r in rows), "s",
               "per seed: " + ", ".join(f"{r['wall']:.0f}" for r in rows)),
        Figure(f"plain / incremental, {span}", plain_sum / inc, "x",
               "per seed: " + ", ".join(f"{x:.1f}" for x in ratios)),
        Figure("plain / incremental, median seed", statistics.median(ratios), "x"),
    ] if len(rows) > 1 else []
    return [
        Figure(f"seed {first['seed']} to 300 s, incremental", first["incremental"], "clocks",
               f"{first['generations']:,} generations, {first['steps']:,} steps simulated"),
        Figure(f"seed {first['seed']} to 300 s, plain", measured, "clocks",
               "cycle-accurate"),
        Figure(f"seed {first['seed']}: wall time, incremental", first["wall"], "s",
               "Verilator, one core, the control program in Python"),
        Figure(f"seed {first['seed']}: wall time, plain", plain_wall, "s",
               "Verilator, one core"),
        Figure(f"seed {first['seed']}: plain / incremental", ratios[0], "x"),
        Figure(f"seed {first['seed']}: clocks a generation besides the steps simulated",
               (first["incremental"] - first["steps"]) / first["generations"], "clocks",
               "the walk, the commands and the mutation"),
        *over_seeds,
        Figure(f"plain count / plain simulated, seed {first['seed']}", counted / measured, "x",
               f"{counted:,} against {measured:,} clocks cycle-accurate"),
        *_board_figures(),
    ]
