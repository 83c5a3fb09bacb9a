"""The fast engine: identical logs to the clear model (control program on the model backend) on
both systems for several seeds, with every shortcut on or off, across a checkpoint/resume; its
bit-sliced controller tables; its replay."""

import asyncio
import json

import numpy as np
import pytest

from evohw.host.access.model import ModelAccess
from evohw.host.control.program import comparable
from evohw.host.engines.program_run import run_evolution, run_fast
from evohw.host.records.outcome import replay_rows
from evohw.host.records.record import LOG, CheckpointError, RunRecord
from evohw.params.ga import ch9_rate
from evohw.params.systems import get_system
from evohw.sim.engine import planes
from evohw.sim.engine.compiled import CH9_THRESHOLDS, CompiledEvolution
from evohw.sim.vfpga.fast import equivalent_table

CH9 = get_system("ch9")
FIXED_CH9 = get_system("fixed-ch9")


def _model(spec, seed, generations, replay=True):
    program, _, rows = asyncio.run(run_evolution(ModelAccess(spec), spec, seed=seed,
                                                 max_generations=generations, replay=replay))
    return program, rows


@pytest.mark.parametrize("spec,seeds,generations", [
    (CH9, (1, 2, 3), 1500),
    (get_system("ch8-1ms"), (5, 8), 200),
    (get_system("ch8-2ms"), (3,), 200),
    (FIXED_CH9, (4,), 600),
], ids=["ch9", "ch8-1ms", "ch8-2ms", "fixed-ch9"])
def test_engine_log_equals_the_clear_model(spec, seeds, generations):
    for seed in seeds:
        engine = CompiledEvolution(spec, seed)
        engine.run(generations)
        program, _ = _model(spec, seed, generations)
        assert comparable(engine.log) == comparable(program.log), f"{spec.name} seed {seed}"
        assert np.array_equal(engine.parent, np.array([u.parent for u in program.shadow]))


def test_a_whole_ch9_evolution_equals_the_clear_model():
    # seed 7 under the trace calibration: 3,174 generations to 300 s (under the default one a
    # whole run takes 5,567 generations at the fastest, seed 18, and the clear model ~4x longer)
    spec = CH9.with_(beam=CH9.beam.calibrated("trace"))
    engine = CompiledEvolution(spec, 7)
    engine.run()
    program, _ = _model(spec, 7, None, replay=False)
    assert engine.success and program.success
    assert comparable(engine.log) == comparable(program.log)


def test_the_engine_replay_is_the_control_programs():
    spec = CH9.with_(beam=CH9.beam.with_(max_fitness=5_000))
    engine = CompiledEvolution(spec, 2)
    engine.run()
    program, rows = _model(spec, 2, None)
    assert engine.success and len(rows) == 5_001
    assert replay_rows(spec, list(engine.parent)) == rows


@pytest.mark.parametrize("neutral,resume", [(True, False), (False, True), (False, False)])
def test_the_shortcuts_change_nothing_but_the_work(neutral, resume):
    fast = CompiledEvolution(CH9, 7)
    fast.run(3000)
    plain = CompiledEvolution(CH9, 7, neutral=neutral, resume=resume)
    plain.run(3000)
    assert comparable(plain.log) == comparable(fast.log)
    assert plain.stats.steps_simulated > fast.stats.steps_simulated
    assert (plain.stats.neutral > 0) == neutral


def test_the_engine_rate_schedule_is_the_control_programs():
    for best in range(0, 300_001, 250):
        assert 4 - int((best >= CH9_THRESHOLDS).sum()) == ch9_rate(best)


@pytest.mark.parametrize("arch", ["reducing", "fixed"])
def test_bit_sliced_tables_equal_the_equivalent_table(arch):
    rng = np.random.default_rng(len(arch))
    inputs = planes.input_planes()
    sel, func, work = planes.decoded_buffers()
    out = np.zeros(planes.LANES, np.uint64)
    length = 383 if arch == "reducing" else 704
    for _ in range(100):
        bits = rng.integers(0, 2, length).astype(np.uint8)
        planes.motor_plane(planes.ARCH_CODES[arch], bits, inputs, sel, func, work, out)
        got = [planes.plane_bit(out, c) for c in range(570)]
        assert got == equivalent_table(arch, bits).reshape(-1).tolist()


def test_target_must_fit_the_cap():
    with pytest.raises(ValueError, match="target_ms must be in 1..300000"):
        CompiledEvolution(CH9, 1, target_ms=300_001)
    with pytest.raises(TypeError, match="spec must be a SystemSpec"):
        CompiledEvolution("ch9", 1)


# --- checkpoint and resume ------------------------------------------------------------------

def _interrupted_run(tmp_path, spec, seed, stop_after, every):
    record = RunRecord.create("test", dict(spec=spec.to_dict()), seed=seed, out=tmp_path / "run")
    seen = []
    engine, summary, _ = run_fast(spec, seed, record=record, checkpoint_every=every,
                                  on_generation=seen.append,
                                  should_stop=lambda: seen[-1]["generation"] >= stop_after)
    assert summary["interrupted"] and summary["resumable"]      # stopped, not finished
    assert record.path("best.chrom").exists() and record.summary()["interrupted"]
    return record


