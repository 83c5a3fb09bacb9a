"""Whole systems: the control program on the model, on cocotb-RTL and on the Verilated harness
gives identical per-generation logs for the same seed (lockstep), reads back the model's
parent, and replays; plus the control program's own rules."""

import asyncio
import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from evohw.host.access.model import ModelAccess
from evohw.host.access.verilator import VerilatedAccess
from evohw.host.control.program import ControlProgram, ReadbackMismatch, comparable
from evohw.host.engines.registry import RtlEngine
from evohw.host.engines.program_run import run_evolution
from evohw.host.records.record import RunRecord, read_replay
from evohw.params.ga import ch9_rate
from evohw.params.systems import get_system
from evohw.params.vfpga import VfpgaVariant
from tests.support import simulator_params

CH9_COMB = get_system("ch9").with_(vfpga=VfpgaVariant.COMBINATIONAL)
CH9_PIPE = get_system("ch9")
CH8 = get_system("ch8-1ms")


def _model_log(spec, seed, generations):
    program, summary, rows = asyncio.run(run_evolution(
        ModelAccess(spec), spec, seed=seed, max_generations=generations))
    return program, summary, rows


def _rtl_run(tmp_path, spec, seed, generations, simulator="verilator"):
    record = RunRecord.create("test", spec.to_dict(), seed=seed, out=tmp_path / "rtl")
    RtlEngine(simulator).run(spec, seed, record, max_generations=generations, replay=True)
    return record


# --- lockstep: RTL under cocotb = model ---------------------------------------------------------

@pytest.mark.parametrize("simulator", simulator_params())
@pytest.mark.parametrize("spec,seed,generations", [
    # (cocotb drives every clock from Python: short windows here, which still exercise every
    # control line and the read-back and replay; the Verilated harness below runs the same
    # systems for longer in lockstep, and the simulated board 2,000 generations. ch.8 is
    # slow-marked: its build is its own, and the harness's lockstep below checks the same
    # gateware and control lines in the default suite.)
    pytest.param(CH9_COMB, 11, 60, id="ch9-combinational"),
    pytest.param(CH9_PIPE, 12, 8, id="ch9-pipelined"),
    pytest.param(CH8, 13, 20, id="ch8-1ms", marks=pytest.mark.slow),
])
def test_rtl_under_cocotb_runs_in_lockstep_with_the_model(tmp_path, simulator, spec, seed,
                                                          generations):
    if simulator == "icarus":
        if spec is not CH9_COMB:
            pytest.skip("Icarus runs the ch.9 combinational system only (it is slow per clock)")
        generations = 30
    record = _rtl_run(tmp_path, spec, seed, generations, simulator)
    program, _, rows = _model_log(spec, seed, generations)
    rtl_log = record.read_log()
    assert len(rtl_log) == generations + 1      # generation 0 and G generations
    assert comparable(rtl_log) == comparable(program.log), f"seed {seed}"
    summary = record.summary()
    assert summary["readback_ok"] and summary["best_fitness_ms"] == program.best
    # The chromosome file holds the read-back configuration, which is the model's parent.
    from evohw.sim.vfpga.codec import read_chromosome
    _, bits = read_chromosome(record.path("best.chrom"))
    assert np.array_equal(bits, spec.vfpga_config([u.parent for u in program.shadow]))
    if rows is not None:                        # the last offspring was accepted: replayed
        replay = read_replay(record)
        assert replay == rows
        assert replay[-1]["ms"] == program.best


# --- lockstep: the Verilated harness = model -------------------------------------------------

@pytest.mark.cocotb
@pytest.mark.parametrize("spec,seed,generations", [
    pytest.param(CH9_COMB, 21, 1500, id="ch9-combinational"),
    pytest.param(CH8, 22, 150, id="ch8-1ms"),
])
def test_verilated_harness_runs_in_lockstep_with_the_model(spec, seed, generations):
    # plain: every offspring from reset (tests/test_incremental_program.py: with the unit)
    hw = VerilatedAccess(spec, "plain")
    rtl, summary, rtl_rows = asyncio.run(run_evolution(hw, spec, seed=seed,
                                                       max_generations=generations))
    model, _, model_rows = _model_log(spec, seed, generations)
    assert comparable(rtl.log) == comparable(model.log), f"seed {seed}"
    assert rtl_rows == model_rows
    assert summary["cycles"] >= summary["simulated_ms"] * spec.step_period \
        if spec.hardware_simulation else summary["cycles"] > 0


