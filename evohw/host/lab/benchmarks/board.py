"""Benchmark of the board: the clocks an evolution to 300 s takes on the board with the
incremental evaluation and with the plain one (every offspring from reset), seeds 1-10.

The simulated board is built with the real board's UART divisor (1 Mbaud from 25 MHz), so its
clocks include the line: the whole per-generation log goes out in log packets while it
evolves, and the count stops only when the last one is on the line. Incremental runs are
simulated cycle-accurately to 300 s. A plain run of a slow seed takes billions of clocks (hours
here), so plain clocks come from the exact log (the fast engine's: the same as the board's) by
the plain control unit's cost per generation, ``P * fitness + rate + PLAIN_OVERHEAD + P - 1``
(P the system's clocks a step: 2 on the default, two-stage board); the
benchmark checks that model against a plain run simulated cycle-accurately on the fastest seed
and prints both.
"""

import statistics
import time

from evohw.host.lab.benchmarks.figure import Figure
from evohw.host.board.link import BoardLink
from evohw.host.board.program import run_on_board
from evohw.params.board import BAUD, CLOCK_HZ, BoardSpec, board_divisor
from evohw.sim.engine.compiled import CompiledEvolution
from evohw.sim.toolchain.uart_bridge import build_bridge, start_bridge

__all__ = ["run", "run_simulated", "plain_clocks", "PLAIN_OVERHEAD"]

#: Clocks of the plain control unit per generation besides the steps and the mutation's
#: points (mutate, its wait, the simulation reset, settling, the decision, the log entry):
#: measured on the simulated board (seeds 1 and 2, 2,000 generations: 6.9 a generation, a
#: step a clock); a board whose steps take P clocks waits P - 1 more a generation to settle
#: (the two-stage board's seed 1 to 300 s: 7.6 a generation; trace seed 7: 8.2).
PLAIN_OVERHEAD = 7
SEEDS = range(1, 11)


def plain_clocks(log, step_period=1):
    """Board clocks of a plain evolution with this per-generation log (model) on a board whose
    simulation steps every ``step_period`` clocks."""
    return sum(step_period * e["fitness"] + (e["rate"] or 0) + PLAIN_OVERHEAD + step_period - 1
               for e in log)


def run_simulated(bridge, spec, seed, evaluation, **options):
    """The summary of one run of the host program on a simulated board's bridge program
    (no replay; ``options`` for :func:`run_on_board`), with its wall time as
    ``bench_wall_s``."""
    process, port = start_bridge(bridge, max_seconds=24 * 3600)
    try:
        with BoardLink(f"socket://127.0.0.1:{port}", BAUD) as link:
            t0 = time.perf_counter()
            summary, _ = run_on_board(link, spec.system_spec(), seed, replay=False,
                                      evaluation=evaluation, **options)
            summary["bench_wall_s"] = time.perf_counter() - t0
            return summary
    finally:
        process.communicate(timeout=60)


def _calibration_figures(calibration, seeds, print_rows=True):
    spec = BoardSpec(divisor=board_divisor(BAUD), timeout=CLOCK_HZ // 100,
                     calibration=calibration)
    bridge = build_bridge(spec)
    rows = []
    for seed in seeds:
        engine = CompiledEvolution(spec.system_spec(), seed)
        engine.run()
        board = run_simulated(bridge, spec, seed, "incremental")
        if (board["generations"], board["best_fitness_ms"]) != (engine.generation, engine.best):
            raise AssertionError(f"seed {seed}: the board ended at generation "
                                 f"{board['generations']}, the fast engine at "
                                 f"{engine.generation}")
        plain = plain_clocks(engine.log, spec.system_spec().step_period)
        rows.append(dict(seed=seed, generations=engine.generation, incremental=board["cycles"],
                         plain=plain, wall=board["bench_wall_s"],
                         steps=board["steps_simulated"]))
        if print_rows:
            print(f"  {calibration} seed {seed}: {engine.generation:,} generations, "
                  f"incremental {board['cycles']:,} clocks ({board['bench_wall_s']:.1f} s "
                  f"simulated), plain {plain:,} clocks, {plain / board['cycles']:.1f}x",
                  flush=True)
    # the plain model against a plain run simulated cycle-accurately (the shortest seed)
    check = min(rows, key=lambda r: r["plain"])
    measured = run_simulated(bridge, spec, check["seed"], "plain")["cycles"]
    inc = sum(r["incremental"] for r in rows)
    plain = sum(r["plain"] for r in rows)
    gens = sum(r["generations"] for r in rows)
    ratios = [r["plain"] / r["incremental"] for r in rows]
    first = rows[0]
    name = f"{calibration} calibration"
    return [
        Figure(f"{name}: seed {first['seed']} to 300 s, incremental", first["incremental"],
               "clocks", f"{first['incremental'] / CLOCK_HZ:.2f} s at 25 MHz, "
                         f"{first['generations']:,} generations, the log at 1 Mbaud"),
        Figure(f"{name}: seed {first['seed']} to 300 s, plain", first["plain"], "clocks",
               f"{first['plain'] / CLOCK_HZ:.1f} s at 25 MHz (model)"),
        Figure(f"{name}: seeds {seeds[0]}-{seeds[-1]}, incremental", inc, "clocks",
               f"{gens:,} generations; {(inc - sum(r['steps'] for r in rows)) / gens:.0f} "
               f"clocks a generation besides the steps simulated"),
        Figure(f"{name}: seeds {seeds[0]}-{seeds[-1]}, plain", plain, "clocks", "model"),
        Figure(f"{name}: plain / incremental, all seeds", plain / inc, "x",
               "per seed: " + ", ".join(f"{x:.0f}" for x in ratios)),
        Figure(f"{name}: plain / incremental, median seed", statistics.median(ratios), "x"),
        Figure(f"{name}: simulated board, seed {first['seed']} to 300 s", first["wall"], "s",
               "wall time, Verilator, one core"),
        Figure(f"{name}: plain model / plain simulated, seed {check['seed']}",
               check["plain"] / measured, "x",
               f"{check['plain']:,} against {measured:,} clocks cycle-accurate"),
    ]


def run(quick):
    figures = _calibration_figures("trace", list(SEEDS))
    # the thesis' difficulty: seeds 1-10 take 3.26 M generations (about 40 minutes here)
    figures += _calibration_figures("evolution", [1] if quick else list(SEEDS))
    return figures
