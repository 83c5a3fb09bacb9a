# amaranth: UnusedElaboratable=no
"""amaranth.sim tier: the virtual-FPGA RTL against the models (hand-built circuits, seeded random
chromosomes) and the pipelined reducing layer's timing."""

import numpy as np
import pytest
from amaranth.hdl import Module
from amaranth.sim import Simulator

from evohw.hdl.vfpga.fixed import FixedLayerVFPGA
from evohw.hdl.vfpga.reducing import ReducingLayerVFPGA
from evohw.params.sensors import reachable_words
from evohw.params.vfpga import FIXED, REDUCING, VfpgaVariant
from evohw.sim.vfpga.codec import bits_to_int
from evohw.sim.vfpga.fast import outputs
from evohw.sim.vfpga.model import random_vectors
from tests.support import HAND_BUILT, function_code_chromosome

#: The edit loop's tier (make check): no Verilator build.
pytestmark = pytest.mark.check

SEEDS = range(1000, 1010)      # 10 chromosomes x (570 reachable + 100 random words) per design
N_RANDOM = 100


def _output(dut):
    return dut.motor if isinstance(dut, FixedLayerVFPGA) else dut.out


def _combinational(dut, cases):
    """Run ``(bits, words)`` cases through a combinational design; the outputs per case."""
    results = []

    async def bench(ctx):
        for bits, words in cases:
            ctx.set(dut.config, bits_to_int(bits))
            got = []
            for w in words.tolist():
                ctx.set(dut.state.as_value(), w)
                got.append(ctx.get(_output(dut)))
                if isinstance(dut, ReducingLayerVFPGA):
                    assert ctx.get(dut.motor) == got[-1] >> 2
            results.append(np.array(got, np.uint8))

    sim = Simulator(dut)
    sim.add_testbench(bench)
    sim.run()
    return results


def _assert_equal(arch, bits, words, got, what):
    expected = outputs(arch, bits, words)
    bad = np.flatnonzero(got != expected)
    assert not bad.size, (f"{what}: {bad.size} vectors differ; first word "
                          f"{int(words[bad[0]]):#010x}: RTL {got[bad[0]]}, "
                          f"model {expected[bad[0]]}")


@pytest.mark.parametrize("make,arch", [pytest.param(FixedLayerVFPGA, FIXED, marks=pytest.mark.long),
                                      (ReducingLayerVFPGA, REDUCING)], ids=["fixed", "reducing"])
def test_rtl_equals_model_on_seeded_random_chromosomes(make, arch):
    cases = [random_vectors(arch, seed, N_RANDOM) for seed in SEEDS]
    for seed, (bits, words), got in zip(SEEDS, cases, _combinational(make(), cases)):
        _assert_equal(arch, bits, words, got, f"{arch.name} seed {seed}")


def test_rtl_computes_the_hand_built_functions_and_every_function_code():
    words = reachable_words()
    rng = np.random.default_rng(3)
    low = np.arange(64, dtype=np.uint32) | (rng.integers(0, 1 << 26, 64, dtype=np.uint32) << 6)
    for make, arch in ((FixedLayerVFPGA, FIXED), (ReducingLayerVFPGA, REDUCING)):
        hand = [(name, bits, expected) for name, a, bits, expected, _ in HAND_BUILT if a is arch]
        codes = [(f"{arch.name} layer {n} code {c}", function_code_chromosome(arch, n, c), None)
                 for n in range(2, len(arch.layers) + 1) for c in range(8)]
        cases = [(bits, words) for _, bits, _ in hand] + [(bits, low) for _, bits, _ in codes]
        for (name, bits, expected), (_, w), got in zip(hand + codes, cases,
                                                       _combinational(make(), cases)):
            if expected is not None:           # against the independent expectation
                np.testing.assert_array_equal(got, expected(w), err_msg=name)
            _assert_equal(arch, bits, w, got, name)


CLOCKED = {"pipelined": (VfpgaVariant.PIPELINED, 5), "two-stage": (VfpgaVariant.TWO_STAGE, 1)}


