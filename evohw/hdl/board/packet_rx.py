"""Packet receiver: the host's commands out of a byte stream, malformed packets discarded."""

from amaranth.hdl import Cat, Module, Signal
from amaranth.lib import stream, wiring
from amaranth.lib.wiring import In, Out

from evohw.hdl.board.protocol import COMMAND_DATA, CommandPacket, command_signature
from evohw.params.board import COMMANDS, END, HEADER

__all__ = ["PacketReceiver"]


class PacketReceiver(wiring.Component):
    """Frames of :mod:`evohw.params.board` out of received bytes, with the rules of
    :class:`evohw.sim.board.packets.PacketParser` (its bit-exact model).

    Outside a packet every byte but a header is ignored. After a header come the data length
    (more than :data:`evohw.hdl.board.protocol.COMMAND_DATA`: discarded), the instruction
    (unknown, or a length it does not allow: discarded), the data and the end byte (another
    byte: discarded). A discarded packet pulses ``bad``; when the byte that broke it is a
    header, it starts the next packet. When ``timeout`` clocks pass without a byte in the
    middle of a packet, the packet is abandoned (``bad`` too), so a half-sent packet cannot
    swallow the next one.

    Parameters
    ----------
    timeout : int
        Clocks of silence that abandon a packet begun (0: never).

    Members
    -------
    bytes : In(stream.Signature(8, always_ready=True))
        The received bytes, one per ``valid`` clock.
    commands : Out(evohw.hdl.board.protocol.command_signature())
        One ``valid`` clock per complete packet; the payload
        (:data:`evohw.hdl.board.protocol.CommandPacket`) holds it on that clock only (the next
        packet's bytes overwrite it: latch what you need). Data bytes beyond ``length`` are
        those of earlier packets.
    bad : Out(1)
        One clock per discarded packet.
    """

    def __init__(self, timeout=0):
        if not isinstance(timeout, int) or timeout < 0:
            raise ValueError(f"timeout must be a non-negative integer (clocks), not {timeout!r}")
        self._timeout = timeout
        super().__init__({
            "bytes":    In(stream.Signature(8, always_ready=True)),
            "commands": Out(command_signature()),
            "bad":      Out(1),
        })

    @property
    def timeout(self):
        return self._timeout

    def elaborate(self, platform):
        m = Module()
        byte, valid = self.bytes.payload, self.bytes.valid
        packet = Signal(CommandPacket, name="packet_rx")        # the packet being received
        index = Signal(range(COMMAND_DATA + 1), name="index")   # data bytes received

        # The byte is a known instruction that allows the length received.
        allowed = Signal(name="allowed")
        m.d.comb += allowed.eq(Cat((byte == c.code)
                                   & Cat(packet.length == n for n in c.lengths).any()
                                   for c in COMMANDS).any())

        # Silence in the middle of a packet abandons it.
        timed_out = Signal(name="timed_out")
        if self._timeout:
            idle = Signal(range(self._timeout + 1), name="idle")
            m.d.comb += timed_out.eq(idle == self._timeout)
            m.d.sync += idle.eq(0)
            with m.If(~valid & ~timed_out):
                m.d.sync += idle.eq(idle + 1)

        def discard():
            """Count the packet begun and drop it; a header byte starts the next packet."""
            m.d.comb += self.bad.eq(1)
            m.next = "HUNT"
            with m.If(valid & (byte == HEADER)):
                m.next = "LENGTH"

        with m.FSM(name="rx"):
            with m.State("HUNT"):
                if self._timeout:
                    m.d.sync += idle.eq(0)
                with m.If(valid & (byte == HEADER)):
                    m.next = "LENGTH"
            with m.State("LENGTH"):
                with m.If(timed_out):
                    discard()
                with m.Elif(valid):
                    with m.If(byte > COMMAND_DATA):
                        discard()
                    with m.Else():
                        m.d.sync += packet.length.eq(byte)
                        m.next = "CODE"
            with m.State("CODE"):
                with m.If(timed_out):
                    discard()
                with m.Elif(valid):
                    with m.If(~allowed):
                        discard()
                    with m.Else():
                        m.d.sync += [packet.code.eq(byte), index.eq(0)]
                        m.next = "END"
                        with m.If(packet.length != 0):
                            m.next = "DATA"
            with m.State("DATA"):
                with m.If(timed_out):
                    discard()
                with m.Elif(valid):
                    m.d.sync += [packet.data.bytes[index].eq(byte), index.eq(index + 1)]
                    with m.If(index == packet.length - 1):
                        m.next = "END"
            with m.State("END"):
                with m.If(timed_out):
                    discard()
                with m.Elif(valid):
                    with m.If(byte == END):
                        m.d.comb += self.commands.valid.eq(1)
                        m.next = "HUNT"
                    with m.Else():
                        discard()
        # The payload follows the packet being received; it is meaningful on the ``valid``
        # clock, and the control unit latches what it needs then.
        m.d.comb += self.commands.payload.eq(packet)
        return m
