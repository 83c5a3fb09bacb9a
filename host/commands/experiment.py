"""`evohw experiment`: the thesis' evolution experiments, many seeded runs on the fast engine."""

import json


from evohw.host.commands.options import (
    add_json,
    add_run_dir,
    add_system_options,
    check_seeds,
    seed,
)
from evohw.host.lab.studies.experiment import EXPERIMENTS, ExperimentInterrupted, run_experiment
from evohw.host.records.interrupts import INTERRUPTED_EXIT
from evohw.host.records.terminal import console as terminal_console

__all__ = ["add_arguments", "run"]


def add_arguments(parser):
    parser.add_argument("name", choices=tuple(EXPERIMENTS), metavar="NAME",
                        help="; ".join(f"{k}: {v[0]}" for k, v in EXPERIMENTS.items()))
    parser.add_argument("--runs", type=int, default=10, help="seeded runs per variant")
    parser.add_argument("--jobs", type=int, default=1, help="runs in parallel (processes)")
    add_run_dir(parser, "runs/experiment-NAME-<time>", "experiment directory; one that holds "
                "this experiment already keeps its finished runs and resumes the others")
    parser.add_argument("--seed-base", type=seed, default=1, help="first seed")
    parser.add_argument("--max-generations", type=int, default=5_000_000,
                        help="a run that has not reached the target by then counts as failed")
    add_system_options(parser, ("calibration",))
    parser.add_argument("--replay", action="store_true",
                        help="also write each run's replay (slow: 300,000 rows per run)")
    add_json(parser, "the summary")


def run(args):
    for flag in ("runs", "jobs", "max_generations"):
        if getattr(args, flag) < 1:
            raise ValueError(f"--{flag.replace('_', '-')} must be at least 1")
    check_seeds("--seed-base", args.seed_base, args.runs)
    console = terminal_console(stderr=args.json, soft_wrap=True)
    try:
        out, summary = run_experiment(args.name, runs=args.runs, jobs=args.jobs, out=args.out,
                                      seed_base=args.seed_base,
                                      max_generations=args.max_generations, replay=args.replay,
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
