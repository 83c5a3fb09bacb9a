"""cocotb backend of the control program: the generated Verilog of a system, cycle-accurately.

The clock runs in C (``Clock(impl="gpi")``); Python wakes only to drive a control line or when
a status line it waits on changes (``done`` rising: one wake per fitness evaluation), never per
simulation step. Inputs are driven and outputs sampled at falling edges, half a clock away from
the rising edges where the design samples and updates.
"""

from cocotb.clock import Clock
from cocotb.triggers import ClockCycles, FallingEdge, RisingEdge

from .control import Hardware, Observation

__all__ = ["CocotbSystem"]

_PERIOD_NS = 20            # a 50 MHz system clock, as on the thesis' board


class CocotbSystem(Hardware):
    """A system toplevel under cocotb.

    Parameters
    ----------
    dut : cocotb handle of the system toplevel
    spec : sim.systems.SystemSpec
    """

    def __init__(self, dut, spec):
        self.dut = dut
        self.spec = spec
        self.controller_latency = spec.controller_latency
        self._lines = ["seed_load", "ga_reset", "mutate", "replace", "ser_reset", "ser_clk"]
        if spec.hardware_simulation:
            self._lines += ["sim_reset", "single", "strobe"]
        else:
            self._lines += ["ser_unit"]

    @property
    def cycles(self):
        from cocotb.simtime import get_sim_time
        return int(get_sim_time("ns")) // _PERIOD_NS

    async def start(self):
        """Start the clock and apply the domain reset (two clocks), lines low."""
        dut = self.dut
        Clock(dut.clk, _PERIOD_NS, unit="ns", impl="gpi").start(start_high=False)
        for name in self._lines:
            getattr(dut, name).value = 0
        if self.spec.hardware_simulation:
            dut.rate.value = 0
        else:
            dut.state.value = 0
        dut.rst.value = 1
        await ClockCycles(dut.clk, 2)
        dut.rst.value = 0
        await FallingEdge(dut.clk)

    async def _clocks(self, n):
        for _ in range(n):
            await FallingEdge(self.dut.clk)

    async def load_seed(self, state):
        self.dut.seed.value = state
        await self.pulse("seed_load")

    async def pulse(self, line):
        if line not in self._lines:
            raise ValueError(f"{self.spec.name} has no control line {line!r}")
        high, low = self._pulse_shape(line)
        getattr(self.dut, line).value = 1
        await self._clocks(high)
        getattr(self.dut, line).value = 0
        await self._clocks(low)

    async def set_rate(self, rate):
        if rate not in (1, 2, 3, 4):
            raise ValueError(f"mutation rate must be 1..4, not {rate!r}")
        self.dut.rate.value = rate - 1

    async def set_single_step(self, on):
        self.dut.single.value = int(bool(on))
        await self._clocks(1)

    async def wait_ga_ready(self):
        while int(self.dut.ga_busy.value):
            await FallingEdge(self.dut.clk)

    async def wait_done(self):
        if not int(self.dut.done.value):
            await RisingEdge(self.dut.done)
            await FallingEdge(self.dut.clk)

    async def read_fitness(self):
        return self.dut.fitness.value.to_unsigned()

    async def select_unit(self, unit):
        if self.spec.hardware_simulation:
            if unit != 0:
                raise ValueError(f"{self.spec.name} has one GA unit, not unit {unit}")
            return
        self.dut.ser_unit.value = unit
        await self._clocks(1)

    async def read_ser_data(self):
        return int(self.dut.ser_data.value)

    async def write_state(self, word):
        self.dut.state.value = word
        await FallingEdge(self.dut.clk)        # combinational vFPGA: settled by now

    async def read_motor(self):
        return int(self.dut.motor.value)

    async def observe(self):
        d = self.dut
        return Observation(d.fitness.value.to_unsigned(), d.x.value.to_signed(),
                           d.v.value.to_signed(), d.b.value.to_signed(),
                           d.state.value.to_unsigned(), int(d.motor.value), int(d.done.value))
