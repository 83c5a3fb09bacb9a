"""One recorded evolution on any backend: evolve, read back, replay, write the run directory."""

import json

import numpy as np

from sim.chromosome import write_chromosome
from sim.ga_model import rate_from_bits

from .control import ControlProgram

__all__ = ["run_evolution", "summary_of"]


def summary_of(program, *, wall_s, cycles=None):
    """The JSON summary of a finished :class:`host.control.ControlProgram` run.

    ``simulated_ms`` is the total simulated time of all evaluations (the sum of the fitnesses);
    ``cycles`` the clocks the backend simulated (None for the model)."""
    log = program.log
    return dict(system=program.spec.name, seed=program.seed,
                generations=log[-1]["generation"] if log else 0,
                evaluations=len(log), best_fitness_ms=int(program.best),
                success=bool(program.success), target_ms=program.target_ms,
                wall_s=round(wall_s, 3), cycles=cycles,
                simulated_ms=sum(e["fitness"] for e in log))


async def run_evolution(hw, spec, *, seed, record=None, target_ms=None, max_generations=None,
                        replay=True, on_generation=None, clock=None):
    """Evolve on ``hw`` and, with a :class:`host.runs.RunRecord`, record everything.

    Writes into the run directory: ``log.jsonl`` (one line per generation, as it goes),
    ``best.chrom`` (the read-back chromosome in the codec's file format, rate bits as comments),
    ``replay.jsonl`` (the final run state by state) and ``summary.json``. Returns
    ``(program, summary)``; ``clock`` is a zero-argument function giving wall seconds.
    """
    import time
    clock = clock or time.perf_counter
    t0 = clock()

    def on_entry(entry):
        if record is not None:
            record.log(entry)
        if on_generation is not None:
            on_generation(entry)

    program = ControlProgram(hw, spec, seed=seed, target_ms=target_ms,
                             max_generations=max_generations, on_generation=on_entry)
    await program.evolve()
    units = await program.read_back()           # raises if the hardware disagrees with the model
    rows = await program.replay() if replay and program.log[-1]["accepted"] else None
    summary = summary_of(program, wall_s=clock() - t0, cycles=hw.cycles)
    summary["readback_ok"] = True
    if record is not None:
        comments = [f"system {spec.name}, seed {seed}, fitness {program.best} ms"]
        if spec.rate_from_chromosome:
            comments += [f"unit {k} rate bits {u[-2]}{u[-1]} (rate {rate_from_bits(u)})"
                         for k, u in enumerate(units)]
        write_chromosome(record.path("best.chrom"), spec.arch, spec.vfpga_config(units),
                         comments=comments)
        np.save(record.path("units.npy"), np.array(units, np.uint8))
        if rows is not None:
            with open(record.path("replay.jsonl"), "w") as f:
                for row in rows:
                    f.write(json.dumps(row, separators=(",", ":")) + "\n")
        summary["run_dir"] = str(record.dir)
        record.finish(summary)
    return program, summary, rows
