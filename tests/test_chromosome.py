"""The chromosome codec: documented bit positions, round trips, per-layer parts, files, errors."""

import numpy as np
import pytest

from evohw.params.sensors import input_name
from evohw.params.vfpga import FIXED, REDUCING, get_architecture
from evohw.sim.vfpga.codec import (
    LogicElement,
    as_chromosome,
    bits_to_int,
    decode,
    encode,
    format_chromosome,
    int_to_bits,
    join_layers,
    parse_chromosome,
    random_chromosome,
    read_chromosome,
    split_layers,
    write_chromosome,
)

#: The edit loop's tier (make check): no Verilator build.
pytestmark = pytest.mark.check

ARCHS = [pytest.param(FIXED, id="fixed"), pytest.param(REDUCING, id="reducing")]


def test_lengths_and_layer_sizes_are_those_of_the_spec():
    assert FIXED.length == 704 and [la.bits for la in FIXED.layers] == [176] * 4
    assert [la.le_bits for la in FIXED.layers] == [11] * 4
    assert REDUCING.length == 383
    assert [la.bits for la in REDUCING.layers] == [240, 88, 36, 14, 5]
    assert [la.le_bits for la in REDUCING.layers] == [15, 11, 9, 7, 5]
    assert [la.offset for la in REDUCING.layers] == [0, 240, 328, 364, 378]


@pytest.mark.parametrize("arch,bit,layer,le,field,value", [
    # fixed, layer 1 LE 0: sel A bits 0-4, sel B bits 5-9, function bit 10
    (FIXED, 0, 1, 0, "sel0", 1), (FIXED, 4, 1, 0, "sel0", 16), (FIXED, 5, 1, 0, "sel1", 1),
    (FIXED, 10, 1, 0, "func", 1), (FIXED, 11, 1, 1, "sel0", 1),
    # fixed, layer 3 (bits 352-527) LE 3 (offset 33): sel A 4 bits, sel B 4 bits, 3 func bits
    (FIXED, 352 + 33 + 3, 3, 3, "sel0", 8), (FIXED, 352 + 33 + 4, 3, 3, "sel1", 1),
    (FIXED, 352 + 33 + 8, 3, 3, "func", 1), (FIXED, 352 + 33 + 10, 3, 3, "func", 4),
    (FIXED, 703, 4, 15, "func", 4),
    # reducing, layer 1 LE 2 (bits 30-44): three 5-bit selections
    (REDUCING, 30, 1, 2, "sel0", 1), (REDUCING, 35 + 4, 1, 2, "sel1", 16),
    (REDUCING, 44, 1, 2, "sel2", 16),
    # reducing, layer 2 LE 0 (bits 240-250), layer 4 LE 1 (371-377), layer 5 (378-382)
    (REDUCING, 243, 2, 0, "sel0", 8), (REDUCING, 248, 2, 0, "func", 1),
    (REDUCING, 371 + 2, 4, 1, "sel1", 1), (REDUCING, 371 + 6, 4, 1, "func", 4),
    (REDUCING, 378, 5, 0, "sel0", 1), (REDUCING, 379, 5, 0, "sel1", 1),
    (REDUCING, 382, 5, 0, "func", 4),
])
def test_one_set_bit_decodes_to_the_documented_field(arch, bit, layer, le, field, value):
    bits = np.zeros(arch.length, np.uint8)
    bits[bit] = 1
    for les in decode(arch, bits):
        for e in les:
            fields = {f"sel{k}": s for k, s in enumerate(e.selects)}
            fields["func"] = e.function
            expected = {k: 0 for k in fields} if arch.layers[e.layer - 1].func_bits else \
                {k: 0 for k in fields if k != "func"} | {"func": None}
            if (e.layer, e.index) == (layer, le):
                expected[field] = value
            assert fields == expected, f"bit {bit}: layer {e.layer} LE {e.index}"


@pytest.mark.parametrize("arch", ARCHS)
@pytest.mark.parametrize("seed", range(20))
def test_decode_encode_round_trip(arch, seed):
    bits = random_chromosome(arch, np.random.default_rng(seed))
    layers = decode(arch, bits)
    assert [len(les) for les in layers] == [la.les for la in arch.layers]
    np.testing.assert_array_equal(encode(arch, layers), bits, err_msg=f"seed {seed}")
    assert as_chromosome("".join(map(str, bits)), arch).tolist() == bits.tolist()
    assert int_to_bits(bits_to_int(bits), arch.length).tolist() == bits.tolist()


def test_bits_to_int_maps_bit_i_to_two_to_the_i():
    bits = np.zeros(704, np.uint8)
    bits[[0, 5, 700]] = 1
    assert bits_to_int(bits) == 1 + 32 + 2 ** 700
    assert bits_to_int([1, 0, 1]) == 5
    assert int_to_bits(6, 4).tolist() == [0, 1, 1, 0]
    with pytest.raises(ValueError, match="does not fit in 4 bits"):
        int_to_bits(16, 4)


