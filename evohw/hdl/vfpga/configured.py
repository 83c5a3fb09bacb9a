"""A virtual FPGA with its configuration folded in: one evolved controller as a circuit."""

from amaranth.hdl import Const, Module
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from evohw.hdl.layouts import SensorWord
from evohw.hdl.vfpga.fixed import fixed_network
from evohw.hdl.vfpga.reducing import reducing_network
from evohw.params.vfpga import FIXED, MOTOR_BIT, get_architecture

__all__ = ["ConfiguredVFPGA"]


class ConfiguredVFPGA(wiring.Component):
    """The vFPGA of ``arch`` with its ``config`` port tied to a constant chromosome
    (docs/artefacts.md, Export): the same LE network as :class:`~evohw.hdl.vfpga.fixed.
    FixedLayerVFPGA` / :class:`~evohw.hdl.vfpga.reducing.ReducingLayerVFPGA` (combinational), built
    by the same function, so that Yosys can fold the multiplexers and functions of the
    configuration away and keep only the evolved circuit.

    Parameters
    ----------
    arch : evohw.params.vfpga.Architecture or str
        ``"fixed"`` or ``"reducing"``.
    config : int
        The value of the generic design's ``config`` port: bit ``i`` is chromosome bit ``i``
        (:func:`evohw.sim.vfpga.codec.bits_to_int`).

    Members
    -------
    state : In(SensorWord)
        The 32-bit sensor word.
    motor : Out(1)
        Motor direction (the reducing layer's output bit :data:`evohw.params.vfpga.MOTOR_BIT`).

    Raises
    ------
    ValueError
        Unknown architecture, or ``config`` does not fit its chromosome length.
    TypeError
        ``config`` is not an integer.
    """

    def __init__(self, arch, config):
        self._arch = get_architecture(arch)
        if isinstance(config, bool) or not isinstance(config, int):
            raise TypeError(f"config must be an int (the config port's value), not {config!r}")
        if not 0 <= config < 1 << self._arch.length:
            raise ValueError(f"config must be in 0 .. 2**{self._arch.length} - 1 for the "
                             f"{self._arch.name} layer, not {config:#x}")
        self._config = config
        super().__init__({
            "state": In(SensorWord),
            "motor": Out(1),
        })

    @property
    def arch(self):
        """The architecture (:mod:`evohw.params.vfpga`)."""
        return self._arch

    @property
    def config(self):
        """The configuration constant (chromosome bit ``i`` is bit ``i``)."""
        return self._config

    @property
    def latency(self):
        """Clocks from ``state`` to ``motor``: 0 (combinational)."""
        return 0

    def elaborate(self, platform):
        m = Module()
        state = self.state.as_value()
        config = Const(self._config, self._arch.length)
        if self._arch is FIXED:
            m.d.comb += self.motor.eq(fixed_network(m, state, config))
        else:
            m.d.comb += self.motor.eq(reducing_network(m, state, config)[MOTOR_BIT])
        return m
