"""What a finished run leaves in its run directory, whichever engine or board ran it: its
summary, the replay of its best controller state by state, ``best.chrom`` and ``units.npy``
(:mod:`evohw.host.records.record` keeps the files)."""

import numpy as np

from evohw.host.records.columns import ColumnRows
from evohw.params.ga import rate_from_bits
from evohw.sim.beam.fast import table_trace
from evohw.sim.vfpga.codec import write_chromosome
from evohw.sim.vfpga.ram_table import controller_table

__all__ = ["summarize", "replay_rows", "write_results"]


def summarize(spec, seed, *, generations, evaluations, best, target_ms, wall_s, simulated_ms,
              cycles=None):
    """The JSON summary of a finished run. ``simulated_ms`` is the total simulated time of all
    evaluations (the sum of the fitnesses); ``cycles`` the clocks a clocked backend simulated."""
    return dict(system=spec.name, seed=seed, generations=generations, evaluations=evaluations,
                best_fitness_ms=int(best), success=best >= target_ms, target_ms=target_ms,
                wall_s=round(wall_s, 3), cycles=cycles, simulated_ms=simulated_ms)


def replay_rows(spec, units, should_stop=None):
    """The run of the best controller from reset, state by state, computed by the compiled
    model (:func:`evohw.sim.beam.fast.table_trace`, bit-exact with the clear one): the rows the
    control program's replay reads from the hardware; None if ``should_stop()`` was already
    true (the whole trace takes a few milliseconds; turning it into rows, a fraction of a
    second)."""
    if should_stop is not None and should_stop():
        return None
    table = controller_table(spec.controller, spec.vfpga_config(units))
    return ColumnRows(table_trace(spec.beam, table))


def write_results(record, spec, seed, units, best, rows, summary):
    comments = [f"system {spec.name}, seed {seed}, fitness {best} ms"]
    if spec.rate_from_chromosome:
        comments += [f"unit {k} rate bits {u[-2]}{u[-1]} (rate {rate_from_bits(u)})"
                     for k, u in enumerate(units)]
    write_chromosome(record.path("best.chrom"), spec.controller, spec.vfpga_config(units),
                     comments=comments)
    np.save(record.path("units.npy"), np.array(units, np.uint8))
    if rows is not None:
        record.write_replay(rows)
    summary["run_dir"] = str(record.dir)
    record.finish(summary)
