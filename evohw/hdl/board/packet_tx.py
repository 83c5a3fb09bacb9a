"""Packet transmitter: the board's reports framed as packets onto a byte stream."""

from amaranth.hdl import Module, Signal
from amaranth.lib import stream, wiring
from amaranth.lib.wiring import In, Out

from evohw.hdl.board.protocol import report_signature
from evohw.params.board import END, HEADER

__all__ = ["PacketTransmitter"]


class PacketTransmitter(wiring.Component):
    """Sends ``HEADER, length, code, data..., END`` (:mod:`evohw.params.board`), the data bytes
    taken one by one from ``reports.data`` as the line can carry them (so no report is held in
    a wide register: the control unit produces each byte when it is wanted).

    Members
    -------
    reports : In(evohw.hdl.board.protocol.report_signature())
        ``start``: send a packet of ``code`` with ``length`` data bytes (ignored while
        ``busy``); ``data``: the data bytes, in order; ``index``: the position of the data
        byte wanted next; ``busy``: a packet is being sent (from the clock after ``start``).
    bytes : Out(stream.Signature(8))
        To the UART transmitter.
    """

    def __init__(self):
        super().__init__({
            "reports": In(report_signature()),
            "bytes":   Out(stream.Signature(8)),
        })

    def elaborate(self, platform):
        m = Module()
        report = self.reports
        code = Signal.like(report.code, name="code_tx")
        length = Signal.like(report.length, name="length_tx")
        sent = self.bytes.valid & self.bytes.ready

        with m.FSM(name="tx"):
            with m.State("IDLE"):
                with m.If(report.start):
                    m.d.sync += [code.eq(report.code), length.eq(report.length),
                                 report.index.eq(0)]
                    m.next = "HEADER"
            with m.State("HEADER"):
                m.d.comb += [report.busy.eq(1), self.bytes.valid.eq(1),
                             self.bytes.payload.eq(HEADER)]
                with m.If(sent):
                    m.next = "LENGTH"
            with m.State("LENGTH"):
                m.d.comb += [report.busy.eq(1), self.bytes.valid.eq(1),
                             self.bytes.payload.eq(length)]
                with m.If(sent):
                    m.next = "CODE"
            with m.State("CODE"):
                m.d.comb += [report.busy.eq(1), self.bytes.valid.eq(1),
                             self.bytes.payload.eq(code)]
                with m.If(sent):
                    m.next = "DATA"
            with m.State("DATA"):
                m.d.comb += report.busy.eq(1)
                with m.If(report.index == length):
                    m.next = "END"
                with m.Else():
                    m.d.comb += [self.bytes.valid.eq(report.data.valid),
                                 self.bytes.payload.eq(report.data.payload),
                                 report.data.ready.eq(self.bytes.ready)]
                    with m.If(sent):
                        m.d.sync += report.index.eq(report.index + 1)
            with m.State("END"):
                m.d.comb += [report.busy.eq(1), self.bytes.valid.eq(1),
                             self.bytes.payload.eq(END)]
                with m.If(sent):
                    m.next = "IDLE"
        return m
