# amaranth: UnusedElaboratable=no
"""amaranth.sim tier: the fault-injection vFPGAs against the model under seeded random faults
(and, with no fault, against the plain vFPGAs), and the specialised (configured) vFPGA against the
model on evolved and random chromosomes."""

from functools import partial

import numpy as np
import pytest
from amaranth.hdl import Module
from amaranth.sim import Simulator

from evohw.hdl.vfpga.configured import ConfiguredVFPGA
from evohw.hdl.vfpga.fixed import FixedLayerVFPGA
from evohw.hdl.vfpga.reducing import ReducingLayerVFPGA
from evohw.params.vfpga import FIXED, REDUCING, VfpgaVariant
from evohw.sim.vfpga.codec import bits_to_int
from evohw.sim.vfpga.fast import motors, outputs
from evohw.sim.vfpga.faults import random_fault_vectors
from evohw.sim.vfpga.model import random_vectors
from evohw.sim.vfpga.sites import fault_sites
from tests.support import evolved_chromosome

#: The edit loop's tier (make check): no Verilator build.
pytestmark = pytest.mark.check

SEEDS = range(2000, 2006)       # 6 chromosomes x random masks x (570 + 40 words) per design
N_RANDOM = 40
# The masks-cleared pass (the faulty design = the plain vFPGA) on the first two chromosomes: it
# checks the wiring of the fault gates, which one chromosome's 610 words already exercise.
CLEAN_SEEDS = SEEDS[:2]
FAULTY = [(partial(FixedLayerVFPGA, faults=True), FixedLayerVFPGA, FIXED),
          (partial(ReducingLayerVFPGA, faults=True), ReducingLayerVFPGA, REDUCING)]


def _output(dut):
    return dut.out if hasattr(dut, "out") else dut.motor


@pytest.mark.parametrize("make,plain,arch", [pytest.param(*FAULTY[0], marks=pytest.mark.long),
                                             FAULTY[1]], ids=["fixed", "reducing"])
def test_fault_injection_rtl_equals_the_model_under_random_faults(make, plain, arch):
    """Each seed: random chromosome and masks; the faulty design equals the model with the
    masks, and (the first two seeds) with the masks cleared it equals the plain vFPGA word for
    word."""
    dut, ref = make(), plain()
    m = Module()
    m.submodules.dut, m.submodules.ref = dut, ref
    cases = [random_fault_vectors(arch, seed, N_RANDOM) for seed in SEEDS]
    results = []

    async def bench(ctx):
        for seed, (bits, stuck0, stuck1, words) in zip(SEEDS, cases):
            ctx.set(dut.config, bits_to_int(bits))
            ctx.set(ref.config, bits_to_int(bits))
            got, clean, plain_out = [], [], []
            passes = [((stuck0, stuck1), got)]
            if seed in CLEAN_SEEDS:
                passes.append(((0 * stuck0, 0 * stuck1), clean))
            for masks, sink in passes:
                ctx.set(dut.stuck0, bits_to_int(masks[0]))
                ctx.set(dut.stuck1, bits_to_int(masks[1]))
                for w in words.tolist():
                    ctx.set(dut.state.as_value(), w)
                    sink.append(ctx.get(_output(dut)))
                    if sink is clean:        # (the plain vFPGA is read in this pass only)
                        ctx.set(ref.state.as_value(), w)
                        plain_out.append(ctx.get(_output(ref)))
                    if arch is REDUCING:
                        assert ctx.get(dut.motor) == sink[-1] >> 2
            results.append((np.array(got, np.uint8), np.array(clean), np.array(plain_out)))

    sim = Simulator(m)
    sim.add_testbench(bench)
    sim.run()
    for seed, (bits, stuck0, stuck1, words), (got, clean, plain_out) in zip(SEEDS, cases,
                                                                           results):
        expected = outputs(arch, bits, words, stuck0=stuck0, stuck1=stuck1)
        bad = np.flatnonzero(got != expected)
        assert not bad.size, (f"{arch.name} seed {seed} (stuck0 {np.flatnonzero(stuck0)}, "
                              f"stuck1 {np.flatnonzero(stuck1)}): first word "
                              f"{int(words[bad[0]]):#010x}: RTL {got[bad[0]]}, model "
                              f"{expected[bad[0]]}")
        if seed in CLEAN_SEEDS:
            assert len(clean) == len(words)
            np.testing.assert_array_equal(clean, plain_out, err_msg=f"{arch.name} seed {seed}")


