"""Reducing-layer virtual FPGA: 16-8-4-2-1 LEs on 3-bit groups, combinational, in two stages or
pipelined (:class:`evohw.params.vfpga.VfpgaVariant`)."""

from amaranth.hdl import Array, Cat, Module, Signal
from amaranth.lib.wiring import In, Out

from evohw.hdl.vfpga.controller import Controller
from evohw.params.vfpga import MOTOR_BIT, REDUCING, TWO_STAGE_CUT, VfpgaVariant

__all__ = ["ReducingLayerVFPGA", "reducing_network", "FAULT_SITES", "TWO_STAGE_CUT"]

#: LE output bits of the reducing layer, one fault-mask bit each ((16+8+4+2+1) LEs x 3 bits).
FAULT_SITES = sum(layer.les for layer in REDUCING.layers) * REDUCING.group_bits


def reducing_network(m, state, config, *, variant=VfpgaVariant.COMBINATIONAL, stuck0=None,
                     stuck1=None):
    """Add the reducing-layer LE network to module ``m``; returns the 3-bit output group (layer
    5's LE; the motor direction is its bit :data:`evohw.params.vfpga.MOTOR_BIT`).

    Shared by :class:`ReducingLayerVFPGA` (with and without fault masks) and the specialised
    controller, so that they cannot drift apart.

    Parameters
    ----------
    state : Value, 32 bits
        The sensor word.
    config : Value, 383 bits
        The chromosome: a port, or a ``Const`` for a specialised circuit.
    variant : evohw.params.vfpga.VfpgaVariant
        Which layers' groups are registered in the ``sync`` domain (its
        :attr:`~evohw.params.vfpga.VfpgaVariant.registered_layers`; see
        :class:`ReducingLayerVFPGA`).
    stuck0, stuck1 : Value, 93 bits, optional
        Fault masks (combinational network only): bit ``3 r + k`` for group bit ``k`` of LE
        ``r``, the LEs counted layer by layer from layer 1's LE 0 (``r`` = 0 ... 30). That
        group bit is ``(f & ~stuck0) | stuck1`` where ``f`` is the LE's own value
        (stuck-at-1 wins when both are set). Both or neither.
    """
    faulty = stuck0 is not None
    if faulty != (stuck1 is not None):
        raise ValueError("stuck0 and stuck1 must be given together")
    variant = VfpgaVariant.of(variant)
    if faulty and variant is not VfpgaVariant.COMBINATIONAL:
        raise ValueError("fault masks are supported on the combinational network only")
    g = REDUCING.group_bits
    inputs = state
    cfg = config
    prev = []
    site = 0                                    # LE index; its fault-mask bits are 3 site + k
    for n, layer in enumerate(REDUCING.layers, start=1):
        # A registered layer's output is a flip-flop group; an unregistered one a wire.
        registered = n in variant.registered_layers
        domain = m.d.sync if registered else m.d.comb
        w = layer.sel_bits
        groups = []
        for j in range(layer.les):
            o = layer.le_offset(j)
            y = Signal(g, name=f"l{n}_le{j}_raw" if faulty else f"l{n}_le{j}")
            if n == 1:
                # Group bit k = input chosen by multiplexer k.
                domain += y.eq(Cat(inputs.bit_select(cfg[o + k * w:o + (k + 1) * w], 1)
                                   for k in range(layer.muxes)))
            else:
                a = Signal(g, name=f"l{n}_le{j}_a")
                b = Signal(g, name=f"l{n}_le{j}_b")
                func = cfg[o + 2 * w:o + layer.le_bits]
                m.d.comb += [a.eq(Cat(prev).word_select(cfg[o:o + w], 3)),
                             b.eq(Cat(prev).word_select(cfg[o + w:o + 2 * w], 3))]
                domain += y.eq(Array([a, ~a, (a + b)[:3], a & b, a | b, ~(a & b),
                                      ~(a | b), a ^ b])[func])
            if faulty:
                # The group after its faults: bits forced to 0 by stuck0, to 1 by stuck1.
                f = Signal(g, name=f"l{n}_le{j}")
                bits = slice(g * site, g * (site + 1))
                m.d.comb += f.eq((y & ~stuck0[bits]) | stuck1[bits])
                y = f
            site += 1
            groups.append(y)
        prev = groups
    return prev[0]


