"""The evolution's counters that the "finished" report carries."""

from amaranth.hdl import Cat, Module, Signal
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

__all__ = ["RunCounters"]


class RunCounters(wiring.Component):
    """Clocks while the evolution runs, the steps simulated, and the offspring whose run was
    the parent's (neutral) or resumed from it.

    On a board with the incremental evaluation the steps and offspring are counted from the
    system's pulses while an offspring is evaluated, a clock late (the pulses end long
    combinational paths, the walk's comparison; the counters' adders must not lengthen them).
    Without it every run is simulated from reset: ``add`` adds a run's steps at once.

    Parameters
    ----------
    incremental : bool
        The system has the incremental evaluation's pulses.

    Members
    -------
    clear : In(1)
        All counters to 0 (a new evolution; wins over counting).
    counting : In(1)
        The evolution runs: count this clock.
    evaluating : In(1)
        An offspring is being evaluated (its pulses count).
    pulse_stepped, pulse_neutral, pulse_resumed : In(1)
        Only with ``incremental``: the system's pulses.
    add : In(1); amount : In(32)
        Only without ``incremental``: add ``amount`` steps on this clock.
    cycles : Out(64); steps : Out(64); neutral, resumed : Out(32)
    """

    def __init__(self, *, incremental):
        self._incremental = bool(incremental)
        lines = ({"pulse_stepped": In(1), "pulse_neutral": In(1), "pulse_resumed": In(1)}
                 if incremental else {"add": In(1), "amount": In(32)})
        super().__init__({
            "clear":      In(1),
            "counting":   In(1),
            "evaluating": In(1),
            **lines,
            "cycles":     Out(64),
            "steps":      Out(64),
            "neutral":    Out(32),
            "resumed":    Out(32),
        })

    def elaborate(self, platform):
        m = Module()
        with m.If(self.counting):
            m.d.sync += self.cycles.eq(self.cycles + 1)
        if self._incremental:
            pulses = Signal(3, name="pulses")
            m.d.sync += pulses.eq(Cat(self.pulse_stepped, self.pulse_neutral, self.pulse_resumed)
                                  & self.evaluating.replicate(3))
            for k, counter in enumerate((self.steps, self.neutral, self.resumed)):
                with m.If(self.counting & pulses[k]):
                    m.d.sync += counter.eq(counter + 1)
        else:
            with m.If(self.add):
                m.d.sync += self.steps.eq(self.steps + self.amount)
        with m.If(self.clear):
            m.d.sync += [counter.eq(0) for counter in
                         (self.cycles, self.steps, self.neutral, self.resumed)]
        return m
