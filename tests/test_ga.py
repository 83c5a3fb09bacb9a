# amaranth: UnusedElaboratable=no
"""LFSR and GA unit: maximality, model semantics on small cases, RTL = model (amaranth.sim)."""

import numpy as np
import pytest
from amaranth.hdl import Elaboratable, Module
from amaranth.sim import Simulator

from evohw.hdl.ga.lfsr import LFSR
from evohw.hdl.ga.unit import GAUnit
from evohw.params.ga import LFSR_WIDTH as WIDTH
from evohw.params.ga import MASK, PERIOD, mutation_probability, rate_from_bits, state_from_seed
from evohw.sim.ga.lfsr import LFSRModel, step
from evohw.sim.ga.unit import GAUnitModel

#: The edit loop's tier (make check): no Verilator build.
pytestmark = pytest.mark.check

# --- LFSR -------------------------------------------------------------------------------------

def _transition_matrix():
    """Rows as bitmasks: bit i of the next state = parity(row[i] & state)."""
    rows = []
    for i in range(WIDTH):
        row = 0
        for j in range(WIDTH):
            nxt, _ = step(1 << j)
            if (nxt >> i) & 1:
                row |= 1 << j
        rows.append(row)
    return rows


def _mat_mul(a, b):
    # (a b)[i] = XOR of b[j] over the bits j set in a[i]
    out = []
    for row in a:
        acc, j = 0, 0
        while row:
            if row & 1:
                acc ^= b[j]
            row >>= 1
            j += 1
        out.append(acc)
    return out


def _mat_pow(m, e):
    result = [1 << i for i in range(WIDTH)]
    while e:
        if e & 1:
            result = _mat_mul(result, m)
        m = _mat_mul(m, m)
        e >>= 1
    return result


