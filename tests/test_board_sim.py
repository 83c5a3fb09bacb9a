"""The simulated board (its logic Verilated behind a TCP socket) driven by the host program
through socket://: the on-chip control unit runs in lockstep with the Python control program,
the command line records a run like `evohw evolve`, and the simulator's loops are bounded."""

import asyncio
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from evohw.host.access.model import ModelAccess
from evohw.host.control.program import ControlProgram, comparable
from evohw.host.records.outcome import replay_rows
from evohw.host.records.record import RunRecord, read_replay
from evohw.params.board import BoardSpec
from evohw.params.systems import with_target
from evohw.sim.engine.compiled import CompiledEvolution
from evohw.sim.toolchain.uart_bridge import build_bridge, start_bridge
from tests.support import SerialDeviceBridge, on_simulated_board

pytestmark = pytest.mark.cocotb
SPEC = BoardSpec().system_spec()


@pytest.fixture(scope="module")
def bridge():
    return build_bridge(BoardSpec())


def _on_board(bridge, seed, **options):
    return on_simulated_board(bridge, SPEC, seed, **options)


# The plain evaluation runs 500 generations (2,000 took 11 s a seed, simulating every ms of
# every run): the same packets and counters as the incremental evaluation's 2,000 generations,
# which simulate a tenth of the steps.
@pytest.mark.parametrize("seed,evaluation,report_every,generations", [
    (1, "incremental", None, 2000), (2, "incremental", None, 2000), (1, "plain", None, 500),
    (2, "plain", None, 500),
    # a fitness report per generation instead of the compact log packets
    (1, "incremental", 1, 2000),
])
def test_the_control_unit_runs_in_lockstep_with_the_control_program(bridge, seed, evaluation,
                                                                     report_every, generations):
    entries = []
    summary, _ = _on_board(bridge, seed, max_generations=generations, report_every=report_every,
                           replay=False, on_generation=entries.append, evaluation=evaluation)
    program = ControlProgram(ModelAccess(SPEC), SPEC, seed=seed, max_generations=generations)
    asyncio.run(program.evolve())
    assert comparable(entries) == comparable(program.log), f"seed {seed}"
    assert summary["generations"] == generations and summary["best_fitness_ms"] == program.best
    assert summary["readback_ok"]                  # the chromosome sent = the model's parent
    # The board's counters: the incremental evaluation simulates exactly the steps the fast
    # engine's shortcuts do and finds the same neutral offspring; plain simulates every run.
    engine = CompiledEvolution(SPEC, seed)
    engine.run(generations)
    assert summary["evaluation"] == evaluation
    if evaluation == "incremental":
        assert summary["steps_simulated"] == engine.stats.steps_simulated
        assert summary["neutral_offspring"] == engine.stats.neutral
        assert summary["neutral_offspring"] + summary["resumed_offspring"] == generations
    else:
        assert summary["steps_simulated"] == sum(e["fitness"] for e in program.log)
        assert summary["neutral_offspring"] == summary["resumed_offspring"] == 0


# The default board (the two-stage vFPGA: layer 3 registered, a step every 2 clocks, the
# incremental evaluation with a walk a stage longer) and the board's other vFPGAs
# (docs/board.md), each its own build, against the same model: the log, the read-back, the
# replay (single steps that wait for the vFPGA's latency) and the counters.
# - combinational: the reducing layer unclocked, a step every clock (no timing margin);
# - pipelined: the clocked reducing layer, a step every 10 clocks, the plain evaluation.
PIPELINED = BoardSpec(evaluation="plain", vfpga="pipelined")
COMBINATIONAL = BoardSpec(vfpga="combinational")
#: board -> (generations, seed, replay's graphics period, step period, controller latency)
BOARDS = {"two-stage": (BoardSpec(), 1500, 3, 200, 2, 1),
          "combinational": (COMBINATIONAL, 1500, 3, 200, 1, 0),
          "pipelined": (PIPELINED, 120, 5, 50, 10, 5)}


