"""The virtual-FPGA models: hand-built circuits of known function, every function code, and the
fast (numba) engine equal to the clear model on the seeded vectors of every tier."""

import numpy as np
import pytest

from evohw.params.sensors import BALL_BINS, TABLE_SHAPE, reachable_words, word_of
from evohw.params.vfpga import FIXED, REDUCING
from evohw.sim.vfpga.codec import random_chromosome
from evohw.sim.vfpga.fast import equivalent_table, equivalent_tables, motors, outputs
from evohw.sim.vfpga.model import evaluate, evaluate_words, layer_values, motor, random_vectors
from tests.support import (
    CELL_BALL,
    CELL_BEAM,
    HAND_BUILT,
    HAND_IDS,
    N_RANDOM,
    SEEDS,
    bit,
    function_code_chromosome,
)

#: The edit loop's tier (make check): no Verilator build.
pytestmark = pytest.mark.check

# Textbook definitions of the function codes (docs/vfpga.md), independent of the model's tables.
FIXED_SPEC = {0b000: lambda a, b: a, 0b001: lambda a, b: 1 - a, 0b010: lambda a, b: b,
              0b011: lambda a, b: 1 - b, 0b100: lambda a, b: a & b, 0b101: lambda a, b: a | b,
              0b110: lambda a, b: 1 - (a & b), 0b111: lambda a, b: 1 - (a | b)}
REDUCING_SPEC = {0b000: lambda a, b: a, 0b001: lambda a, b: 7 - a,
                 0b010: lambda a, b: (a + b) % 8, 0b011: lambda a, b: a & b,
                 0b100: lambda a, b: a | b, 0b101: lambda a, b: 7 - (a & b),
                 0b110: lambda a, b: 7 - (a | b), 0b111: lambda a, b: a ^ b}


def _operands(arch, words):
    if arch is FIXED:
        return bit(words, 3), bit(words, 26)
    return words.astype(np.int64) & 7, (words.astype(np.int64) >> 3) & 7


def _all_operand_words(rng):
    """All 64 values of the low six bits, high bits random, plus random words."""
    low = np.arange(64, dtype=np.uint64)
    high = rng.integers(0, 1 << 26, 64, dtype=np.uint64) << np.uint64(6)
    return np.concatenate([low | high, rng.integers(0, 1 << 32, 500, dtype=np.uint64)])


def check_model(arch, bits, words, expected, what):
    """The clear model and the fast engine against an independent expectation."""
    expected = np.asarray(expected, np.int64)
    clear = np.array(evaluate_words(arch, bits, words))
    bad = np.flatnonzero(clear != expected)
    assert not bad.size, (f"{what}: clear model wrong for word {int(words[bad[0]]):#010x}: "
                          f"{clear[bad[0]]}, expected {expected[bad[0]]}")
    fast = outputs(arch, bits, words)
    bad = np.flatnonzero(fast != expected)
    assert not bad.size, (f"{what}: fast model wrong for word {int(words[bad[0]]):#010x}: "
                          f"{fast[bad[0]]}, expected {expected[bad[0]]}")


@pytest.mark.parametrize("name,arch,bits,expected,table", HAND_BUILT, ids=HAND_IDS)
def test_hand_built_circuit_computes_its_function(name, arch, bits, expected, table):
    rng = np.random.default_rng(7)
    words = np.concatenate([reachable_words(),
                            rng.integers(0, 1 << 32, 2000, dtype=np.uint64).astype(np.uint32)])
    check_model(arch, bits, words, expected(words), f"{name} (seed 7)")
    np.testing.assert_array_equal(equivalent_table(arch, bits), table, err_msg=name)


@pytest.mark.parametrize("layer", [2, 3, 4])
@pytest.mark.parametrize("code", range(8))
def test_every_fixed_function_code(layer, code):
    bits = function_code_chromosome(FIXED, layer, code)
    words = _all_operand_words(np.random.default_rng(code))
    words[:4] = [0, 1 << 3, 1 << 26, (1 << 3) | (1 << 26)]     # the four (A, B) cases
    a, b = _operands(FIXED, words)
    check_model(FIXED, bits, words, FIXED_SPEC[code](a, b), f"fixed layer {layer} code {code:03b}")
    table = equivalent_table(FIXED, bits)
    a_t, b_t = (CELL_BALL == 3).astype(int), (CELL_BEAM == 4).astype(int)
    np.testing.assert_array_equal(table, FIXED_SPEC[code](a_t, b_t), err_msg=f"code {code:03b}")


