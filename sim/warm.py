"""Compile the numba kernels once, at set-up (``make setup`` runs this module), so that the first
evolution on a fresh clone does not spend its first 20 s compiling. The kernels are cached on
disk (``cache=True``, in ``__pycache__`` beside their sources): later processes load them.

Each kernel is compiled once per argument types, not per value, so one short run per
architecture and simulation kind covers every system."""

import time

import numpy as np

from evohw.params.systems import SYSTEMS
from evohw.params.vfpga import get_architecture
from evohw.sim.beam.fast import table_fitness, table_trace
from evohw.sim.engine.compiled import CompiledEvolution
from evohw.sim.vfpga.fast import equivalent_table

__all__ = ["warm_kernels", "main"]


def warm_kernels():
    """Run every compiled path once (a few generations of each thesis system and a lookup
    table's fitness); returns the seconds it took."""
    t0 = time.perf_counter()
    for spec in SYSTEMS.values():
        CompiledEvolution(spec, 0).run(2)
    spec = SYSTEMS["ch9"]
    table_fitness(spec.beam, np.zeros((19, 10, 3), np.uint8))
    table_trace(spec.beam, np.zeros((19, 10, 3), np.uint8))
    for arch in ("reducing", "fixed"):          # a run's table, for its replay and records
        equivalent_table(arch, np.zeros(get_architecture(arch).length, np.uint8))
    return time.perf_counter() - t0


def main():
    print(f"numba kernels compiled and cached in {warm_kernels():.1f} s")


if __name__ == "__main__":
    main()
