"""The generation log: a FIFO of (generation, fitness) entries, read out as log packets' bytes.

The control unit writes an entry per logged generation and goes on evolving; the packet
transmitter takes the bytes as the line carries them. The evolution waits only when the FIFO is
full, so at any baud rate the UART costs the evolution nothing until its average rate exceeds
the line's.
"""

from amaranth.hdl import Module, Signal
from amaranth.lib import data, stream, wiring
from amaranth.lib.fifo import SyncFIFOBuffered
from amaranth.lib.wiring import In, Out

from evohw.params.board import LOG_ENTRY_BYTES

__all__ = ["GenerationLog", "LogEntry"]

#: One entry as it is sent (little-endian, generation first): the layout of a "log" packet's
#: fields ``generation<k>``, ``fitness<k>``.
LogEntry = data.StructLayout({"generation": 24, "fitness": 24})
assert LogEntry.size == 8 * LOG_ENTRY_BYTES


class GenerationLog(wiring.Component):
    """A FIFO of :data:`LogEntry` read a byte at a time.

    Parameters
    ----------
    depth : int
        Entries it holds.

    Members
    -------
    entry : In(stream.Signature(LogEntry))
        Entries in (``ready`` low: full).
    bytes : Out(stream.Signature(8))
        The entries' bytes, in order; an entry leaves the FIFO with its last byte.
    level : Out(range(depth + 1))
        Entries held (the one being read out included).
    """

    def __init__(self, depth):
        if not isinstance(depth, int) or depth < 2:
            raise ValueError(f"depth must be an integer >= 2, not {depth!r}")
        self._depth = depth
        super().__init__({
            "entry": In(stream.Signature(LogEntry)),
            "bytes": Out(stream.Signature(8)),
            "level": Out(range(depth + 1)),
        })

    @property
    def depth(self):
        return self._depth

    def elaborate(self, platform):
        m = Module()
        m.submodules.fifo = fifo = SyncFIFOBuffered(width=LogEntry.size, depth=self._depth)
        byte = Signal(range(LOG_ENTRY_BYTES), name="byte")     # of the head entry
        m.d.comb += [
            fifo.w_data.eq(self.entry.payload.as_value()), fifo.w_en.eq(self.entry.valid),
            self.entry.ready.eq(fifo.w_rdy),
            self.bytes.valid.eq(fifo.r_rdy),
            self.bytes.payload.eq(fifo.r_data.word_select(byte, 8)),
            self.level.eq(fifo.level),
        ]
        with m.If(self.bytes.valid & self.bytes.ready):
            with m.If(byte == LOG_ENTRY_BYTES - 1):
                m.d.sync += byte.eq(0)
                m.d.comb += fifo.r_en.eq(1)
            with m.Else():
                m.d.sync += byte.eq(byte + 1)
        return m
