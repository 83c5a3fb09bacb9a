"""The command queue: the host's queries, waiting in order of arrival to be answered."""

from amaranth.hdl import Cat, Module
from amaranth.lib import stream, wiring
from amaranth.lib.fifo import SyncFIFO
from amaranth.lib.wiring import In, Out

from evohw.hdl.board.protocol import CommandPacket, command_signature

__all__ = ["CommandQueue"]


class CommandQueue(wiring.Component):
    """A FIFO of received commands of the instruction ``codes`` (the others pass it by), whole
    packets (:data:`evohw.hdl.board.protocol.CommandPacket`), so that each is answered later
    with its own data. A command that finds the queue full is discarded (``overflow``).

    Parameters
    ----------
    codes : iterable of int
        The instruction codes queued.
    depth : int
        Commands it holds.

    Members
    -------
    commands : In(evohw.hdl.board.protocol.command_signature())
        Every command received.
    head : Out(stream.Signature(CommandPacket))
        The oldest command queued; taken off the queue on a clock with ``ready``.
    overflow : Out(1)
        One clock per command of ``codes`` discarded because the queue was full.
    """

    def __init__(self, codes, depth):
        self._codes = tuple(codes)
        if not self._codes:
            raise ValueError("codes must name at least one instruction")
        if not isinstance(depth, int) or depth < 1:
            raise ValueError(f"depth must be a positive integer, not {depth!r}")
        self._depth = depth
        super().__init__({
            "commands": In(command_signature()),
            "head":     Out(stream.Signature(CommandPacket)),
            "overflow": Out(1),
        })

    @property
    def codes(self):
        return self._codes

    @property
    def depth(self):
        return self._depth

    def elaborate(self, platform):
        m = Module()
        m.submodules.fifo = fifo = SyncFIFO(width=CommandPacket.size, depth=self._depth)
        command = self.commands.payload
        queued = self.commands.valid & Cat(command.code == c for c in self._codes).any()
        m.d.comb += [
            fifo.w_data.eq(command),
            fifo.w_en.eq(queued),
            self.overflow.eq(queued & ~fifo.w_rdy),
            self.head.payload.eq(fifo.r_data),
            self.head.valid.eq(fifo.r_rdy),
            fifo.r_en.eq(self.head.ready),
        ]
        return m
