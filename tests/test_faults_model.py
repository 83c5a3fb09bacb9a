"""Fault models: the clear evaluator under stuck-at masks (hand-worked cases), the bit-sliced
evaluators equal to it under seeded random faults, the fault list and the single-fault
analysis."""

import numpy as np
import pytest

from evohw.params.beam import BeamParams
from evohw.params.sensors import reachable_words
from evohw.params.vfpga import FIXED, REDUCING
from evohw.sim.beam.fast import table_fitness
from evohw.sim.engine import planes
from evohw.sim.vfpga.fast import equivalent_table, outputs
from evohw.sim.vfpga.faults import (
    Fault,
    analyse_faults,
    apply_fault,
    config_bit_name,
    fault_codes,
    faulty_table,
    parse_classes,
    random_fault_vectors,
    single_faults,
)
from evohw.sim.vfpga.model import evaluate, evaluate_words, layer_values
from evohw.sim.vfpga.sites import as_mask, fault_sites, mask_of, site_le, site_name
from tests.support import BEAM0, HAND_BUILT, evolved_chromosome

#: The edit loop's tier (make check): no Verilator build.
pytestmark = pytest.mark.check

ARCHS = [FIXED, REDUCING]
SEEDS = range(300, 340)


def test_sites_number_every_le_output_bit_layer_by_layer():
    assert fault_sites(FIXED) == 64 and fault_sites(REDUCING) == 93
    assert [site_le(FIXED, s) for s in (0, 15, 16, 63)] == [(1, 0, 0), (1, 15, 0), (2, 0, 0),
                                                            (4, 15, 0)]
    assert [site_le(REDUCING, s) for s in (0, 2, 3, 47, 48, 92)] == [
        (1, 0, 0), (1, 0, 2), (1, 1, 0), (1, 15, 2), (2, 0, 0), (5, 0, 2)]
    assert site_name(FIXED, 17) == "L2.1" and site_name(REDUCING, 50) == "L2.0[2]"
    with pytest.raises(ValueError, match="site must be in 0..92"):
        site_le(REDUCING, 93)
    with pytest.raises(ValueError, match="stuck0: expected 64 elements"):
        as_mask(np.zeros(63, np.uint8), FIXED, "stuck0")
    with pytest.raises(ValueError, match="only 0 and 1"):
        as_mask(np.full(93, 2), REDUCING)


@pytest.mark.parametrize("name,arch,bits,expected,table", HAND_BUILT[:1] + HAND_BUILT[4:5],
                         ids=["fixed NOT beam 9", "reducing NOT beam 9"])
def test_stuck_at_faults_on_hand_built_circuits(name, arch, bits, expected, table):
    """motor = NOT beam bin 9: fixed L1.0 = NOT B (beam 9); reducing L2.0 = NOT L1.0."""
    word = 1 << (BEAM0 + 9)
    if arch is FIXED:
        # L1.0 stuck at 1 -> layers 2-4 pass it on to L4.0: the motor is 1 for every word.
        assert evaluate(arch, bits, word) == 0
        assert evaluate(arch, bits, word, stuck1=mask_of(arch, [0])) == 1
        assert evaluate(arch, bits, 0, stuck0=mask_of(arch, [0])) == 0
        # stuck-at-1 wins where both masks are set
        both = mask_of(arch, [48])
        assert evaluate(arch, bits, 0, stuck0=both, stuck1=both) == 1
    else:
        # L1.0 group = (speed0, ball0, beam9); bit 2 of L1.0 stuck at 0: NOT gives motor 1.
        assert evaluate(arch, bits, word) >> 2 == 0
        assert evaluate(arch, bits, word, stuck0=mask_of(arch, [2])) >> 2 == 1
        # L5.0 bits 0 and 2 stuck at 1, bit 1 at 0
        out = evaluate(arch, bits, 0, stuck0=mask_of(arch, [91]), stuck1=mask_of(arch, [90, 92]))
        assert out == 0b101
        values = layer_values(arch, bits, word, stuck1=mask_of(arch, [3, 4, 5]))
        assert values[0][1] == 0b111                # LE 1 of layer 1, all three bits
    # fixed: L1.0 stuck at 1 -> motor 1 everywhere; reducing: L1.0 bit 2 (beam 9) stuck at 1
    # -> NOT gives motor 0 everywhere
    constant = equivalent_table(arch, bits, stuck1=mask_of(arch, [0 if arch is FIXED else 2]))
    np.testing.assert_array_equal(constant, np.full(table.shape, int(arch is FIXED)))


@pytest.mark.parametrize("arch", ARCHS, ids=lambda a: a.name)
def test_bit_sliced_evaluators_equal_the_clear_model_under_random_faults(arch):
    for seed in SEEDS:
        bits, stuck0, stuck1, words = random_fault_vectors(arch, seed, n_random=50)
        clear = evaluate_words(arch, bits, words, stuck0=stuck0, stuck1=stuck1)
        fast = outputs(arch, bits, words, stuck0=stuck0, stuck1=stuck1)
        bad = np.flatnonzero(np.array(clear) != fast)
        assert not bad.size, (f"{arch.name} seed {seed}: fast != clear at word "
                              f"{int(words[bad[0]]):#010x}: {fast[bad[0]]} vs {clear[bad[0]]}")
        table = equivalent_table(arch, bits, stuck0=stuck0, stuck1=stuck1).reshape(-1)
        motor = fast[:570] if arch is FIXED else fast[:570] >> 2
        np.testing.assert_array_equal(table, motor, err_msg=f"{arch.name} seed {seed}")


