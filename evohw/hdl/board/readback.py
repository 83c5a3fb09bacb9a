"""The chromosome read-back: the GA unit's parent through its serial lines, a byte at a time."""

from amaranth.hdl import Module, Signal
from amaranth.lib import stream, wiring
from amaranth.lib.wiring import In, Out

__all__ = ["Readback"]


class Readback(wiring.Component):
    """Reads ``bits`` chromosome bits out of the GA unit's serial read-back (the first bit on
    ``ser_data`` after a ``ser_reset``, one ``ser_clk`` pulse per further bit) and offers them
    as ``size`` bytes, bit ``i`` in bit ``i % 8`` of byte ``i // 8``; the bits past the
    chromosome are 0. Each byte is gathered only once the one before it was taken, so the
    read-back goes at the pace of the line.

    Parameters
    ----------
    bits : int
        The chromosome's length.
    size : int
        Bytes offered (``8 size >= bits``).

    Members
    -------
    start : In(1)
        Begin with bit 0 (the GA unit's read-back must be at bit 0: ``ser_reset`` on this
        clock at the latest).
    cancel : In(1)
        Stop offering a byte that is not wanted any more (back to waiting for ``start``).
    ser_clk : Out(1)
        To the GA unit: the next bit.
    ser_data : In(1)
        From the GA unit: the bit read.
    bytes : Out(stream.Signature(8))
        The bytes, in order.
    """

    def __init__(self, bits, size):
        if not isinstance(bits, int) or not isinstance(size, int) or not 0 < bits <= 8 * size:
            raise ValueError(f"bits and size must be integers with 0 < bits <= 8 size, not "
                             f"{bits!r} and {size!r}")
        self._bits, self._size = bits, size
        super().__init__({
            "start":    In(1),
            "cancel":   In(1),
            "ser_clk":  Out(1),
            "ser_data": In(1),
            "bytes":    Out(stream.Signature(8)),
        })

    def elaborate(self, platform):
        m = Module()
        bit = Signal(range(8 * self._size + 1), name="bit")    # read-back position
        byte = Signal(8, name="byte")                          # the byte being gathered
        m.d.comb += self.bytes.payload.eq(byte)

        with m.FSM(name="readback"):
            with m.State("IDLE"):
                with m.If(self.start):
                    m.d.sync += [bit.eq(0), byte.eq(0)]
                    m.next = "READ_BIT"
            with m.State("READ_BIT"):
                m.d.sync += byte.bit_select(bit[:3], 1).eq(self.ser_data & (bit < self._bits))
                m.next = "SER_CLK"
            with m.State("SER_CLK"):
                m.d.comb += self.ser_clk.eq(bit < self._bits)
                m.d.sync += bit.eq(bit + 1)
                m.next = "READ_BIT"
                with m.If(bit[:3] == 7):
                    m.next = "OFFER"
            with m.State("OFFER"):
                m.d.comb += self.bytes.valid.eq(1)
                with m.If(self.bytes.ready):
                    m.d.sync += byte.eq(0)
                    m.next = "READ_BIT"
                    with m.If(bit == 8 * self._size):
                        m.next = "IDLE"
                with m.Elif(self.cancel):
                    m.next = "IDLE"
        return m
