"""`evohw experiment`: the thesis' evolution experiments, many seeded runs on the fast engine.

Every run is a full run record (``DIR/<variant>/seed-<n>/``); the experiment directory gets
``summary.json``, ``summary.md`` (success rate, median and quartiles of generations and wall time
to success) and thesis-style plots: best fitness vs generation for all runs, and best fitness vs
wall time. Runs are independent, so ``--jobs`` spreads them over the cores; each run keeps its
(1+1) semantics and its log is the one a serial run gives. Ctrl-C stops every run at its next
compiled chunk (checkpointed); the same command with the same ``--out`` keeps the finished runs,
resumes the stopped ones and runs the rest.
"""

import json
import signal
import statistics
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from pathlib import Path

from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

from evohw.host.engines.program_run import run_fast
from evohw.host.records.interrupts import stop_requests
from evohw.host.plots.evolution import plot_evolution, plot_fitness_vs_time
from evohw.host.records.record import STOP_FILE, RunRecord
from evohw.params.systems import get_system
from evohw.sim.lut.beam import evaluate_bit_tables
from evohw.sim.vfpga.fast import equivalent_table

__all__ = ["EXPERIMENTS", "ExperimentInterrupted", "run_experiment", "quartiles",
           "control_quality"]

#: experiment -> (description, [(variant label, system name)])
EXPERIMENTS = {
    "ch9": ("reducing layer, hardware-simulation setup, target 300 s, 2-speed motor, STEP 1250",
            [("reducing", "ch9")]),
    "ch8-1ms": ("fixed layer, four GA units, target 500 s, a motor pulse every 1 ms",
                [("fixed", "ch8-1ms")]),
    "ch8-2ms": ("fixed layer, four GA units, target 500 s, a motor pulse every 2 ms",
                [("fixed", "ch8-2ms")]),
    "fixed-vs-reducing": ("both architectures on the ch.9 simulation and GA (the thesis' open "
                          "question)",
                          [("reducing", "ch9"), ("fixed", "fixed-ch9")]),
}


def quartiles(values):
    """(lower quartile, median, upper quartile) of a non-empty list, or Nones."""
    if not values:
        return None, None, None
    if len(values) == 1:
        return values[0], values[0], values[0]
    q = statistics.quantiles(values, n=4, method="inclusive")
    return q[0], statistics.median(values), q[2]


def _ignore_sigint():
    """Worker initialiser: Ctrl-C reaches the whole process group; the parent alone takes it
    and asks the workers to stop through the stop file."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _one_run(system, seed, out, max_generations, replay, stop_file):
    """One recorded fast-engine run (in a worker process); returns its summary, with the
    control quality of its best controller. A run already finished in ``out`` is kept as it
    is; one interrupted there goes on from its checkpoint; ``stop_file`` appearing stops it
    (its summary then says ``interrupted``)."""
    spec = get_system(system)
    out = Path(out)
    resume = False
    if (out / "config.json").exists():
        record = RunRecord.open(out)
        done = record.summary() if record.path("summary.json").exists() else None
        if isinstance(done, dict) and not done.get("interrupted") and "lut_7_starts_s" in done:
            return done
        resume = record.checkpoint_path.exists()
        if not resume:
            record.truncate_log(0)             # killed before its first checkpoint: start over
    else:
        record = RunRecord.create("experiment", dict(system=system, engine="fast",
                                                     generations=max_generations,
                                                     spec=spec.to_dict()),
                                  seed=seed, out=out)
    stop_file = Path(stop_file)
    engine, summary, _ = run_fast(spec, seed, record=record, max_generations=max_generations,
                                  replay=replay, checkpoint_every=100_000, resume=resume,
                                  should_stop=stop_file.exists)
    if not summary.get("interrupted"):
        summary["lut_7_starts_s"] = control_quality(spec, engine.parent)
        record.finish(summary)
    return summary


def control_quality(spec, units):
    """How well a controller generalises beyond the start it was evolved on: its fitness (s,
    max 420) on the thesis' ch. 7 task (7 starts, beam level, ball at rest, 60 s each;
    :func:`evohw.sim.lut.beam.evaluate_bit_tables`) at the system's beam speed."""
    table = equivalent_table(spec.controller, spec.vfpga_config(units))
    return float(evaluate_bit_tables(table, spec.beam)["lut_ms"]) / 1000.0


def _variant_summary(runs):
    done = [r for r in runs if r["success"]]
    gens = quartiles(sorted(r["generations"] for r in done))
    walls = quartiles(sorted(r["wall_s"] for r in done))
    quality = quartiles(sorted(r["lut_7_starts_s"] for r in done))
    return dict(runs=len(runs), successes=len(done), success_rate=len(done) / len(runs),
                generations_q1_median_q3=gens, wall_s_q1_median_q3=walls,
                lut_7_starts_s_q1_median_q3=quality,
                median_simulated_ms=statistics.median(r["simulated_ms"] for r in runs),
                seeds=[r["seed"] for r in runs])


