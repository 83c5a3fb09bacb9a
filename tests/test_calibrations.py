"""The named calibrations everywhere a system is chosen: both run in lockstep on every engine,
the gateware follows the calibration, the records keep it, and a wrong name or a resume with
another calibration is refused."""

import asyncio
import subprocess
import sys

import pytest

from evohw.hdl.designs import DESIGNS
from evohw.host.access.model import ModelAccess
from evohw.host.control.program import comparable
from evohw.host.engines.program_run import run_evolution
from evohw.host.engines.recorded_run import resume_or_create
from evohw.host.engines.registry import RtlEngine, make_engine
from evohw.host.records.record import RunRecord
from evohw.params.beam import CALIBRATIONS, DEFAULT_CALIBRATION
from evohw.params.board import BoardSpec
from evohw.params.systems import system_spec
from evohw.sim.engine.compiled import CompiledEvolution


def _cli(*argv, **kw):
    return subprocess.run([sys.executable, "-m", "evohw", *argv], capture_output=True,
                          text=True, **kw)


@pytest.mark.cocotb
@pytest.mark.parametrize("calibration", CALIBRATIONS)
def test_model_rtl_and_fast_run_in_lockstep_under_each_calibration(tmp_path, calibration):
    spec = system_spec(vfpga="combinational", calibration=calibration)
    assert spec.beam.calibration == calibration
    generations, seed = 40, 5
    record = RunRecord.create("test", spec.to_dict(), seed=seed, out=tmp_path / "rtl")
    RtlEngine("verilator").run(spec, seed, record, max_generations=generations, replay=False)
    program, _, _ = asyncio.run(run_evolution(ModelAccess(spec), spec, seed=seed,
                                              max_generations=generations, replay=False))
    engine = CompiledEvolution(spec, seed)
    engine.run(generations)
    assert comparable(record.read_log()) == comparable(program.log) == comparable(engine.log)


def test_the_calibrations_give_different_runs_and_the_gateware_follows():
    logs = {}
    for name in CALIBRATIONS:
        engine = CompiledEvolution(system_spec(calibration=name), 1)
        engine.run(300)
        logs[name] = comparable(engine.log)
    assert logs["evolution"] != logs["trace"]
    # The simulation unit's constants are the calibration's: one build (and Verilog) each.
    design = DESIGNS["system_ch9_comb"]
    digests = {design.digest(design.calibrated(name)) for name in CALIBRATIONS}
    assert len(digests) == len(CALIBRATIONS)
    assert design.calibrated(None) == design.default
    assert BoardSpec(calibration="evolution").system_spec().beam.calibration == "evolution"
    assert DESIGNS["vfpga_fixed"].calibrated("trace") is None


def test_a_run_records_its_calibration_and_resume_refuses_another(tmp_path):
    out = tmp_path / "run"
    engine = make_engine("fast")
    spec = system_spec(calibration="trace")
    done, run = resume_or_create(out, spec, 3, engine, generations=5, replay=False)
    assert done is None
    record = run[0]
    assert record.config["config"]["calibration"] == "trace"
    assert record.config["config"]["spec"]["beam"]["speed_edges"] == \
        list(CALIBRATIONS["trace"].speed_edges)
    with pytest.raises(ValueError, match="calibration trace there, evolution now"):
        resume_or_create(out, system_spec(calibration="evolution"), 3, engine, generations=5)


def test_an_unknown_calibration_names_the_known_ones(tmp_path):
    proc = _cli("evolve", "--seed", "1", "--calibration", "nope")
    assert proc.returncode != 0 and "--calibration: invalid choice: 'nope'" in proc.stderr
    assert "'evolution', 'trace'" in proc.stderr
    with pytest.raises(ValueError, match="calibration: unknown calibration 'nope'; expected one "
                                         "of evolution, trace"):
        system_spec(calibration="nope")
    with pytest.raises(ValueError, match="unknown calibration 'x'"):
        BoardSpec(calibration="x")
    proc = _cli("evolve", "--resume", str(tmp_path), "--calibration", "trace")
    assert proc.returncode != 0 and "--calibration: not with --resume" in proc.stderr


def test_evolve_and_freeroll_take_the_calibration(tmp_path):
    import json
    proc = _cli("evolve", "--seed", "2", "--generations", "20", "--calibration", "trace",
                "--no-replay", "--out", str(tmp_path / "run"), "--json")
    assert proc.returncode == 0, proc.stderr
    config = json.loads((tmp_path / "run" / "config.json").read_text())
    assert config["config"]["calibration"] == "trace"
    # Both are fitted to Table 9-3, so the free roll's bins change at the same ms in both.
    rolls = {name: json.loads(_cli("freeroll", "--json", "--calibration", name).stdout)
             for name in CALIBRATIONS}
    assert rolls["evolution"] == rolls["trace"] and len(rolls["trace"]) >= 19
    assert DEFAULT_CALIBRATION in CALIBRATIONS
