"""The control program drives the incremental evaluation unit: on the bit-exact model, on the
Verilated system and under cocotb it resumes every offspring after generation 0 against its
parent's visit log, in lockstep with the fast engine (the same per-generation log, the same
steps simulated and neutral offspring as the engine's shortcuts); the unit's compiled model
equals the clear one; the choice of evaluation is checked by name."""

import asyncio
import json
import subprocess
import sys

import numpy as np
import pytest

import evohw
from evohw.host.access.model import ModelAccess
from evohw.host.access.verilator import VerilatedAccess
from evohw.host.control.program import ControlProgram, comparable
from evohw.host.engines.program_run import run_evolution
from evohw.host.engines.registry import RtlEngine, make_engine
from evohw.host.records.record import RunRecord, read_replay
from evohw.params.sensors import TABLE_SIZE
from evohw.params.systems import SpecOptionError, evaluation_for, get_system
from evohw.params.vfpga import VfpgaVariant
from evohw.sim.beam.incremental_unit import IncrementalUnitModel
from evohw.sim.beam.visit_log import evaluate_offspring, record_run
from evohw.sim.engine.compiled import CompiledEvolution
from tests.support import simulator_params

CH9 = get_system("ch9")
COMB = CH9.with_(vfpga=VfpgaVariant.COMBINATIONAL)
TWO_STAGE = CH9.with_(vfpga=VfpgaVariant.TWO_STAGE)


def _fast(spec, seed, generations):
    engine = CompiledEvolution(spec, seed)
    engine.run(generations)
    return engine


def _assert_lockstep(summary, log, spec, seed, generations):
    """The log, steps and neutral offspring of a control-program run are the fast engine's."""
    engine = _fast(spec, seed, generations)
    assert comparable(log) == comparable(engine.log), f"{spec.name} seed {seed}"
    assert summary["evaluation"] == "incremental"
    assert summary["steps_simulated"] == engine.stats.steps_simulated
    assert summary["neutral_offspring"] == engine.stats.neutral
    assert summary["neutral_offspring"] + summary["resumed_offspring"] == generations


# --- the unit's compiled model = the clear model ----------------------------------------------

def _offspring(rng, parent, flips):
    """``parent`` with 0 .. ``flips`` random cells flipped (0: the same table)."""
    child = parent.copy()
    child[rng.integers(0, TABLE_SIZE, rng.integers(0, flips + 1))] ^= 1
    return child


@pytest.mark.parametrize("seed", range(4))
def test_the_compiled_unit_model_equals_the_clear_model(seed):
    # a chain of offspring, each a few cells from the parent then, accepted when it scores at
    # least as well (as the GA does)
    params = COMB.beam.with_(max_fitness=20_000)
    rng = np.random.default_rng(seed)
    parent_table = rng.integers(0, 2, TABLE_SIZE, dtype=np.uint8)
    unit = IncrementalUnitModel(params)
    assert unit.run_from_reset(parent_table).fitness == record_run(parent_table, params).fitness
    unit.accept()
    clear = record_run(parent_table, params)
    kinds = set()
    for _ in range(150):
        table = _offspring(rng, parent_table, flips=3)
        identical = bool(np.array_equal(table, parent_table))
        outcome = unit.resume(table, identical)
        expected = evaluate_offspring(clear, parent_table, table, params)
        kinds.add(expected.kind)
        assert outcome.kind == expected.kind
        assert outcome.fitness == expected.run.fitness
        assert outcome.simulated == expected.simulated
        record = unit.current
        assert [int(c) for c in record.steps] == [v.step for v in expected.run.visits]
        assert [tuple(map(int, s)) for s in record.states] == \
            [(v.x, v.v, v.b) for v in expected.run.visits]
        assert [int(m) for m in record.motors] == [v.motor for v in expected.run.visits]
        final = expected.run.final
        assert record.final == (final.x, final.v, final.b)
        if outcome.fitness >= clear.fitness:              # accepted: the parent's now
            unit.accept()
            clear, parent_table = expected.run, table
    assert kinds == {"identical", "neutral", "resumed"}   # every path was taken