@pytest.mark.parametrize("layer", [2, 3, 4, 5])
@pytest.mark.parametrize("code", range(8))
def test_every_reducing_function_code(layer, code):
    bits = function_code_chromosome(REDUCING, layer, code)
    words = _all_operand_words(np.random.default_rng(code))
    a, b = _operands(REDUCING, words)
    expected = REDUCING_SPEC[code](a, b)
    check_model(REDUCING, bits, words, expected, f"reducing layer {layer} code {code:03b}")
    np.testing.assert_array_equal(motors(REDUCING, bits, words), expected >> 2)


def test_the_3_bit_sum_wraps_and_drops_its_carry():
    bits = function_code_chromosome(REDUCING, 2, 0b010)
    cases = {(7, 1): 0, (4, 4): 0, (7, 7): 6, (5, 6): 3, (3, 4): 7, (0, 0): 0}
    for (a, b), total in cases.items():
        assert evaluate(REDUCING, bits, a | b << 3) == total, (a, b)
        assert outputs(REDUCING, bits, [a | b << 3])[0] == total, (a, b)


def test_reducing_motor_is_bit_2_of_the_output():
    bits = function_code_chromosome(REDUCING, 3, 0b000)      # out = group (in0, in1, in2)
    for value in range(8):
        assert evaluate(REDUCING, bits, value) == value
        assert motor(REDUCING, bits, value) == value >> 2
    assert layer_values(REDUCING, bits, 0b101)[0][0] == 0b101


@pytest.mark.parametrize("arch", [pytest.param(FIXED, marks=pytest.mark.long), REDUCING],
                         ids=["fixed", "reducing"])
def test_fast_equals_clear_on_the_seeded_vectors_of_every_tier(arch):
    """The 200 seeded chromosomes x (570 reachable + 1,000 random words) that the cocotb tier
    checks against the fast engine."""
    varied = 0
    for seed in SEEDS:
        bits, words = random_vectors(arch, seed, N_RANDOM)
        clear = np.array(evaluate_words(arch, bits, words), np.uint8)
        fast = outputs(arch, bits, words)
        bad = np.flatnonzero(fast != clear)
        assert not bad.size, (f"{arch.name} seed {seed}: fast != clear at word "
                              f"{int(words[bad[0]]):#010x}: {fast[bad[0]]} vs {clear[bad[0]]}")
        table = equivalent_table(arch, bits)
        np.testing.assert_array_equal(table.ravel(), motors(arch, bits, words[:570]),
                                      err_msg=f"{arch.name} seed {seed}")
        varied += int(table.min() != table.max())
    # The stimulus must exercise the designs: most random circuits are not constant.
    assert varied > len(SEEDS) // 4, f"only {varied} of {len(SEEDS)} tables vary"


@pytest.mark.parametrize("arch", [FIXED, REDUCING], ids=["fixed", "reducing"])
def test_equivalent_table_layout_and_batch(arch):
    rng = np.random.default_rng(11)
    pop = np.stack([random_chromosome(arch, rng) for _ in range(8)])
    tables = equivalent_tables(arch, pop)
    assert tables.shape == (8, *TABLE_SHAPE) and tables.dtype == np.uint8
    for c in range(8):
        np.testing.assert_array_equal(tables[c], equivalent_table(arch, pop[c]))
        for ball, beam, speed in [(0, 0, 0), (18, 9, 2), (5, 7, 1), (BALL_BINS - 1, 0, 2)]:
            assert tables[c, ball, beam, speed] == motor(arch, pop[c], word_of(ball, beam, speed))
    if arch is REDUCING:
        full = equivalent_tables(arch, pop, full_output=True)
        np.testing.assert_array_equal(full >> 2, tables)
        assert full.max() > 1


def test_fast_engine_rejects_bad_input():
    with pytest.raises(ValueError, match="expected a 2-d array"):
        equivalent_tables(FIXED, np.zeros((3, 383), np.uint8))
    with pytest.raises(ValueError, match="expected only 0 and 1"):
        equivalent_tables(REDUCING, np.full((1, 383), 3))
    with pytest.raises(ValueError, match="32-bit unsigned"):
        outputs(FIXED, np.zeros(704, np.uint8), [1 << 32])
    with pytest.raises(ValueError, match="expected 383 bits"):
        equivalent_table(REDUCING, np.zeros(704, np.uint8))
    with pytest.raises(ValueError, match="32-bit unsigned"):
        evaluate(FIXED, np.zeros(704, np.uint8), -1)