@pytest.mark.parametrize("name", list(BOARDS))
def test_each_boards_vfpga_runs_in_lockstep_and_replays_its_best(name, bridge):
    board, generations, seed, graphics_period, period, latency = BOARDS[name]
    spec = board.system_spec()
    assert (spec.step_period, spec.controller_latency) == (period, latency)
    entries = []
    summary, rows = on_simulated_board(bridge if board == BoardSpec() else build_bridge(board),
                                       spec, seed,
                                       max_generations=generations, evaluation=board.evaluation,
                                       on_generation=entries.append,
                                       graphics_period=graphics_period)
    program = ControlProgram(ModelAccess(SPEC), SPEC, seed=seed, max_generations=generations)
    asyncio.run(program.evolve())
    assert comparable(entries) == comparable(program.log), f"seed {seed}"
    assert summary["readback_ok"] and summary["replay_ok"]
    assert summary["best_fitness_ms"] == program.best
    if board.incremental:             # the steps and neutral offspring of the engine's shortcuts
        engine = CompiledEvolution(SPEC, seed)
        engine.run(generations)
        assert summary["steps_simulated"] == engine.stats.steps_simulated
        assert summary["neutral_offspring"] == engine.stats.neutral
        assert summary["neutral_offspring"] + summary["resumed_offspring"] == generations
    else:
        assert summary["steps_simulated"] == sum(e["fitness"] for e in program.log)
    assert summary["cycles"] >= period * summary["steps_simulated"]
    assert rows == replay_rows(SPEC, [program.shadow[0].parent])


@pytest.mark.parametrize("board", [PIPELINED, COMBINATIONAL],
                         ids=["pipelined", "combinational"])
