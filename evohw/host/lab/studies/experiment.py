"""`evohw experiment`: the thesis' evolution experiments, a built-in set of sweep variants.

An experiment is a sweep (:mod:`evohw.host.lab.sweeps.sweep`) of its variants over ``runs`` seeds
on the fast engine, run by the same worker pool as ``evohw sweep``: every run is a full run
record (``DIR/runs/<variant>/seed-<n>/``, its result in ``DIR/results/``). The experiment
directory gets, besides the sweep's own files, ``experiment.json`` (its settings),
``summary.json`` and ``summary.md`` (success rate, median and quartiles of generations, wall
time and control quality to success) and thesis-style plots: best fitness vs generation for
all runs, and best fitness vs wall time. Ctrl-C stops every run at its next compiled chunk
(checkpointed); the same command with the same ``--out`` keeps the finished runs, resumes the
stopped ones and runs the rest.
"""

import json
import statistics
import time
from pathlib import Path

from rich.console import Console

from evohw.host.plots.evolution import plot_evolution, plot_fitness_vs_time
from evohw.host.records.interrupts import stop_requests
from evohw.host.records.record import RunRecord, check_folder_is_ours
from evohw.host.lab.stats import quartiles
from evohw.params.beam import DEFAULT_CALIBRATION

__all__ = ["EXPERIMENTS", "ExperimentInterrupted", "experiment_sweep", "run_experiment"]

#: experiment -> (description, {variant label: options of the sweep's "evolve" runner})
EXPERIMENTS = {
    "ch9": ("reducing layer, hardware-simulation setup, target 300 s, 2-speed motor, STEP 1250",
            {"reducing": dict(system="ch9")}),
    "ch8-1ms": ("fixed layer, four GA units, target 500 s, a motor pulse every 1 ms",
                {"fixed": dict(system="ch8", pulse_ms=1)}),
    "ch8-2ms": ("fixed layer, four GA units, target 500 s, a motor pulse every 2 ms",
                {"fixed": dict(system="ch8", pulse_ms=2)}),
    "fixed-vs-reducing": ("both architectures on the ch.9 simulation and GA (the thesis' open "
                          "question)",
                          {"reducing": dict(system="ch9"),
                           "fixed": dict(system="ch9", controller="fixed")}),
}


def experiment_sweep(name, *, runs, seed_base=1, max_generations=5_000_000, replay=False,
                     calibration=None):
    """The sweep an experiment is: its variants (each run's control quality measured, its
    plots left to the experiment's own) over seeds ``seed_base`` .. ``seed_base + runs - 1``."""
    from evohw.host.lab.sweeps.sweep import make_sweep

    if name not in EXPERIMENTS:
        raise ValueError(f"unknown experiment {name!r}; expected one of "
                         f"{', '.join(EXPERIMENTS)}")
    _, variants = EXPERIMENTS[name]
    common = dict(generations=max_generations, replay=replay, control_quality=True, plots=False,
                  **({} if calibration is None else dict(calibration=calibration)))
    return make_sweep({label: {**options, **common} for label, options in variants.items()},
                      list(range(seed_base, seed_base + runs)))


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
                   replay=False, console=None, backend="local", address=None, calibration=None):
    """Run an experiment (on the sweep's ``backend``: local processes or dask); returns
    ``(directory, summary dict)``."""
    from evohw.host.lab.sweeps.sweep import SweepInterrupted, read_results, run_sweep

    sweep = experiment_sweep(name, runs=runs, seed_base=seed_base,
                             max_generations=max_generations, replay=replay,
                             calibration=calibration)
    description, _ = EXPERIMENTS[name]
    out = Path(out) if out else Path("runs") / f"experiment-{name}-{time.strftime('%Y%m%dT%H%M%S')}"
    settings = dict(experiment=name, runs=runs, seed_base=seed_base,
                    max_generations=max_generations, replay=replay,
                    calibration=calibration or DEFAULT_CALIBRATION)
    _check_settings(out, settings)
    console = console or Console()
    t0 = time.perf_counter()
    with stop_requests() as stop:
        try:
            run_sweep(sweep, out, backend=backend, jobs=jobs, address=address, console=console,
                      should_stop=stop.is_set)
        except SweepInterrupted as exc:
            raise ExperimentInterrupted(
                f"interrupted: {exc}; continue with the same command and --out {out}") from None
    _, by_variant = read_results(out)
    # (a result names its run directory relative to the sweep's: here it is made whole)
    results = {label: [dict(r, run_dir=str((out / r["run_dir"]).resolve()))
                       for r in (by_variant[label][seed] for seed in sweep.seeds)]
               for label in sweep.variants}
    variants_summary = {label: _variant_summary(r) for label, r in results.items()}
    summary = dict(experiment=name, description=description, runs_per_variant=runs,
                   jobs=jobs, max_generations=max_generations,
                   wall_s=round(time.perf_counter() - t0, 2), variants=variants_summary,
                   runs=results)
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
    check_folder_is_ours(out, path.name, "an experiment")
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
