"""`evohw experiment`: the thesis' evolution experiments, many seeded runs on the fast engine."""

import json

from evohw.host.commands.options import (
    add_json,
    add_run_dir,
    add_system_options,
    check_seeds,
    seed,
)
from evohw.host.engines.run_options import RUN_OPTIONS
from evohw.host.lab.studies.experiment import EXPERIMENTS, ExperimentInterrupted, run_experiment
from evohw.host.records.interrupts import INTERRUPTED_EXIT
from evohw.host.records.terminal import console as terminal_console

__all__ = ["add_arguments", "run"]


def add_arguments(parser):
    parser.add_argument("name", choices=tuple(EXPERIMENTS), metavar="NAME",
                        help="; ".join(f"{k}: {v[0]}" for k, v in EXPERIMENTS.items()))
    RUN_OPTIONS["runs"].add_to(parser, help="seeded runs per variant", default=10)
    RUN_OPTIONS["jobs"].add_to(parser, help="runs in parallel (processes)", default=1)
    add_run_dir(parser, "runs/experiment-NAME-<time>", "experiment directory; one that holds "
                "this experiment already keeps its finished runs and resumes the others")
    parser.add_argument("--seed-base", type=seed, default=1, help="first seed")
    RUN_OPTIONS["generations"].add_to(parser, help="a run that has not reached the target after "
                                      "G generations counts as failed", default=5_000_000)
    add_system_options(parser, ("calibration",))
    parser.add_argument("--replay", action="store_true",
                        help="also write each run's replay (slow: 300,000 rows per run)")
    add_json(parser, "the summary")


def run(args):
    check_seeds("--seed-base", args.seed_base, args.runs)
    console = terminal_console(stderr=args.json, soft_wrap=True)
    try:
        out, summary = run_experiment(args.name, runs=args.runs, jobs=args.jobs, out=args.out,
                                      seed_base=args.seed_base,
                                      max_generations=args.generations, replay=args.replay,
                                      calibration=args.calibration,
                                      console=console)
    except ExperimentInterrupted as exc:
        console.print(str(exc))
        return INTERRUPTED_EXIT
    if args.json:
        print(json.dumps({k: v for k, v in summary.items() if k != "runs"}))
    else:
        console.print((out / "summary.md").read_text())
        console.print(f"records and plots: {out}/")
    return 0