def test_a_short_evolution_to_a_low_target_replays_the_winner():
    spec = CH9_COMB.with_(beam=CH9_COMB.beam.with_(max_fitness=3_000))
    program, summary, rows = _model_log(spec, seed=5, generations=None)
    assert summary["success"] and program.best == 3_000
    assert rows[0]["ms"] == 0 and rows[-1]["ms"] == 3_000 and rows[-1]["done"] == 1
    assert [r["ms"] for r in rows] == list(range(3_001))


# --- the control program's rules ------------------------------------------------------------

def test_equal_fitness_is_accepted_and_best_never_decreases():
    program, _, _ = _model_log(CH9_COMB, seed=3, generations=400)
    best = program.log[0]["fitness"]
    saw_equal = False
    for entry in program.log[1:]:
        assert entry["accepted"] == (entry["fitness"] >= best)
        saw_equal |= entry["accepted"] and entry["fitness"] == best
        best = max(best, entry["fitness"])
        assert entry["best"] == best
    assert saw_equal


def test_the_ch9_rate_follows_the_best_fitness():
    program, _, _ = _model_log(CH9_COMB, seed=3, generations=300)
    for before, entry in zip(program.log, program.log[1:]):
        assert entry["rate"] == ch9_rate(before["best"])
    assert [ch9_rate(ms) for ms in (0, 1_999, 2_000, 19_999, 20_000, 150_000, 300_000)] \
        == [4, 4, 3, 3, 2, 1, 1]


def test_ch8_rates_come_from_each_units_own_bits():
    program, _, _ = _model_log(CH8, seed=5, generations=300)
    rates = [tuple(e["rate"]) for e in program.log[1:]]
    assert all(len(r) == 4 and all(1 <= k <= 4 for k in r) for r in rates)
    assert len(set(rates)) > 1                  # the rates evolve


def test_the_same_seed_gives_the_same_run_and_another_seed_another():
    a, _, _ = _model_log(CH9_COMB, seed=8, generations=200)
    b, _, _ = _model_log(CH9_COMB, seed=8, generations=200)
    c, _, _ = _model_log(CH9_COMB, seed=9, generations=200)
    assert comparable(a.log) == comparable(b.log) != comparable(c.log)


class _CorruptReadback(ModelAccess):
    def get(self, port):
        value = super().get(port)
        return value ^ (self.ser_index == 7) if port == "ser_data" else value


def test_a_wrong_read_back_is_caught():
    spec = CH9_COMB
    program = ControlProgram(_CorruptReadback(spec), spec, seed=1, max_generations=5)
    asyncio.run(program.evolve())
    with pytest.raises(ReadbackMismatch, match="unit 0: .* first at bit 7"):
        asyncio.run(program.read_back())


def test_target_outside_the_cap_is_refused():
    with pytest.raises(ValueError, match="target_ms must be in 1..300000"):
        ControlProgram(ModelAccess(CH9_COMB), CH9_COMB, seed=1, target_ms=400_000)


# --- the command line, across process boundaries -------------------------------------------------

@pytest.mark.cocotb
def test_evolve_on_rtl_from_the_repo_root_with_the_default_run_directory():
    # The cocotb simulator runs in its build directory: the relative default run directory
    # must reach it as an absolute path.
    root = Path(__file__).resolve().parent.parent
    summaries = {}
    for engine in ("rtl", "model"):
        proc = subprocess.run([sys.executable, "-m", "evohw.host.cli", "evolve", "--engine", engine,
                               "--seed", "7", "--generations", "150", "--json"],
                              cwd=root, capture_output=True, text=True, timeout=900)
        assert proc.returncode == 0, proc.stderr[-3000:]
        summaries[engine] = json.loads(proc.stdout.strip().splitlines()[-1])
        run_dir = Path(summaries[engine]["run_dir"])
        assert run_dir.is_relative_to(root / "runs")
        log = RunRecord.open(run_dir).read_log()
        shutil.rmtree(run_dir)
        assert len(log) == 151 and log[-1]["generation"] == 150
    for engine, summary in summaries.items():
        assert summary["generations"] == 150 and summary["evaluations"] == 151, engine
    assert summaries["rtl"]["best_fitness_ms"] == summaries["model"]["best_fitness_ms"]
