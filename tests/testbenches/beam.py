"""cocotb bench: the generated Verilog of evohw.hdl.beam.simulator.BeamSimulator against the clear
model.

Run through :func:`evohw.sim.toolchain.cocotb_runner.run_bench` (from pytest:
tests/test_beam_cocotb.py). Configuration: ``params`` (BeamParams dict), ``seeds``, ``cycles``.
"""

import cocotb
import numpy as np
from cocotb.triggers import FallingEdge

from evohw.params.beam import BeamParams
from evohw.sim.beam.model import BeamModel
from evohw.sim.beam.vectors import OUTPUTS, beam_vectors, first_mismatch
from evohw.sim.testbenches.config import bench_config
from evohw.sim.testbenches.tb import TB, beam_state, uint


def _read(dut):
    return (*beam_state(dut.plant), uint(dut.state), uint(dut.fitness), uint(dut.done))


async def _start(dut):
    """Clock and domain reset, the inputs low; returns at a falling edge (clock low)."""
    await TB(dut).start(reset=0, motor=0, single=0, strobe=0)


def _config():
    cfg = bench_config()
    return BeamParams.from_dict(cfg["params"]), cfg


def _check(expected, observed, seed):
    message = first_mismatch(expected, {k: np.array(v) for k, v in observed.items()}, seed=seed)
    assert message is None, message


@cocotb.test()
async def fast_mode_matches_model(dut):
    """Every output, every clock, for every seeded vector set (random and balanced motor, resets
    mid-run and after done)."""
    params, cfg = _config()
    await _start(dut)
    assert _read(dut) == (params.start_x, params.start_v, params.start_b,
                          BeamModel(params).word, 0, 0), "state after domain reset"
    for seed in cfg["seeds"]:
        vec = beam_vectors(params, seed, cfg["cycles"])
        observed = {k: [] for k in OUTPUTS}
        for t in range(len(vec)):
            dut.reset.value = int(vec.reset[t])
            dut.motor.value = int(vec.motor[t])
            await FallingEdge(dut.clk)
            for k, value in zip(OUTPUTS, _read(dut)):
                observed[k].append(value)
        _check(vec.expected, observed, seed)
        dut.reset.value = 1                 # next seed starts from the start state
        await FallingEdge(dut.clk)
        dut.reset.value = 0


@cocotb.test()
async def single_step_matches_fast_mode(dut):
    """Single-step mode: one step per rising edge of ``strobe`` with random gaps, the motor
    scrambled on every clock but the stepping one; the state after each step must be the
    fast-mode trajectory, and nothing may change between steps."""
    params, cfg = _config()
    rng = np.random.default_rng(cfg["seeds"][0] + 1000)
    await _start(dut)
    dut.single.value = 1
    vec = beam_vectors(params, cfg["seeds"][0], min(cfg["cycles"], 1500))
    observed = {k: [] for k in OUTPUTS}
    for t in range(len(vec)):
        if vec.reset[t]:
            dut.reset.value = 1
            await FallingEdge(dut.clk)
            dut.reset.value = 0
        else:
            for _ in range(int(rng.integers(1, 4))):       # strobe low, motor meaningless
                dut.strobe.value = 0
                dut.motor.value = int(rng.integers(2))
                await FallingEdge(dut.clk)
                assert int(dut.tick.value) == 0
            dut.strobe.value = 1                          # the rising edge: the step
            dut.motor.value = int(vec.motor[t])
            await FallingEdge(dut.clk)
            for _ in range(int(rng.integers(0, 3))):      # strobe held high: no more steps
                dut.motor.value = int(rng.integers(2))
                before = _read(dut)
                await FallingEdge(dut.clk)
                assert _read(dut) == before, f"state changed with strobe held high (step {t})"
        for k, value in zip(OUTPUTS, _read(dut)):
            observed[k].append(value)
    _check(vec.expected, observed, vec.seed)


@cocotb.test()
async def completion_at_end_stop_and_cap(dut):
    """Free roll from reset (motor held at 1): ``done`` rises on exactly the step the model says,
    by the end-stop or by the cap, with the model's fitness; then the state stays frozen."""
    params, _ = _config()
    await _start(dut)
    model = BeamModel(params)
    dut.motor.value = 1
    while not model.done:
        model.step(1)
        await FallingEdge(dut.clk)
        assert int(dut.done.value) == int(model.done), f"done at fitness {model.fitness}"
    assert dut.fitness.value.to_unsigned() == model.fitness
    assert int(dut.finished.value) == int(model.finished)
    frozen = _read(dut)
    for motor in (0, 1, 0):
        dut.motor.value = motor
        await FallingEdge(dut.clk)
        assert _read(dut) == frozen, "state or fitness changed after done"
        assert int(dut.tick.value) == 0
    dut._log.info("done after %d ms (%s)", model.fitness,
                  "end-stop" if model.finished else "cap")
