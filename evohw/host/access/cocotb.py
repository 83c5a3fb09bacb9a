"""cocotb backend: the generated Verilog of a system, cycle-accurately, inside the simulator.

The clock runs in C (``impl="gpi"``); Python wakes only to drive a line or when a status line it
waits on changes (``done`` rising: one wake per fitness evaluation), never per simulation step.
Inputs are driven and outputs sampled at falling edges, half a clock away from the rising edges
where the design samples and updates.
"""

import cocotb
from amaranth.hdl import Shape
from amaranth.lib import wiring
from cocotb.simtime import get_sim_time
from cocotb.triggers import FallingEdge, RisingEdge

from evohw.hdl.systems.signature import system_signature
from evohw.host.access.base import Access
from evohw.params.systems import evaluation_for
from evohw.sim.testbenches.tb import TB, uint

__all__ = ["CocotbAccess"]

_PERIOD_NS = 20            # a 50 MHz system clock, as on the thesis' board


class CocotbAccess(Access):
    """A system toplevel under cocotb.

    Parameters
    ----------
    dut : cocotb handle of the system toplevel
    spec : evohw.params.systems.SystemSpec
    evaluation : str or None
        How the toplevel was built: "incremental" (with the incremental evaluation unit) or
        "plain"; None: incremental wherever the system allows it
        (:func:`evohw.params.systems.evaluation_for`), as the engines build it.
    """

    def __init__(self, dut, spec, evaluation=None):
        self.dut = dut
        self.spec = spec
        self.evaluation = evaluation_for(spec, evaluation)
        self.signature = system_signature(spec, self.evaluation == "incremental")
        self.tb = TB(dut, _PERIOD_NS, impl="gpi")
        self._waves = None                  # (task, stop flag) of a dump under way

    async def start(self):
        """Start the clock and apply the domain reset, every input low."""
        await self.tb.start(**{name: 0 for name, member in self.signature.members.items()
                               if member.flow == wiring.In})

    @property
    def cycles(self):
        return int(get_sim_time("ns")) // _PERIOD_NS

    def set(self, port, value):
        getattr(self.dut, port).value = value

    def get(self, port):
        return uint(getattr(self.dut, port))

    def start_waves(self, path, max_clocks):
        """Sample every top-level port at each falling clock edge into a VCD file (pyvcd): the
        system's boundary, whatever the simulator, only while the window is open."""
        self.stop_waves()
        stop = []
        self._waves = (cocotb.start_soon(self._dump_ports(path, max_clocks, stop)), stop)

    def stop_waves(self):
        if self._waves is not None:
            self._waves[1].append(True)

    async def finish_waves(self):
        if self._waves is not None:
            task, stop = self._waves
            stop.append(True)
            await task
            self._waves = None

    async def _dump_ports(self, path, max_clocks, stop):
        from vcd import VCDWriter
        ports = [(name, Shape.cast(member.shape).width)
                 for name, member in self.signature.members.items()]
        with open(path, "w") as f, VCDWriter(f, timescale="1 ns", version="evohw") as vcd:
            handles = [(getattr(self.dut, name),
                        vcd.register_var("system", name, "wire", size=width))
                       for name, width in ports]
            for _ in range(max_clocks):
                if stop:
                    break
                t = int(get_sim_time("ns"))
                for handle, var in handles:
                    vcd.change(var, t, uint(handle))
                await self.tb.falling

    async def tick(self, n=1):
        await self.tb.clocks(n)

    async def wait_until(self, port, value):
        handle = getattr(self.dut, port)
        if Shape.cast(self.signature.members[port].shape).width == 1:
            # One wake: on the line's own edge, then at the next falling clock edge.
            if uint(handle) != value:
                await (RisingEdge if value else FallingEdge)(handle)
                await self.tb.falling
        while uint(handle) != value:
            await self.tb.falling

    async def settle(self):
        await self.tb.falling               # a clock for the written state to reach the vFPGA
