# amaranth: UnusedElaboratable=no
"""amaranth.sim tier: the beam-simulator RTL (and its blocks) against the clear model."""

import numpy as np
import pytest
from amaranth.hdl import Const
from amaranth.sim import Simulator

from evohw.hdl.beam.clock_speed import ClockSpeedUnit
from evohw.hdl.beam.completion import CompletionUnit
from evohw.hdl.beam.math_unit import BeamMath
from evohw.hdl.beam.sensor_encoder import SensorEncoder
from evohw.hdl.beam.simulator import BeamSimulator
from evohw.params.beam import STEPS, BeamParams
from evohw.sim.beam.model import BeamState, sensor_word
from evohw.sim.beam.vectors import OUTPUTS, beam_vectors, first_mismatch


def _simulate(dut, bench):
    sim = Simulator(dut)
    sim.add_clock(1e-6)
    sim.add_testbench(bench)
    sim.run()


def _read(ctx, dut):
    return (ctx.get(dut.x), ctx.get(dut.v), ctx.get(dut.b), ctx.get(dut.state.as_value()),
            ctx.get(dut.fitness), ctx.get(dut.done))


@pytest.mark.parametrize("step", STEPS)
@pytest.mark.parametrize("seed", [100, 101])
def test_rtl_equals_model_on_random_vectors(step, seed):
    params = BeamParams(step=step)
    vec = beam_vectors(params, seed, 1200)
    dut = BeamSimulator(params)
    observed = {k: [] for k in OUTPUTS}

    async def bench(ctx):
        for t in range(len(vec)):
            ctx.set(dut.reset, int(vec.reset[t]))
            ctx.set(dut.motor, int(vec.motor[t]))
            await ctx.tick()
            for k, value in zip(OUTPUTS, _read(ctx, dut)):
                observed[k].append(value)

    _simulate(dut, bench)
    assert first_mismatch(vec.expected, observed, seed=seed) is None


def test_pipelined_period_steps_every_tenth_clock():
    params = BeamParams()
    vec = beam_vectors(params, 5, 150)
    dut = BeamSimulator(params, period=10)
    observed = {k: [] for k in OUTPUTS}

    async def bench(ctx):
        ctx.set(dut.reset, 1)                 # restart the period count
        await ctx.tick()
        for t in range(len(vec)):
            ctx.set(dut.reset, int(vec.reset[t]))
            ctx.set(dut.motor, int(vec.motor[t]))
            if vec.reset[t]:
                await ctx.tick()
            else:
                for k in range(10):
                    assert ctx.get(dut.tick) == (k == 9 and not ctx.get(dut.done))
                    await ctx.tick()
                    ctx.set(dut.reset, 0)
            for k, value in zip(OUTPUTS, _read(ctx, dut)):
                observed[k].append(value)

    _simulate(dut, bench)
    assert first_mismatch(vec.expected, observed, seed=5) is None


def test_clock_speed_unit_single_step_ticks_once_per_rising_edge():
    dut = ClockSpeedUnit(period=3)
    pattern = [0, 1, 1, 1, 0, 1, 0, 0, 1, 1, 0]
    ticks = []

    async def bench(ctx):
        ctx.set(dut.single, 1)
        for level in pattern:
            ctx.set(dut.strobe, level)
            ticks.append(ctx.get(dut.tick))
            await ctx.tick()

    _simulate(dut, bench)
    rising = [int(b and not a) for a, b in zip([0] + pattern, pattern)]
    assert ticks == rising


def test_clock_speed_unit_fast_mode_counts_from_reset():
    dut = ClockSpeedUnit(period=4)
    ticks = []

    async def bench(ctx):
        for cycle in range(20):
            ctx.set(dut.reset, int(cycle == 6))
            ticks.append(ctx.get(dut.tick))
            await ctx.tick()

    _simulate(dut, bench)
    assert [i for i, t in enumerate(ticks) if t] == [3, 10, 14, 18]


def test_sensor_encoder_at_every_edge():
    params = BeamParams()
    dut = SensorEncoder(params)
    values = []
    for edges in (params.ball_edges, params.speed_edges, params.beam_edges):
        for e in edges:
            values += [e - 1, e, e + 1]
    values += [-2**31, 2**31 - 1, 0]
    rng = np.random.default_rng(3)
    triples = [(int(a), int(b), int(c)) for a, b, c in rng.choice(values, size=(400, 3))]

    async def bench(ctx):
        for x, v, b in triples:
            ctx.set(dut.x, x)
            ctx.set(dut.v, v)
            ctx.set(dut.b, b)
            assert ctx.get(dut.word.as_value()) == sensor_word(BeamState(x, v, b), params), \
                (x, v, b)

    sim = Simulator(dut)
    sim.add_testbench(bench)
    sim.run()


def test_completion_unit_cap_and_end_stop():
    dut = CompletionUnit(max_fitness=1000)

    async def bench(ctx):
        for finished, fitness, done in [(0, 999, 0), (0, 1000, 1), (0, 2**32 - 1, 1),
                                        (1, 0, 1), (1, 1000, 1), (0, 0, 0)]:
            ctx.set(dut.finished, finished)
            ctx.set(dut.fitness, fitness)
            assert ctx.get(dut.done) == done
            assert ctx.get(dut.capped) == (fitness >= 1000)

    sim = Simulator(dut)
    sim.add_testbench(bench)
    sim.run()


def test_latencies_are_declared():
    # registered maths (1 clock) then a combinational encoder
    assert BeamSimulator.latency == BeamMath.latency + SensorEncoder.latency == 1


@pytest.mark.parametrize("factory,message", [
    (lambda: BeamSimulator(params="x"), "params must be a BeamParams"),
    (lambda: BeamSimulator(period=0), "period must be an integer in 1..65536"),
    (lambda: CompletionUnit(0), "max_fitness must be an integer"),
    (lambda: SensorEncoder(params=3), "params must be a BeamParams"),
])
def test_bad_hardware_parameters_are_named(factory, message):
    with pytest.raises((TypeError, ValueError), match=message):
        factory()


def test_start_state_is_the_register_reset_value():
    params = BeamParams()
    dut = BeamSimulator(params)

    async def bench(ctx):
        assert _read(ctx, dut) == (params.start_x, params.start_v, params.start_b,
                                   sensor_word(BeamState(params.start_x, 0, params.start_b),
                                               params), 0, 0)
        assert Const.cast(ctx.get(dut.state.as_value())).value != 0

    _simulate(dut, bench)
