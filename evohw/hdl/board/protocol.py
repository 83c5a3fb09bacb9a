"""The packet protocol's shapes in gateware, built from :mod:`evohw.params.board`."""

from amaranth.hdl import signed, unsigned
from amaranth.lib import data, enum, stream, wiring
from amaranth.lib.wiring import In, Out

from evohw.params.board import COMMANDS, REPORTS, report

__all__ = ["COMMAND_DATA", "REPORT_DATA", "CODE_BITS", "field_layout", "flags_layout",
           "report_layout",
           "report_size", "CommandData", "CommandPacket", "Report", "command_signature",
           "report_signature"]

#: The longest data of a host -> board packet.
COMMAND_DATA = max(max(c.lengths) for c in COMMANDS)
#: The longest data of a board -> host packet (the chromosome).
REPORT_DATA = max(max(c.lengths) for c in REPORTS)
#: Bits of an instruction code (the packet's instruction byte carries no more).
CODE_BITS = 4
assert all(c.code < 1 << CODE_BITS for c in (*COMMANDS, *REPORTS))


def flags_layout(field):
    """A flags field's layout: a bit per name of ``field.bits`` (bit 0 first), in its bytes."""
    return data.FlexibleLayout(8 * field.size, {name: data.Field(unsigned(1), bit)
                                                for bit, name in enumerate(field.bits)})


def _field_shape(f):
    if f.bits:
        return flags_layout(f)
    return signed(8 * f.size) if f.signed else 8 * f.size


def field_layout(fields, echo=0):
    """The ``data.StructLayout`` of a packet's data: each :class:`evohw.params.board.Field` of
    ``fields`` (``8 size`` bits, signed if it is; a flags field as :func:`flags_layout`),
    little-endian, in order, then ``echo`` free bytes as the member ``echo``."""
    members = {f.name: _field_shape(f) for f in fields}
    if echo:
        members["echo"] = data.ArrayLayout(8, echo)
    return data.StructLayout(members)


def report_size(name):
    """The data bytes of the report ``name`` before any echoed bytes."""
    return sum(f.size for f in report(name).layouts[0])


def report_layout(name):
    """The data of the report ``name`` (:data:`evohw.params.board.REPORTS`; each has one
    layout), with room for its longest echo."""
    r = report(name)
    return field_layout(r.layouts[0], r.echo)


#: The data of a received command: its bytes, or the fields of the instruction whose layout
#: has fields (``start``, ``graphics_on``), by name.
CommandData = data.UnionLayout({
    "bytes": data.ArrayLayout(8, COMMAND_DATA),
    **{c.name: field_layout(fields) for c in COMMANDS for fields in c.layouts if fields},
})
assert CommandData.size == 8 * COMMAND_DATA

#: A received command: the instruction code, the data length and the data (bytes beyond
#: ``length`` are left over from earlier packets).
CommandPacket = data.StructLayout({
    "code":   CODE_BITS,
    "length": range(COMMAND_DATA + 1),
    "data":   CommandData,
})


class Report(enum.Enum, shape=CODE_BITS):
    """The reports (board -> host), each by its instruction code."""
    FITNESS = report("fitness").code
    IO = report("io").code
    CHROMOSOME = report("chromosome").code
    BEAM = report("beam").code
    FINISHED = report("finished").code
    TEST = report("test").code
    LOG = report("log").code


assert [k.name.lower() for k in Report] == [r.name for r in REPORTS]


def command_signature():
    """The commands received, from the packet receiver: one ``valid`` clock per packet, taken
    then (the payload changes with the next packet's bytes)."""
    return stream.Signature(CommandPacket, always_ready=True)


def report_signature():
    """A report to the packet transmitter, from the sender's side: ``start`` (while not
    ``busy``) a packet of ``code`` with ``length`` data bytes; the transmitter then asks for
    data byte ``index`` and takes it from the ``data`` stream."""
    return wiring.Signature({
        "start":  Out(1),
        "code":   Out(CODE_BITS),
        "length": Out(range(REPORT_DATA + 1)),
        "data":   Out(stream.Signature(8)),
        "index":  In(range(REPORT_DATA + 1)),
        "busy":   In(1),
    })
