"""Analysis tools and the `evohw vfpga` CLI: the active cone, the LE dump, the equivalent table."""

import json

import numpy as np
import pytest

from evohw.host.cli import main
from evohw.params.vfpga import FIXED, REDUCING
from evohw.sim.vfpga.analysis import active_cone, describe, format_table
from evohw.sim.vfpga.codec import random_chromosome, read_chromosome, write_chromosome
from evohw.sim.vfpga.fast import equivalent_table, motors, outputs
from tests.support import HAND_BUILT, function_code_chromosome

#: The edit loop's tier (make check): no Verilator build.
pytestmark = pytest.mark.check

HAND = {name: (arch, bits) for name, arch, bits, _, _ in HAND_BUILT}
ARCHS = [pytest.param(FIXED, id="fixed"), pytest.param(REDUCING, id="reducing")]


@pytest.mark.parametrize("name,output,inputs", [
    ("fixed: motor = NOT beam bin 9", "motor", (31,)),
    ("fixed: motor right iff ball in right half", "motor", tuple(range(10, 19))),
    ("fixed: parity of inputs 0-15 (16-way XOR)", "motor", tuple(range(16))),
    ("fixed: parity of NOT inputs 16-31 (layer-1 NOT B)", "motor", tuple(range(16, 32))),
    ("reducing: motor = NOT beam bin 9", "motor", (31,)),
    ("reducing: motor = NOT beam bin 9", "out", (0, 19, 31)),
    ("reducing: motor right iff ball in right half", "motor", tuple(range(10, 19))),
    ("reducing: motor right iff ball in right half", "out", (*range(10, 19), 19, 31)),
])
def test_cone_of_hand_built_circuits_is_exactly_their_inputs(name, output, inputs):
    arch, bits = HAND[name]
    assert active_cone(arch, bits, output).inputs == tuple(sorted(inputs))


def test_cone_tracks_the_bits_of_3_bit_groups():
    # Bit 2 of a sum depends on bits 0-2 of both operands; bit 2 of an AND on bit 2 only.
    sum_cone = active_cone(REDUCING, function_code_chromosome(REDUCING, 2, 0b010))
    and_cone = active_cone(REDUCING, function_code_chromosome(REDUCING, 2, 0b011))
    not_cone = active_cone(REDUCING, function_code_chromosome(REDUCING, 2, 0b001))
    assert sum_cone.inputs == (0, 1, 2, 3, 4, 5)
    assert and_cone.inputs == (2, 5)
    assert not_cone.inputs == (2,)
    assert sum_cone.les == ((0, 1), (0,), (0,), (0,), (0,)) and sum_cone.active == 6
    assert not_cone.les[0] == (0,)


def test_fixed_cone_of_the_function_codes_reads_only_the_used_operands():
    # L3.0 = f(L2.0, L2.1), which carry inputs 3 and 26; L2.15 (input 3) always feeds the
    # constant-0 LEs L4.1-15 (L3.14 AND L3.15).
    for code in range(8):
        uses = {0: "A", 1: "A", 2: "B", 3: "B"}.get(code, "AB")
        cone = active_cone(FIXED, function_code_chromosome(FIXED, 3, code))
        layer2 = {15} | ({0} if "A" in uses else set()) | ({1} if "B" in uses else set())
        assert cone.les[1] == tuple(sorted(layer2)), code
        assert cone.inputs == ((3, 26) if "B" in uses else (3,)), code


@pytest.mark.parametrize("arch", ARCHS)
@pytest.mark.parametrize("seed", range(20))
def test_inputs_outside_the_cone_never_change_the_output(arch, seed):
    rng = np.random.default_rng(seed)
    bits = random_chromosome(arch, rng)
    words = rng.integers(0, 1 << 32, 300, dtype=np.uint64).astype(np.uint32)
    for output, fn in (("motor", motors), ("out", outputs)):
        cone = active_cone(arch, bits, output)
        base = fn(arch, bits, words)
        for i in sorted(set(range(32)) - set(cone.inputs)):
            flipped = fn(arch, bits, words ^ np.uint32(1 << i))
            np.testing.assert_array_equal(flipped, base,
                                          err_msg=f"{arch.name} seed {seed}: input {i} "
                                                  f"outside the {output} cone matters")


def test_describe_marks_the_active_les():
    arch, bits = HAND["fixed: motor = NOT beam bin 9"]
    text = describe(arch, bits)
    lines = text.splitlines()
    assert lines[0].startswith("fixed-layer vFPGA, 704 bits; active cone of the motor bit: ")
    assert lines[1] == "inputs: beam[9]"
    le0 = next(ln for ln in lines if ln.split()[:2] == ["*", "0"])
    assert le0.split()[2:] == ["-", "beam[9]", "NOT", "B"]
    marked = [ln for ln in lines if ln.startswith("  * ")]
    assert len(marked) == active_cone(arch, bits).active
    red = describe(*HAND["reducing: motor = NOT beam bin 9"])
    assert "motor direction = bit 2" in red and "inputs: beam[9]" in red


def test_format_table_has_a_row_per_ball_bin():
    arch, bits = HAND["fixed: motor right iff ball in right half"]
    lines = format_table(equivalent_table(arch, bits)).splitlines()
    assert len(lines) == 2 + 19 + 1
    assert lines[2].split() == ["0"] + ["000"] * 10
    assert lines[2 + 18].split() == ["18"] + ["111"] * 10
    assert lines[-1] == "motor = 1 in 270 of 570 states"
    with pytest.raises(ValueError, match="expected shape"):
        format_table(np.zeros((10, 19, 3)))


@pytest.mark.parametrize("arch", ARCHS)
def test_cli_random_show_and_table(arch, tmp_path, capsys):
    path = tmp_path / "c.chr"
    assert main(["vfpga", "random", arch.name, "-o", str(path), "--seed", "4"]) == 0
    got_arch, bits = read_chromosome(path)
    assert got_arch is arch
    np.testing.assert_array_equal(bits, random_chromosome(arch, np.random.default_rng(4)))
    capsys.readouterr()
    assert main(["vfpga", "show", str(path)]) == 0
    assert capsys.readouterr().out.strip() == describe(arch, bits)
    assert main(["vfpga", "table", str(path)]) == 0
    assert capsys.readouterr().out.strip() == format_table(equivalent_table(arch, bits))
    assert main(["vfpga", "table", "--json", str(path)]) == 0
    table = np.array(json.loads(capsys.readouterr().out))
    np.testing.assert_array_equal(table, equivalent_table(arch, bits))


def test_cli_reports_bad_files(tmp_path, capsys):
    bad = tmp_path / "bad.chr"
    bad.write_text("evohw-chromosome 1\narch fixed\npart 1 00\n")
    assert main(["vfpga", "show", str(bad)]) == 1
    assert "expected 44 hex digits for part 1" in capsys.readouterr().err
    assert main(["vfpga", "table", str(tmp_path / "missing.chr")]) == 1
    assert "No such file" in capsys.readouterr().err
    arch, bits = HAND["reducing: motor = NOT beam bin 9"]
    good = write_chromosome(tmp_path / "good.chr", arch, bits)
    assert main(["vfpga", "table", str(good)]) == 0
    assert "motor = 1 in 513 of 570 states" in capsys.readouterr().out
