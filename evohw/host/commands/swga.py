"""`evohw swga`: the software GA of thesis ch. 7 (population 100, tournament, two-point
crossover, bit-flip mutation) on a ch.9 controller chromosome, against which the hardware's
mutation-only GA (`evohw evolve`) is compared by evaluations (:mod:`evohw.host.lab.swga.chromosome`)."""

import datetime as _dt
import json
from types import SimpleNamespace

from evohw.host.commands.options import (
    add_json,
    add_run_dir,
    add_system_options,
    number_in,
    positive,
    seed,
    spec_from_args,
)
from evohw.host.lab.swga.chromosome import POPULATION, run_software_ga
from evohw.host.records.interrupts import INTERRUPTED_EXIT, stop_requests
from evohw.host.records.progress import EvolutionProgress
from evohw.host.records.record import DEFAULT_RUNS_DIR
from evohw.host.records.terminal import console as terminal_console

__all__ = ["add_arguments", "run"]


def _population(text):
    value = positive(text)
    if value < 4 or value % 4:
        raise ValueError(f"expected a multiple of 4 (pairs of pairs), got {value}")
    return value


def add_arguments(parser):
    add_system_options(parser, ("controller", "step", "target_ms", "calibration"),
                       help=dict(controller="the chromosome: reducing-layer vFPGA (383 bits), "
                                            "fixed-layer vFPGA (704) or RAM table (570) "
                                            "(default: reducing)"))
    parser.add_argument("--seed", type=seed, required=True, help="seed of the GA (required)")
    parser.add_argument("--population", type=_population, default=POPULATION, metavar="P",
                        help=f"population size, a multiple of 4 (default {POPULATION})")
    parser.add_argument("--gene-rate", type=number_in(0, 1, lo_open=True, what="a probability"),
                        metavar="R",
                        help="probability that a child's bit flips (default 1/L: one bit a "
                             "child on average)")
    parser.add_argument("--generations", type=positive, default=2000, metavar="G",
                        help="stop after G bred generations if not solved (default 2000)")
    add_run_dir(parser, "runs/swga-<controller>-<time>-s<seed>; an interrupted run's "
                        "directory continues it")
    add_json(parser, "the summary")


def run(args):
    spec = spec_from_args(args)
    args.controller = spec.controller
    out = args.out
    if out is None:
        stamp = _dt.datetime.now(_dt.timezone.utc).strftime("%Y%m%dT%H%M%S")
        out = DEFAULT_RUNS_DIR / f"swga-{args.controller}-{stamp}-s{args.seed}"
    console = terminal_console(stderr=args.json, soft_wrap=True)
    console.print(f"run directory: {out}")
    ga = SimpleNamespace(name="the software GA", cycles=None)
    with stop_requests() as stop, EvolutionProgress(console, spec, ga,
                                                    args.generations) as progress:
        def on_generation(entry):
            progress.update(dict(generation=entry["generation"],
                                 best=int(round(entry["best_s"] * 1000))))

        result = run_software_ga(args.seed, controller=args.controller, step=args.step,
                                 target_ms=args.target_ms, calibration=args.calibration,
                                 population=args.population,
                                 gene_rate=args.gene_rate, generations=args.generations,
                                 out=out, on_generation=on_generation, should_stop=stop.is_set)
    if result["interrupted"]:
        console.print(f"interrupted after {result['generations']:,} generations; the same "
                      f"command with --out {out} goes on")
    else:
        verdict = "reached" if result["success"] else "did not reach"
        console.print(f"{verdict} {result['target_ms']:,} ms: best {result['best_fitness_ms']:,} "
                      f"ms after {result['generations']:,} generations, "
                      f"{result['evaluations']:,} evaluations, {result['wall_s']:.1f} s")
    if args.json:
        print(json.dumps(result))
    return INTERRUPTED_EXIT if result["interrupted"] else 0
