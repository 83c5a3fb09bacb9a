"""The named calibrations: each one's committed constants are what its fit produces, and it
reproduces the table it is fitted to (``evolution``: Table 9-3; ``trace``: Tables 9-3 and 9-4);
and everywhere a system is chosen both run in lockstep on every engine, the gateware follows the
calibration, the records keep it, and a wrong name or a resume with another calibration is
refused."""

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
from evohw.params.beam import CALIBRATIONS, DEFAULT_CALIBRATION, BeamParams, get_calibration
from evohw.params.board import BoardSpec
from evohw.params.systems import system_spec
from evohw.params.thesis import TABLE_9_3, TABLE_9_4
from evohw.sim.beam.calibrate import (
    calibrate,
    main,
    residual_table,
    roundest_in,
    table_9_4_rows,
    trace_events,
)
from evohw.sim.beam.model import BeamModel
from evohw.sim.engine.compiled import CompiledEvolution

TRACE = BeamParams().calibrated("trace")
EVOLUTION = BeamParams().calibrated("evolution")


@pytest.mark.parametrize("name", CALIBRATIONS)
def test_the_fit_reproduces_the_committed_constants(name):
    fit = calibrate(name)
    assert fit == get_calibration(name)
    assert BeamParams().calibrated(name).calibration == name


def test_the_default_calibration_is_a_named_one_and_an_unknown_name_is_refused():
    assert BeamParams().calibration == DEFAULT_CALIBRATION
    with pytest.raises(ValueError, match="unknown calibration 'nope'; expected one of "
                                         "evolution, trace"):
        BeamParams().calibrated("nope")
    assert TRACE.with_(stop_right=200_000).calibration is None


def test_calibrate_check_accepts_the_committed_constants(capsys):
    assert main(["--check"]) == 0
    out = capsys.readouterr().out
    assert out.count("Table 9-3: free roll") == 2 and out.count("Table 9-4: from reset") == 2
    assert "'evolution', fitted to Table 9-3" in out and "'trace', fitted to Tables 9-3" in out


@pytest.mark.parametrize("params", [EVOLUTION, TRACE], ids=["evolution", "trace"])
def test_every_table_9_3_row_is_within_6_ms_and_the_free_edges_are_exact(params):
    rows = residual_table(params)
    assert len(rows) == len(TABLE_9_3)
    assert all(got is not None for *_, got, _ in rows)
    assert max(abs(res) for *_, res in rows) <= 6
    # Only the three rows crossing the published edges can miss (the start x is shared by them).
    assert [ball for ball, _, _, _, _, res in rows if res] == [1, 2, 3]


def test_the_evolution_calibration_misses_table_9_4s_speed_row():
    # Fitted to Table 9-3 alone: symmetric speed edges, and the speed leaves the slow bin at
    # 240 ms, not at the thesis' 157 (docs/thesis-figures.md).
    lo, hi = EVOLUTION.speed_edges
    assert lo == 1 - hi
    events = trace_events(EVOLUTION, motor=0)
    assert (0, 0, 8, 157) not in events and [e for e in events if e[1] == 0][0][3] == 240


def test_motor_held_at_0_shows_exactly_the_table_9_4_events():
    # Beam 9->8 at 16 ms, speed leaves the slow bin at 157 ms, beam 8->7 at 176 ms, the left
    # end-stop at 264 ms, the ball in bin 0 throughout; nothing else changes.
    assert trace_events(TRACE, motor=0) == [
        (0, 1, 9, 0), (0, 1, 8, 16), (0, 0, 8, 157), (0, 0, 7, 176), (None, None, None, 264)]
    assert trace_events(TRACE, motor=0) == [tuple(e[1:]) for e in TABLE_9_4 if e[0] == 0]


def test_the_free_roll_hits_the_right_end_stop_11_ms_after_bin_18():
    events = trace_events(TRACE, motor=1)
    assert events[-2:] == [(18, 2, 9, 1085), (None, None, None, 1096)]
    model = BeamModel(TRACE)
    while not model.done:
        model.step(1)
    assert model.fitness == 1096 and model.state.x > TRACE.stop_right


def test_the_table_9_4_comparison_has_no_difference():
    rows = table_9_4_rows(TRACE)
    assert len(rows) == len(TABLE_9_4)
    assert [diff for *_, diff in rows] == [0] * len(TABLE_9_4)


def test_the_beam_edges_depend_only_on_b():
    # Driving left, b = 900,000 - 1250 t: the beam bin turns 9->8 after 16 steps, 8->7 after 176.
    p = TRACE
    assert p.beam_edges[-1] - p.beam_edges[-2] == 200_000
    for t, bins in ((15, 9), (16, 8), (175, 8), (176, 7)):
        assert sum(900_000 - 1250 * t >= e for e in p.beam_edges) == bins, t


def test_the_speed_edges_are_independent_and_slow_contains_rest():
    lo, hi = TRACE.speed_edges
    assert lo < 0 < hi and lo != 1 - hi


@pytest.mark.parametrize("lo,hi,expected", [
    (-118_259, -117_946, -118_000), (44_679, 44_955, 44_800), (0, 1, 1), (-3, -1, -2),
    (10, 11, 11), (1_400, 2_600, 2_000),
])
def test_roundest_in_picks_the_roundest_number(lo, hi, expected):
    assert roundest_in(lo, hi) == expected


def test_roundest_in_refuses_an_empty_interval():
    with pytest.raises(ValueError, match="empty interval"):
        roundest_in(5, 5)


# --- the calibrations everywhere a system is chosen --------------------------------------------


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
