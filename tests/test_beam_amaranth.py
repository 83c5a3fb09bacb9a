# amaranth: UnusedElaboratable=no
"""amaranth.sim tier: the beam-simulator RTL (and its blocks) against the clear model."""

from collections import Counter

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
from evohw.sim.beam.model import BeamState, next_state, sensor_word
from evohw.sim.beam.vectors import OUTPUTS, beam_vectors, first_mismatch

#: The edit loop's tier (make check): no Verilator build.
pytestmark = pytest.mark.check


def _simulate(dut, bench):
    sim = Simulator(dut)
    sim.add_clock(1e-6)
    sim.add_testbench(bench)
    sim.run()


def _read(ctx, dut):
    plant = ctx.get(dut.plant)
    return (plant.x, plant.v, plant.b, ctx.get(dut.state.as_value()),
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
            ctx.set(dut.state.x, x)
            ctx.set(dut.state.v, v)
            ctx.set(dut.state.b, b)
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
    # registered maths (1 clock), the sensor word registered beside the state
    assert BeamSimulator.latency == BeamMath.latency == 1
    assert SensorEncoder.latency == 0


@pytest.mark.parametrize("factory,message", [
    (lambda: BeamSimulator(params="x"), "params must be a BeamParams"),
    (lambda: BeamSimulator(period=0), "period must be an integer in 1..65536"),
    (lambda: BeamSimulator(registered_next=True), "registered_next needs a step at most every "
                                                  "2 clocks, not a period of 1"),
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


#: Clocks a seed of the register test runs: each seed meets every kind of event it checks at
#: least ten times (asserted at its end).
REGISTER_CLOCKS = 1500


@pytest.mark.parametrize("seed, period, registered_next", [
    pytest.param(7, 1, False, marks=pytest.mark.long),
    pytest.param(8, 1, False, marks=pytest.mark.long), (9, 2, True), (10, 3, True)])
def test_registered_word_and_end_stop_follow_every_load_reset_and_step(seed, period,
                                                                      registered_next):
    """The sensor word and the end-stop flag are registers formed from the next state's
    candidates; they must equal the encoding of the state registers on every clock, through
    loads of arbitrary states (beyond the end-stops and at the bin edges), resets and steps.
    With the next state registered too (the two-stage system's maths, a step every 2 or more
    clocks) every step must still be the model's."""
    params = BeamParams()
    rng = np.random.default_rng(seed)
    edges = [e + d for e in (*params.ball_edges, params.stop_left, params.stop_right)
             for d in (-1, 0, 1)]
    dut = BeamSimulator(params, loadable=True, period=period, registered_next=registered_next)

    def random_state():
        x = int(rng.choice(edges)) if rng.random() < 0.5 else int(rng.integers(-3_000_000,
                                                                               3_000_000))
        return BeamState(x, int(rng.integers(-200_000, 200_000)),
                         int(rng.choice(params.beam_edges)) + int(rng.integers(-2, 3)))

    seen = Counter()

    async def bench(ctx):
        state, fitness = BeamState(params.start_x, params.start_v, params.start_b), 0
        for _ in range(REGISTER_CLOCKS):
            action = rng.random()
            reset, load, motor = action < 0.02, 0.02 <= action < 0.08, int(rng.integers(2))
            loaded, load_fitness = random_state(), int(rng.integers(0, 1000))
            ctx.set(dut.reset, int(reset))
            ctx.set(dut.load.valid, int(load))
            ctx.set(dut.load.state.x, loaded.x)
            ctx.set(dut.load.state.v, loaded.v)
            ctx.set(dut.load.state.b, loaded.b)
            ctx.set(dut.load.fitness, load_fitness)
            ctx.set(dut.motor, motor)
            stepped = ctx.get(dut.tick)
            await ctx.tick()
            if reset:
                state, fitness = BeamState(params.start_x, params.start_v, params.start_b), 0
            elif load:
                state, fitness = loaded, load_fitness
            elif stepped:
                state, fitness = next_state(state, motor, params), fitness + 1
            beyond = not params.stop_left <= state.x <= params.stop_right
            seen.update(reset=reset, step=bool(stepped) and not (reset or load),
                        load=load and not reset, beyond=beyond,
                        edge=load and not reset and loaded.x in edges)
            plant = ctx.get(dut.plant)
            assert (plant.x, plant.v, plant.b) == (state.x, state.v, state.b)
            assert ctx.get(dut.state.as_value()) == sensor_word(state, params), state
            assert ctx.get(dut.finished) == beyond, state
            assert ctx.get(dut.fitness) == fitness

    _simulate(dut, bench)
    # The clocks must reach what the test names: resets, steps, loads, loads at the edges and
    # states beyond the end-stops (a run too short to meet one would pass without checking it).
    assert all(seen[k] >= 10 for k in ("reset", "step", "load", "edge", "beyond")), seen


def test_the_hosts_packing_of_a_beam_state_is_the_layouts():
    """The host packs and unpacks the 96-bit beam state by the layout's offsets (fast, once per
    replayed step): the same bits as the layout's own constant, and back, at the extremes too."""
    from evohw.hdl.layouts import BeamState as BeamStateLayout
    from evohw.hdl.layouts import beam_state_bits, beam_state_of
    rng = np.random.default_rng(5)
    extremes = [-2**31, -1, 0, 1, 2**31 - 1]
    triples = [tuple(int(v) for v in rng.integers(-2**31, 2**31, 3)) for _ in range(300)]
    triples += [(a, b, c) for a in extremes for b in extremes for c in extremes]
    for x, v, b in triples:
        bits = beam_state_bits(x, v, b)
        assert bits == BeamStateLayout.const({"x": x, "v": v, "b": b}).as_bits()
        assert beam_state_of(bits) == (x, v, b)