@pytest.mark.parametrize("arch", ARCHS, ids=lambda a: a.name)
def test_zero_masks_are_the_fault_free_circuit(arch):
    bits, _, _, words = random_fault_vectors(arch, 7, n_random=100)
    zero = np.zeros(fault_sites(arch), np.uint8)
    np.testing.assert_array_equal(outputs(arch, bits, words, stuck0=zero, stuck1=zero),
                                  outputs(arch, bits, words))
    assert evaluate_words(arch, bits, words[:20], stuck0=zero) == evaluate_words(arch, bits,
                                                                                words[:20])


@pytest.mark.parametrize("arch", ARCHS, ids=lambda a: a.name)
def test_the_engines_faulty_planes_equal_the_faulty_tables(arch):
    inputs = planes.input_planes()
    sel, func, work = planes.decoded_buffers()
    s0, s1 = planes.fault_masks()
    out = np.zeros(planes.LANES, np.uint64)
    n = fault_sites(arch)
    for seed in SEEDS:
        bits, stuck0, stuck1, _ = random_fault_vectors(arch, seed, n_random=0)
        s0[:n], s1[:n] = stuck0, stuck1
        planes.motor_plane_faulty(planes.ARCH_CODES[arch.name], bits, inputs, sel, func, work,
                                  out, s0, s1)
        got = [planes.plane_bit(out, c) for c in range(570)]
        expected = equivalent_table(arch, bits, stuck0=stuck0, stuck1=stuck1).reshape(-1)
        assert got == expected.tolist(), f"{arch.name} seed {seed}"


def test_the_fault_list_and_its_order():
    assert len(single_faults(FIXED)) == 64 + 64 + 704
    assert len(single_faults(REDUCING)) == 93 + 93 + 383
    faults = single_faults(REDUCING, "stuck1,flip")
    assert faults[0] == Fault("stuck1", 0) and faults[93] == Fault("flip", 0)
    codes = fault_codes(REDUCING)
    assert codes.shape == (569, 2) and codes[93].tolist() == [1, 0]
    assert codes[-1].tolist() == [2, 382]
    assert parse_classes("flip,stuck0") == ("stuck0", "flip")
    with pytest.raises(ValueError, match="fault classes must be some of"):
        parse_classes("stuck2")
    with pytest.raises(ValueError, match="fault kind must be one of"):
        Fault("open", 1)
    assert config_bit_name(REDUCING, 0) == "L1.0 mux 0 bit 0"
    assert config_bit_name(REDUCING, 14) == "L1.0 mux 2 bit 4"
    assert config_bit_name(REDUCING, 250) == "L2.0 function bit 2"
    assert config_bit_name(FIXED, 176 + 11 + 10) == "L2.1 function bit 2"
    assert Fault("stuck0", 50).describe(REDUCING) == "stuck-at-0 at L2.0[2]"
    bits, s0, s1 = apply_fault(FIXED, np.zeros(704, np.uint8), Fault("flip", 3))
    assert bits[3] == 1 and bits.sum() == 1 and s0 is None and s1 is None


@pytest.mark.parametrize("arch", ["reducing", "fixed"])
def test_the_single_fault_analysis_of_an_evolved_controller(arch):
    spec, bits = evolved_chromosome(arch)
    report = analyse_faults(arch, bits, spec.beam)
    assert report.baseline == spec.target_ms == report.target
    assert len(report.faults) == len(single_faults(arch))
    # spot checks against a fresh evaluation of the faulty table
    rng = np.random.default_rng(5)
    for n in rng.choice(len(report.faults), 25, replace=False):
        fault = report.faults[n]
        assert report.fitness[n] == table_fitness(spec.beam, faulty_table(arch, bits, fault)), \
            fault
        assert report.changed[n] == (faulty_table(arch, bits, fault)
                                     != equivalent_table(arch, bits)).any()
    assert (report.fitness[~report.changed] == report.baseline).all()
    summary = report.summary()
    assert set(summary) == {"stuck0", "stuck1", "flip", "all"}
    for s in summary.values():
        assert 0 <= s["keep_target"] <= 1 and s["retained_q1"] <= s["retained_median"] \
            <= s["retained_q3"] <= 1
    d = report.to_dict()
    assert len(d["faults"]) == len(report.faults) and d["baseline_ms"] == report.baseline


def test_a_fault_that_breaks_the_only_path_leaves_the_constant_controllers_fitness():
    _, arch, bits, _, _ = HAND_BUILT[4]            # reducing: motor = NOT beam bin 9
    beam = BeamParams(step=1250, max_fitness=300_000)
    report = analyse_faults(arch, bits, beam, classes="stuck0")
    n = [f.index for f in report.faults].index(2)  # L1.0 bit 2 stuck at 0: motor always 1
    assert report.fitness[n] == table_fitness(beam, np.ones(570, np.uint8))
    assert reachable_words().size == 570
