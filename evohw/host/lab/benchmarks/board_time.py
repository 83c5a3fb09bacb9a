"""Benchmark of the default board's time to a 300 s controller at its core clock (the
bitstream's 25 MHz): seed 1, and the median of seeds 1-10, beside the thesis' 110 s a run at
50 MHz (docs/board.md, Timing margin).

The clocks are the simulated board's, cycle-accurate, built with the real board's UART divisor
(1 Mbaud from 25 MHz), so they include the log on the line. Simulating all ten seeds takes
hours here (the median seed needs about 100,000 generations), so the median is found as
follows:
- the fast engine runs each seed (seconds): its generations and the steps the incremental
  evaluation simulates, which are the board's (tests/test_board_sim.py);
- the seeds are ranked by ``2 * steps + k * generations``, the two-stage board's cost (a
  resumed step takes 2 clocks, a generation about ``k`` besides);
- seed 1 and the two middle seeds of that ranking are simulated cycle-accurately, and ``k`` is
  fitted to each. The ranking is taken as found only if it is the same for every ``k`` between
  the smallest and largest fitted (it is refused otherwise, naming the seeds that swap), so the
  median is the mean of two measured runs.
"""

import statistics

from evohw.hdl.board.targets import get_target
from evohw.host.lab.benchmarks.board import run_simulated
from evohw.host.lab.benchmarks.figure import Figure
from evohw.params.thesis import CH9_CLOCK_HZ, CH9_RUN_SECONDS
from evohw.sim.engine.compiled import CompiledEvolution
from evohw.sim.toolchain.uart_bridge import build_bridge

__all__ = ["run", "SEEDS", "rank", "median_seeds", "stable_middle"]

SEEDS = tuple(range(1, 11))


def rank(runs, k):
    """The seeds of ``runs`` (seed -> (generations, steps)) by ``2 * steps + k * generations``."""
    return sorted(runs, key=lambda s: (2 * runs[s][1] + k * runs[s][0], s))


def median_seeds(order):
    """The one or two seeds of a ranking whose clocks make its median."""
    n = len(order)
    return (order[n // 2],) if n % 2 else (order[n // 2 - 1], order[n // 2])


def stable_middle(runs, ks):
    """The median seeds of ``runs`` (seed -> (generations, steps)) for every clock cost a
    generation may have between the least and the most of ``ks``; ValueError when the two
    ends rank them differently (the median would then depend on unmeasured clocks)."""
    low, high = rank(runs, min(ks)), rank(runs, max(ks))
    if set(median_seeds(low)) != set(median_seeds(high)):
        raise ValueError(f"the median seeds depend on the clocks a generation takes "
                         f"({min(ks):.0f} to {max(ks):.0f}): {low} against {high}")
    return median_seeds(low)


def run(quick):
    board = get_target("ulx3s")                # the default board, at its core clock
    spec = board.spec()
    clock_hz = board.core_hz
    engine = {}
    for seed in SEEDS:
        e = CompiledEvolution(spec.system_spec(), seed)
        e.run()
        engine[seed] = (e.generation, e.stats.steps_simulated)
    # a first ranking with the cost a generation has besides its steps on the combinational
    # board (bench-board: 286 clocks); refined below by the measured runs
    guess = median_seeds(rank(engine, 287))
    bridge = build_bridge(spec)
    measured = {}
    for seed in dict.fromkeys((1, *guess)):
        r = run_simulated(bridge, spec, seed, "incremental")
        if (r["generations"], r["steps_simulated"]) != engine[seed]:
            raise AssertionError(f"seed {seed}: the board ended at {r['generations']:,} "
                                 f"generations and {r['steps_simulated']:,} steps, the fast "
                                 f"engine at {engine[seed][0]:,} and {engine[seed][1]:,}")
        measured[seed] = r["cycles"]
        print(f"  seed {seed}: {r['generations']:,} generations, {r['cycles']:,} clocks "
              f"({r['cycles'] / clock_hz:.2f} s at {clock_hz / 1e6:g} MHz; "
              f"{r['bench_wall_s']:.0f} s simulated)", flush=True)
    ks = [(measured[s] - 2 * engine[s][1]) / engine[s][0] for s in measured]
    middle = stable_middle(engine, ks)
    if set(middle) - set(measured):
        raise AssertionError(f"the median seeds are {middle}, not the {guess} simulated")
    median = statistics.mean(measured[s] for s in middle)
    gens = statistics.median(engine[s][0] for s in SEEDS)
    thesis = f"the thesis: about {CH9_RUN_SECONDS} s a run at {CH9_CLOCK_HZ / 1e6:g} MHz"
    return [
        Figure("seed 1 to 300 s", measured[1], "clocks",
               f"{engine[1][0]:,} generations, cycle-accurate"),
        Figure(f"seed 1 to 300 s at {clock_hz / 1e6:g} MHz", measured[1] / clock_hz, "s",
               thesis),
        Figure("median of seeds 1-10 to 300 s", median, "clocks",
               f"seeds {' and '.join(map(str, middle))} cycle-accurate, the middle of the ten "
               f"ranked by the fast engine's steps and generations"),
        Figure(f"median of seeds 1-10 to 300 s at {clock_hz / 1e6:g} MHz", median / clock_hz,
               "s", f"{thesis}; seeds 1-10 take a median of {gens:,.0f} generations"),
        Figure("clocks a generation besides twice its steps", statistics.mean(ks), "clocks",
               "fitted on " + ", ".join(f"seed {s}: {k:.1f}" for s, k in zip(measured, ks))),
    ]
