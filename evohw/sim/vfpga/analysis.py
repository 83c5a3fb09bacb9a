"""Analysis of evolved virtual-FPGA circuits: the active cone and readable dumps.

The *active cone* is structural: an LE is active when a path of used multiplexers leads from it
to the output, where an LE uses A only for the functions A / NOT A, B only for B / NOT B
(fixed layer), and both otherwise. For the reducing layer the cone is tracked bit by bit on
the 3-bit groups (bitwise functions keep bit k in bit k; bit k of the 3-bit sum depends on bits
0..k of both operands), starting from the motor bit (out[2]) or from all three output bits.
Inputs outside the cone cannot influence the output; inputs inside it may still not (for
example two identical LEs cancel in the fixed layer's XOR): the cone is an over-approximation.
"""

from dataclasses import dataclass

import numpy as np

from evohw.params.sensors import BALL_BINS, BEAM_BINS, SPEED_BINS, input_name
from evohw.params.vfpga import FIXED, MOTOR_BIT, get_architecture
from evohw.sim.vfpga.codec import as_chromosome, decode

__all__ = ["Cone", "active_cone", "describe", "format_table", "used_sources"]


@dataclass(frozen=True)
class Cone:
    """``les``: per layer (layer 1 first), the sorted indices of the active LEs; ``inputs``: the
    sorted indices (0-31) of the sensor inputs that can influence the output."""

    les: tuple
    inputs: tuple

    @property
    def active(self):
        """Number of active LEs."""
        return sum(len(layer) for layer in self.les)


def used_sources(arch, le):
    """Which of the LE's multiplexers its function reads: a tuple of mux indices."""
    arch = get_architecture(arch)
    if le.function is None:
        return tuple(range(len(le.selects)))
    if arch is FIXED and le.layer == 1:
        return (0,) if le.function == 0 else (1,)
    if le.function in (0, 1):
        return (0,)
    if arch is FIXED and le.function in (2, 3):
        return (1,)
    return (0, 1)


def _operand_mask(arch, le, mask):
    """The bits of each operand that output bits ``mask`` of the LE depend on."""
    if arch is FIXED or le.function != 2:
        return mask
    return (1 << mask.bit_length()) - 1           # 3-bit sum: bit k needs bits 0..k


def active_cone(arch, bits, output="motor"):
    """The structural cone of influence of the output (see the module docstring).

    Parameters
    ----------
    output : "motor" or "out"
        Reducing layer: the motor bit only, or all three output bits.
    """
    arch = get_architecture(arch)
    if output not in ("motor", "out"):
        raise ValueError(f"output must be 'motor' or 'out', not {output!r}")
    layers = decode(arch, bits)
    if arch is FIXED:
        need = [1] * len(layers[-1])              # all 16 feed the XOR
    else:
        need = [1 << MOTOR_BIT if output == "motor" else 0b111]
    active = []
    for n in range(len(layers), 0, -1):
        les, prev_need = layers[n - 1], {}
        for le, mask in zip(les, need):
            if not mask:
                continue
            if le.function is None:               # reducing layer 1: group bit k <- mux k
                for k, s in enumerate(le.selects):
                    if mask >> k & 1:
                        prev_need[s] = 1
                continue
            op = _operand_mask(arch, le, mask)
            for mux in used_sources(arch, le):
                s = le.selects[mux]
                prev_need[s] = prev_need.get(s, 0) | op
        active.append(tuple(i for i, mask in enumerate(need) if mask))
        width = arch.layers[0].sources if n == 1 else len(layers[n - 2])
        need = [prev_need.get(i, 0) for i in range(width)]
    inputs = tuple(i for i, mask in enumerate(need) if mask)
    return Cone(tuple(reversed(active)), inputs)


def _source_name(layer, index):
    return input_name(index) if layer == 1 else f"L{layer - 1}.{index}"


def describe(arch, bits):
    """A readable dump of a circuit: one line per LE (``*`` marks the active cone), with its
    sources (``-``: not read by its function) and function."""
    arch = get_architecture(arch)
    bits = as_chromosome(bits, arch)
    cone = active_cone(arch, bits)
    n_les = sum(la.les for la in arch.layers)
    lines = [f"{arch.name}-layer vFPGA, {arch.length} bits; active cone of the motor bit: "
             f"{cone.active} of {n_les} LEs, {len(cone.inputs)} of 32 inputs",
             "inputs: " + (", ".join(input_name(i) for i in cone.inputs) or "none")]
    for layer, les in zip(arch.layers, decode(arch, bits)):
        n = les[0].layer
        mux_names = ["bit0", "bit1", "bit2"] if layer.func_bits == 0 else ["A", "B"]
        lines += ["", f"layer {n}: {layer.les} LEs, {layer.le_bits} bits each, chromosome bits "
                      f"{layer.offset}-{layer.offset + layer.bits - 1}",
                  "    LE  " + "".join(f"{m:<10}" for m in mux_names) + "function"]
        for le in les:
            used = used_sources(arch, le)
            srcs = "".join(f"{_source_name(n, s) if k in used else '-':<10}"
                           for k, s in enumerate(le.selects))
            func = "" if le.function is None else layer.functions[le.function]
            mark = "*" if le.index in cone.les[n - 1] else " "
            lines.append(f"  {mark} {le.index:>2}  {srcs}{func}")
    if arch is not FIXED:
        lines += ["", f"output: L5.0 (3 bits); motor direction = bit {MOTOR_BIT}"]
    else:
        lines += ["", "output: motor = XOR of L4.0 ... L4.15"]
    return "\n".join(lines)


def format_table(table):
    """The 19 x 10 x 3 equivalent table as text: a row per ball bin, a column per beam bin,
    each cell the motor bits for speed 0, 1, 2 (moving left, slow, moving right)."""
    table = np.asarray(table)
    if table.shape != (BALL_BINS, BEAM_BINS, SPEED_BINS):
        raise ValueError(f"table: expected shape {(BALL_BINS, BEAM_BINS, SPEED_BINS)}, "
                         f"got {table.shape}")
    lines = ["motor direction per state; cell = speed 0 1 2 (left, slow, right)",
             "ball\\beam " + " ".join(f"{b:>3}" for b in range(BEAM_BINS))]
    for ball in range(BALL_BINS):
        cells = " ".join("".join(str(int(v)) for v in table[ball, beam])
                         for beam in range(BEAM_BINS))
        lines.append(f"{ball:>9} {cells}")
    ones = int(table.sum())
    lines.append(f"motor = 1 in {ones} of {table.size} states")
    return "\n".join(lines)
