"""`evohw lut`: evolve lookup-table controllers (thesis ch. 7) with the software GA.

``--plant pendulum`` evolves the 13 x 13 table (:class:`sim.lut_pendulum.PendulumTask`),
``--plant beam`` the 19 x 10 x 3 table (:class:`sim.lut_beam.BeamTask`) on the ch. 7 fitness or,
with ``--start hardware``, on the virtual FPGAs' ch. 9 fitness (for the comparison).

Each invocation writes a run set directory (``--out``, default
``runs/lut-<plant>-<UTC time>-s<seed>``), itself a :class:`host.runs.RunRecord`:

* ``config.json``, ``log.jsonl`` (one line per finished run), ``summary.json`` (the object that
  ``--json`` prints), ``fitness.png`` (best and mean fitness vs generation, every run);
* ``s<seed>/`` per run, also a run record: ``config.json``, ``log.jsonl`` (one line per
  generation), ``summary.json`` (with the best table), ``best_table.npy`` (uint8 levels),
  ``table.png`` (the table as a heat map with the robot's path) and ``motion.png``.
"""

import datetime as _dt
import json
import statistics
import sys
from pathlib import Path

import numpy as np
from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

from sim.lut_beam import START_DEGREES, BeamTask
from sim.lut_pendulum import ANGLE_CHOICES, PendulumTask
from sim.lut_tables import PULSE_STEPS, SPEED_CHOICES

from .lut_ga import BEAM_GA, PENDULUM_GA, evolve
from .runs import DEFAULT_RUNS_DIR, RunRecord

__all__ = ["add_arguments", "run", "make_task", "run_one"]

_DEFAULTS = dict(speeds=2, pulse_ms=4, start="lut", spread=max(START_DEGREES), angles=18)