def test_a_resume_with_no_parent_runs_from_reset():
    params = COMB.beam
    table = np.random.default_rng(5).integers(0, 2, TABLE_SIZE, dtype=np.uint8)
    outcome = IncrementalUnitModel(params).resume(table, identical=False)
    assert (outcome.kind, outcome.start_step) == ("reset", 0)
    assert outcome.fitness == record_run(table, params).fitness


# --- the control program on each backend, in lockstep with the fast engine --------------------

@pytest.mark.parametrize("spec,seed,generations", [
    (COMB, 1, 800), (TWO_STAGE, 2, 600), (get_system("fixed-ch9"), 3, 400),
    (get_system("ram-ch9"), 4, 400),
], ids=["ch9-combinational", "ch9-two-stage", "fixed-ch9", "ram-ch9"])
def test_the_model_backend_drives_the_unit_in_lockstep_with_the_fast_engine(spec, seed,
                                                                             generations):
    access = ModelAccess(spec)
    assert access.incremental and "sim_resume" in access.signature.members
    program, summary, rows = asyncio.run(run_evolution(access, spec, seed=seed,
                                                       max_generations=generations))
    _assert_lockstep(summary, program.log, spec, seed, generations)


def test_the_plain_evaluation_simulates_every_run_from_reset():
    access = ModelAccess(COMB, "plain")
    assert not access.incremental and "sim_resume" not in access.signature.members
    program, summary, _ = asyncio.run(run_evolution(access, COMB, seed=1, max_generations=300))
    engine = _fast(COMB, 1, 300)
    assert comparable(program.log) == comparable(engine.log)
    assert summary["evaluation"] == "plain"
    assert summary["steps_simulated"] == sum(e["fitness"] for e in program.log) \
        > engine.stats.steps_simulated
    assert summary["neutral_offspring"] == summary["resumed_offspring"] == 0


def test_a_resumed_incremental_run_goes_on_exactly(tmp_path):
    # a model run stopped at a checkpoint and resumed: the unit's record of the parent is
    # rebuilt by evaluating it once, and the counters go on from the checkpoint's
    stops = iter([False] * 250 + [True])
    record = RunRecord.create("test", {}, seed=6, out=tmp_path / "run")
    _, first, _ = asyncio.run(run_evolution(ModelAccess(COMB), COMB, seed=6, record=record,
                                            max_generations=500, should_stop=lambda: next(stops),
                                            replay=False))
    assert first["interrupted"]
    program, summary, _ = asyncio.run(run_evolution(ModelAccess(COMB), COMB, seed=6,
                                                    record=record, max_generations=500,
                                                    resume=True, replay=False))
    _assert_lockstep(summary, record.read_log(), COMB, 6, 500)


# (the two-stage system is slow-marked: its build is one more, and the board's tests run the
# same unit with the two-stage vFPGA under its control unit in the default suite)
@pytest.mark.cocotb
@pytest.mark.parametrize("spec,seed,generations", [
    (COMB, 21, 1500), pytest.param(TWO_STAGE, 22, 800, marks=pytest.mark.slow),
    (get_system("ram-ch9"), 23, 500),
], ids=["ch9-combinational", "ch9-two-stage", "ram-ch9"])
def test_the_verilated_system_drives_the_unit_in_lockstep_with_the_fast_engine(spec, seed,
                                                                               generations):
    target = spec.with_(beam=spec.beam.with_(max_fitness=20_000))   # a short replay as well
    hw = VerilatedAccess(target)
    assert hw.evaluation == "incremental"
    program, summary, rows = asyncio.run(run_evolution(hw, target, seed=seed,
                                                       max_generations=generations))
    _assert_lockstep(summary, program.log, target, seed, program.log[-1]["generation"])
    # the walk is the whole overhead: at most 576 + L clocks a generation beyond the steps
    steps = summary["steps_simulated"] * target.step_period
    assert steps <= summary["cycles"] <= steps + len(program.log) * 2000 + 20 * len(rows or ())
    model, _, model_rows = asyncio.run(run_evolution(ModelAccess(target), target, seed=seed,
                                                     max_generations=generations))
    assert rows == model_rows


