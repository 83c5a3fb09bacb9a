"""The two virtual-FPGA architectures as data: layers, LEs, selection and function widths
(docs/vfpga.md). The gateware, the models, the codec and the fast engine all read these.

Fixed layer (thesis ch. 8): 32 inputs, 4 layers x 16 two-input LEs, the 16 layer-4 outputs
XOR-ed into the motor bit; 704 configuration bits kept as four 176-bit layer parts.
Reducing layer (thesis ch. 9): 16-8-4-2-1 LEs on 3-bit groups; 383 bits; the motor direction is
bit :data:`MOTOR_BIT` (the MSB) of the 3-bit output.
"""

import enum
from dataclasses import dataclass

from evohw.params.sensors import SENSOR_BITS

__all__ = ["LayerSpec", "Architecture", "FIXED", "REDUCING", "ARCHITECTURES",
           "FIXED_L1_FUNCTIONS", "FIXED_FUNCTIONS", "REDUCING_FUNCTIONS", "MOTOR_BIT",
           "get_architecture", "VfpgaVariant", "VFPGA_VARIANTS", "TWO_STAGE_CUT"]

#: The reducing-layer design's motor direction is bit 2 (the MSB) of its 3-bit output.
MOTOR_BIT = 2

#: Fixed layer, layer 1: the function bit.
FIXED_L1_FUNCTIONS = ("A", "NOT B")
#: Fixed layer, layers 2-4: function code 0-7 (000 A ... 111 NOR).
FIXED_FUNCTIONS = ("A", "NOT A", "B", "NOT B", "AND", "OR", "NAND", "NOR")
#: Reducing layer, layers 2-5: function code 0-7 on 3-bit groups (SUM drops its carry).
REDUCING_FUNCTIONS = ("A", "NOT A", "SUM", "AND", "OR", "NAND", "NOR", "XOR")


@dataclass(frozen=True)
class LayerSpec:
    """One layer of a virtual FPGA: ``les`` LEs, each ``muxes`` selections of ``sel_bits`` bits
    choosing among ``sources`` signals (bits or groups) of the layer before, then ``func_bits``
    function bits naming one of ``functions`` (empty: the LE only routes)."""

    les: int
    muxes: int
    sel_bits: int
    func_bits: int
    functions: tuple
    offset: int

    @property
    def le_bits(self):
        return self.muxes * self.sel_bits + self.func_bits

    @property
    def bits(self):
        return self.les * self.le_bits

    @property
    def sources(self):
        return 1 << self.sel_bits

    def le_offset(self, index):
        """First chromosome bit of LE ``index`` of this layer."""
        return self.offset + index * self.le_bits


@dataclass(frozen=True)
class Architecture:
    """A virtual-FPGA architecture: its name, layers and the width of its signals (1 bit for
    the fixed layer, 3-bit groups for the reducing layer)."""

    name: str
    layers: tuple
    group_bits: int
    #: Chromosome parts kept separately (the fixed layer: one per layer; reducing: one).
    part_bits: int

    @property
    def length(self):
        return sum(layer.bits for layer in self.layers)

    @property
    def parts(self):
        return self.length // self.part_bits


def _layers(specs):
    out, offset = [], 0
    for les, muxes, sel_bits, func_bits, functions in specs:
        layer = LayerSpec(les, muxes, sel_bits, func_bits, functions, offset)
        out.append(layer)
        offset += layer.bits
    return tuple(out)


#: Fixed-layer vFPGA: 32 inputs, 4 x 16 LEs of 11 bits; 704 bits in four 176-bit parts.
FIXED = Architecture("fixed", _layers([
    (16, 2, 5, 1, FIXED_L1_FUNCTIONS),
    *[(16, 2, 4, 3, FIXED_FUNCTIONS)] * 3,
]), group_bits=1, part_bits=176)

#: Reducing-layer vFPGA: 16-8-4-2-1 LEs on 3-bit groups; 240 + 88 + 36 + 14 + 5 = 383 bits.
REDUCING = Architecture("reducing", _layers([
    (16, 3, 5, 0, ()),
    (8, 2, 4, 3, REDUCING_FUNCTIONS),
    (4, 2, 3, 3, REDUCING_FUNCTIONS),
    (2, 2, 2, 3, REDUCING_FUNCTIONS),
    (1, 2, 1, 3, REDUCING_FUNCTIONS),
]), group_bits=3, part_bits=383)

