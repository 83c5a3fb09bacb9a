"""Benchmarks of the fault analysis (`evohw vfpga faults`): every single fault of one evolved
controller per architecture, on one core, in the library and as the whole command (process
start, imports and compiled-code cache included); the target is well under a minute."""

import subprocess
import sys
import tempfile
import time
from pathlib import Path

from evohw.host.artefacts.faults import fault_analysis
from evohw.host.lab.benchmarks.figure import Figure
from evohw.params.systems import get_system
from evohw.sim.engine.compiled import CompiledEvolution
from evohw.sim.vfpga.codec import write_chromosome

#: The evolved controllers measured: (system, seed), each reaching 300 s in about a second.
CONTROLLERS = (("ch9", 1), ("fixed-ch9", 2))
TARGET_S = 60


def _evolved(directory, system, seed):
    spec = get_system(system)
    engine = CompiledEvolution(spec, seed)
    engine.run()
    return write_chromosome(Path(directory) / f"{system}-s{seed}.chrom", spec.controller,
                            spec.vfpga_config(engine.parent))


def run(quick):
    figures = []
    repeats = 1 if quick else 3
    with tempfile.TemporaryDirectory() as tmp:
        for system, seed in CONTROLLERS:
            chrom = _evolved(tmp, system, seed)
            fault_analysis(chrom, out_dir=tmp, plot=False)        # compiled outside the timing
            best = float("inf")
            for _ in range(repeats):
                t0 = time.perf_counter()
                report, _ = fault_analysis(chrom, out_dir=tmp)
                best = min(best, time.perf_counter() - t0)
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-m", "evohw.host.cli", "vfpga", "faults", str(chrom),
                            "--out", tmp], check=True, capture_output=True)
            command = time.perf_counter() - t0
            arch = report.arch.name
            figures += [
                Figure(f"{arch}: all single faults, library", best, "s",
                       f"{system} seed {seed}: {len(report.faults)} faults, {report.runs} "
                       f"distinct faulty tables run from reset; JSON + PNG; one core"),
                Figure(f"{arch}: evohw vfpga faults, whole command", command, "s",
                       f"process start, imports, cached compiled code; target < {TARGET_S} s"),
                Figure(f"{arch}: faults per second", len(report.faults) / report.seconds,
                       "faults/s", "the analysis alone (faulty tables and their runs), no "
                                   "files"),
            ]
    return figures