@pytest.mark.parametrize("variant", list(CLOCKED))
def test_a_clocked_variant_is_the_combinational_design_delayed_by_latency_clocks(variant):
    clocked, latency = CLOCKED[variant]
    comb, pipe = ReducingLayerVFPGA(), ReducingLayerVFPGA(clocked)
    assert (comb.latency, pipe.latency) == (0, latency)
    m = Module()
    m.submodules.comb, m.submodules.pipe = comb, pipe
    cases = [random_vectors(REDUCING, seed, 30) for seed in SEEDS[:4]]
    lat = pipe.latency
    log = []

    async def bench(ctx):
        for _ in range(lat):                   # after reset the pipeline holds zeros
            assert ctx.get(pipe.out) == 0 and ctx.get(pipe.motor) == 0
            await ctx.tick()
        for bits, words in cases:
            for dut in (comb, pipe):
                ctx.set(dut.config, bits_to_int(bits))
            got_c, got_p = [], []
            # One new word per clock, no enable; read before each rising edge.
            for w in [*words.tolist(), *[0] * lat]:
                for dut in (comb, pipe):
                    ctx.set(dut.state.as_value(), w)
                got_c.append(ctx.get(comb.out))
                got_p.append(ctx.get(pipe.out))
                assert ctx.get(pipe.motor) == got_p[-1] >> 2
                await ctx.tick()
            log.append((bits, words, np.array(got_c), np.array(got_p)))

    sim = Simulator(m)
    sim.add_clock(1e-6)
    sim.add_testbench(bench)
    sim.run()
    for seed, (bits, words, got_c, got_p) in zip(SEEDS, log):
        n = len(words)
        np.testing.assert_array_equal(got_p[lat:lat + n], got_c[:n], err_msg=f"seed {seed}")
        _assert_equal(REDUCING, bits, words, got_p[lat:lat + n].astype(np.uint8),
                      f"{variant} seed {seed}")


@pytest.mark.parametrize("variant", list(CLOCKED))
def test_a_clocked_variants_latency_is_exact(variant):
    """An identity circuit (out = inputs 0-2) fed a new value every clock: the value comes out
    after exactly ``latency`` clocks, not one earlier or later."""
    dut = ReducingLayerVFPGA(CLOCKED[variant][0])
    bits = function_code_chromosome(REDUCING, 5, 0b000)
    values = [(3 * t + 1) % 8 for t in range(40)]        # consecutive values all differ
    seen = []

    async def bench(ctx):
        ctx.set(dut.config, bits_to_int(bits))
        for v in values:
            ctx.set(dut.state.as_value(), v)
            seen.append(ctx.get(dut.out))
            await ctx.tick()

    sim = Simulator(dut)
    sim.add_clock(1e-6)
    sim.add_testbench(bench)
    sim.run()
    lat = dut.latency
    assert seen[:lat] == [0] * lat
    assert seen[lat:] == values[:-lat]
    assert seen[lat - 1:-1] != values[:-lat]


def test_parameters_and_ports():
    with pytest.raises(ValueError, match="unknown vFPGA variant True; expected one of "
                                         "combinational, two-stage, pipelined"):
        ReducingLayerVFPGA(True)
    with pytest.raises(TypeError, match="faults must be a bool, not 'yes'"):
        ReducingLayerVFPGA(faults="yes")
    with pytest.raises(ValueError, match="combinational vFPGA only"):
        ReducingLayerVFPGA(VfpgaVariant.TWO_STAGE, faults=True)
    assert ReducingLayerVFPGA("two-stage").variant is VfpgaVariant.TWO_STAGE   # or its word
    pipe = ReducingLayerVFPGA(VfpgaVariant.PIPELINED)
    assert pipe.variant is VfpgaVariant.PIPELINED and pipe.arch is REDUCING
    with pytest.raises(AttributeError):
        pipe.variant = VfpgaVariant.COMBINATIONAL
    fixed = FixedLayerVFPGA()
    assert fixed.latency == 0 and fixed.arch is FIXED
    assert len(fixed.config) == 704 and len(pipe.config) == 383
    assert len(fixed.state.as_value()) == 32 and len(pipe.out) == 3 and len(pipe.motor) == 1
