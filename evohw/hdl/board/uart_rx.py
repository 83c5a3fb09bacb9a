"""UART receiver: 8 data bits, no parity, one stop bit (8N1), LSB first."""

from amaranth.hdl import Module, Signal
from amaranth.lib import stream, wiring
from amaranth.lib.cdc import FFSynchronizer
from amaranth.lib.wiring import In, Out

__all__ = ["UARTReceiver", "check_divisor"]


def check_divisor(divisor):
    """Clocks per bit: an integer of at least 4 (the receiver samples mid-bit, a quarter of a
    bit either side of the ideal point is its margin)."""
    if not isinstance(divisor, int) or not 4 <= divisor <= 2**20:
        raise ValueError(f"divisor must be an integer in 4..2^20 (clocks per bit), "
                         f"not {divisor!r}")
    return divisor


class UARTReceiver(wiring.Component):
    """Receives bytes on ``rx`` (idle high).

    The line passes a two-flip-flop synchroniser first. A falling edge starts a byte; half a bit
    later the start bit is checked (a glitch shorter than that is ignored), then each data bit
    and the stop bit are sampled one bit period apart, in the middle of the bit. A byte whose
    stop bit is low is not delivered: ``frame_error`` pulses instead, and the receiver waits for
    the line to go idle (high) before it looks for the next start bit.

    Parameters
    ----------
    divisor : int
        Clocks per bit (>= 4).

    Members
    -------
    rx : In(1)
        The serial line (asynchronous to the clock).
    bytes : Out(stream.Signature(8, always_ready=True))
        One ``valid`` clock per byte received (the consumer must take it then).
    frame_error : Out(1)
        One clock per byte whose stop bit was low.
    """

    def __init__(self, divisor):
        self._divisor = check_divisor(divisor)
        super().__init__({
            "rx":          In(1, init=1),
            "bytes":       Out(stream.Signature(8, always_ready=True)),
            "frame_error": Out(1),
        })

    @property
    def divisor(self):
        return self._divisor

    def elaborate(self, platform):
        m = Module()
        d = self._divisor
        line = Signal(init=1, name="line")
        m.submodules.sync_rx = FFSynchronizer(self.rx, line, init=1)

        timer = Signal(range(d), name="timer")           # clocks left to the next sample
        bit = Signal(range(8), name="bit")
        shift = Signal(8, name="shift")
        with m.If(timer != 0):
            m.d.sync += timer.eq(timer - 1)

        with m.FSM(name="rx"):
            with m.State("IDLE"):
                with m.If(~line):
                    m.d.sync += timer.eq(d // 2 - 1)     # to the middle of the start bit
                    m.next = "START"
            with m.State("START"):
                with m.If(timer == 0):
                    with m.If(line):
                        m.next = "IDLE"                  # a glitch, not a start bit
                    with m.Else():
                        m.d.sync += [timer.eq(d - 1), bit.eq(0)]
                        m.next = "DATA"
            with m.State("DATA"):
                with m.If(timer == 0):
                    m.d.sync += [shift.eq(shift >> 1 | line << 7), timer.eq(d - 1)]
                    with m.If(bit == 7):
                        m.next = "STOP"
                    with m.Else():
                        m.d.sync += bit.eq(bit + 1)
            with m.State("STOP"):
                with m.If(timer == 0):
                    with m.If(line):
                        m.d.comb += self.bytes.valid.eq(1)
                        m.next = "IDLE"
                    with m.Else():
                        m.d.comb += self.frame_error.eq(1)
                        m.next = "BREAK"
            with m.State("BREAK"):                       # wait for the line to go idle
                with m.If(line):
                    m.next = "IDLE"
        m.d.comb += self.bytes.payload.eq(shift)
        return m
