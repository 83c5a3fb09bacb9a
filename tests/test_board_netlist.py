"""The board's gate-level netlist (Yosys' synth_ecp5 output with the ECP5 cell models and the
MULT18X18D model) behind the same socket bridge as the RTL board, driven by the same host
program: it evolves in lockstep with the fast engine and with the RTL board, reads its
chromosome back and replays it. The netlist's first build takes several minutes (synthesis about
two), so no netlist run is in `make test`: a short lockstep is the `gates` tier (`make
test-gates`, which CI runs after `make test`), the longer runs are slow."""

import asyncio
import json
import subprocess
import sys

import pytest

from evohw.host.access.model import ModelAccess
from evohw.host.control.program import ControlProgram, comparable
from evohw.host.records.outcome import replay_rows
from evohw.params.board import BoardSpec
from evohw.sim.engine.compiled import CompiledEvolution
from evohw.sim.toolchain.uart_bridge import build_bridge
from tests.support import on_simulated_board

pytestmark = pytest.mark.cocotb
SPEC = BoardSpec().system_spec()


def _on_board(bridge, seed, **options):
    return on_simulated_board(bridge, SPEC, seed, max_seconds=1800, **options)


@pytest.mark.gates
def test_a_short_lockstep_of_the_netlist_board_reads_back_and_replays():
    """The default board's netlist (the two-stage vFPGA, the incremental unit) runs seed 7 to
    1.8 s (190 generations): the best of every generation is the fast engine's, the
    chromosome read back is the engine's, and the replay of the best run (the board replays a
    run that reached its target) is the model's, state by state."""
    netlist = build_bridge(BoardSpec(), netlist=True)
    entries = []
    summary, rows = _on_board(netlist, 7, target_ms=1800, on_generation=entries.append)
    engine = CompiledEvolution(SPEC, 7, target_ms=1800)
    engine.run()
    assert engine.generation == 190
    assert [e["best"] for e in entries] == [e["best"] for e in engine.log[:191]]
    assert (summary["generations"], summary["best_fitness_ms"]) == (190, engine.best)
    assert summary["readback_ok"] and summary["replay_ok"]
    assert rows == replay_rows(SPEC, [engine.parent[0]])


@pytest.mark.slow
@pytest.mark.parametrize("evaluation", ["incremental", "plain"])
def test_the_netlist_board_evolves_as_the_rtl_board_and_the_engine(evaluation):
    netlist = build_bridge(BoardSpec(), netlist=True)
    rtl = build_bridge(BoardSpec())
    entries = {}
    summaries = {}
    for name, bridge in (("netlist", netlist), ("rtl", rtl)):
        entries[name] = []
        summaries[name], _ = _on_board(bridge, 2, max_generations=300, replay=False,
                                       evaluation=evaluation,
                                       on_generation=entries[name].append)
    engine = CompiledEvolution(SPEC, 2)
    engine.run(300)
    assert comparable(entries["netlist"]) == comparable(entries["rtl"])
    assert [e["best"] for e in entries["netlist"]] == [e["best"] for e in engine.log[:301]]
    # (not the clocks: after 5 s without a report the host asks for the fitness, and the board
    # answers between generations, so the clocks count the wall time of a slow simulator too)
    for key in ("generations", "best_fitness_ms", "steps_simulated",
                "neutral_offspring", "resumed_offspring", "readback_ok"):
        assert summaries["netlist"][key] == summaries["rtl"][key], key
    assert summaries["netlist"]["readback_ok"]


#: The board's other vFPGAs (docs/board.md): the pipelined one with the plain evaluation, and
#: the combinational one with the incremental evaluation; generations and seed.
OTHER_BOARDS = {
    "pipelined": (BoardSpec(evaluation="plain", vfpga="pipelined"), 120, 5),
    "combinational": (BoardSpec(vfpga="combinational"), 400, 3),
}


@pytest.mark.slow
@pytest.mark.parametrize("name", list(OTHER_BOARDS))
def test_another_vfpgas_netlist_runs_in_lockstep_and_replays_its_best(name):
    """A board with another vFPGA at gate level: the control program's log, the read-back
    and the replay state by state, as its RTL does in tests/test_board_sim.py."""
    board, generations, seed = OTHER_BOARDS[name]
    entries = []
    summary, rows = on_simulated_board(build_bridge(board, netlist=True), board.system_spec(),
                                       seed, max_seconds=3600, max_generations=generations,
                                       evaluation=board.evaluation,
                                       on_generation=entries.append, graphics_period=50)
    program = ControlProgram(ModelAccess(SPEC), SPEC, seed=seed, max_generations=generations)
    asyncio.run(program.evolve())
    assert comparable(entries) == comparable(program.log)
    assert summary["readback_ok"] and summary["replay_ok"]
    assert summary["best_fitness_ms"] == program.best
    assert rows == replay_rows(SPEC, [program.shadow[0].parent])
    if board.incremental:                 # the steps the fast engine's shortcuts simulate
        engine = CompiledEvolution(SPEC, seed)
        engine.run(generations)
        assert summary["steps_simulated"] == engine.stats.steps_simulated


@pytest.mark.slow
def test_evohw_board_sim_netlist_reads_back_and_replays(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "evohw.host.cli", "board", "--sim", "--netlist",
                           "--seed", "7", "--target-ms", "5000", "--json",
                           "--out", str(tmp_path / "run")],
                          capture_output=True, text=True, timeout=3600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    summary = json.loads(proc.stdout.strip().splitlines()[-1])
    engine = CompiledEvolution(SPEC, 7, target_ms=5000)
    engine.run()
    assert (summary["generations"], summary["best_fitness_ms"]) == (engine.generation,
                                                                    engine.best)
    assert summary["readback_ok"] and summary["replay_ok"]


def test_netlist_needs_the_simulated_board():
    proc = subprocess.run([sys.executable, "-m", "evohw.host.cli", "board", "--port",
                           "socket://127.0.0.1:9", "--netlist", "--seed", "1"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode != 0 and "--netlist" in proc.stderr
