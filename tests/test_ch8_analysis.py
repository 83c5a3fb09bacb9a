"""The evidence behind the ch.8 generation-count comparison (evohw.host.lab.studies.ch8_generations):
each figure is checked against an independent model or the lockstep-tested fast engine."""

import numpy as np
import pytest

from evohw.host.lab.studies.ch8_generations import (
    RECONSTRUCTIONS,
    THESIS_TRAVEL,
    reconstruct,
    solver_share,
    start_x_for_roll,
)
from evohw.params.systems import system_spec
from evohw.sim.beam.model import BeamModel
from evohw.sim.engine.compiled import CompiledEvolution


def _roll_ms(beam):
    """ms until done with the motor held at 1, stepping the plain Python model."""
    model = BeamModel(beam)
    while not model.step(1):
        pass
    return model.fitness


@pytest.mark.parametrize("pulse_ms", [1, 2])
def test_start_for_a_600_ms_roll(pulse_ms):
    beam = reconstruct(system_spec("ch8", pulse_ms=pulse_ms), "travel").beam
    assert beam.limit == beam.start_b == THESIS_TRAVEL
    x = start_x_for_roll(beam, 600)
    assert _roll_ms(beam.with_(start_x=x)) <= 600 < _roll_ms(beam.with_(start_x=x - 1))


def test_solver_share_scores_as_the_engine_does():
    """Generation 0 of the fast engine is a random chromosome: its fitness is solver_share's."""
    spec = system_spec("ch8", pulse_ms=1)
    chromosomes, expected = [], []
    for seed in range(1, 41):
        engine = CompiledEvolution(spec, seed)
        engine.run(0)
        chromosomes.append(spec.vfpga_config(engine.parent))
        expected.append(engine.log[0]["fitness"])
    fitness, share = solver_share(spec, np.array(chromosomes))
    assert fitness.tolist() == expected
    assert share == np.mean(np.array(expected) >= spec.target_ms)


def test_unknown_reconstruction_is_named():
    with pytest.raises(ValueError, match="unknown reconstruction 'wide'"):
        reconstruct(system_spec("ch8"), "wide")
    assert set(RECONSTRUCTIONS) >= {"default", "travel"}