@pytest.mark.slow
@pytest.mark.cocotb
def test_make_sims_whole_run_is_the_fast_engines_generation_by_generation():
    # seed 1 to 300 s on make sim's system (about 20 s; the make-sim record checks it too)
    program, summary, rows = asyncio.run(run_evolution(VerilatedAccess(COMB), COMB, seed=1))
    assert summary["success"] and rows[-1]["ms"] == 300_000 and summary["readback_ok"]
    _assert_lockstep(summary, program.log, COMB, 1, program.log[-1]["generation"])


@pytest.mark.parametrize("simulator", simulator_params())
def test_a_cocotb_testbench_drives_the_unit_in_lockstep_with_the_model(tmp_path, simulator):
    # the rtl engine: the control program inside cocotb, on the system's Verilog with the unit
    generations = 300 if simulator == "verilator" else 150
    record = RunRecord.create("test", {}, seed=1, out=tmp_path / "rtl")
    summary, rows = RtlEngine(simulator).run(COMB, 1, record, max_generations=generations)
    log = record.read_log()
    assert len(log) == generations + 1
    _assert_lockstep(summary, log, COMB, 1, generations)
    program, _, model_rows = asyncio.run(run_evolution(ModelAccess(COMB), COMB, seed=1,
                                                       max_generations=generations))
    assert comparable(log) == comparable(program.log) and summary["readback_ok"]
    if model_rows is not None:
        assert read_replay(record) == model_rows


# --- the choice of evaluation, by name -------------------------------------------------------

def test_incremental_is_the_default_wherever_the_controller_allows_it():
    assert [evaluation_for(CH9.with_(vfpga=v)) for v in VfpgaVariant] == \
        ["incremental" if v.steps_as_it_answers else "plain" for v in VfpgaVariant]
    assert evaluation_for(get_system("ch8-1ms")) == "plain"
    assert evaluation_for(COMB, "plain") == "plain"
    assert not ControlProgram(ModelAccess(CH9), CH9, seed=1).incremental      # pipelined


@pytest.mark.parametrize("spec,word", [(CH9, "pipelined"), (get_system("ch8-1ms"), "ch8")])
def test_incremental_where_the_system_cannot_have_it_is_refused_by_name(spec, word):
    with pytest.raises(SpecOptionError, match=f"evaluation: incremental .*{word}"):
        evaluation_for(spec, "incremental")
    with pytest.raises(ValueError, match=word):
        ModelAccess(spec, "incremental")
    with pytest.raises(ValueError, match=f"evaluation: incremental .*{word}"):
        evohw.evolve(seed=1, engine="model", evaluation="incremental", out=None,
                     **({"vfpga": "pipelined"} if word == "pipelined" else {"system": "ch8"}))


def test_an_unknown_evaluation_names_the_choices():
    with pytest.raises(ValueError, match="expected one of incremental, plain, got 'bogus'"):
        make_engine("verilator", evaluation="bogus")
    with pytest.raises(ValueError, match="expected one of incremental, plain, got 'bogus'"):
        evaluation_for(COMB, "bogus")


@pytest.mark.parametrize("args,message", [
    (["--engine", "verilator", "--vfpga", "pipelined", "--evaluation", "incremental"],
     "--evaluation: incremental is not possible here: the pipelined vFPGA"),
    (["--engine", "model", "--evaluation", "bogus"],
     "invalid choice: 'bogus' (choose from 'incremental', 'plain')"),
    (["--engine", "fast", "--evaluation", "plain"],
     "--evaluation: applies to --engine model, rtl, verilator and board, not to --engine fast"),
])
def test_the_command_line_refuses_a_wrong_evaluation_by_name(tmp_path, args, message):
    done = subprocess.run([sys.executable, "-m", "evohw", "evolve", "--seed", "1", *args,
                           "--out", str(tmp_path / "run")], capture_output=True, text=True)
    assert done.returncode != 0 and message in done.stderr
    assert not (tmp_path / "run").exists()                 # nothing was started


def test_a_run_records_the_evaluation_it_had(tmp_path):
    summary, run_dir = evohw.evolve(seed=2, engine="model", vfpga="two-stage", generations=40,
                                    replay=False, out=tmp_path / "run")
    config = json.loads((run_dir / "config.json").read_text())["config"]
    assert config["evaluation"] == summary["evaluation"] == "incremental"
