"""The public task API (`evohw.task`): its fitness is the engines' and the models' exact fitness
for random and evolved controllers, it counts evaluations, and bad input is named."""

import numpy as np
import pytest

import evohw
from evohw.params.systems import system_spec
from evohw.sim.beam.fast import table_fitness
from evohw.sim.engine.compiled import CompiledEvolution
from evohw.sim.lut.beam import BeamTask, evaluate_bit_tables
from evohw.sim.lut.pendulum import PendulumTask
from evohw.sim.vfpga.fast import equivalent_tables

LENGTHS = {"ram-table": 570, "reducing": 383, "fixed": 704}


@pytest.mark.parametrize("calibration", ["evolution", "trace"])
@pytest.mark.parametrize("controller", ["ram-table", "reducing", "fixed"])
def test_random_and_evolved_controllers_score_the_engines_fitness(controller, calibration):
    task = evohw.task("ch9", controller=controller, calibration=calibration)
    assert task.length == LENGTHS[controller] and task.goal == 300_000
    spec = system_spec("ch9", controller=controller, calibration=calibration)
    rng = np.random.default_rng(5)
    batch = rng.integers(0, 2, (40, task.length), dtype=np.uint8)
    tables = batch if controller == "ram-table" else \
        equivalent_tables(controller, batch).reshape(40, -1)
    expected = [table_fitness(spec.beam, t) for t in tables]
    assert task.evaluate(batch).tolist() == expected and task.evaluations == 40
    for seed in (1, 2):
        engine = CompiledEvolution(spec, seed)
        engine.run(0)
        assert task.evaluate(engine.parent)[0] == engine.log[0]["fitness"]
        engine.run(400)                           # an evolved parent: the engine's best
        assert engine.best > engine.log[0]["fitness"]
        assert task.evaluate(engine.parent)[0] == engine.best
    assert task.evaluations == 44


def test_an_evolved_controller_at_the_target_scores_the_target():
    spec = system_spec("ch9", controller="ram-table", calibration="trace", target_ms=30_000)
    engine = CompiledEvolution(spec, 3)
    engine.run(20_000)
    assert engine.success
    task = evohw.task("ch9", controller="ram-table", calibration="trace", target_ms=30_000)
    assert task.evaluate(engine.parent).tolist() == [30_000]
    assert task.solved(task.evaluate(engine.parent)).all()
    # the same table without the lower target balances at least as long
    full = evohw.task("ch9", controller="ram-table", calibration="trace")
    assert full.evaluate(engine.parent)[0] >= 30_000


def test_the_cache_changes_nothing_but_the_cost():
    rng = np.random.default_rng(2)
    batch = rng.integers(0, 2, (30, 570), dtype=np.uint8)
    batch = np.concatenate([batch, batch[:10]])   # repeats are counted as evaluations
    cached, plain = evohw.task("ch9"), evohw.task("ch9", cache=False)
    assert cached.evaluate(batch).tolist() == plain.evaluate(batch).tolist()
    assert cached.evaluations == plain.evaluations == 40
    cached.reset_count()
    assert cached.evaluations == 0


def test_functions_and_decoders_are_scored_through_their_tables():
    task = evohw.task("ch9", controller="function")
    words = task.words
    assert len(words) == 570 and all(bin(int(w)).count("1") == 3 for w in words)
    # a function of the beam field: beam up while the beam is in its lower half
    beam_low = lambda w: int(((w >> 22) & 0x1F) != 0)            # noqa: E731
    table = np.array([beam_low(int(w)) for w in words], np.uint8)
    fitness = task.evaluate([beam_low, lambda w: 1])
    assert fitness.tolist() == [table_fitness(task.params, table),
                                table_fitness(task.params, np.ones(570, np.uint8))]
    # a decoder: a linear threshold unit over the one-hot word
    bits = ((words[:, None] >> np.arange(32)) & 1).astype(float)
    decoder = evohw.task("ch9", controller=lambda w, ws: (bits @ w[:32] + w[32]) > 0)
    weights = np.random.default_rng(1).normal(size=(3, 33))
    tables = (bits @ weights[:, :32].T + weights[:, 32]).T > 0
    assert decoder.evaluate(weights).tolist() == \
        [table_fitness(task.params, t.astype(np.uint8)) for t in tables]


def test_bad_input_is_named():
    task = evohw.task("ch9", controller="reducing")
    with pytest.raises(ValueError, match=r"383 bits: expected a batch of shape \(P, 383\), "
                                         r"got \(2, 570\)"):
        task.evaluate(np.zeros((2, 570), np.uint8))
    with pytest.raises(ValueError, match=r"a batch of one: \[chromosome\]"):
        task.evaluate(np.zeros(383, np.uint8))
    with pytest.raises(ValueError, match="only 0 and 1"):
        task.evaluate(np.full((1, 383), 2))
    with pytest.raises(ValueError, match=r"individual 1, for sensor word 0x[0-9a-f]{8}, "
                                         r"returned 0\.5; a motor bit is 0 or 1"):
        evohw.task("ch9", controller="function").evaluate([lambda w: 0, lambda w: 0.5])
    with pytest.raises(ValueError, match="returned None"):
        evohw.task("ch9", controller=lambda g, ws: [None] * 570).evaluate([0])
    with pytest.raises(ValueError, match="does not take 'speeds'"):
        evohw.task("ch9", speeds=3)
    with pytest.raises(ValueError, match="controller: expected 'ram-table'"):
        evohw.task("ch9", controller="lut")
    with pytest.raises(ValueError, match="unknown calibration 'best'"):
        evohw.task("ch9", calibration="best")
    with pytest.raises(ValueError, match="unknown task 'ch8'"):
        evohw.task("ch8")
    with pytest.raises(ValueError, match="levels are integers 0 ... 10"):
        evohw.task("pendulum").evaluate(np.full((1, 13, 13), 11))


def test_the_ch7_tasks_score_the_models_fitness():
    rng = np.random.default_rng(4)
    beam = evohw.task("ch7-beam")
    levels = rng.integers(0, 11, (6, 19, 10, 3))
    assert beam.evaluate(levels).tolist() == \
        BeamTask(speeds=2, pulse_ms=4).evaluate(levels).sum(axis=1).tolist()
    assert beam.evaluate(levels.reshape(6, 570)).tolist() == beam.evaluate(levels).tolist()
    # a 2-speed table is the 1-bit table level >= 5
    bits = (levels >= 5).astype(np.uint8)
    assert beam.evaluate(levels).tolist() == \
        evaluate_bit_tables(bits, step=2500)["lut_ms"].tolist()
    # at 4 ms pulses the +-12 degree starts cannot be caught (BeamTask.bound): 5 x 60 s
    assert beam.goal == BeamTask(pulse_ms=4).goal.sum() == 300_000
    assert beam.evaluations == 4 * 6
    assert evohw.task("ch7-beam", pulse_ms=8).goal == BeamTask(pulse_ms=8).goal.sum() == 180_000
    trace = evohw.task("ch7-beam", calibration="trace", start="hardware", pulse_ms=8)
    assert trace.goal == 300_000
    pendulum = evohw.task("pendulum", angles=12)
    tables = rng.integers(0, 11, (4, 13, 13))
    assert pendulum.evaluate(tables).tolist() == \
        PendulumTask(angles=12).evaluate(tables).sum(axis=1).tolist()
    assert pendulum.goal == 8 * 60_000 and len(pendulum.starts) == 8
