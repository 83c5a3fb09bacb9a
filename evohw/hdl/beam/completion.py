"""Simulation-complete unit: the evaluation is over at an end-stop or at the fitness cap."""

from amaranth.hdl import Module
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

__all__ = ["CompletionUnit"]


class CompletionUnit(wiring.Component):
    """Combinational: ``done = finished | (fitness >= max_fitness)``.

    Parameters
    ----------
    max_fitness : int
        Fitness cap in steps (ms), 1 .. 2^32-1.

    Members
    -------
    finished : In(1)
        The ball is beyond an end-stop.
    fitness : In(32)
    capped : Out(1)
        The fitness reached the cap.
    done : Out(1)
    """

    def __init__(self, max_fitness):
        if not isinstance(max_fitness, int) or not 0 < max_fitness < 2**32:
            raise ValueError(f"max_fitness must be an integer in 1..2^32-1, not {max_fitness!r}")
        self._max_fitness = max_fitness
        super().__init__({
            "finished": In(1),
            "fitness":  In(32),
            "capped":   Out(1),
            "done":     Out(1),
        })

    @property
    def max_fitness(self):
        return self._max_fitness

    def elaborate(self, platform):
        m = Module()
        m.d.comb += [
            self.capped.eq(self.fitness >= self._max_fitness),
            self.done.eq(self.finished | self.capped),
        ]
        return m