def _markdown(name, description, variants):
    lines = [f"# Experiment {name}", "", description, "",
             "| variant | runs | success | generations (q1 / median / q3) | "
             "wall s (q1 / median / q3) | ch. 7 task s (q1 / median / q3) |",
             "|---|---|---|---|---|---|"]

    def fmt(triple, spec):
        return " / ".join("-" if v is None else format(v, spec) for v in triple)

    for label, s in variants.items():
        lines.append(f"| {label} | {s['runs']} | {s['successes']}/{s['runs']} | "
                     f"{fmt(s['generations_q1_median_q3'], ',.0f')} | "
                     f"{fmt(s['wall_s_q1_median_q3'], '.2f')} | "
                     f"{fmt(s['lut_7_starts_s_q1_median_q3'], '.1f')} |")
    lines += ["", "Control quality: the ch. 7 task is the lookup-table experiments' fitness "
              "(7 starts over +-12 degrees, beam level, 60 s each, max 420 s) at the system's "
              "beam speed, for the successful runs' best controllers."]
    return "\n".join(lines) + "\n"


def run_experiment(name, *, runs, jobs=1, out=None, seed_base=1, max_generations=5_000_000,
                   replay=False, console=None):
    """Run an experiment; returns ``(directory, summary dict)``."""
    if name not in EXPERIMENTS:
        raise ValueError(f"unknown experiment {name!r}; expected one of "
                         f"{', '.join(EXPERIMENTS)}")
    description, variants = EXPERIMENTS[name]
    out = Path(out) if out else Path("runs") / f"experiment-{name}-{time.strftime('%Y%m%dT%H%M%S')}"
    settings = dict(experiment=name, runs=runs, seed_base=seed_base,
                    max_generations=max_generations, replay=replay)
    _check_settings(out, settings)
    console = console or Console()
    seeds = list(range(seed_base, seed_base + runs))
    jobs_list = [(label, system, seed) for label, system in variants for seed in seeds]
    results = {label: [] for label, _ in variants}
    stop_file = out / STOP_FILE
    stop_file.unlink(missing_ok=True)
    t0 = time.perf_counter()
    progress = Progress(TextColumn(f"[bold]{name}"), BarColumn(), MofNCompleteColumn(),
                        TimeElapsedColumn(), TextColumn("{task.fields[last]}"),
                        console=console)
    with progress, stop_requests() as stop, \
            ProcessPoolExecutor(max_workers=jobs, initializer=_ignore_sigint) as pool:
        task = progress.add_task(name, total=len(jobs_list), last="")
        futures = {pool.submit(_one_run, system, seed, out / label / f"seed-{seed}",
                               max_generations, replay, stop_file): label
                   for label, system, seed in jobs_list}
        pending = set(futures)
        while pending:
            finished, pending = wait(pending, timeout=0.2, return_when=FIRST_COMPLETED)
            if stop.is_set() and not stop_file.exists():
                stop_file.touch()                # running workers stop at their next chunk
                for future in pending:           # and the runs not started yet never start
                    future.cancel()
            for future in finished:
                if future.cancelled():
                    continue
                label = futures[future]
                summary = future.result()
                results[label].append(summary)
                progress.update(task, advance=1, last=(
                    f"{label} seed {summary['seed']}: "
                    + ("interrupted" if summary.get("interrupted") else
                       f"{summary['generations']:,} generations, {summary['wall_s']:.2f} s"
                       if summary["success"] else
                       f"not reached ({summary['best_fitness_ms']:,} ms)")))
    stop_file.unlink(missing_ok=True)
    finished = sum(not r.get("interrupted") for rs in results.values() for r in rs)
    if finished < len(jobs_list):
        raise ExperimentInterrupted(
            f"interrupted: {finished} of {len(jobs_list)} runs finished and kept, the stopped "
            f"ones checkpointed; continue with the same command and --out {out}")
    for label in results:
        results[label].sort(key=lambda r: r["seed"])
    variants_summary = {label: _variant_summary(r) for label, r in results.items()}
    summary = dict(experiment=name, description=description, runs_per_variant=runs,
                   jobs=jobs, max_generations=max_generations,
                   wall_s=round(time.perf_counter() - t0, 2), variants=variants_summary,
                   runs={label: r for label, r in results.items()})
    out.mkdir(parents=True, exist_ok=True)
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    (out / "summary.md").write_text(_markdown(name, description, variants_summary))
    _plots(out, name, results)
    return out, summary


class ExperimentInterrupted(Exception):
    """The experiment was stopped by a signal; its message says how to go on."""


def _check_settings(out, settings):
    """Record the experiment's settings in ``out``; a directory holding another experiment's
    runs is refused (naming what differs), one holding this one's is continued."""
    path = out / "experiment.json"
    if path.exists():
        before = json.loads(path.read_text())
        differ = [k for k in settings if before.get(k) != settings[k]]
        if differ:
            raise ValueError(f"{out} holds an experiment with other settings ("
                             + ", ".join(f"{k} {before.get(k)!r}, not {settings[k]!r}"
                                         for k in differ)
                             + "); choose another --out")
    out.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(settings, indent=2) + "\n")


def _plots(out, name, results):
    logs = []
    for label, runs in results.items():
        for r in runs:
            log = RunRecord.open(r["run_dir"]).read_log_columns()
            logs.append((f"{label} s{r['seed']}" if len(results) > 1 else f"seed {r['seed']}",
                         log))
    target = max(r["target_ms"] for runs in results.values() for r in runs)
    plot_evolution(out / "fitness_vs_generation.png", logs, target_ms=target,
                   title=f"{name}: best fitness vs generation", log_x=True)
    plot_fitness_vs_time(out / "fitness_vs_time.png", logs, target_ms=target,
                         title=f"{name}: best fitness vs wall time (fast engine, one core)")
