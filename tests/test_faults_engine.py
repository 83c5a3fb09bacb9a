"""The fast engine's fault option: the same evolution as a clear reference (the GA models, the
equivalent tables and one SplitMix64 fault draw per evaluation), deterministic per seed, exact
with its shortcuts off and across a checkpoint; and without faults, the engine unchanged."""

import asyncio

import numpy as np
import pytest

from evohw.host.access.model import ModelAccess
from evohw.host.control.program import comparable
from evohw.host.engines.program_run import run_evolution
from evohw.params.ga import ch9_rate, state_from_seed
from evohw.params.systems import get_system
from evohw.sim.beam.fast import table_fitness
from evohw.sim.engine.compiled import CompiledEvolution, FaultInjection
from evohw.sim.ga.lfsr import LFSRModel
from evohw.sim.ga.unit import GAUnitModel
from evohw.sim.vfpga.fast import equivalent_table
from evohw.sim.vfpga.faults import faulty_table, single_faults

CH9, FIXED_CH9 = get_system("ch9"), get_system("fixed-ch9")
_M64 = (1 << 64) - 1


class SplitMix64:
    """The fault stream as docs/artefacts.md states it: state = seed XOR 0x65766F6877466C74,
    each draw the standard SplitMix64 output; the fault is single_faults()[draw mod count]."""

    def __init__(self, seed):
        self.state = (seed ^ 0x6576_6F68_7746_6C74) & _M64

    def draw(self):
        self.state = (self.state + 0x9E3779B97F4A7C15) & _M64
        z = self.state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & _M64
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & _M64
        return z ^ (z >> 31)


def _reference(spec, seed, generations, classes=("stuck0", "stuck1", "flip"), per_evaluation=1):
    """The evolution under faults, written plainly: per evaluation the fault-free fitness and
    the fitness with each of ``per_evaluation`` drawn faults, the smallest one scored; (1+1)
    acceptance on >=."""
    unit = GAUnitModel(spec.unit_length, spec.pos_width, LFSRModel(state_from_seed(seed)))
    faults, stream = single_faults(spec.controller, classes), SplitMix64(seed)

    def evaluate(bits):
        fitness = table_fitness(spec.beam, equivalent_table(spec.controller, bits))
        for _ in range(per_evaluation):
            fault = faults[stream.draw() % len(faults)]
            fitness = min(fitness,
                          table_fitness(spec.beam, faulty_table(spec.controller, bits, fault)))
        return fitness

    unit.reset()
    best = evaluate(unit.parent)
    log = [(0, best, True, best)]
    for g in range(1, generations + 1):
        if best >= spec.target_ms:
            break
        unit.mutate(ch9_rate(best))
        fitness = evaluate(unit.offspring)
        accepted = fitness >= best
        if accepted:
            unit.replace()
            best = fitness
        log.append((g, fitness, accepted, best))
    return log, unit.parent


# ch9 seed 27 reaches 300 s under faults after 2,258 generations (the default calibration)
@pytest.mark.parametrize("spec,seed,generations", [(CH9, 27, 3000), (FIXED_CH9, 2, 2000)],
                         ids=["ch9 (a whole run to 300 s)", "fixed-ch9"])
def test_the_engine_under_faults_is_the_clear_reference(spec, seed, generations):
    engine = CompiledEvolution(spec, seed, faults=FaultInjection())
    engine.run(generations)
    got = [(e["generation"], e["fitness"], e["accepted"], e["best"]) for e in engine.log]
    expected, parent = _reference(spec, seed, generations)
    first = next((n for n, (a, b) in enumerate(zip(got, expected)) if a != b), None)
    assert first is None and len(got) == len(expected), \
        f"{spec.name} seed {seed}: first difference at generation {first}: engine " \
        f"{got[first] if first is not None else None}, reference " \
        f"{expected[first] if first is not None else None}"
    np.testing.assert_array_equal(engine.parent[0], parent)
    assert engine.stats.faulty_runs > 0 and engine.stats.faulty_unchanged > 0
    if spec is CH9:
        assert engine.success and got[-1][3] == spec.target_ms


@pytest.mark.parametrize("classes,per_evaluation", [(("flip",), 1), (("stuck0", "stuck1"), 3)])
def test_fault_classes_and_several_faults_per_evaluation(classes, per_evaluation):
    engine = CompiledEvolution(CH9, 5, faults=FaultInjection(classes, per_evaluation))
    engine.run(1500)
    expected, _ = _reference(CH9, 5, 1500, classes=classes, per_evaluation=per_evaluation)
    assert [(e["generation"], e["fitness"], e["accepted"], e["best"])
            for e in engine.log] == expected


@pytest.mark.parametrize("spec,seed", [(CH9, 2), (FIXED_CH9, 4)], ids=["ch9", "fixed-ch9"])
def test_under_faults_the_run_is_deterministic_and_the_shortcuts_exact(spec, seed):
    runs = []
    for flags in ({}, {}, dict(neutral=False), dict(resume=False),
                  dict(neutral=False, resume=False)):
        engine = CompiledEvolution(spec, seed, faults=FaultInjection(), **flags)
        engine.run(4000)
        runs.append((comparable(engine.log), engine.parent.copy(), engine.stats))
    for n, (log, parent, _) in enumerate(runs[1:], start=1):
        assert log == runs[0][0], f"{spec.name} seed {seed}: run {n} differs"
        np.testing.assert_array_equal(parent, runs[0][1])
    assert runs[2][2].steps_simulated > runs[0][2].steps_simulated
    plain = CompiledEvolution(spec, seed)
    plain.run(4000)
    assert comparable(plain.log) != runs[0][0]      # the faults do change the evolution


def test_without_faults_the_engine_is_unchanged():
    """faults=None is the plain engine, which still equals the control program on the model."""
    engine = CompiledEvolution(CH9, 1, faults=None)
    engine.run(500)
    program, _, _ = asyncio.run(run_evolution(ModelAccess(CH9), CH9, seed=1, max_generations=500,
                                              replay=False))
    assert comparable(engine.log) == comparable(program.log)
    assert engine.faults is None and "faults" not in engine.state_dict()
    assert engine.stats.faulty_runs == 0


def test_a_resumed_run_under_faults_goes_on_exactly():
    whole = CompiledEvolution(CH9, 6, faults=FaultInjection(per_evaluation=2))
    whole.run(3000)
    first = CompiledEvolution(CH9, 6, faults=FaultInjection(per_evaluation=2))
    first.run(1200)
    state = first.state_dict()
    assert state["faults"] == {"classes": ["stuck0", "stuck1", "flip"], "per_evaluation": 2}
    resumed = CompiledEvolution.from_state_dict(state, first.log)
    resumed.run(3000)
    assert comparable(resumed.log) == comparable(whole.log)
    np.testing.assert_array_equal(resumed.parent, whole.parent)
    bad = dict(state, parent_fault_free=state["parent_fault_free"] + 1)
    with pytest.raises(ValueError, match="checkpoint parent evaluates to"):
        CompiledEvolution.from_state_dict(bad, first.log)


def test_fault_option_parameters():
    with pytest.raises(TypeError, match="faults must be a FaultInjection or None"):
        CompiledEvolution(CH9, 1, faults="all")
    with pytest.raises(ValueError, match="fault classes must be some of"):
        FaultInjection(("bridging",))
    assert FaultInjection("flip,stuck1").classes == ("stuck1", "flip")
    assert FaultInjection.from_dict(FaultInjection().to_dict()) == FaultInjection()
    with pytest.raises(ValueError, match="per_evaluation must be a positive integer, not 0"):
        FaultInjection(per_evaluation=0)