class ReducingLayerVFPGA(Controller):
    """The reducing-layer virtual FPGA of thesis ch. 9 (docs/vfpga.md, Reducing layer).

    Layer 1: 16 LEs, each three 5-bit multiplexers choosing three of the 32 sensor inputs as
    one 3-bit group (the first multiplexer drives group bit 0). Layers 2-5 (8, 4, 2, 1 LEs):
    two multiplexers choose groups A and B of the layer before and a 3-bit code picks the
    function: 000 A, 001 NOT A, 010 A+B (3-bit sum, carry dropped), 011 AND, 100 OR, 101 NAND,
    110 NOR, 111 XOR. ``out`` is layer 5's group; the motor direction is its MSB
    (bit :data:`evohw.params.vfpga.MOTOR_BIT` = 2). Configuration bit order:
    :mod:`evohw.params.vfpga`. Bit-exact with :func:`evohw.sim.vfpga.model.evaluate` for
    ``"reducing"``.

    With ``faults`` (combinational only) it has two fault-mask ports (docs/artefacts.md, Fault
    injection). The LEs are counted layer by layer from layer 1's LE 0 (``r`` = 0 ... 30); mask
    bit ``3 r + k`` belongs to bit ``k`` of LE ``r``'s 3-bit group: a 1 in ``stuck0`` holds that
    bit at 0, a 1 in ``stuck1`` at 1 (``stuck1`` wins when both are set); the layers after it
    see the faulty group. With both masks 0 it is the plain vFPGA; bit-exact with
    :func:`evohw.sim.vfpga.model.evaluate` given the same masks.

    Parameters
    ----------
    variant : evohw.params.vfpga.VfpgaVariant or its word
        ``COMBINATIONAL`` (the default): unclocked, latency 0. ``PIPELINED``: every layer's
        output is registered in the ``sync`` domain ("clocked"): ``out`` answers the ``state``
        of :attr:`latency` = 5 clocks earlier, one new state accepted per clock, no enable. The
        configuration is not pipelined: it must be held for 5 clocks before the output is
        that of the new configuration. Registers reset to 0. ``TWO_STAGE``: layer
        :data:`TWO_STAGE_CUT`'s groups only registered: ``out`` answers the ``state`` of
        :attr:`latency` = 1 clock earlier, a new state every clock; the configuration must be
        held a clock. It halves the combinational path (the board's loop through the vFPGA).
    faults : bool
        Add the fault-mask ports.

    Members
    -------
    state : In(SensorWord)
        The 32-bit one-hot sensor word.
    config : In(383)
        The chromosome.
    stuck0, stuck1 : In(93)
        The fault masks (with ``faults`` only).
    out : Out(3)
        The (faulty) 3-bit output group of layer 5.
    motor : Out(1)
        Motor direction, ``out[2]``.

    Raises
    ------
    TypeError
        ``faults`` is not a bool.
    ValueError
        ``variant`` is not a variant, or ``faults`` with a clocked one.
    """

    def __init__(self, variant=VfpgaVariant.COMBINATIONAL, *, faults=False):
        if not isinstance(faults, bool):
            raise TypeError(f"faults must be a bool, not {faults!r}")
        variant = VfpgaVariant.of(variant)
        if faults and variant is not VfpgaVariant.COMBINATIONAL:
            raise ValueError("fault masks are supported on the combinational vFPGA only")
        self._variant = variant
        self._faults = faults
        masks = {"stuck0": In(FAULT_SITES), "stuck1": In(FAULT_SITES)} if faults else {}
        super().__init__(REDUCING, {**masks, "out": Out(REDUCING.group_bits)})

    @property
    def variant(self):
        """How it is clocked (:class:`evohw.params.vfpga.VfpgaVariant`)."""
        return self._variant

    @property
    def faults(self):
        """Whether it has the fault-mask ports."""
        return self._faults

    @property
    def latency(self):
        """Clocks from ``state`` to ``out``: one per registered layer (5 pipelined, 1 in two
        stages, 0 combinational)."""
        return self._variant.latency

    def elaborate(self, platform):
        m = Module()
        masks = dict(stuck0=self.stuck0, stuck1=self.stuck1) if self._faults else {}
        out = reducing_network(m, self.state.as_value(), self.config,
                               variant=self._variant, **masks)
        m.d.comb += [self.out.eq(out), self.motor.eq(out[MOTOR_BIT])]
        return m
