"""Why evohw's ch.8 system needs 65-180x fewer generations than the thesis reports, with the
evidence (docs/thesis-figures.md, ch.8 generations to success).

``python -m evohw.host.lab.studies.ch8_generations`` prints, for the 1 ms and 2 ms systems:

* the share of *random* fixed-layer chromosomes (and of uniformly random tables) that already
  balance for the whole 500 s, and the number of table cells such a solver's run visits (its
  limit cycle);
* the generations to success of the GA (median and range over seeds), beside ``1 / share``,
  the generations a search that drew a fresh random chromosome every generation would need;
* the same for the reconstructions the thesis' text allows: the real beam's travel of
  +-1,350,000 (the beam starting at its top), and a ball start from which an unmoving beam lets
  the ball reach the right end-stop after about 600 ms.

Every figure comes from the bit-exact models (:func:`evohw.sim.beam.fast.table_fitness` of
:func:`evohw.sim.vfpga.fast.equivalent_tables`, the fast engine), seeded.
"""

import argparse
import statistics
from dataclasses import dataclass

import numpy as np

from evohw.params.sensors import TABLE_SIZE, flat_index
from evohw.params.systems import CH8_PULSE_MS, system_spec
from evohw.sim.beam.fast import table_fitness, table_trace
from evohw.sim.engine.compiled import CompiledEvolution
from evohw.sim.vfpga.fast import equivalent_tables

__all__ = ["RECONSTRUCTIONS", "reconstruct", "start_x_for_roll", "solver_share",
           "cells_visited", "generations_to_success", "Finding", "analyse", "main"]

#: The real beam's travel the thesis gives (the model's is +-900,000).
THESIS_TRAVEL = 1_350_000
#: The thesis: at the start of its ch.8 experiments an unmoving beam let the ball reach the right
#: end-stop after about this many ms.
THESIS_UNMOVING_MS = 600

#: name -> what it changes
RECONSTRUCTIONS = {
    "default": "the SPEC's system (the ch.9 calibration, beam travel +-900,000)",
    "travel": "beam travel +-1,350,000, the beam starting at its top",
    "start-600": "the ball starting where an unmoving beam loses it at the right end-stop "
                 "after 600 ms",
    "travel+start-600": "both",
}


def start_x_for_roll(beam, ms):
    """The start x (the right-most one) from which the ball, the beam held still at its start,
    passes the right end-stop within ``ms`` ms (bisection on :func:`table_fitness`)."""
    hold = np.ones(TABLE_SIZE, np.uint8)              # motor 1 holds the beam at +limit
    lo, hi = beam.stop_left + 1, beam.stop_right - 1
    if table_fitness(beam.with_(start_x=lo), hold) <= ms:
        raise ValueError(f"no start x rolls for longer than {ms} ms")
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if table_fitness(beam.with_(start_x=mid), hold) > ms:
            lo = mid
        else:
            hi = mid
    return hi


def reconstruct(spec, name):
    """``spec`` (a ch.8 system) with reconstruction ``name`` of :data:`RECONSTRUCTIONS`."""
    if name not in RECONSTRUCTIONS:
        raise ValueError(f"unknown reconstruction {name!r}; expected one of "
                         f"{', '.join(RECONSTRUCTIONS)}")
    beam = spec.beam
    if "travel" in name:
        beam = beam.with_(limit=THESIS_TRAVEL, start_b=THESIS_TRAVEL)
    if "start-600" in name:
        beam = beam.with_(start_x=start_x_for_roll(beam, THESIS_UNMOVING_MS))
    return spec.with_(beam=beam)


def solver_share(spec, chromosomes):
    """Fitness (ms) of each chromosome (rows of the system's 704 configuration bits) and the
    share that reach the target."""
    tables = equivalent_tables(spec.controller, chromosomes).reshape(len(chromosomes), TABLE_SIZE)
    fitness = np.array([table_fitness(spec.beam, t) for t in tables], np.int64)
    return fitness, float((fitness >= spec.target_ms).mean())


