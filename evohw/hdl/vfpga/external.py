"""A test harness around an external controller module: sensor word in, motor bit out."""

from amaranth.hdl import Instance, Module
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from evohw.hdl.layouts import SensorWord

__all__ = ["ExternalController"]


class ExternalController(wiring.Component):
    """Instantiates the Verilog module ``module`` (ports ``state[31:0]`` in, ``motor`` out, as
    written by ``evohw vfpga export``) and passes its ports through, so that a cocotb bench
    built from the design registry can drive a controller that Amaranth did not write (the
    module's Verilog file is given to the simulator beside this one).

    Parameters
    ----------
    module : str
        The instantiated module's name: a Verilog identifier other than ``TOP``.

    Members
    -------
    state : In(SensorWord)
    motor : Out(1)

    Raises
    ------
    ValueError
        ``module`` is not a usable Verilog identifier.
    """

    def __init__(self, module):
        if not isinstance(module, str) or not module.isidentifier() or module.upper() == "TOP":
            raise ValueError(f"module must be a Verilog identifier other than TOP, "
                             f"not {module!r}")
        self._module = module
        super().__init__({
            "state": In(SensorWord),
            "motor": Out(1),
        })

    @property
    def module(self):
        return self._module

    def elaborate(self, platform):
        m = Module()
        m.submodules.controller = Instance(self._module, i_state=self.state.as_value(),
                                           o_motor=self.motor)
        return m
