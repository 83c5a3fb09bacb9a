"""Benchmarks of the virtual-FPGA models: the equivalent table per chromosome, word throughput."""

import time

import numpy as np

from evohw.host.lab.benchmarks.figure import Figure
from evohw.params.sensors import reachable_words
from evohw.params.vfpga import FIXED, REDUCING
from evohw.sim.vfpga.fast import equivalent_table, equivalent_tables, outputs
from evohw.sim.vfpga.model import evaluate_words


def _per_call(fn, n):
    t0 = time.perf_counter()
    for _ in range(n):
        fn()
    return (time.perf_counter() - t0) / n


def run(quick):
    rng = np.random.default_rng(0)
    n = 200 if quick else 2000
    figures = []
    for arch in (FIXED, REDUCING):
        pop = rng.integers(0, 2, (n, arch.length), dtype=np.uint8)
        equivalent_tables(arch, pop[:2])                           # compile outside the timing
        single = _per_call(lambda: equivalent_table(arch, pop[0]), n)
        t0 = time.perf_counter()
        equivalent_tables(arch, pop)
        batch = (time.perf_counter() - t0) / n
        words = rng.integers(0, 1 << 32, 100_000 if quick else 1_000_000, dtype=np.uint64)
        words = words.astype(np.uint32)
        outputs(arch, pop[0], words[:64])
        t0 = time.perf_counter()
        outputs(arch, pop[0], words)
        word_rate = len(words) / (time.perf_counter() - t0)
        clear = _per_call(lambda: evaluate_words(arch, pop[0], reachable_words()),
                          1 if quick else 3)
        figures += [
            Figure(f"{arch.name}: 570-entry table, one chromosome", single * 1e6, "us",
                   "evohw.sim.vfpga.fast.equivalent_table (numba, bit-sliced), incl. validation"),
            Figure(f"{arch.name}: 570-entry table, in a batch", batch * 1e6, "us/chromosome",
                   f"evohw.sim.vfpga.fast.equivalent_tables, {n} chromosomes, one core"),
            Figure(f"{arch.name}: 570-entry table, clear model", clear * 1e3, "ms",
                   "evohw.sim.vfpga.model.evaluate_words, Python, one LE at a time"),
            Figure(f"{arch.name}: arbitrary words", word_rate, "words/s",
                   "evohw.sim.vfpga.fast.outputs, one chromosome, incl. bit-plane transpose"),
        ]
    return figures
