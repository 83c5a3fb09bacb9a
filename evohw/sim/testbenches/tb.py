"""The one test-bench helper every cocotb bench uses: the clock, the domain reset, port values.

Amaranth's ``sync`` domain exports ``clk`` and a synchronous active-high ``rst``; every bench
drives its inputs and samples its outputs at falling edges, half a clock away from the rising
edges where the design samples and updates.
"""

import cocotb
from cocotb.clock import Clock
from cocotb.handle import Immediate
from cocotb.triggers import ClockCycles, FallingEdge
from cocotb.types import Logic

from evohw.hdl.layouts import beam_state_of

__all__ = ["TB", "uint", "signed", "beam_state", "immediate_writer"]


def uint(handle):
    """A port's value as an unsigned integer (1-bit ports hold a ``Logic``)."""
    value = handle.value
    return int(value) if isinstance(value, Logic) else value.to_unsigned()


def signed(handle):
    """A port's value as a signed integer."""
    return handle.value.to_signed()


def beam_state(handle):
    """A :data:`~evohw.hdl.layouts.BeamState` port's value as ``(x, v, b)``."""
    return beam_state_of(uint(handle))


class TB:
    """Owns a design's clock and reset.

    Parameters
    ----------
    dut : cocotb handle of the toplevel
    period_ns : int
        Clock period.
    impl : "py" or "gpi"
        Where the clock is generated: in Python (a wake per edge) or in C (``impl="gpi"``, for
        long runs that wait on status lines).
    """

    def __init__(self, dut, period_ns=10, *, impl="py"):
        self.dut = dut
        self.period_ns = period_ns
        self.impl = impl
        self.falling = FallingEdge(dut.clk)

    async def start(self, **inputs):
        """Start the clock, set ``inputs`` (port name -> value), hold the domain reset for two
        edges; returns at a falling edge (clock low)."""
        Clock(self.dut.clk, self.period_ns, unit="ns", impl=self.impl).start(start_high=False)
        for name, value in inputs.items():
            getattr(self.dut, name).value = value
        await self.cycle_reset()

    async def cycle_reset(self):
        """The domain reset: ``rst`` high for two clocks, then low at a falling edge."""
        self.dut.rst.value = 1
        await ClockCycles(self.dut.clk, 2)
        self.dut.rst.value = 0
        await self.falling

    async def clocks(self, n=1):
        """Wait ``n`` falling edges."""
        for _ in range(n):
            await self.falling


def immediate_writer():
    """``write(handle, value)`` for this simulator: immediate writes on Verilator (2-3x faster
    than scheduled ones); scheduled writes elsewhere (Icarus does not propagate an immediate
    write on an input net through continuous assignments)."""
    if cocotb.SIM_NAME.lower().startswith("verilator"):
        def write(handle, value):
            handle.set(Immediate(value))
    else:
        def write(handle, value):
            handle.value = value
    return write
