# amaranth: UnusedElaboratable=no
"""The RAM-table controller: its model (the unreachable-word rule, the table layout) and its
Amaranth RTL against the model (amaranth.sim) on every reachable word and seeded unreachable
ones; its spec, chromosome file and fast-engine plane."""

import numpy as np
import pytest
from amaranth.sim import Simulator

from evohw.hdl.designs import system_design
from evohw.hdl.systems.hardware_simulation import HardwareSimulationSystem
from evohw.hdl.vfpga.ram_table import RamTable
from evohw.params.controllers import RAM_TABLE, field_bin, get_controller
from evohw.params.sensors import (
    BALL_BINS,
    BEAM_BINS,
    SPEED_BINS,
    TABLE_SHAPE,
    flat_index,
    reachable_words,
    word_of,
)
from evohw.params.systems import get_system, system_spec
from evohw.params.vfpga import VfpgaVariant, get_architecture
from evohw.sim.engine import planes
from evohw.sim.vfpga.codec import bits_to_int, format_chromosome, parse_chromosome
from evohw.sim.vfpga.ram_table import (
    cell_of_word,
    cells_of_words,
    controller_table,
    motor,
    motors,
    random_vectors,
    table_of,
)

#: The edit loop's tier (make check): no Verilator build.
pytestmark = pytest.mark.check

SEEDS = range(3000, 3010)      # 10 tables x (570 reachable + 300 unreachable words)
N_UNREACHABLE = 300
RAM_CH9 = get_system("ram-ch9")


# --- the model -----------------------------------------------------------------------------------

def test_the_ram_ch9_system_is_one_570_bit_unit_with_10_bit_positions():
    assert RAM_TABLE.length == 570 and RAM_TABLE.parts == 1
    assert (RAM_CH9.controller, RAM_CH9.units, RAM_CH9.unit_length, RAM_CH9.pos_width) == \
        ("ram-table", 1, 570, 10)
    assert 570 < 1 << RAM_CH9.pos_width                # positions 570..1023 invert nothing
    ch9 = get_system("ch9")
    assert RAM_CH9.beam == ch9.beam and not RAM_CH9.rate_from_chromosome
    assert RAM_CH9.hardware_simulation and RAM_CH9.controller_latency == 0
    assert RAM_CH9.step_period == 1
    assert system_spec("ch9", controller="ram-table") == RAM_CH9
    assert system_spec("ch9", controller="fixed") == get_system("fixed-ch9")
    assert system_spec("ch9", controller="reducing") == ch9
    assert system_spec("ch9", controller="reducing", vfpga="combinational") == \
        ch9.with_(vfpga=VfpgaVariant.COMBINATIONAL)
    with pytest.raises(ValueError, match="controller: applies to system ch9, not to ch8"):
        system_spec("ch8", controller="ram-table")
    with pytest.raises(ValueError, match="controller: expected one of .*, got 'rom'"):
        system_spec("ch9", controller="rom")
    with pytest.raises(ValueError, match="vfpga pipelined: only the reducing-layer vFPGA has a "
                                         "clocked variant"):
        RAM_CH9.with_(vfpga=VfpgaVariant.PIPELINED)
    with pytest.raises(ValueError, match="vfpga two-stage: only the reducing-layer vFPGA has a "):
        RAM_CH9.with_(vfpga="two-stage")
    with pytest.raises(ValueError, match="unknown vFPGA variant 'clocked'"):
        ch9.with_(vfpga="clocked")
    assert ch9.vfpga is VfpgaVariant.PIPELINED                # ch9 is the pipelined one
    assert ch9.with_(vfpga="two-stage").step_period == 2
    with pytest.raises(ValueError, match="unknown architecture 'lut'"):
        get_controller("lut")
    with pytest.raises(ValueError, match="RAM-table controller .* is not a virtual FPGA"):
        get_architecture(RAM_TABLE)                    # evohw vfpga show/export/faults say so


def test_a_reachable_word_reads_its_own_cell_bit_i_is_flat_cell_i():
    words = reachable_words()
    assert [cell_of_word(w) for w in words.tolist()] == list(range(570))
    assert np.array_equal(cells_of_words(words), np.arange(570))
    for ball, beam, speed in [(0, 0, 0), (18, 9, 2), (7, 3, 1), (10, 0, 2)]:
        bits = np.zeros(570, np.uint8)
        bits[flat_index(ball, beam, speed)] = 1
        table = table_of(bits)
        assert table.shape == TABLE_SHAPE and table.sum() == 1 and table[ball, beam, speed]
        assert motor(bits, word_of(ball, beam, speed)) == 1
        assert motors(bits, words).sum() == 1
    assert np.array_equal(controller_table("ram-table", bits), table_of(bits))


