"""Benchmark of the board's vFPGA variants under the incremental evaluation: the clocks the
combinational board and the two-stage board (a step every 2 clocks, docs/board.md) take for
the same evolution, seeds 1-3 to 2,000 generations on the simulated board. Both must end with
the same generations, best and steps simulated (the same log); the two-stage board's extra
clocks are the resumed steps' second clock and the walk's longer pipeline."""

from evohw.host.lab.benchmarks.board import run_simulated
from evohw.host.lab.benchmarks.figure import Figure
from evohw.params.board import BoardSpec
from evohw.sim.toolchain.uart_bridge import build_bridge

__all__ = ["run", "SEEDS", "GENERATIONS"]

SEEDS = (1, 2, 3)
GENERATIONS = 2000
VARIANTS = ("combinational", "two-stage")


def run(quick):
    seeds = SEEDS[:1] if quick else SEEDS
    boards = {v: BoardSpec(vfpga=v) for v in VARIANTS}
    bridges = {v: build_bridge(board) for v, board in boards.items()}
    figures, totals = [], dict.fromkeys(VARIANTS, 0)
    for seed in seeds:
        runs = {v: run_simulated(bridges[v], boards[v], seed, "incremental",
                                 max_generations=GENERATIONS) for v in VARIANTS}
        same = {(r["generations"], r["best_fitness_ms"], r["steps_simulated"])
                for r in runs.values()}
        if len(same) != 1:
            raise AssertionError(f"seed {seed}: the variants evolved differently: {runs}")
        comb, two = (runs[v]["cycles"] for v in VARIANTS)
        steps = runs["two-stage"]["steps_simulated"]
        for v in VARIANTS:
            totals[v] += runs[v]["cycles"]
        print(f"  seed {seed}: combinational {comb:,} clocks, two-stage {two:,} "
              f"({two / comb:.2f}x)", flush=True)
        figures.append(Figure(f"seed {seed}, {GENERATIONS:,} generations: two-stage / "
                              f"combinational clocks", two / comb, "x",
                              f"{two:,} against {comb:,}; {two - comb:,} more for {steps:,} "
                              f"steps simulated"))
    figures.append(Figure(f"seeds {seeds[0]}-{seeds[-1]}: two-stage / combinational clocks",
                          totals["two-stage"] / totals["combinational"], "x",
                          "the same generations, best and steps simulated"))
    return figures
