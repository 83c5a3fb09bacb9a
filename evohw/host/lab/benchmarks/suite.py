"""The benchmarks of ``evohw bench`` (``make bench``): measured figures, printed. Speed targets
live here, not in timed tests.

Each benchmark is a module of :mod:`evohw.host.lab.benchmarks` with ``run(quick) -> list[Figure]``; it
is imported by name when it runs, so listing the benchmarks loads none of them.
"""

import importlib
import time

from rich.table import Table

__all__ = ["BENCHMARKS", "run_benchmark", "figure_table"]

#: name -> (module, what it measures)
BENCHMARKS = {
    "beam": ("evohw.host.lab.benchmarks.beam",
             "beam simulator: scalar and numba models, amaranth.sim, cocotb"),
    "systems": ("evohw.host.lab.benchmarks.systems", "whole systems: RTL and model speed, hardware vs "
                                      "software simulation, lockstep"),
    "engine": ("evohw.host.lab.benchmarks.engine",
               "fast engine: inner loop, time to 300 s, its shortcuts"),
    "lut": ("evohw.host.lab.benchmarks.lut", "lookup tables: evaluation speed, GA time to solve"),
    "vfpga": ("evohw.host.lab.benchmarks.vfpga", "vFPGA models: equivalent tables, word throughput"),
    "board": ("evohw.host.lab.benchmarks.board",
              "the board: clocks to 300 s, incremental against plain evaluation, seeds 1-10"),
    "evaluation": ("evohw.host.lab.benchmarks.evaluation",
                   "the control program on the Verilated ch.9 system: clocks and wall time to "
                   "300 s, incremental against plain evaluation, seeds 1-10, beside the "
                   "board's"),
    "board-variants": ("evohw.host.lab.benchmarks.board_variants",
                       "the board's vFPGA variants: clocks of the two-stage board against the "
                       "combinational one for the same evolution, seeds 1-3"),
    "board-time": ("evohw.host.lab.benchmarks.board_time",
                   "the default board's time to 300 s at its 25 MHz: seed 1 and the median of "
                   "seeds 1-10, beside the thesis' 110 s at 50 MHz"),
    "netlist": ("evohw.host.lab.benchmarks.netlist",
                "the gate-level board: synthesis, export and build times; its clock rate "
                "against the RTL board's"),
    "faults": ("evohw.host.lab.benchmarks.faults", "fault analysis: every single fault of an evolved "
                                    "controller (evohw vfpga faults)"),
    "view": ("evohw.host.lab.benchmarks.view",
             "evohw view: a 5-million-generation log's page, ready in "
             "a browser"),
    "task": ("evohw.host.lab.benchmarks.task",
             "the task API: evaluations/s of evohw.task for 1,000 tables against the bare "
             "fitness and the fast engine"),
    "coldstart": ("evohw.host.lab.benchmarks.coldstart",
                  "a new user's first fast run on a fresh clone, "
                  "after make setup's warm-up"),
}


def run_benchmark(name, quick=False):
    """``(figures, seconds)`` of one benchmark; ValueError for an unknown name."""
    if name not in BENCHMARKS:
        raise ValueError(f"unknown benchmark {name!r}; known: {', '.join(BENCHMARKS)}")
    module = importlib.import_module(BENCHMARKS[name][0])
    t0 = time.perf_counter()
    figures = module.run(quick)
    return figures, time.perf_counter() - t0


def figure_table(name, figures, seconds):
    """A rich table of one benchmark's figures."""
    table = Table(title=f"{name} ({seconds:.1f} s)", title_justify="left")
    for col in ("figure", "value", "unit", "how"):
        table.add_column(col, justify="right" if col == "value" else "left")
    for f in figures:
        value = f"{f.value:,.0f}" if abs(f.value) >= 100 else f"{f.value:.3g}"
        table.add_row(f.name, value, f.unit, f.note)
    return table
