"""Benchmark of the board: the simulated board's evolution to 300 s (the control unit in the
gateware, Python out of the loop) beside `make sim`'s (the same ch.9 system Verilated, the
control program in Python), measured in the same run; and what the clocks mean on a 25 MHz
board."""

import tempfile
import time
from pathlib import Path

from evohw.hdl.designs import system_design
from evohw.params.board import CLOCK_HZ
from evohw.params.systems import get_system
from evohw.sim.toolchain.verilated import build_model
from evohw.host.benchmarks.figure import Figure
from evohw.host.engines.registry import make_engine
from evohw.host.records.record import RunRecord

__all__ = ["run"]

SEED = 1


def _evolve(engine, spec, generations, **options):
    """The summary of one evolution from seed 1 to 300 s (or ``generations``), without replay,
    in a scratch run."""
    with tempfile.TemporaryDirectory() as tmp:
        record = RunRecord.create("bench", {}, seed=SEED, out=Path(tmp) / "run")
        summary, _ = make_engine(engine, **options).run(spec, SEED, record, replay=False,
                                                        max_generations=generations)
        return summary


def _raw_rate(spec, clocks):
    """Clocks per second of the Verilated system alone, clocked in C++ (no Python between
    clocks): what bounds both runs."""
    model = build_model(system_design(spec), spec)
    model.tick(1000)
    t0 = time.perf_counter()
    model.tick(clocks)
    return clocks / (time.perf_counter() - t0)


def run(quick):
    spec = get_system("ch9").with_(pipelined=False)
    generations = 3000 if quick else None
    make_sim = _evolve("verilator", spec, generations)
    # the board reports every 1,000 generations and at improvements
    board = _evolve("board", spec, generations, sim=True, report_every=1000)
    raw = _raw_rate(spec, 2_000_000 if quick else 20_000_000)
    same = (board["generations"], board["best_fitness_ms"]) == \
        (make_sim["generations"], make_sim["best_fitness_ms"])
    return [
        Figure("make sim: Verilated ch.9, Python control program", make_sim["wall_s"], "s",
               f"seed {SEED}: {make_sim['generations']:,} generations, "
               f"{make_sim['cycles']:,} clocks"),
        Figure("simulated board: control unit in the gateware", board["wall_s"], "s",
               f"{board['generations']:,} generations, {board['cycles']:,} board clocks, "
               f"same generations and best as make sim: {'yes' if same else 'NO'}"),
        Figure("make sim / simulated board", make_sim["wall_s"] / board["wall_s"], "x",
               "wall time of the evolution (build excluded)"),
        Figure("the same evolution on a 25 MHz board", board["cycles"] / CLOCK_HZ, "s",
               "board clocks / 25 MHz"),
        Figure("simulated board clock rate", board["cycles"] / board["wall_s"], "clocks/s",
               "Verilator, one core"),
        Figure("make sim clock rate", make_sim["cycles"] / make_sim["wall_s"], "clocks/s",
               "Verilator, one core, Python between generations"),
        Figure("the ch.9 system alone, clocked in C++", raw, "clocks/s",
               "the bound of both: Python's share of make sim is 1 - its rate / this"),
    ]
