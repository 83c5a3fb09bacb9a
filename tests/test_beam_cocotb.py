"""Cocotb tier: the generated Verilog of the beam simulator equals the clear model, every clock."""

import pytest

from evohw.hdl.designs import DESIGNS
from evohw.params.beam import CALIBRATIONS, DEFAULT_CALIBRATION, STEPS, BeamParams
from evohw.sim.toolchain.cocotb_runner import run_bench
from tests.support import simulator_params

# >= 20 seeded vector sets of >= 2,000 clocks for every STEP value (the vectors reset after each
# fall, so every set holds many runs).
SEEDS = list(range(20))
CYCLES = 2000


def _run(simulator, params, seeds, cycles, testcase=None):
    run_bench(DESIGNS["beam_simulator"], params, bench_module="tests.testbenches.beam",
              simulator=simulator, testcase=testcase,
              config=dict(params=params.to_dict(), seeds=seeds, cycles=cycles))


#: Every STEP is a build of its own. The ch.9 STEP (the slowest) runs in the default suite; the
#: others are slow-marked: amaranth.sim checks every STEP against the model there
#: (tests/test_beam_amaranth.py), and they differ from this one only in the constant.
STEP_PARAMS = [step if step == min(STEPS) else pytest.param(step, marks=pytest.mark.slow)
               for step in STEPS]


@pytest.mark.parametrize("simulator", simulator_params())
@pytest.mark.parametrize("step", STEP_PARAMS)
def test_beam_simulator_matches_model(simulator, step):
    _run(simulator, BeamParams(step=step), SEEDS, CYCLES)


# Slow-marked: the default suite runs the other calibration's gateware in lockstep with its model
# in a whole ch.9 system on Verilator (tests/test_calibration.py).
@pytest.mark.slow
@pytest.mark.parametrize("simulator", simulator_params())
@pytest.mark.parametrize("calibration", [c for c in CALIBRATIONS if c != DEFAULT_CALIBRATION])
def test_the_other_calibrations_gateware_matches_its_model(simulator, calibration):
    # The default calibration's gateware is checked at every STEP above; each other one at the
    # ch.9 STEP (its constants are the only difference).
    _run(simulator, BeamParams().calibrated(calibration), SEEDS[:10], CYCLES)


# Slow-marked: amaranth.sim checks the completion unit's cap in the default suite
# (tests/test_beam_amaranth.py), and the whole systems stop at their targets under cocotb.
@pytest.mark.slow
@pytest.mark.parametrize("simulator", simulator_params())
def test_beam_simulator_fitness_cap(simulator):
    # A cap below the free-roll time: done must come from the cap, not an end-stop.
    _run(simulator, BeamParams(max_fitness=500), SEEDS[:3], CYCLES)
