"""Reducing-layer virtual FPGA with fault-mask ports: stuck-at-0/1 on any LE output bit."""

from amaranth.hdl import Module
from amaranth.lib.wiring import In, Out

from evohw.hdl.vfpga.controller import Controller
from evohw.hdl.vfpga.reducing import reducing_network
from evohw.params.vfpga import MOTOR_BIT, REDUCING

__all__ = ["FaultyReducingLayerVFPGA"]

#: LE output bits of the reducing layer, one fault-mask bit each ((16+8+4+2+1) LEs x 3 bits).
SITES = sum(layer.les for layer in REDUCING.layers) * REDUCING.group_bits


class FaultyReducingLayerVFPGA(Controller):
    """The combinational :class:`evohw.hdl.vfpga.reducing.ReducingLayerVFPGA` with two fault-mask
    ports (docs/artefacts.md, Fault injection). With both masks 0 it is the reducing-layer
    vFPGA.

    The LEs are counted layer by layer from layer 1's LE 0 (``r`` = 0 ... 30); mask bit
    ``3 r + k`` belongs to bit ``k`` of LE ``r``'s 3-bit group: a 1 in ``stuck0`` holds that
    bit at 0, a 1 in ``stuck1`` at 1 (``stuck1`` wins when both are set); the layers after it
    see the faulty group. Bit-exact with :func:`evohw.sim.vfpga.model.evaluate` given the same masks.

    Members
    -------
    state : In(SensorWord)
        The 32-bit sensor word.
    config : In(383)
        The chromosome.
    stuck0, stuck1 : In(93)
        The fault masks.
    out : Out(3)
        The (faulty) 3-bit output group of layer 5.
    motor : Out(1)
        Motor direction, ``out[2]``.
    """

    def __init__(self):
        super().__init__(REDUCING, {"stuck0": In(SITES), "stuck1": In(SITES),
                                    "out": Out(REDUCING.group_bits)})           # combinational

    def elaborate(self, platform):
        m = Module()
        out = reducing_network(m, self.state.as_value(), self.config,
                               stuck0=self.stuck0, stuck1=self.stuck1)
        m.d.comb += [self.out.eq(out), self.motor.eq(out[MOTOR_BIT])]
        return m
