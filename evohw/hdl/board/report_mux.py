"""The report multiplexer: the length and the data bytes of the report being sent."""

from amaranth.hdl import Module
from amaranth.lib import stream, wiring
from amaranth.lib.wiring import In, Out

from evohw.hdl.board.protocol import REPORT_DATA, Report, report_layout, report_size
from evohw.params.board import ECHO_MAX

__all__ = ["ReportMux"]

#: The reports whose data arrive whole, each on the port of its name (the chromosome arrives a
#: byte at a time, from the serial read-back; the log from the generation log's FIFO).
WHOLE = tuple(k for k in Report if k not in (Report.CHROMOSOME, Report.LOG))


class ReportMux(wiring.Component):
    """Chooses the report ``kind`` for the packet transmitter: its data length, and its data
    byte at ``index`` as the transmitter asks for it, so that no report is copied into a
    register of its own (the control unit's registers and the system's outputs are read as
    they are; they do not change while a report is being sent).

    Members
    -------
    kind : In(evohw.hdl.board.protocol.Report)
        The report being sent.
    fitness, io, beam, finished, test : In(evohw.hdl.board.protocol.report_layout(name))
        Each report's data (``test``: with the echoed bytes).
    echo_length : In(range(ECHO_MAX + 1))
        The echoed bytes of the ``test`` report.
    chromosome : In(stream.Signature(8))
        The chromosome report's bytes, as the read-back gathers them.
    log : In(stream.Signature(8))
        The log report's bytes (:class:`evohw.hdl.board.generation_log.GenerationLog`).
    log_length : In(range(REPORT_DATA + 1))
        The log report's data bytes.
    index : In(range(REPORT_DATA + 1))
        The position of the data byte wanted (from the transmitter).
    length : Out(range(REPORT_DATA + 1))
        The report's data bytes.
    data : Out(stream.Signature(8))
        The data byte at ``index`` (to the transmitter).
    """

    def __init__(self):
        super().__init__({
            "kind":        In(Report),
            **{k.name.lower(): In(report_layout(k.name.lower())) for k in WHOLE},
            "echo_length": In(range(ECHO_MAX + 1)),
            "chromosome":  In(stream.Signature(8)),
            "log":         In(stream.Signature(8)),
            "log_length":  In(range(REPORT_DATA + 1)),
            "index":       In(range(REPORT_DATA + 1)),
            "length":      Out(range(REPORT_DATA + 1)),
            "data":        Out(stream.Signature(8)),
        })

    def elaborate(self, platform):
        m = Module()
        with m.Switch(self.kind):
            for k in WHOLE:
                name = k.name.lower()
                with m.Case(k):
                    echo = self.echo_length if k is Report.TEST else 0
                    m.d.comb += [self.length.eq(report_size(name) + echo),
                                 self.data.valid.eq(1),
                                 self.data.payload.eq(getattr(self, name).as_value()
                                                      .word_select(self.index, 8))]
            with m.Case(Report.CHROMOSOME):
                m.d.comb += [self.length.eq(report_size("chromosome")),
                             self.data.valid.eq(self.chromosome.valid),
                             self.data.payload.eq(self.chromosome.payload),
                             self.chromosome.ready.eq(self.data.ready)]
            with m.Case(Report.LOG):
                m.d.comb += [self.length.eq(self.log_length),
                             self.data.valid.eq(self.log.valid),
                             self.data.payload.eq(self.log.payload),
                             self.log.ready.eq(self.data.ready)]
        return m
