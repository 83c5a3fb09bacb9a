"""`evohw lut`: evolve lookup-table controllers (thesis ch. 7) with the software GA.

``--plant pendulum`` evolves the 13 x 13 table (:class:`evohw.sim.lut.pendulum.PendulumTask`),
``--plant beam`` the 19 x 10 x 3 table (:class:`evohw.sim.lut.beam.BeamTask`) on the ch. 7
fitness or, with ``--start hardware``, on the virtual FPGAs' ch. 9 fitness (for the
comparison). Each invocation writes a run set directory (:mod:`evohw.host.lab.swga.lut_runs`).
"""

import json

from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

from evohw.host.commands.options import add_json, add_run_dir, check_seeds, seed
from evohw.host.lab.swga.lut_runs import default_set_dir, make_task, run_set
from evohw.host.records.interrupts import INTERRUPTED_EXIT, stop_requests
from evohw.host.records.terminal import console as terminal_console
from evohw.params.beam import CALIBRATIONS, DEFAULT_CALIBRATION
from evohw.sim.lut.beam import START_DEGREES
from evohw.sim.lut.pendulum import ANGLE_CHOICES
from evohw.sim.lut.tables import PULSE_MS, SPEED_CHOICES

__all__ = ["add_arguments", "run"]

_DEFAULTS = dict(speeds=2, pulse_ms=4, start="lut", spread=max(START_DEGREES), angles=18,
                 calibration=DEFAULT_CALIBRATION)


def add_arguments(parser):
    parser.add_argument("--plant", choices=("pendulum", "beam"), required=True,
                        help="the robot to control (required)")
    parser.add_argument("--speeds", type=int, choices=SPEED_CHOICES,
                        help=f"beam: motor speeds the table is quantised to "
                             f"(default: {_DEFAULTS['speeds']})")
    parser.add_argument("--pulse-ms", type=int, choices=PULSE_MS,
                        help=f"beam: motor pulse period at full speed, 8 ms = 125 pulses/s, "
                             f"4 ms = 250 pulses/s (default: {_DEFAULTS['pulse_ms']})")
    parser.add_argument("--start", choices=("lut", "hardware"),
                        help="beam: 'lut' = thesis ch. 7 fitness (7 starts, beam horizontal, "
                             "60 s each); 'hardware' = ch. 9 fitness (reset state, 300 s), the "
                             "virtual FPGAs' task with --speeds 2 --pulse-ms 8 "
                             f"(default: {_DEFAULTS['start']})")
    parser.add_argument("--spread", type=float, metavar="DEG",
                        help=f"beam: the 7 start positions spread evenly over +-DEG degrees "
                             f"of ball angle from the top (default: {_DEFAULTS['spread']:g})")
    parser.add_argument("--calibration", choices=tuple(CALIBRATIONS),
                        help=f"beam: the named beam constants (docs/beam.md, Calibration) "
                             f"(default: {_DEFAULTS['calibration']})")
    parser.add_argument("--angles", type=int, choices=ANGLE_CHOICES,
                        help=f"pendulum: start angles +-3 ... +-ANGLES degrees "
                             f"(12 or 8 starts) (default: {_DEFAULTS['angles']})")
    parser.add_argument("--seed", type=seed, required=True,
                        help="seed of the first run; run k uses seed + k (required)")
    parser.add_argument("--runs", type=int, default=1, metavar="R",
                        help="independent runs (default: 1)")
    parser.add_argument("--generations", type=int, default=500, metavar="G",
                        help="stop after G bred generations if not solved (default: 500)")
    parser.add_argument("--population", type=int, default=100, metavar="P",
                        help="population size, a multiple of 4 (default: 100)")
    add_run_dir(parser, "runs/lut-<plant>-<time>-s<seed>", "run set directory; an interrupted "
                "set's directory continues it")
    parser.add_argument("--no-plots", action="store_true",
                        help="write no PNG files (default: write them)")
    add_json(parser, "the set summary (generations: median over runs, best_fitness_s: best "
                     "run, success: every run solved, wall_s: total, runs: per run) instead of "
                     "a text summary")


def _options(args):
    """The plant's options with defaults filled in; options of the other plant are refused."""
    given = {k: getattr(args, k) for k in _DEFAULTS if getattr(args, k) is not None}
    other = {"beam": ("angles",),
             "pendulum": ("speeds", "pulse_ms", "start", "spread", "calibration")}
    wrong = [k for k in other[args.plant] if k in given]
    if wrong:
        flags = ", ".join("--" + k.replace("_", "-") for k in wrong)
        raise ValueError(f"{flags} does not apply to --plant {args.plant}")
    if given.get("start") == "hardware" and "spread" in given:
        raise ValueError("--spread does not apply to --start hardware")
    if args.runs < 1:
        raise ValueError(f"--runs must be >= 1, got {args.runs}")
    if args.spread is not None and not 0 < args.spread < 90:
        raise ValueError(f"--spread must be more than 0 and less than 90 degrees, got "
                         f"{args.spread:g}")
    check_seeds("--seed", args.seed, args.runs)
    keys = ("speeds", "pulse_ms", "start", "spread", "calibration") if args.plant == "beam" \
        else ("angles",)
    options = {k: given.get(k, _DEFAULTS[k]) for k in keys}
    if options.get("start") == "hardware":
        del options["spread"]
    return options


def run(args):
    options = _options(args)
    task, ga = make_task(args.plant, **options)
    ga = ga.with_(generations=args.generations, population=args.population)
    seeds = [args.seed + k for k in range(args.runs)]
    out = args.out or default_set_dir(args.plant, args.seed)
    console = terminal_console(stderr=True, soft_wrap=True)
    with Progress(TextColumn("{task.description}"), BarColumn(), TextColumn("{task.fields[info]}"),
                  TimeElapsedColumn(), console=console, transient=args.json) as progress:
        bars = []

        def start(k, seed):
            if bars:
                progress.update(bars[-1], completed=ga.generations)
            bars.append(progress.add_task(f"run {k + 1}/{len(seeds)} seed {seed}",
                                          total=ga.generations, info=""))

        def show(entry):
            progress.update(bars[-1], completed=entry["generation"],
                            info=f"gen {entry['generation']}: best {entry['best_s']:.2f} s, "
                                 f"mean {entry['mean_s']:.2f} s")

        with stop_requests() as stop:
            final = run_set(args.plant, options, task, ga, seeds, out, plots=not args.no_plots,
                            on_run=start, on_generation=show, should_stop=stop.is_set)
        progress.update(bars[-1], completed=ga.generations)
    if final.get("interrupted"):
        console.print(f"interrupted: the finished runs, the stopped run's best table, plots and "
                      f"checkpoint are in {out}/; continue with the same command and --out {out}")
        return INTERRUPTED_EXIT
    if args.json:
        print(json.dumps(final))
    else:
        for s in final["runs"]:
            print(f"seed {s['seed']}: {'solved' if s['success'] else 'not solved'} after "
                  f"{s['generations']} generations, best {s['best_fitness_s']:.3f} s, "
                  f"{s['wall_s']:.1f} s wall")
        print(f"# run set written to {out}")
    return 0
