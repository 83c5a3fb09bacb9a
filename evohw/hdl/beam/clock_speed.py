"""Clock-speed unit: simulation ticks at full speed, or one per single-step strobe."""

from amaranth.hdl import Const, Module, Mux, Signal
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

__all__ = ["ClockSpeedUnit"]


class ClockSpeedUnit(wiring.Component):
    """Generates the simulation clock enable ``tick``.

    * Fast mode (``single = 0``): one tick every ``period`` system clocks, counted from the last
      ``reset`` (so the first tick after a reset comes ``period`` clocks later, leaving time for a
      pipelined controller to answer the start state).
    * Single-step mode (``single = 1``): one tick on each rising edge of the ``strobe`` control
      line (a level line driven by the control program; hold it low and high for at least one
      clock each, and for at least the controller's latency between steps).

    Parameters
    ----------
    period : int
        System clocks per simulation step in fast mode (1 = every clock; 10 for the pipelined
        reducing-layer system: 5 MHz steps on a 50 MHz clock).

    Members
    -------
    single : In(1)
        Select single-step mode.
    strobe : In(1)
        Single-step control line.
    reset : In(1)
        Restart the fast-mode period count.
    tick : Out(1)
        Take a simulation step on this clock.
    """

    @staticmethod
    def check_period(period):
        if not isinstance(period, int) or not 1 <= period <= 2**16:
            raise ValueError(f"period must be an integer in 1..65536, not {period!r}")

    def __init__(self, period=1):
        self.check_period(period)
        self._period = period
        super().__init__({
            "single": In(1),
            "strobe": In(1),
            "reset":  In(1),
            "tick":   Out(1),
        })

    @property
    def period(self):
        return self._period

    def elaborate(self, platform):
        m = Module()
        strobe_prev = Signal(name="strobe_prev")       # the strobe level one clock ago
        m.d.sync += strobe_prev.eq(self.strobe)
        rising = self.strobe & ~strobe_prev

        if self._period == 1:
            fast = Const(1)
        else:
            count = Signal(range(self._period), name="count")
            fast = count == self._period - 1
            with m.If(self.reset | fast):
                m.d.sync += count.eq(0)
            with m.Else():
                m.d.sync += count.eq(count + 1)

        m.d.comb += self.tick.eq(~self.reset & Mux(self.single, rising, fast))
        return m
