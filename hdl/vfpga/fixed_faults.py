"""Fixed-layer virtual FPGA with fault-mask ports: stuck-at-0/1 on any LE output."""

from amaranth.hdl import Module
from amaranth.lib.wiring import In

from evohw.hdl.vfpga.controller import Controller
from evohw.hdl.vfpga.fixed import fixed_network
from evohw.params.vfpga import FIXED

__all__ = ["FaultyFixedLayerVFPGA"]

#: LE outputs of the fixed layer, one fault-mask bit each (4 x 16).
SITES = sum(layer.les for layer in FIXED.layers) * FIXED.group_bits


class FaultyFixedLayerVFPGA(Controller):
    """:class:`evohw.hdl.vfpga.fixed.FixedLayerVFPGA` with two fault-mask ports (docs/artefacts.md,
    Fault injection), combinational. With both masks 0 it is the fixed-layer vFPGA.

    Mask bit ``16 (layer - 1) + j`` belongs to LE ``j`` of a layer (layer 1 first): a 1 in
    ``stuck0`` holds that LE's output at 0, a 1 in ``stuck1`` at 1 (``stuck1`` wins when both
    are set); the layers after it see the faulty value. Bit-exact with
    :func:`evohw.sim.vfpga.model.evaluate` given the same masks.

    Members
    -------
    state : In(SensorWord)
        The 32-bit sensor word.
    config : In(704)
        The chromosome.
    stuck0, stuck1 : In(64)
        The fault masks.
    motor : Out(1)
        Motor direction: the XOR of the 16 (faulty) layer-4 outputs.
    """

    def __init__(self):
        super().__init__(FIXED, {"stuck0": In(SITES), "stuck1": In(SITES)})    # combinational

    def elaborate(self, platform):
        m = Module()
        m.d.comb += self.motor.eq(fixed_network(m, self.state.as_value(), self.config,
                                                stuck0=self.stuck0, stuck1=self.stuck1))
        return m