ARCHITECTURES = {arch.name: arch for arch in (FIXED, REDUCING)}

assert FIXED.length == 704 and FIXED.parts == 4
assert REDUCING.length == 383 and [la.bits for la in REDUCING.layers] == [240, 88, 36, 14, 5]
assert all(la.sources == SENSOR_BITS for arch in ARCHITECTURES.values()
           for la in arch.layers[:1])



def get_architecture(arch):
    """An :class:`Architecture`, given one or its name (``"fixed"``, ``"reducing"``)."""
    if isinstance(arch, Architecture):
        return arch
    if getattr(arch, "name", arch) == "ram-table":
        raise ValueError("the RAM-table controller (evohw.params.controllers) is not a virtual "
                         "FPGA: its chromosome is its table (no LEs, circuit or fault sites)")
    try:
        return ARCHITECTURES[arch]
    except (KeyError, TypeError):
        raise ValueError(f"unknown architecture {arch!r}; expected one of "
                         f"{', '.join(ARCHITECTURES)}") from None


#: The layer whose groups the two-stage reducing layer registers: layers 1-3 hold about half the
#: logic levels of the whole (layer 1's 32-to-1 multiplexers are shallower than the later
#: layers' choice and function), so each stage is about half the combinational network.
TWO_STAGE_CUT = 3


class VfpgaVariant(enum.StrEnum):
    """How the reducing-layer vFPGA is clocked: one value, read by the system specs, the
    gateware, the engines and every command's ``--vfpga``. A ``StrEnum``: its value is the word
    (``"two-stage"``), which is what it prints as and compares equal to.

    The three answer the same sensor word with the same motor bit; they differ in the clocks
    between (:attr:`latency`) and so in how often the ch.9 simulation can step
    (:attr:`step_period`). The fixed layer and the RAM table are combinational.
    """

    #: Unclocked: the answer in the same clock, a simulation step every clock.
    COMBINATIONAL = "combinational"
    #: Layer :data:`TWO_STAGE_CUT` registered: the loop through the vFPGA cut in two, a step
    #: every 2 clocks (the board's default: it meets the board clock with margin).
    TWO_STAGE = "two-stage"
    #: Every layer registered: 5 clocks' latency, a step every 10 clocks (the thesis' 5 MHz
    #: simulation on a 50 MHz clock).
    PIPELINED = "pipelined"

    @classmethod
    def of(cls, variant):
        """A variant, given one or its word; ValueError naming the words otherwise."""
        if isinstance(variant, cls):
            return variant
        try:
            return cls(variant)
        except ValueError:
            raise ValueError(f"unknown vFPGA variant {variant!r}; expected one of "
                             f"{', '.join(VFPGA_VARIANTS)}") from None

    @property
    def registered_layers(self):
        """The reducing layer's layers (1-5) whose groups are registered."""
        layers = range(1, len(REDUCING.layers) + 1)
        return {VfpgaVariant.COMBINATIONAL: (), VfpgaVariant.TWO_STAGE: (TWO_STAGE_CUT,),
                VfpgaVariant.PIPELINED: tuple(layers)}[self]

    @property
    def latency(self):
        """Clocks from a new sensor word to the motor bit: one per registered layer."""
        return len(self.registered_layers)

    @property
    def step_period(self):
        """System clocks per ch.9 simulation step: as soon as the vFPGA answers, but for the
        pipelined vFPGA's 10, the thesis' ratio of clocks."""
        return {VfpgaVariant.COMBINATIONAL: 1, VfpgaVariant.TWO_STAGE: 2,
                VfpgaVariant.PIPELINED: 10}[self]

    @property
    def steps_as_it_answers(self):
        """The simulation steps on the clock after the answer (:attr:`step_period` is
        :attr:`latency` + 1): what the incremental evaluation's walk needs (not the pipelined
        vFPGA, whose period keeps the thesis' ratio)."""
        return self.step_period == self.latency + 1


#: The words of the variants, as every command's ``--vfpga`` offers them.
VFPGA_VARIANTS = tuple(v.value for v in VfpgaVariant)