def cells_visited(spec, table):
    """Distinct table cells a controller's run from reset visits: all of it, and its second
    half (the limit cycle it settles in)."""
    run = table_trace(spec.beam, table)
    cells = flat_index(run["ball"], run["beam"], run["speed"])
    return len(np.unique(cells)), len(np.unique(cells[len(cells) // 2:]))


def generations_to_success(spec, seeds, max_generations=3_000_000):
    """Generations to the target per seed (the fast engine; inf when not reached)."""
    out = []
    for seed in seeds:
        engine = CompiledEvolution(spec, seed)
        engine.run(max_generations)
        out.append(engine.log[-1]["generation"] if engine.best >= spec.target_ms
                   else float("inf"))
    return out


@dataclass
class Finding:
    system: str
    reconstruction: str
    unmoving_ms: int            # the beam held still (motor 1): ms to the right end-stop
    wrong_way_ms: int           # the beam driven the wrong way (motor 0): ms to the left one
    random_median_ms: float     # median fitness of random fixed-layer chromosomes
    random_share: float         # random fixed-layer chromosomes that reach the target
    table_share: float          # uniformly random tables that do
    cells_median: float         # cells a random solver's run visits (median)
    cells_cycle_min: int        # fewest cells of a solver's limit cycle
    generations: list           # GA generations to success per seed


def analyse(pulse_ms, reconstruction="default", *, samples=4000, seeds=range(1, 11), seed=0):
    spec = reconstruct(system_spec("ch8", pulse_ms=pulse_ms), reconstruction)
    rng = np.random.default_rng(seed)
    chromosomes = rng.integers(0, 2, (samples, spec.units * spec.config_bits), dtype=np.uint8)
    fitness, share = solver_share(spec, chromosomes)
    tables = rng.integers(0, 2, (samples, TABLE_SIZE), dtype=np.uint8)
    table_share = float(np.mean([table_fitness(spec.beam, t) >= spec.target_ms
                                 for t in tables]))
    solvers = equivalent_tables(spec.controller, chromosomes[fitness >= spec.target_ms]
                                ).reshape(-1, TABLE_SIZE)
    visits = [cells_visited(spec, t) for t in solvers]
    return Finding(spec.name, reconstruction,
                   table_fitness(spec.beam, np.ones(TABLE_SIZE, np.uint8)),
                   table_fitness(spec.beam, np.zeros(TABLE_SIZE, np.uint8)),
                   float(np.median(fitness)), share, table_share,
                   statistics.median(v[0] for v in visits) if visits else float("nan"),
                   min((v[1] for v in visits), default=0),
                   generations_to_success(spec, seeds))


def markdown(findings):
    lines = ["| system | reconstruction | unmoving beam | wrong way | random circuits: median "
             "fitness | solving | random tables solving | 1 / share | GA generations, median "
             "(range) | cells visited (cycle min) |", "|---|---|---|---|---|---|---|---|---|---|"]
    for f in findings:
        g = f.generations
        inv = f"{1 / f.random_share:,.0f}" if f.random_share else "-"
        lines.append(f"| {f.system} | {f.reconstruction} | {f.unmoving_ms:,} ms | "
                     f"{f.wrong_way_ms:,} ms | {f.random_median_ms:,.0f} ms | "
                     f"{f.random_share:.2%} | {f.table_share:.2%} | "
                     f"{inv} | {statistics.median(g):,.0f} ({min(g):,}-{max(g):,}) | "
                     f"{f.cells_median:.0f} ({f.cells_cycle_min}) |")
    return "\n".join(lines)


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m evohw.host.lab.studies.ch8_generations",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=4000,
                        help="random chromosomes and tables per system (default 4000)")
    parser.add_argument("--seeds", type=int, default=10, help="GA seeds 1..N (default 10)")
    args = parser.parse_args(argv)
    findings = [analyse(p, r, samples=args.samples, seeds=range(1, args.seeds + 1))
                for p in CH8_PULSE_MS for r in RECONSTRUCTIONS]
    print(markdown(findings))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
