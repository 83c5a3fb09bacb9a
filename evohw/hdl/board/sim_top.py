"""The board for a simulator: the board's logic with a power-on reset instead of a reset input."""

from amaranth.hdl import ClockDomain, ClockSignal, Module, ResetSignal, Signal
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from evohw.hdl.board.core import LEDS, BoardCore
from evohw.params.board import BoardSpec

__all__ = ["SimulatedBoard"]


class SimulatedBoard(wiring.Component):
    """:class:`evohw.hdl.board.core.BoardCore` with its ``sync`` domain made here: clocked by
    ``clk``, reset for the first clocks by a power-on counter, as a real board's configuration
    resets it. Without a reset input every register's reset path is internal, so a Verilated model
    re-evaluates it once per clock instead of on every change of an input (a third fewer
    instructions per clock than the same logic with a top-level reset).

    Parameters
    ----------
    spec : evohw.params.board.BoardSpec

    Members
    -------
    clk : In(1)
    rx : In(1)
    tx : Out(1)
    leds : Out(8)
    """

    def __init__(self, spec=None):
        self._spec = BoardSpec() if spec is None else spec
        super().__init__({
            "clk":  In(1),
            "rx":   In(1, init=1),
            "tx":   Out(1, init=1),
            "leds": Out(len(LEDS)),
        })

    @property
    def spec(self):
        return self._spec

    def elaborate(self, platform):
        m = Module()
        m.domains.por = ClockDomain(reset_less=True)
        m.domains.sync = ClockDomain()
        power_on = Signal(2, init=3, name="power_on")      # clocks of reset left
        m.d.comb += [ClockSignal("por").eq(self.clk), ClockSignal("sync").eq(self.clk),
                     ResetSignal("sync").eq(power_on != 0)]
        with m.If(power_on != 0):
            m.d.por += power_on.eq(power_on - 1)
        m.submodules.core = core = BoardCore(self._spec)
        m.d.comb += [core.rx.eq(self.rx), self.tx.eq(core.tx), self.leds.eq(core.leds)]
        return m
