"""Packet transmitter: the board's reports framed as packets onto a byte stream."""

from amaranth.hdl import Module, Signal
from amaranth.lib import stream, wiring
from amaranth.lib.wiring import In, Out

from evohw.params.board import END, HEADER, REPORTS

__all__ = ["PacketTransmitter", "REPORT_DATA"]

#: The longest data of a board -> host packet (the chromosome).
REPORT_DATA = max(max(c.lengths) for c in REPORTS)


class PacketTransmitter(wiring.Component):
    """Sends ``HEADER, length, code, data..., END`` (:mod:`evohw.params.board`), the data bytes taken
    one by one from ``data`` as the line can carry them (so no report is held in a wide
    register: the control unit produces each byte when it is wanted).

    Members
    -------
    start : In(1)
        Send a packet of ``code`` with ``length`` data bytes (ignored while ``busy``).
    code : In(4)
    length : In(range(REPORT_DATA + 1))
    data : In(stream.Signature(8))
        The data bytes, in order.
    index : Out(range(REPORT_DATA + 1))
        The position of the data byte wanted next.
    busy : Out(1)
        A packet is being sent (from the clock after ``start``).
    bytes : Out(stream.Signature(8))
        To the UART transmitter.
    """

    def __init__(self):
        super().__init__({
            "start":  In(1),
            "code":   In(4),
            "length": In(range(REPORT_DATA + 1)),
            "data":   In(stream.Signature(8)),
            "index":  Out(range(REPORT_DATA + 1)),
            "busy":   Out(1),
            "bytes":  Out(stream.Signature(8)),
        })

    def elaborate(self, platform):
        m = Module()
        code = Signal.like(self.code, name="code_tx")
        length = Signal.like(self.length, name="length_tx")
        sent = self.bytes.valid & self.bytes.ready

        with m.FSM(name="tx"):
            with m.State("IDLE"):
                with m.If(self.start):
                    m.d.sync += [code.eq(self.code), length.eq(self.length),
                                 self.index.eq(0)]
                    m.next = "HEADER"
            with m.State("HEADER"):
                m.d.comb += [self.busy.eq(1), self.bytes.valid.eq(1),
                             self.bytes.payload.eq(HEADER)]
                with m.If(sent):
                    m.next = "LENGTH"
            with m.State("LENGTH"):
                m.d.comb += [self.busy.eq(1), self.bytes.valid.eq(1),
                             self.bytes.payload.eq(length)]
                with m.If(sent):
                    m.next = "CODE"
            with m.State("CODE"):
                m.d.comb += [self.busy.eq(1), self.bytes.valid.eq(1),
                             self.bytes.payload.eq(code)]
                with m.If(sent):
                    m.next = "DATA"
            with m.State("DATA"):
                m.d.comb += self.busy.eq(1)
                with m.If(self.index == length):
                    m.next = "END"
                with m.Else():
                    m.d.comb += [self.bytes.valid.eq(self.data.valid),
                                 self.bytes.payload.eq(self.data.payload),
                                 self.data.ready.eq(self.bytes.ready)]
                    with m.If(sent):
                        m.d.sync += self.index.eq(self.index + 1)
            with m.State("END"):
                m.d.comb += [self.busy.eq(1), self.bytes.valid.eq(1),
                             self.bytes.payload.eq(END)]
                with m.If(sent):
                    m.next = "IDLE"
        return m
