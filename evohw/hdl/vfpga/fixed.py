"""Fixed-layer virtual FPGA: 32 inputs, 4 x 16 two-input LEs, XOR-reduced to the motor bit."""

from amaranth.hdl import Array, Cat, Module, Mux, Signal
from amaranth.lib.wiring import In

from evohw.hdl.vfpga.controller import Controller
from evohw.params.vfpga import FIXED

__all__ = ["FixedLayerVFPGA", "fixed_network", "FAULT_SITES"]

#: LE outputs of the fixed layer, one fault-mask bit each (4 x 16).
FAULT_SITES = sum(layer.les for layer in FIXED.layers) * FIXED.group_bits


def fixed_network(m, state, config, *, stuck0=None, stuck1=None):
    """Add the fixed-layer LE network to module ``m``; returns the motor bit (a Value).

    Shared by :class:`FixedLayerVFPGA` (with and without fault masks) and the specialised
    controller, so that they cannot drift apart.

    Parameters
    ----------
    state : Value, 32 bits
        The sensor word (input ``i`` is bit ``i``).
    config : Value, 704 bits
        The chromosome: a port, or a ``Const`` for a specialised circuit.
    stuck0, stuck1 : Value, 64 bits, optional
        Fault masks, bit ``16 (layer - 1) + j`` for LE ``j`` of a layer: that LE's output is
        ``(f & ~stuck0) | stuck1`` where ``f`` is its function's value (stuck-at-1 wins when
        both are set). Both or neither.
    """
    faulty = stuck0 is not None
    if faulty != (stuck1 is not None):
        raise ValueError("stuck0 and stuck1 must be given together")
    prev = state
    site = 0                                    # LE output index: the fault-mask bit
    for n, layer in enumerate(FIXED.layers, start=1):
        outs = []
        for j in range(layer.les):
            o = layer.le_offset(j)
            w = layer.sel_bits
            a = Signal(name=f"l{n}_le{j}_a")
            b = Signal(name=f"l{n}_le{j}_b")
            y = Signal(name=f"l{n}_le{j}_raw" if faulty else f"l{n}_le{j}")
            func = config[o + 2 * w:o + layer.le_bits]
            m.d.comb += [
                a.eq(prev.bit_select(config[o:o + w], 1)),
                b.eq(prev.bit_select(config[o + w:o + 2 * w], 1)),
            ]
            if n == 1:
                m.d.comb += y.eq(Mux(func, ~b, a))              # 0: A, 1: NOT B
            else:
                m.d.comb += y.eq(Array([a, ~a, b, ~b, a & b, a | b,
                                        ~(a & b), ~(a | b)])[func])
            if faulty:
                # The LE's output after its fault: forced to 0 by stuck0, to 1 by stuck1.
                f = Signal(name=f"l{n}_le{j}")
                m.d.comb += f.eq((y & ~stuck0[site]) | stuck1[site])
                y = f
            site += 1
            outs.append(y)
        prev = Cat(outs)
    return prev.xor()


class FixedLayerVFPGA(Controller):
    """The fixed-layer virtual FPGA of thesis ch. 8 (docs/vfpga.md, Fixed layer), combinational.

    Each LE picks A and B with two multiplexers from the layer before (layer 1: the 32 sensor
    inputs, 5-bit selections; layers 2-4: the 16 outputs of the previous layer, 4-bit
    selections). Layer-1 function bit: 0 A, 1 NOT B. Layers 2-4 function code:
    000 A, 001 NOT A, 010 B, 011 NOT B, 100 AND, 101 OR, 110 NAND, 111 NOR. The motor bit is the
    XOR of the 16 layer-4 outputs. Configuration bit order: :mod:`evohw.params.vfpga` (config
    bit i is chromosome bit i). The configuration arrives in parallel, driven by the GA.
    Bit-exact with :func:`evohw.sim.vfpga.model.evaluate` for ``"fixed"``.

    With ``faults`` it has two fault-mask ports (docs/artefacts.md, Fault injection): mask bit
    ``16 (layer - 1) + j`` belongs to LE ``j`` of a layer (layer 1 first); a 1 in ``stuck0``
    holds that LE's output at 0, a 1 in ``stuck1`` at 1 (``stuck1`` wins when both are set);
    the layers after it see the faulty value. With both masks 0 it is the plain vFPGA;
    bit-exact with :func:`evohw.sim.vfpga.model.evaluate` given the same masks.

    Parameters
    ----------
    faults : bool
        Add the fault-mask ports.

    Members
    -------
    state : In(SensorWord)
        The 32-bit one-hot sensor word (input ``i`` is bit ``i``).
    config : In(704)
        The chromosome.
    stuck0, stuck1 : In(64)
        The fault masks (with ``faults`` only).
    motor : Out(1)
        Motor direction.

    Raises
    ------
    TypeError
        ``faults`` is not a bool.
    """

    def __init__(self, faults=False):
        if not isinstance(faults, bool):
            raise TypeError(f"faults must be a bool, not {faults!r}")
        self._faults = faults
        masks = {"stuck0": In(FAULT_SITES), "stuck1": In(FAULT_SITES)} if faults else None
        super().__init__(FIXED, masks)          # combinational: latency 0

    @property
    def faults(self):
        """Whether it has the fault-mask ports."""
        return self._faults

    def elaborate(self, platform):
        m = Module()
        masks = dict(stuck0=self.stuck0, stuck1=self.stuck1) if self._faults else {}
        m.d.comb += self.motor.eq(fixed_network(m, self.state.as_value(), self.config, **masks))
        return m
