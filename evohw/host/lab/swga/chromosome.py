"""The software GA of thesis ch. 7 on a ch.9 controller chromosome: the thesis' open question
of a population GA against the hardware's mutation-only (1+1) GA, on the same simulation and the
same virtual FPGA (or RAM table).

Settings (docs/ga.md, Software GA against the hardware GA): population 100; tournament of two
over adjacent pairs (the loser is dropped); the survivors shuffled into parent pairs; two-point
crossover of the bit string; bit-flip mutation of the children, each bit with probability
``gene_rate`` (default 1/L: one flip per child on average, L the chromosome length). A survivor is
never changed, so the best chromosome is never lost. The run ends when a chromosome reaches the
target (300 s) or after ``generations`` bred generations. Each generation scores its 50 children,
so a run of G generations costs 100 + 50 G evaluations, against G + 1 for the hardware GA: the
two are compared by evaluations.
"""

from pathlib import Path

import numpy as np

from evohw.host.lab.swga.ga import GAConfig
from evohw.host.lab.swga.lut_runs import run_one
from evohw.params.systems import system_spec
from evohw.sim.engine.chromosome_task import ChromosomeTask
from evohw.sim.vfpga.codec import write_chromosome

__all__ = ["software_ga", "run_software_ga", "POPULATION", "SWEEP_OPTIONS", "check_sweep_options",
           "sweep_run", "sweep_warm"]

#: The ch. 7 population.
POPULATION = 100


def software_ga(length, *, population=POPULATION, gene_rate=None, generations=2000):
    """The GA settings for a chromosome of ``length`` bits (see the module docstring)."""
    rate = 1.0 / length if gene_rate is None else gene_rate
    return GAConfig(population=population, generations=generations, gene_rate=rate,
                    mutation="flip")


def run_software_ga(seed, *, controller="reducing", step=None, target_ms=None, calibration=None,
                    population=POPULATION, gene_rate=None, generations=2000, out=None,
                    on_generation=None, should_stop=None):
    """One software-GA run on the ch.9 task with ``controller`` ("reducing", "fixed",
    "ram-table"), the beam's ``step`` per ms (default the system's 1250), ``target_ms`` and
    ``calibration`` (the named beam constants),
    recorded in ``out`` (a run directory; an interrupted one resumes) when given.

    Returns the summary: ``generations`` (bred), ``evaluations``, ``success``,
    ``best_fitness_ms``, ``wall_s``, and ``dir``."""
    spec = system_spec("ch9", controller=controller, step=step, target_ms=target_ms,
                       calibration=calibration)
    task = ChromosomeTask(spec)
    ga = software_ga(task.shape[0], population=population, gene_rate=gene_rate,
                     generations=generations)
    summary = run_one(task, ga, seed, out, plots=False, on_generation=on_generation,
                      should_stop=should_stop)
    best_ms = int(round(summary["best_fitness_s"] * 1000))
    result = dict(seed=seed, controller=task.controller.name, system=spec.name,
                  step=spec.beam.step, ga="software", generations=summary["generations"],
                  evaluations=summary["evaluations"], success=summary["success"],
                  best_fitness_ms=best_ms, target_ms=spec.target_ms, wall_s=summary["wall_s"],
                  interrupted=bool(summary.get("interrupted")))
    if out is not None:
        best = np.load(Path(out) / "best_table.npy")
        write_chromosome(Path(out) / "best.chrom", task.controller.name, best,
                         comments=[f"software GA, seed {seed}, {best_ms} ms"])
        result["dir"] = str(out)
    return result


#: The options of a sweep's "software-ga" runner (:mod:`evohw.host.lab.sweeps.runners`).
SWEEP_OPTIONS = ("controller", "step", "target_ms", "calibration", "population", "gene_rate",
                 "generations")


def check_sweep_options(options):
    """Refuse a "software-ga" variant's options that this runner does not take or that are
    out of range, naming the key."""
    unknown = sorted(set(options) - set(SWEEP_OPTIONS))
    if unknown:
        raise ValueError(f"unknown key {unknown[0]!r} (the software-ga runner takes: "
                         f"{', '.join(SWEEP_OPTIONS)})")
    try:
        spec = system_spec("ch9", **{k: options[k] for k in ("controller", "step", "target_ms",
                                                             "calibration") if k in options})
        software_ga(ChromosomeTask(spec).shape[0],
                    population=options.get("population", POPULATION),
                    gene_rate=options.get("gene_rate"),
                    generations=options.get("generations", 2000))
    except (TypeError, ValueError) as exc:
        raise ValueError(f"software-ga: {exc}") from None


def sweep_run(options, seed, run_dir, should_stop):
    """The sweep runner: one recorded run (a stopped one in ``run_dir`` goes on)."""
    return run_software_ga(seed, out=run_dir, should_stop=should_stop, **options)


def sweep_warm(options_list):
    """Compile (or load) the kernels a run uses before the first one is timed."""
    for options in options_list:
        run_software_ga(0, generations=0, **{k: v for k, v in options.items()
                                              if k != "generations"})
