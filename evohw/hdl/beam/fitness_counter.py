"""Fitness unit: a 32-bit counter of simulation steps taken since reset."""

from amaranth.hdl import Module
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

__all__ = ["FitnessCounter"]


class FitnessCounter(wiring.Component):
    """Counts the simulation steps (milliseconds balanced) since the last reset.

    Parameters
    ----------
    loadable : bool
        Add the ``load`` port.

    Members
    -------
    en : In(1)
        A step is taken on this clock.
    reset : In(1)
        Clear the count (wins over ``en``).
    load : In(1)
        Only when ``loadable``: set the count to ``load_count`` (``reset`` wins, it wins over
        ``en``).
    load_count : In(32)
    count : Out(32)
    """

    def __init__(self, *, loadable=False):
        self._loadable = bool(loadable)
        load = {"load": In(1), "load_count": In(32)} if loadable else {}
        super().__init__({
            "en":    In(1),
            "reset": In(1),
            **load,
            "count": Out(32),
        })

    def elaborate(self, platform):
        m = Module()
        with m.If(self.reset):
            m.d.sync += self.count.eq(0)
        if self._loadable:
            with m.Elif(self.load):
                m.d.sync += self.count.eq(self.load_count)
        with m.Elif(self.en):
            m.d.sync += self.count.eq(self.count + 1)
        return m