@pytest.mark.parametrize("seed", range(5))
def test_fixed_layer_parts_are_the_four_176_bit_layers(seed):
    bits = random_chromosome(FIXED, np.random.default_rng(seed))
    parts = split_layers(bits)
    assert [p.shape for p in parts] == [(176,)] * 4
    for k, part in enumerate(parts):
        np.testing.assert_array_equal(part, bits[176 * k:176 * (k + 1)], err_msg=f"seed {seed}")
    np.testing.assert_array_equal(join_layers(parts), bits)
    assert len(split_layers(random_chromosome(REDUCING, np.random.default_rng(seed)),
                            "reducing")) == 1


@pytest.mark.parametrize("arch", ARCHS)
@pytest.mark.parametrize("seed", range(5))
def test_file_round_trip(arch, seed, tmp_path):
    bits = random_chromosome(arch, np.random.default_rng(seed))
    path = write_chromosome(tmp_path / "c.chr", arch, bits, comments=["a comment"])
    text = path.read_text()
    assert text.startswith("evohw-chromosome 1\narch " + arch.name + "\n# a comment\n")
    assert len([ln for ln in text.splitlines() if ln.startswith("part ")]) == arch.parts
    got_arch, got = read_chromosome(path)
    assert got_arch is arch
    np.testing.assert_array_equal(got, bits, err_msg=f"seed {seed}")


def test_file_hex_is_the_config_value_of_each_part():
    bits = np.zeros(704, np.uint8)
    bits[[0, 176 + 4, 703]] = 1
    lines = format_chromosome(FIXED, bits).splitlines()
    assert lines[2:] == [f"part 1 {1:044x}", f"part 2 {16:044x}", f"part 3 {0:044x}",
                         f"part 4 {1 << 175:044x}"]


@pytest.mark.parametrize("bad,needle", [
    (np.zeros(703, np.uint8), "expected 704 bits, got shape (703,)"),
    (np.zeros((2, 352), np.uint8), "expected 704 bits, got shape (2, 352)"),
    ("01" * 351 + "0", "expected 704 bits"),
    (np.full(704, 2), "expected only 0 and 1"),
    (np.full(704, 0.5), "expected only 0 and 1"),
    (np.full(704, -1), "expected only 0 and 1"),
    ("01x" + "0" * 701, "expected only '0' and '1', found 'x'"),
    ("0 1" + "0" * 701, "expected only '0' and '1', found ' '"),
])
def test_bad_chromosomes_raise_value_errors_saying_what_was_expected(bad, needle):
    with pytest.raises(ValueError, match="fixed chromosome") as info:
        as_chromosome(bad, FIXED)
    assert needle in str(info.value)


def test_other_codec_errors():
    with pytest.raises(ValueError, match="unknown architecture 'cyclone'"):
        get_architecture("cyclone")
    with pytest.raises(ValueError, match="expected 4 parts of 176 bits, got 3"):
        join_layers([np.zeros(176, np.uint8)] * 3)
    with pytest.raises(ValueError, match="part 2: expected 176 bits"):
        join_layers([np.zeros(176, np.uint8), np.zeros(178, np.uint8)] + [np.zeros(176)] * 2)
    layers = decode(REDUCING, np.zeros(383, np.uint8))
    layers[4][0] = LogicElement(5, 0, (2, 0), 0)
    with pytest.raises(ValueError, match="layer 5 LE 0: selection must be an integer in 0..1"):
        encode(REDUCING, layers)
    layers[4][0] = LogicElement(5, 0, (0, 0), 8)
    with pytest.raises(ValueError, match="function must be an integer in 0..7, got 8"):
        encode(REDUCING, layers)
    with pytest.raises(ValueError, match="input index must be in 0..31"):
        input_name(32)
    assert [input_name(i) for i in (0, 18, 19, 21, 22, 31)] == [
        "ball[0]", "ball[18]", "speed[0]", "speed[2]", "beam[0]", "beam[9]"]


@pytest.mark.parametrize("text,needle", [
    ("", "expected a first line 'evohw-chromosome 1'"),
    ("evohw-chromosome 1\n", "expected a line 'arch NAME'"),
    ("evohw-chromosome 1\narch lut\n", "unknown architecture 'lut'"),
    ("evohw-chromosome 1\narch reducing\n", "missing 1"),
    ("evohw-chromosome 1\narch reducing\npart 1 12\n", "expected 96 hex digits for part 1"),
    ("evohw-chromosome 1\narch reducing\npart 1 " + "g" * 96, "part 1 is not hex digits"),
    ("evohw-chromosome 1\narch reducing\npart 1 " + "8" + "0" * 95, "bits above bit 382"),
    ("evohw-chromosome 1\narch reducing\npart 2 " + "0" * 96, "part number must be a new one"),
    ("evohw-chromosome 1\narch fixed\npart 1 " + "0" * 44 + "\npart 1 " + "0" * 44,
     "part number must be a new one in 1..4, got 1"),
    ("evohw-chromosome 1\narch fixed\nbits 0101", "line 3: expected 'part K HEX'"),
])
def test_bad_chromosome_files_raise_value_errors_naming_the_problem(text, needle):
    with pytest.raises(ValueError, match="my.chr") as info:
        parse_chromosome(text, source="my.chr")
    assert needle in str(info.value)
