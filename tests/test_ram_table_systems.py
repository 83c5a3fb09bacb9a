"""The RAM-table controller (and the fixed layer) on the ch.9 system: the control program on the
model, on the Verilated RTL and on cocotb-RTL and the fast engine give identical per-generation
logs, read-backs and replays for the same seed (lockstep), and ``evohw evolve --controller``
gives the same summary on every engine."""

import asyncio
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import evohw
from evohw.host.access.model import ModelAccess
from evohw.host.access.verilator import VerilatedAccess
from evohw.host.cli import main
from evohw.host.commands.evolve import check_options
from evohw.host.control.program import comparable
from evohw.host.engines.registry import RtlEngine
from evohw.host.engines.program_run import run_evolution, run_fast
from evohw.host.records.outcome import replay_rows
from evohw.host.records.record import RunRecord, read_replay
from evohw.host.view.page import load_run
from evohw.params.systems import get_system
from evohw.sim.engine.compiled import CompiledEvolution, FaultInjection
from evohw.sim.vfpga.codec import read_chromosome

RAM_CH9 = get_system("ram-ch9")
FIXED_CH9 = get_system("fixed-ch9")
ROOT = Path(__file__).resolve().parent.parent


def _model(spec, seed, generations, replay=True):
    return asyncio.run(run_evolution(ModelAccess(spec), spec, seed=seed,
                                     max_generations=generations, replay=replay))


# --- the fast engine = the model ---------------------------------------------------------------

@pytest.mark.parametrize("seed,generations", [(3, None), (4, 800), (5, 800)])
def test_the_fast_engine_equals_the_model(seed, generations):
    engine = CompiledEvolution(RAM_CH9, seed)
    engine.run(generations)
    program, _, rows = _model(RAM_CH9, seed, generations)
    assert comparable(engine.log) == comparable(program.log), f"ram-ch9 seed {seed}"
    assert np.array_equal(engine.parent, np.array([u.parent for u in program.shadow]))
    if generations is None:                    # seed 3 reaches 300 s: the winner replayed
        assert engine.success and rows is not None and rows[-1]["ms"] == 300_000
        assert replay_rows(RAM_CH9, list(engine.parent)) == rows


def test_the_shortcuts_change_nothing_on_the_ram_table():
    logs = []
    for neutral, resume in [(True, True), (False, False)]:
        engine = CompiledEvolution(RAM_CH9, 6, neutral=neutral, resume=resume)
        engine.run(600)
        logs.append(comparable(engine.log))
    assert logs[0] == logs[1]


def test_evolving_under_faults_is_refused_for_the_ram_table():
    with pytest.raises(ValueError, match="ram-table controller has no fault sites"):
        CompiledEvolution(RAM_CH9, 1, faults=FaultInjection())


# --- lockstep on the RTL -------------------------------------------------------------------------

@pytest.mark.cocotb
@pytest.mark.parametrize("spec,seed,generations", [
    pytest.param(RAM_CH9, 21, 1500, id="ram-ch9"),
    pytest.param(FIXED_CH9, 22, 200, id="fixed-ch9"),
])
def test_verilated_harness_runs_in_lockstep_with_the_model(spec, seed, generations):
    # the plain system (every offspring from reset): tests/test_incremental_program.py runs
    # the one with the incremental evaluation unit
    hw, summary, hw_rows = asyncio.run(run_evolution(VerilatedAccess(spec, "plain"), spec,
                                                     seed=seed, max_generations=generations))
    model, _, model_rows = _model(spec, seed, generations)
    engine = CompiledEvolution(spec, seed)
    engine.run(generations)
    assert comparable(hw.log) == comparable(model.log) == comparable(engine.log), f"seed {seed}"
    assert hw_rows == model_rows
    assert summary["readback_ok"] and summary["cycles"] >= summary["simulated_ms"]


@pytest.mark.cocotb
@pytest.mark.parametrize("spec,seed,generations", [
    # (short windows: cocotb drives every clock from Python; the Verilated harness above runs
    # the same systems for longer. The fixed layer's is slow-marked: that harness lockstep
    # checks its gateware and control lines in the default suite, and its build is its own,
    # while the RAM table's cocotb build is shared with the every-engine test below.)
    pytest.param(RAM_CH9, 11, 60, id="ram-ch9"),
    pytest.param(FIXED_CH9, 12, 25, id="fixed-ch9", marks=pytest.mark.slow),
])
def test_rtl_under_cocotb_runs_in_lockstep_with_the_model(tmp_path, spec, seed, generations):
    record = RunRecord.create("test", spec.to_dict(), seed=seed, out=tmp_path / "rtl")
    RtlEngine("verilator").run(spec, seed, record, max_generations=generations, replay=True)
    program, _, rows = _model(spec, seed, generations)
    assert comparable(record.read_log()) == comparable(program.log), f"seed {seed}"
    summary = record.summary()
    assert summary["readback_ok"] and summary["best_fitness_ms"] == program.best
    arch, bits = read_chromosome(record.path("best.chrom"))
    assert arch.name == spec.controller
    assert np.array_equal(bits, spec.vfpga_config([u.parent for u in program.shadow]))
    if rows is not None:
        assert read_replay(record) == rows


