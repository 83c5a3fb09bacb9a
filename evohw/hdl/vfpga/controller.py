"""What every evolvable controller block has in common: the 32-bit sensor word and the
configuration (the chromosome) in, the motor bit out, and the layout of that configuration."""

from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from evohw.hdl.layouts import SensorWord

__all__ = ["Controller"]


class Controller(wiring.Component):
    """A controller block: the virtual FPGAs and the RAM table.

    Parameters
    ----------
    arch : a layout of :mod:`evohw.params.controllers`
        Its ``length`` is the configuration's width.
    members : dict, optional
        Further ports, placed between ``config`` and ``motor`` (fault masks, the reducing
        layer's ``out``).

    Members
    -------
    state : In(SensorWord)
    config : In(arch.length)
    motor : Out(1)
    arch
        The chromosome layout.
    latency : int
        Clocks from ``state``/``config`` to ``motor``: 0 unless a subclass says otherwise.
    """

    latency = 0

    def __init__(self, arch, members=None):
        self._arch = arch
        super().__init__({
            "state":  In(SensorWord),
            "config": In(arch.length),
            **(members or {}),
            "motor":  Out(1),
        })

    @property
    def arch(self):
        return self._arch