def test_fault_ports_are_one_bit_per_site():
    fixed, reducing = FixedLayerVFPGA(faults=True), ReducingLayerVFPGA(faults=True)
    assert len(fixed.stuck0) == len(fixed.stuck1) == fault_sites(FIXED) == 64
    assert len(reducing.stuck0) == len(reducing.stuck1) == fault_sites(REDUCING) == 93
    assert fixed.latency == reducing.latency == 0
    assert fixed.arch is FIXED and reducing.arch is REDUCING
    assert fixed.faults and reducing.faults and reducing.variant is VfpgaVariant.COMBINATIONAL
    # the port order of the fault-injection designs: the masks between config and the outputs
    assert list(fixed.signature.members) == ["state", "config", "stuck0", "stuck1", "motor"]
    assert list(reducing.signature.members) == ["state", "config", "stuck0", "stuck1", "out",
                                                "motor"]


def test_fault_masks_are_an_option_of_the_combinational_vfpgas_only():
    plain = FixedLayerVFPGA(), ReducingLayerVFPGA(), ReducingLayerVFPGA(VfpgaVariant.PIPELINED)
    assert not any(dut.faults or "stuck0" in dut.signature.members for dut in plain)
    with pytest.raises(ValueError, match="combinational vFPGA only"):
        ReducingLayerVFPGA(VfpgaVariant.PIPELINED, faults=True)
    with pytest.raises(TypeError, match="faults must be a bool, not 1"):
        FixedLayerVFPGA(faults=1)
    with pytest.raises(TypeError, match="faults must be a bool, not 1"):
        ReducingLayerVFPGA(faults=1)


def _configured_outputs(dut, words):
    got = []

    async def bench(ctx):
        for w in words.tolist():
            ctx.set(dut.state.as_value(), w)
            got.append(ctx.get(dut.motor))

    sim = Simulator(dut)
    sim.add_testbench(bench)
    sim.run()
    return np.array(got, np.uint8)


@pytest.mark.parametrize("arch", [pytest.param(FIXED, marks=pytest.mark.long), REDUCING],
                         ids=lambda a: a.name)
def test_the_configured_vfpga_is_the_vfpga_with_that_configuration(arch):
    _, evolved = evolved_chromosome(arch.name)
    chromosomes = [evolved, *(random_vectors(arch, seed, 0)[0] for seed in SEEDS[:3])]
    words = random_vectors(arch, 0, 200)[1]
    for n, bits in enumerate(chromosomes):
        got = _configured_outputs(ConfiguredVFPGA(arch, bits_to_int(bits)), words)
        np.testing.assert_array_equal(got, motors(arch, bits, words),
                                      err_msg=f"{arch.name} chromosome {n} (0: evolved)")


def test_configured_vfpga_parameters():
    with pytest.raises(ValueError, match="unknown architecture 'nope'"):
        ConfiguredVFPGA("nope", 0)
    with pytest.raises(TypeError, match="config must be an int"):
        ConfiguredVFPGA("fixed", "0")
    with pytest.raises(ValueError, match=r"config must be in 0 .. 2\*\*383 - 1"):
        ConfiguredVFPGA("reducing", 1 << 383)
    dut = ConfiguredVFPGA(REDUCING, 5)
    assert dut.arch is REDUCING and dut.config == 5 and dut.latency == 0
