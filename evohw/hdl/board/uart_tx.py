"""UART transmitter: 8 data bits, no parity, one stop bit (8N1), LSB first."""

from amaranth.hdl import Cat, Module, Signal
from amaranth.lib import stream, wiring
from amaranth.lib.wiring import In, Out

from evohw.hdl.board.uart_rx import check_divisor

__all__ = ["UARTTransmitter"]


class UARTTransmitter(wiring.Component):
    """Sends each byte taken from ``bytes`` on ``tx`` (idle high): a start bit, 8 data bits LSB
    first and a stop bit, ``divisor`` clocks each.

    Parameters
    ----------
    divisor : int
        Clocks per bit (>= 4).

    Members
    -------
    bytes : In(stream.Signature(8))
        A byte is taken on a clock with ``valid`` and ``ready`` both high.
    tx : Out(1)
        The serial line.
    """

    def __init__(self, divisor):
        self._divisor = check_divisor(divisor)
        super().__init__({
            "bytes": In(stream.Signature(8)),
            "tx":    Out(1, init=1),
        })

    @property
    def divisor(self):
        return self._divisor

    def elaborate(self, platform):
        m = Module()
        d = self._divisor
        frame = Signal(10, name="frame")                 # stop, data[7:0], start; LSB first
        bits = Signal(range(11), name="bits")            # bits of the frame still to send
        timer = Signal(range(d), name="timer")

        m.d.comb += self.bytes.ready.eq(bits == 0)
        with m.If(self.bytes.valid & self.bytes.ready):
            m.d.sync += [frame.eq(Cat(0, self.bytes.payload, 1)), bits.eq(10),
                         timer.eq(d - 1), self.tx.eq(0)]
        with m.Elif(bits != 0):
            with m.If(timer == 0):
                m.d.sync += [timer.eq(d - 1), bits.eq(bits - 1), frame.eq(frame >> 1)]
                # the next bit of the frame, or idle once the stop bit has been sent
                m.d.sync += self.tx.eq(frame[1] | (bits == 1))
            with m.Else():
                m.d.sync += timer.eq(timer - 1)
        return m