def test_evohw_board_sim_builds_and_records_another_vfpgas_board(tmp_path, board):
    out = tmp_path / "run"
    proc = subprocess.run([sys.executable, "-m", "evohw.host.cli", "board", "--sim", "--seed", "2",
                           "--vfpga", board.vfpga, "--evaluation", board.evaluation,
                           "--target-ms", "3000", "--no-replay", "--json", "--out", str(out)],
                          capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    summary = json.loads(proc.stdout.strip().splitlines()[-1])
    engine = CompiledEvolution(SPEC, 2, target_ms=3000)
    engine.run()
    assert summary["success"] and summary["generations"] == engine.generation
    assert summary["evaluation"] == board.evaluation
    spec = RunRecord.open(out).config["config"]["spec"]
    assert spec == with_target(board.system_spec(), 3000).to_dict()
    assert spec["vfpga"] == board.vfpga.value


def test_evohw_board_sim_records_a_run_like_evolve(tmp_path):
    out = tmp_path / "run"
    proc = subprocess.run([sys.executable, "-m", "evohw.host.cli", "board", "--sim", "--seed", "1",
                           "--target-ms", "5000", "--report-every", "10", "--json",
                           "--out", str(out)], capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stderr[-3000:]
    summary = json.loads(proc.stdout.strip().splitlines()[-1])
    engine = CompiledEvolution(SPEC, 1, target_ms=5000)
    engine.run()
    assert summary["generations"] == engine.generation
    assert summary["best_fitness_ms"] == engine.best and summary["success"]
    assert summary["readback_ok"] and summary["replay_ok"] and summary["engine"] == "board"
    for key in ("generations", "evaluations", "best_fitness_ms", "success", "wall_s", "cycles",
                "seed", "run_dir"):
        assert key in summary
    record = RunRecord.open(out)
    log = record.read_log()
    assert log[0]["generation"] == 0 and log[-1]["best"] <= summary["best_fitness_ms"]
    assert all(e["generation"] % 10 == 0 or e["accepted"] for e in log)
    rows = read_replay(record)
    assert rows == replay_rows(SPEC, [engine.parent[0]])
    for name in ("best.chrom", "evolution.png", "replay.png", "summary.json"):
        assert record.path(name).exists()


def test_a_stop_ends_the_run_at_the_next_generation(bridge):
    entries = []
    summary, rows = _on_board(bridge, 4, report_every=1, on_generation=entries.append,
                              should_stop=lambda: len(entries) > 20)
    assert summary["stopped"] and not summary["success"]
    assert summary["generations"] >= 20 and summary["readback_ok"]


def test_the_simulator_exits_when_nobody_connects(bridge):
    process, _ = start_bridge(bridge, accept_seconds=0.5)
    assert process.wait(timeout=30) == 3
    assert "nobody connected" in process.stderr.read()


def _children(pid):
    """The PIDs whose parent is ``pid`` (Linux /proc)."""
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            if int(stat.read_text().rsplit(")", 1)[1].split()[1]) == pid:
                found.append(int(stat.parent.name))
        except (OSError, IndexError, ValueError):
            continue
    return found


#: A run that reaches its target early with a long replay: seed 41 passes 20,000 ms at
#: generation 840 with a controller that balances the whole 300,000 ms (a second of evolution,
#: then seconds of replay to stop or break).
REPLAY_SEED, REPLAY_TARGET_MS = 41, 20_000


def _board_until_the_replay(out, seed=REPLAY_SEED, target_ms=REPLAY_TARGET_MS):
    """`evohw board --sim` started, returned once its replay has begun (the summary written
    before the replay appears)."""
    process = subprocess.Popen([sys.executable, "-m", "evohw.host.cli", "board", "--sim",
                                "--seed", str(seed), "--target-ms", str(target_ms),
                                "--out", str(out)],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    deadline = time.monotonic() + 600
    while not (out / "summary.json").exists():
        assert process.poll() is None and time.monotonic() < deadline, process.communicate()[0]
        time.sleep(0.02)
    return process


def _evolution_kept(out, seed=REPLAY_SEED, target_ms=REPLAY_TARGET_MS):
    """The finished evolution's records are whole: the log to its last generation, the
    read-back chromosome and a summary; returns the summary."""
    record = RunRecord.open(out)
    summary = record.summary()
    engine = CompiledEvolution(SPEC, seed, target_ms=target_ms)
    engine.run()
    assert summary["generations"] == engine.generation and summary["readback_ok"]
    log = record.read_log()
    assert len(log) == engine.generation + 1 and log[-1]["best"] == engine.best
    assert record.path("best.chrom").exists() and record.path("units.npy").exists()
    assert (np.load(record.path("units.npy"))[0] == engine.parent[0]).all()
    return summary


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_a_stop_during_the_replay_keeps_the_evolution_and_exits_130(tmp_path, signum):
    """Ctrl-C during the replay used to be ignored (even three times), SIGTERM killed the
    run at once with only config.json and part of log.bin, and a stopped run exited 0."""
    out = tmp_path / "run"
    process = _board_until_the_replay(out)
    t0 = time.monotonic()
    process.send_signal(signum)
    text, _ = process.communicate(timeout=60)
    assert process.returncode == 130 and time.monotonic() - t0 < 10, text
    assert "stopped during the replay; the evolution had ended" in text
    summary = _evolution_kept(out)
    assert summary["replay"] == "stopped" and "replay_ok" not in summary
    assert read_replay(RunRecord.open(out)) is None


def test_the_bridge_dying_during_the_replay_keeps_the_evolution_and_says_so(tmp_path):
    """The log used to lack its last entries and there was no best.chrom nor summary."""
    out = tmp_path / "run"
    process = _board_until_the_replay(out)
    bridges = _children(process.pid)
    assert bridges, "no simulated board"
    for pid in bridges:
        os.kill(pid, signal.SIGKILL)
    text, _ = process.communicate(timeout=120)
    assert process.returncode == 1, text
    assert "the replay failed" in text and f"are in {out}/" in text
    summary = _evolution_kept(out)
    assert summary["replay"] == "failed" and summary["replay_error"]


def test_the_board_quickstarts_command_runs_over_a_serial_device(bridge, tmp_path):
    """docs/board.md's quickstart command, `evohw board --port /dev/ttyUSB0 --seed 1`, read from
    the docs, on a pseudo-terminal bridged to the simulated board (a real board's USB-UART is
    a tty too), to 3 s of balance: the evolution, the read-back and the replay."""
    doc = (Path(__file__).resolve().parents[1] / "docs" / "board.md").read_text()
    [command] = {line.strip() for line in doc.splitlines()
                 if line.strip().startswith("evohw board --port /dev/ttyUSB0")}
    args = command.split()[1:]
    process, port = start_bridge(bridge, max_seconds=600)
    try:
        with SerialDeviceBridge(port) as device:
            args[args.index("/dev/ttyUSB0")] = device.device
            proc = subprocess.run([sys.executable, "-m", "evohw.host.cli", *args,
                                   "--target-ms", "3000", "--json",
                                   "--out", str(tmp_path / "run")],
                                  capture_output=True, text=True, timeout=600)
    finally:
        _, log = process.communicate(timeout=60)
    assert proc.returncode == 0, proc.stderr[-3000:]
    summary = json.loads(proc.stdout.strip().splitlines()[-1])
    engine = CompiledEvolution(SPEC, 1, target_ms=3000)
    engine.run()
    assert summary["success"] and summary["readback_ok"] and summary["replay_ok"]
    assert (summary["generations"], summary["best_fitness_ms"]) == (engine.generation,
                                                                    engine.best)
    assert "the host disconnected" in log, log