def add_arguments(parser):
    parser.add_argument("--plant", choices=("pendulum", "beam"), required=True,
                        help="the robot to control (required)")
    parser.add_argument("--speeds", type=int, choices=SPEED_CHOICES,
                        help=f"beam: motor speeds the table is quantised to "
                             f"(default: {_DEFAULTS['speeds']})")
    parser.add_argument("--pulse-ms", type=int, choices=tuple(PULSE_STEPS),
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
    parser.add_argument("--angles", type=int, choices=ANGLE_CHOICES,
                        help=f"pendulum: start angles +-3 ... +-ANGLES degrees "
                             f"(12 or 8 starts) (default: {_DEFAULTS['angles']})")
    parser.add_argument("--seed", type=int, required=True,
                        help="seed of the first run; run k uses seed + k (required)")
    parser.add_argument("--runs", type=int, default=1, metavar="R",
                        help="independent runs (default: 1)")
    parser.add_argument("--generations", type=int, default=500, metavar="G",
                        help="stop after G bred generations if not solved (default: 500)")
    parser.add_argument("--population", type=int, default=100, metavar="P",
                        help="population size, a multiple of 4 (default: 100)")
    parser.add_argument("--out", type=Path, metavar="DIR",
                        help="run set directory (default: runs/lut-<plant>-<time>-s<seed>)")
    parser.add_argument("--no-plots", action="store_true",
                        help="write no PNG files (default: write them)")
    parser.add_argument("--json", action="store_true",
                        help="print the set summary as one JSON object: generations (median "
                             "over runs), best_fitness_s (best run), success (every run "
                             "solved), wall_s (total), runs (per run) (default: a text "
                             "summary)")


def _options(args):
    """The plant's options with defaults filled in; options of the other plant are refused."""
    given = {k: getattr(args, k) for k in _DEFAULTS if getattr(args, k) is not None}
    other = {"beam": ("angles",), "pendulum": ("speeds", "pulse_ms", "start", "spread")}
    wrong = [k for k in other[args.plant] if k in given]
    if wrong:
        flags = ", ".join("--" + k.replace("_", "-") for k in wrong)
        raise ValueError(f"{flags} does not apply to --plant {args.plant}")
    if given.get("start") == "hardware" and "spread" in given:
        raise ValueError("--spread does not apply to --start hardware")
    if args.runs < 1:
        raise ValueError(f"--runs must be >= 1, got {args.runs}")
    if args.spread is not None and not 0 < args.spread < 90:
        raise ValueError(f"--spread must be between 0 and 90 degrees, got {args.spread:g}")
    keys = ("speeds", "pulse_ms", "start", "spread") if args.plant == "beam" else ("angles",)
    options = {k: given.get(k, _DEFAULTS[k]) for k in keys}
    if options.get("start") == "hardware":
        del options["spread"]
    return options


def make_task(plant, speeds=2, pulse_ms=4, start="lut", spread=12.0, angles=18):
    """The task and GA settings of an experiment. Returns ``(task, GAConfig)``."""
    if plant == "beam":
        starts = tuple(spread * k / 3 for k in range(-3, 4))
        return BeamTask(speeds, pulse_ms, starts_deg=starts, start=start), BEAM_GA
    if plant == "pendulum":
        return PendulumTask(angles), PENDULUM_GA
    raise ValueError(f"plant must be 'pendulum' or 'beam', got {plant!r}")


def _plots(task, result, run_dir):
    from . import lut_plots
    best = result["best"]
    traces = task.traces(best)
    labels = task.start_labels
    if isinstance(task, BeamTask):
        moves = task.moves[best]
        show = max(range(len(traces)), key=lambda k: (len(traces[k]["cell"]), k))
        lut_plots.plot_beam_table(run_dir / "table.png", moves, task.step, traces[show],
                                  task.params, title=f"Evolved beam table ({task.speeds} speeds, "
                                  f"{task.pulse_ms} ms), path from {labels[show]}")
        lut_plots.plot_beam_motion(run_dir / "motion.png", list(zip(labels, traces)),
                                   task.params, seconds=min(10.0, task.run_ms / 1000))
    else:
        # Per side, the start held longest (the larger angle on a tie).
        sides = (np.nonzero(task.starts_deg < 0)[0], np.nonzero(task.starts_deg > 0)[0])
        ends = [max(side, key=lambda k: (len(traces[k]["t"]), abs(task.starts_deg[k])))
                for side in sides]
        lut_plots.plot_pendulum_table(run_dir / "table.png", best,
                                      [(labels[k], traces[k]) for k in ends],
                                      title=f"Evolved pendulum table (starts +-{task.angles})")
        lut_plots.plot_pendulum_motion(run_dir / "motion.png", list(zip(labels, traces)))


def run_one(task, ga, seed, run_dir=None, *, plots=True, on_generation=None):
    """One GA run, recorded in ``run_dir`` (a :class:`RunRecord`) when given. Returns the
    run's summary dict (``seed, generations, best_fitness_s, success, wall_s, ...``)."""
    record = None
    if run_dir is not None:
        record = RunRecord.create(f"lut-{task.describe()['plant']}",
                                  dict(task=task.describe(), ga=ga.to_dict()), seed=seed,
                                  out=run_dir)

    def logged(entry):
        if record is not None:
            record.log(entry)
        if on_generation is not None:
            on_generation(entry)

    result = evolve(task, ga, seed, on_generation=logged)
    summary = dict(seed=seed, generations=result["generations"],
                   best_fitness_s=result["best_s"], success=result["success"],
                   wall_s=round(result["wall_s"], 3), evaluations=result["evaluations"],
                   best_per_start_s=task.start_seconds(result["best_per_start"]).tolist())
    if record is not None:
        np.save(record.path("best_table.npy"), result["best"])
        if plots:
            _plots(task, result, record.dir)
        record.finish(dict(summary, best_table=result["best"].tolist()))
        summary["dir"] = str(record.dir)
    summary["history"] = result["history"]
    return summary


def run(args):
    options = _options(args)
    task, ga = make_task(args.plant, **options)
    ga = ga.with_(generations=args.generations, population=args.population)
    seeds = [args.seed + k for k in range(args.runs)]
    out = args.out
    if out is None:
        stamp = _dt.datetime.now(_dt.timezone.utc).strftime("%Y%m%dT%H%M%S")
        out = DEFAULT_RUNS_DIR / f"lut-{args.plant}-{stamp}-s{args.seed}"
    config = dict(plant=args.plant, **options, seeds=seeds, task=task.describe(),
                  ga=ga.to_dict())
    record = RunRecord.create(f"lut-{args.plant}-set", config, seed=args.seed, out=out)
    console = Console(stderr=True)
    summaries = []
    with Progress(TextColumn("{task.description}"), BarColumn(), TextColumn("{task.fields[info]}"),
                  TimeElapsedColumn(), console=console, transient=args.json) as progress:
        for k, seed in enumerate(seeds):
            bar = progress.add_task(f"run {k + 1}/{len(seeds)} seed {seed}",
                                    total=ga.generations, info="")

            def show(entry, bar=bar):
                progress.update(bar, completed=entry["generation"],
                                info=f"gen {entry['generation']}: best {entry['best_s']:.2f} s, "
                                     f"mean {entry['mean_s']:.2f} s")

            summary = run_one(task, ga, seed, out / f"s{seed}", plots=not args.no_plots,
                              on_generation=show)
            progress.update(bar, completed=ga.generations)
            summaries.append(summary)
            record.log({k: v for k, v in summary.items() if k != "history"})
    if not args.no_plots:
        from .lut_plots import plot_fitness
        what = (f"beam, {options['speeds']} speeds, {options['pulse_ms']} ms, "
                f"{options['start']} start" if args.plant == "beam"
                else f"pendulum, starts +-{options['angles']} deg")
        plot_fitness(out / "fitness.png", [(f"seed {s['seed']}", s["history"])
                                           for s in summaries],
                     max_s=task.max_s, goal_s=task.best_possible_s,
                     title=f"Fitness vs generation ({what})")
    runs = [{k: v for k, v in s.items() if k != "history"} for s in summaries]
    final = dict(plant=args.plant, **options, max_fitness_s=task.max_s,
                 best_possible_s=task.best_possible_s,
                 generations=statistics.median_low(s["generations"] for s in runs),
                 best_fitness_s=max(s["best_fitness_s"] for s in runs),
                 success=all(s["success"] for s in runs),
                 wall_s=round(sum(s["wall_s"] for s in runs), 3), dir=str(out), runs=runs)
    record.finish(final)
    if args.json:
        print(json.dumps(final))
    else:
        for s in runs:
            print(f"seed {s['seed']}: {'solved' if s['success'] else 'not solved'} after "
                  f"{s['generations']} generations, best {s['best_fitness_s']:.3f} s, "
                  f"{s['wall_s']:.1f} s wall")
        print(f"# run set written to {out}", file=sys.stdout)
    return 0
