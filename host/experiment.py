"""`evohw experiment`: the thesis' evolution experiments, many seeded runs on the fast engine.

Every run is a full run record (``DIR/<variant>/seed-<n>/``); the experiment directory gets
``summary.json``, ``summary.md`` (success rate, median and quartiles of generations and wall time
to success) and thesis-style plots: best fitness vs generation for all runs, and best fitness vs
wall time. Runs are independent, so ``--jobs`` spreads them over the cores; each run keeps its
(1+1) semantics and its log is the one a serial run gives.
"""

import json
import statistics
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

from host.evolution import run_fast
from host.plots.evolution import plot_evolution, plot_fitness_vs_time
from host.runs import RunRecord
from params.systems import get_system
from sim.lut.beam import evaluate_bit_tables
from sim.vfpga.fast import equivalent_table

__all__ = ["EXPERIMENTS", "run_experiment", "quartiles", "control_quality"]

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


def _one_run(system, seed, out, max_generations, replay):
    """One recorded fast-engine run (in a worker process); returns its summary, with the
    control quality of its best controller."""
    spec = get_system(system)
    record = RunRecord.create("experiment", dict(system=system, engine="fast",
                                                 generations=max_generations,
                                                 spec=spec.to_dict()),
                              seed=seed, out=out)
    engine, summary, _ = run_fast(spec, seed, record=record, max_generations=max_generations,
                                  replay=replay)
    summary["lut_7_starts_s"] = control_quality(spec, engine.parent)
    return summary


def control_quality(spec, units):
    """How well a controller generalises beyond the start it was evolved on: its fitness (s,
    max 420) on the thesis' ch. 7 task (7 starts, beam level, ball at rest, 60 s each;
    :func:`sim.lut.beam.evaluate_bit_tables`) at the system's beam speed."""
    table = equivalent_table(spec.arch, spec.vfpga_config(units))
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
    if (out / "summary.json").exists():
        raise FileExistsError(f"{out} already holds an experiment; choose another --out")
    console = console or Console()
    seeds = list(range(seed_base, seed_base + runs))
    jobs_list = [(label, system, seed) for label, system in variants for seed in seeds]
    results = {label: [] for label, _ in variants}
    t0 = time.perf_counter()
    progress = Progress(TextColumn(f"[bold]{name}"), BarColumn(), MofNCompleteColumn(),
                        TimeElapsedColumn(), TextColumn("{task.fields[last]}"),
                        console=console)
    with progress, ProcessPoolExecutor(max_workers=jobs) as pool:
        task = progress.add_task(name, total=len(jobs_list), last="")
        futures = {pool.submit(_one_run, system, seed, out / label / f"seed-{seed}",
                               max_generations, replay): label
                   for label, system, seed in jobs_list}
        for future in as_completed(futures):
            label = futures[future]
            summary = future.result()
            results[label].append(summary)
            progress.update(task, advance=1, last=(
                f"{label} seed {summary['seed']}: "
                + (f"{summary['generations']:,} generations, {summary['wall_s']:.2f} s"
                   if summary["success"] else
                   f"not reached ({summary['best_fitness_ms']:,} ms)")))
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