def test_unreachable_words_follow_the_lowest_set_bit_rule():
    # by hand: ball bits 3 and 7 -> ball bin 3; beam field empty -> beam bin 0; speed bits
    # 1 and 2 -> speed bin 1
    word = (1 << 3) | (1 << 7) | (0b110 << 19)
    assert (field_bin(word, "ball"), field_bin(word, "beam"), field_bin(word, "speed")) == \
        (3, 0, 1)
    assert cell_of_word(word) == flat_index(3, 0, 1)
    assert cell_of_word(0) == 0 and cell_of_word(0xFFFF_FFFF) == 0
    assert cell_of_word(1 << 31) == flat_index(0, 9, 0)
    # the vectorised rule = the scalar one, on seeded unreachable words
    _, words = random_vectors(1, 2000)
    unreachable = words[570:]
    assert len(unreachable) == 2000
    assert np.array_equal(cells_of_words(unreachable),
                          [cell_of_word(w) for w in unreachable.tolist()])
    assert cells_of_words(unreachable).max() < 570
    with pytest.raises(ValueError, match="32-bit"):
        cell_of_word(1 << 32)


def test_a_ram_table_chromosome_file_round_trips():
    bits, _ = random_vectors(7, 0)
    text = format_chromosome("ram-table", bits, comments=["ram"])
    assert "arch ram-table" in text and len(text.splitlines()[-1].split()[2]) == 143
    arch, back = parse_chromosome(text)
    assert arch is RAM_TABLE and np.array_equal(back, bits)


def test_the_fast_engine_plane_of_a_ram_table_is_its_bits():
    sel, func, work = planes.decoded_buffers()
    out = np.zeros(planes.LANES, np.uint64)
    for seed in SEEDS:
        bits, _ = random_vectors(seed, 0)
        planes.motor_plane(planes.ARCH_CODES["ram-table"], bits, planes.input_planes(), sel,
                           func, work, out)
        assert [planes.plane_bit(out, c) for c in range(570)] == bits.tolist(), f"seed {seed}"


# --- the RTL against the model (amaranth.sim) -------------------------------------------------

def _rtl_motors(cases):
    dut = RamTable()
    results = []

    async def bench(ctx):
        for bits, words in cases:
            ctx.set(dut.config, bits_to_int(bits))
            got = []
            for w in words.tolist():
                ctx.set(dut.state.as_value(), w)
                got.append(ctx.get(dut.motor))
            results.append(np.array(got, np.uint8))

    sim = Simulator(dut)
    sim.add_testbench(bench)
    sim.run()
    return results


def test_rtl_equals_model_on_every_reachable_and_seeded_unreachable_words():
    cases = [random_vectors(seed, N_UNREACHABLE) for seed in SEEDS]
    for seed, (bits, words), got in zip(SEEDS, cases, _rtl_motors(cases)):
        expected = motors(bits, words)
        bad = np.flatnonzero(got != expected)
        assert not bad.size, (f"seed {seed}: {bad.size} of {len(words)} words differ; first "
                              f"word {int(words[bad[0]]):#010x}: RTL {got[bad[0]]}, model "
                              f"{expected[bad[0]]}")
        assert np.array_equal(got[:570], bits), f"seed {seed}: the reachable words"


def test_rtl_reads_each_cell_alone():
    """A one-hot table per probed cell: only its own word (and the unreachable words the rule
    sends to it) answer 1."""
    words = reachable_words()
    probes = [0, 1, 2, 3, 29, 30, 299, 568, 569]
    cases = []
    for c in probes:
        bits = np.zeros(570, np.uint8)
        bits[c] = 1
        cases.append((bits, words))
    for c, got in zip(probes, _rtl_motors(cases)):
        assert np.flatnonzero(got).tolist() == [c]


def test_the_ch9_system_takes_the_controller_from_the_spec():
    for name, design in [("ch9", "system_ch9"), ("fixed-ch9", "system_fixed_ch9"),
                         ("ram-ch9", "system_ram_ch9")]:
        spec = get_system(name)
        assert system_design(spec).name == design
        assert HardwareSimulationSystem(spec).controller_latency == spec.controller_latency
    with pytest.raises(ValueError, match="spec must be a ch.9 SystemSpec"):
        HardwareSimulationSystem(get_system("ch8-1ms"))


def test_the_table_has_one_cell_per_bin_combination():
    assert BALL_BINS * BEAM_BINS * SPEED_BINS == 570