def test_a_resumed_run_ends_exactly_like_an_uninterrupted_one(tmp_path):
    whole, _, _ = run_fast(CH9, 3, replay=False)
    record = _interrupted_run(tmp_path, CH9, 3, stop_after=5000, every=1000)
    # the log on disk may run past the checkpoint (written between checkpoints)
    record.log_columns(dict(generation=[999_999], fitness=[0], accepted=[False], best=[0],
                            rate=[1], wall_s=[0.0]))
    engine, summary, _ = run_fast(CH9, 3, record=record, checkpoint_every=1000, resume=True,
                                  replay=False)
    assert summary["success"]
    assert comparable(record.read_log()) == comparable(whole.log)
    assert np.array_equal(engine.parent, whole.parent)
    assert np.array_equal(np.load(record.path("units.npy")), whole.parent)


def test_a_truncated_checkpoint_is_refused_and_nothing_is_overwritten(tmp_path):
    record = _interrupted_run(tmp_path, CH9, 4, stop_after=300, every=100)
    path = record.path("checkpoint.json")
    path.write_text(path.read_text()[:-40])
    before = record.path(LOG).read_bytes()
    with pytest.raises(CheckpointError, match="truncated or corrupt.*nothing was changed"):
        run_fast(CH9, 4, record=record, resume=True)
    assert record.path(LOG).read_bytes() == before


def test_a_tampered_checkpoint_is_refused(tmp_path):
    record = _interrupted_run(tmp_path, CH9, 5, stop_after=300, every=100)
    path = record.path("checkpoint.json")
    data = json.loads(path.read_text())
    data["state"]["best"] += 1
    path.write_text(json.dumps(data))
    with pytest.raises(CheckpointError, match="checksum mismatch"):
        run_fast(CH9, 5, record=record, resume=True)
    # a consistent checkpoint whose parent does not give its best fitness is refused too
    import hashlib
    data["sha256"] = hashlib.sha256(json.dumps(data["state"], sort_keys=True).encode()
                                    ).hexdigest()
    path.write_text(json.dumps(data))
    with pytest.raises(CheckpointError, match="does not fit this run.*evaluates to"):
        run_fast(CH9, 5, record=record, resume=True)


def test_a_checkpoint_needs_its_log(tmp_path):
    record = _interrupted_run(tmp_path, CH9, 6, stop_after=300, every=100)
    record.truncate_log(50)
    with pytest.raises(CheckpointError, match=r"expects \d+ log entries.*has 50"):
        run_fast(CH9, 6, record=record, resume=True)


@pytest.mark.parametrize("options, takers", [
    (dict(waves=True), "an option of the rtl and verilator engines"),
    (dict(simulator="icarus"), "an option of the rtl engine"),
    (dict(netlist=True), "an option of the board engine"),
    (dict(colour=1), "no engine takes it"),
])
def test_the_library_refuses_an_option_its_engine_does_not_take(options, takers):
    """make_engine and evohw.evolve refuse, by name, an option the chosen engine does not take
    (the CLI and the sweeps get this refusal from here), and name the engines that take it."""
    import evohw
    from evohw.host.engines.registry import OptionNotTaken, make_engine
    [name] = options
    with pytest.raises(OptionNotTaken, match=f"^{name}: {takers}, not of the fast engine$"):
        make_engine("fast", **options)
    with pytest.raises(OptionNotTaken, match=f"^{name}: {takers}"):
        evohw.evolve(seed=1, engine="fast", generations=1, **options)
    # not given is not refused: None is every option's "not set"
    assert make_engine("fast", **{name: None}).name == "fast"


@pytest.mark.parametrize("options, message", [
    (dict(seed=-1), "seed: seeds are integers 0..4294967294, got -1"),
    (dict(seed=2**32), "seed: seeds are integers 0..4294967294, got 4294967296"),
    (dict(seed=True), "seed: seeds are integers"),
    (dict(seed=1, generations=0), "generations: expected a positive integer, got 0"),
    (dict(seed=1, replay="yes"), "replay: expected true or false, got 'yes'"),
])
def test_the_api_checks_a_run_as_the_command_line_does(tmp_path, options, message):
    """evohw.evolve refuses a seed, generation limit or replay flag by the same declaration as
    the CLI and the sweeps (evohw.host.engines.run_options), before any run directory."""
    import re

    import evohw
    from evohw.host.engines.run_options import RUN_OPTIONS
    with pytest.raises(ValueError, match=re.escape(message)):
        evohw.evolve(out=tmp_path / "run", **options)
    assert not (tmp_path / "run").exists()
    # a sweep file's key is worded as its key, by the same check
    with pytest.raises(ValueError, match=re.escape("key 'generations': expected a positive")):
        RUN_OPTIONS["generations"].check(0, "key 'generations'")