def test_lfsr_is_maximal_length():
    m = _transition_matrix()
    identity = [1 << i for i in range(WIDTH)]
    assert _mat_pow(m, PERIOD) == identity
    for p in (3, 5, 17, 257, 65537):              # the prime factors of 2^32 - 1
        assert 3 * 5 * 17 * 257 * 65537 == PERIOD
        assert _mat_pow(m, PERIOD // p) != identity, p


def test_lfsr_step_matches_the_galois_definition():
    assert step(1) == (MASK, 1)                   # 1 >> 1 = 0, then toggled by the mask
    assert step(2) == (1, 0)


def test_seeds_never_give_the_all_zero_state():
    for seed in (0, 1, PERIOD - 1, PERIOD, 2**32, -1, 12345):
        assert 1 <= state_from_seed(seed) <= 2**32 - 1
    assert state_from_seed(0) != state_from_seed(1)
    model = LFSRModel()
    model.load(0)
    assert model.state == 1
    with pytest.raises(ValueError, match="32-bit unsigned"):
        model.load(2**32)
    with pytest.raises(TypeError, match="seed must be an integer"):
        state_from_seed("7")


def test_a_draw_is_consecutive_bits_lsb_first():
    a, b = LFSRModel(0xDEADBEEF), LFSRModel(0xDEADBEEF)
    bits = [b.draw(1) for _ in range(9)]
    assert a.draw(9) == sum(bit << j for j, bit in enumerate(bits))
    assert a.state == b.state and a.drawn == b.drawn == 9


@pytest.mark.parametrize("draw", [1, 9, 10, 32])
def test_lfsr_rtl_equals_model(draw):
    rng = np.random.default_rng(draw)
    dut = LFSR(draw)
    model = LFSRModel()
    ops = [(int(rng.integers(4)), int(rng.integers(2**32))) for _ in range(300)]
    ops[5] = (3, 0)                               # load zero: must become 1

    async def bench(ctx):
        for op, seed in ops:
            assert ctx.get(dut.state) == model.state
            peek = LFSRModel(model.state).draw(draw)
            assert ctx.get(dut.bits) == peek
            ctx.set(dut.load, op == 3)
            ctx.set(dut.seed, seed)
            ctx.set(dut.take, op in (1, 2))
            await ctx.tick()
            if op == 3:
                model.load(seed)
            elif op in (1, 2):
                model.draw(draw)

    sim = Simulator(dut)
    sim.add_clock(1e-6)
    sim.add_testbench(bench)
    sim.run()


# --- GA model on small cases ------------------------------------------------------------------

def test_reset_fills_in_draw_order_and_copies_to_offspring():
    lfsr = LFSRModel(0x1234_5678)
    reference = LFSRModel(0x1234_5678)
    ga = GAUnitModel(7, 3, lfsr)
    ga.reset()
    chunks = [reference.draw(3) for _ in range(3)]           # ceil(7 / 3) = 3 draws
    expected = [(chunks[k // 3] >> (k % 3)) & 1 for k in range(7)]
    assert ga.parent.tolist() == expected
    assert ga.offspring.tolist() == expected
    assert lfsr.drawn == 9                                   # the surplus bits are drawn too


def test_positions_beyond_the_length_mutate_nothing_and_repeats_cancel():
    ga = GAUnitModel(5, 3, LFSRModel(99))                    # positions 5, 6, 7 are no-ops
    ga.reset()
    ga.replace()
    seen_noop = seen_cancel = False
    for _ in range(400):
        before = ga.parent.copy()
        positions = ga.mutate(rate=2)
        expected = before.copy()
        for p in positions:
            if p < 5:
                expected[p] ^= 1
        assert ga.offspring.tolist() == expected.tolist()
        assert ga.parent.tolist() == before.tolist()        # mutate never touches the parent
        seen_noop |= all(p >= 5 for p in positions)
        seen_cancel |= positions[0] == positions[1] < 5
    assert seen_noop and seen_cancel


def test_rate_from_the_chromosome_uses_its_last_two_bits():
    ga = GAUnitModel(10, 4, LFSRModel(5), rate_from_chromosome=True)
    for last_two, rate in (((0, 0), 1), ((1, 0), 2), ((0, 1), 3), ((1, 1), 4)):
        ga.parent[-2:] = last_two
        assert rate_from_bits(ga.parent) == rate
        assert len(ga.mutate()) == rate


def test_replace_copies_the_offspring():
    ga = GAUnitModel(12, 4, LFSRModel(3))
    ga.reset()
    ga.mutate(rate=4)
    ga.replace()
    assert ga.parent.tolist() == ga.offspring.tolist()


def test_bad_unit_parameters_are_named():
    with pytest.raises(ValueError, match="cannot address all 600 bits"):
        GAUnitModel(600, 9)
    with pytest.raises(ValueError, match="mutation rate must be 1..4"):
        GAUnitModel(10, 4).mutate(rate=5)
    with pytest.raises(ValueError, match="cannot address all 600 bits"):
        GAUnit(600, 9)


@pytest.mark.parametrize("length,width,points", [(383, 9, 1), (383, 9, 4), (178, 10, 2)])
def test_mutation_probability_matches_the_model(length, width, points):
    ga = GAUnitModel(length, width, LFSRModel(state_from_seed(length * points)))
    ga.reset()
    trials = 3000
    changed = 0
    for _ in range(trials):
        ga.mutate(rate=points)
        changed += bool((ga.offspring != ga.parent).any())
    p = mutation_probability(length, width, points)
    sigma = (p * (1 - p) / trials) ** 0.5
    # Two points on one bit cancel (ignored by the formula): allow that small bias plus 4 sigma.
    assert abs(changed / trials - p) < 4 * sigma + points * (points - 1) / 2 / length


# --- GA unit RTL = model (amaranth.sim) -------------------------------------------------------

class _LFSRAndGA(Elaboratable):
    """One LFSR feeding one GA unit, for the amaranth.sim tier."""

    def __init__(self, length, width, rate_from_chromosome):
        self.lfsr = LFSR(width)
        self.ga = GAUnit(length, width, rate_from_chromosome=rate_from_chromosome)

    def elaborate(self, platform):
        m = Module()
        m.submodules.lfsr, m.submodules.ga = self.lfsr, self.ga
        m.d.comb += [self.ga.rand.eq(self.lfsr.bits), self.lfsr.take.eq(self.ga.take)]
        return m


def _bits(value, n):
    return [(value >> i) & 1 for i in range(n)]


@pytest.mark.parametrize("length,width,from_chromosome", [
    (383, 9, False), (178, 10, True), (20, 5, False)])
def test_ga_unit_rtl_equals_model(length, width, from_chromosome):
    seed = length + width
    rng = np.random.default_rng(seed)
    top = _LFSRAndGA(length, width, from_chromosome)
    ga, lfsr = top.ga, top.lfsr
    model = GAUnitModel(length, width, LFSRModel(), rate_from_chromosome=from_chromosome)
    commands = ["seed", "reset"] + list(rng.choice(
        ["mutate", "mutate", "replace", "read", "reset"], size=60, p=[.4, .2, .2, .15, .05]))

    async def command(ctx, line, clocks=1):
        """Hold a command line high for `clocks` clocks; returns the clocks busy was high after
        the command edge (the op's duration in clocks, as the hardware took it)."""
        ctx.set(line, 1)
        busy = 0
        for j in range(1, 2**12):
            await ctx.tick()
            if j == clocks:
                ctx.set(line, 0)
            if ctx.get(ga.busy):
                busy += 1
            elif j > clocks:            # the line has been low for a clock: the next can rise
                return busy

    async def bench(ctx):
        for cmd in commands:
            if cmd == "seed":
                state = int(rng.integers(1, 2**32))
                ctx.set(lfsr.seed, state)
                ctx.set(lfsr.load, 1)
                await ctx.tick()
                ctx.set(lfsr.load, 0)
                model.lfsr.load(state)
            elif cmd == "reset":
                busy = await command(ctx, ga.ga_reset, clocks=int(rng.integers(1, 4)))
                model.reset()
                assert busy == model.fill_clocks, f"seed {seed}: fill took {busy} clocks"
            elif cmd == "mutate":
                rate = int(rng.integers(1, 5))
                ctx.set(ga.rate, rate - 1)
                n = model.rate(rate)
                busy = await command(ctx, ga.mutate, clocks=int(rng.integers(1, 3)))
                model.mutate(rate)
                assert busy == n, f"seed {seed}: mutation of {n} points took {busy} clocks"
            elif cmd == "replace":
                assert await command(ctx, ga.replace) == 0
                model.replace()
            elif cmd == "read":
                await command(ctx, ga.ser_reset)
                got = []
                for _ in range(length):
                    got.append(ctx.get(ga.ser_data))
                    await command(ctx, ga.ser_clk)
                assert got == model.parent.tolist(), f"seed {seed}: serial read-back"
            assert _bits(ctx.get(ga.parent), length) == model.parent.tolist(), (seed, cmd)
            assert _bits(ctx.get(ga.offspring), length) == model.offspring.tolist(), (seed, cmd)
            assert ctx.get(lfsr.state) == model.lfsr.state, (seed, cmd)

    sim = Simulator(top)
    sim.add_clock(1e-6)
    sim.add_testbench(bench)
    sim.run()


def test_commands_while_busy_are_ignored():
    top = _LFSRAndGA(40, 6, False)
    ga = top.ga
    model = GAUnitModel(40, 6, LFSRModel())

    async def bench(ctx):
        ctx.set(ga.ga_reset, 1)
        await ctx.tick()
        ctx.set(ga.ga_reset, 0)
        await ctx.tick()
        assert ctx.get(ga.busy)
        ctx.set(ga.mutate, 1)                 # arrives mid-fill: ignored
        await ctx.tick()
        ctx.set(ga.mutate, 0)
        while ctx.get(ga.busy):
            await ctx.tick()
        model.reset()
        assert _bits(ctx.get(ga.offspring), 40) == model.offspring.tolist()

    sim = Simulator(top)
    sim.add_clock(1e-6)
    sim.add_testbench(bench)
    sim.run()