# --- run records: resume, view, plot ----------------------------------------------------------

def test_a_ram_table_run_resumes_views_and_plots(tmp_path, capsys):
    whole, _, _ = run_fast(RAM_CH9, 3, replay=False)
    config = dict(system="ram-ch9", engine="fast", spec=RAM_CH9.to_dict(), generations=None,
                  replay=True, checkpoint_every=500)
    record = RunRecord.create("evolve", config, seed=3, out=tmp_path / "run")
    seen = []
    _, summary, _ = run_fast(RAM_CH9, 3, record=record, checkpoint_every=500,
                             on_generation=seen.append,
                             should_stop=lambda: seen[-1]["generation"] >= 1000)
    assert summary["interrupted"] and summary["resumable"]
    summary, run_dir = evohw.resume(record.dir)
    assert summary["success"] and summary["generations"] == whole.generation
    assert comparable(record.read_log()) == comparable(whole.log)
    arch, bits = read_chromosome(record.path("best.chrom"))
    assert arch.name == "ram-table" and np.array_equal(bits, whole.parent[0])
    # the viewer: no circuit, the table is the chromosome itself; the replay checks against it
    data = load_run(run_dir).page()
    assert data["circuit"] is None and data["table"]["labels"] == bits.tolist()
    assert data["motions"] and not data["notes"]
    assert main(["plot", str(run_dir)]) == 0


# --- evohw evolve --controller ------------------------------------------------------------------

def _args(**kw):
    import argparse
    base = dict(system=None, engine=None, seed=1, generations=None, target_ms=None, vfpga=None,
                pulse_ms=None, simulator=None, out=None, no_replay=False, checkpoint_every=None,
                resume=None, controller=None, waves=False, waves_window=None,
                waves_max_clocks=None, step=None, calibration=None, evaluation=None)
    return argparse.Namespace(**{**base, **kw})


def test_controller_options_are_checked_by_name():
    args = _args()
    check_options(args)
    assert args.controller == "reducing"
    with pytest.raises(ValueError, match="--controller: applies to system ch9, not to ch8"):
        check_options(_args(system="ch8", controller="ram-table"))
    with pytest.raises(ValueError, match="--vfpga: chooses the reducing-layer vFPGA's variant"):
        check_options(_args(controller="ram-table", vfpga="combinational"))
    with pytest.raises(ValueError, match="the board's gateware holds the reducing-layer"):
        check_options(_args(controller="fixed", engine="board"))
    with pytest.raises(ValueError, match="--controller.*not with --resume"):
        check_options(_args(controller="ram-table", resume=Path("x")))


def _evolve_cli(tmp_path, engine, generations, controller="ram-table", seed=3):
    out = subprocess.run(
        [sys.executable, "-m", "evohw.host.cli", "evolve", "--system", "ch9", "--controller",
         controller, "--seed", str(seed), "--generations", str(generations), "--json",
         "--engine", engine, "--out", str(tmp_path / engine)],
        cwd=ROOT, capture_output=True, text=True, timeout=1800)
    assert out.returncode == 0, out.stderr[-2000:]
    return json.loads(out.stdout.strip().splitlines()[-1])


def _same_on_every_engine(tmp_path, generations, engines):
    summaries = {e: _evolve_cli(tmp_path, e, generations) for e in engines}
    first = summaries["fast"]
    assert first["system"] == "ram-ch9" and first["generations"] == generations
    for e, s in summaries.items():
        assert (s["generations"], s["best_fitness_ms"], s["simulated_ms"]) == \
            (first["generations"], first["best_fitness_ms"], first["simulated_ms"]), e
    # the run records name the controller: the spec is saved whole, and resumes as it was
    config = json.loads((tmp_path / "fast" / "config.json").read_text())
    assert config["config"]["spec"]["controller"] == "ram-table"
    return summaries


@pytest.mark.cocotb
@pytest.mark.parametrize("generations", [200, pytest.param(2000, marks=pytest.mark.slow)])
def test_evolve_ram_table_on_every_engine(tmp_path, generations):
    """``evohw evolve --system ch9 --controller ram-table --seed 3 --generations G --json
    --engine E`` gives the same summary for every E. The default suite runs 200 generations;
    the 2,000 (about 60 s of cocotb) are slow-marked: the Verilated harness's 1,500-generation
    lockstep above checks as long a window on the same gateware."""
    _same_on_every_engine(tmp_path, generations, ("fast", "model", "verilator", "rtl"))
