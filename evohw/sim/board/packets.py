"""The board's packet codec and the receiver's rules as a stream parser (docs/board.md).

One module for both ends: the host program encodes commands and parses reports with it, the
test benches encode reports' expectations and feed commands, and :class:`PacketParser` is the
bit-exact model of the gateware's receiver (:class:`evohw.hdl.board.packet_rx.PacketReceiver`): the
same packets accepted, the same ones discarded and counted. The parser never raises on bytes
from the wire.
"""

from dataclasses import dataclass, field

from evohw.params.board import COMMANDS, END, HEADER, REPORTS

__all__ = ["Packet", "encode", "encode_raw", "decode_fields", "PacketParser",
           "command_parser", "report_parser"]


@dataclass
class Packet:
    """One received packet: the instruction (a :class:`evohw.params.board.Command`), its raw data
    and the decoded fields (``echo`` holds any echoed bytes)."""
    instruction: object
    data: bytes
    fields: dict = field(default_factory=dict)

    @property
    def name(self):
        return self.instruction.name


def encode_raw(code, data=b""):
    """The bytes of a packet: header, data length, instruction, data, end byte."""
    data = bytes(data)
    if not 0 <= code < 256 or len(data) > 255:
        raise ValueError(f"instruction {code} with {len(data)} data bytes cannot be framed")
    return bytes([HEADER, len(data), code]) + data + bytes([END])


def _pack(layout, values, echo):
    out = bytearray()
    for f in layout:
        try:
            value = int(values[f.name])
        except KeyError:
            raise ValueError(f"missing field {f.name!r}") from None
        out += value.to_bytes(f.size, "little", signed=f.signed)
    return bytes(out) + bytes(echo)


def encode(instruction, echo=b"", **values):
    """The packet of an instruction (:class:`evohw.params.board.Command`) with its fields given by
    name (none: the instruction's data-less form); ``echo`` are free bytes after the fields."""
    layouts = [layout for layout in instruction.layouts
               if {f.name for f in layout} == set(values)]
    if not layouts:
        raise ValueError(f"{instruction.name}: no layout with the fields "
                         f"{sorted(values) or 'none'}")
    data = _pack(layouts[0], values, echo)
    if len(data) not in instruction.lengths:
        raise ValueError(f"{instruction.name}: {len(data)} data bytes is not allowed")
    return encode_raw(instruction.code, data)


def decode_fields(instruction, data):
    """The fields of a packet's data, by name (echoed bytes under ``echo``)."""
    layout = instruction.layout(len(data))
    fields, offset = {}, 0
    for f in layout:
        fields[f.name] = int.from_bytes(data[offset:offset + f.size], "little",
                                        signed=f.signed)
        offset += f.size
    if instruction.echo:
        fields["echo"] = bytes(data[offset:])
    return fields


class PacketParser:
    """The receiver's rules over a stream of bytes.

    Outside a packet every byte but a header is ignored (garbage between packets is not a
    packet). After a header come the data length (more than ``max_data``: discarded), the
    instruction (unknown, or a length it does not allow: discarded), the data and the end byte
    (another byte: discarded). A discarded packet is counted in :attr:`bad_packets`; when the
    byte that broke it is a header, it starts the next packet. :meth:`timeout` abandons a
    packet the line stopped in the middle of (counted too).

    Parameters
    ----------
    table : tuple of evohw.params.board.Command
        The instructions this end accepts.
    """

    def __init__(self, table):
        self.table = {c.code: c for c in table}
        self.max_data = max(max(c.lengths) for c in table)
        self.bad_packets = 0
        self._state = "hunt"
        self._length = self._code = 0
        self._data = bytearray()

    @property
    def in_packet(self):
        """A packet has begun and is not complete."""
        return self._state != "hunt"

    def _discard(self, byte):
        self.bad_packets += 1
        self._state = "length" if byte == HEADER else "hunt"

    def feed(self, data):
        """Bytes from the wire; returns the packets they complete (a list, maybe empty)."""
        packets = []
        for byte in bytes(data):
            state = self._state
            if state == "hunt":
                if byte == HEADER:
                    self._state = "length"
            elif state == "length":
                if byte > self.max_data:
                    self._discard(byte)
                else:
                    self._length, self._state = byte, "instruction"
            elif state == "instruction":
                instruction = self.table.get(byte)
                if instruction is None or self._length not in instruction.lengths:
                    self._discard(byte)
                else:
                    self._code, self._data = byte, bytearray()
                    self._state = "data" if self._length else "end"
            elif state == "data":
                self._data.append(byte)
                if len(self._data) == self._length:
                    self._state = "end"
            elif byte == END:
                instruction = self.table[self._code]
                packets.append(Packet(instruction, bytes(self._data),
                                      decode_fields(instruction, self._data)))
                self._state = "hunt"
            else:
                self._discard(byte)
        return packets

    def timeout(self):
        """The line was idle too long: a packet begun is abandoned (and counted)."""
        if self.in_packet:
            self.bad_packets += 1
            self._state = "hunt"


def command_parser():
    """A parser of host -> board packets (the board's receiver)."""
    return PacketParser(COMMANDS)


def report_parser():
    """A parser of board -> host packets (the host program's receiver)."""
    return PacketParser(REPORTS)
