"""Direct-Verilator backend of the control program: the Verilated system model, clocked from C++.

The same cycle-by-cycle protocol as :mod:`host.backend_cocotb` (inputs change between clocks,
one command per pulse, a wait for ``done`` clocks in C++ until it rises), without cocotb: the
fastest cycle-accurate backend, used by ``make sim``.
"""

from hdl.system_ch8 import SoftwareSimulationSystem
from hdl.system_ch9 import HardwareSimulationSystem
from sim.verilated_lib import build_model

from .control import Hardware, Observation

__all__ = ["VerilatedSystem", "system_component"]

_WAIT_LIMIT = 2**40


def system_component(spec):
    """The Amaranth toplevel of a system spec, and its Verilog module name."""
    if spec.hardware_simulation:
        return HardwareSimulationSystem(spec), "system_ch9"
    return SoftwareSimulationSystem(spec), "system_ch8"


class VerilatedSystem(Hardware):
    """A system's Verilated model behind the control program's interface."""

    def __init__(self, spec):
        self.spec = spec
        component, name = system_component(spec)
        self.model = build_model(component, name=name, design_key=spec.to_dict())
        self.controller_latency = spec.controller_latency

    @property
    def cycles(self):
        return self.model.cycles

    async def load_seed(self, state):
        self.model.set("seed", state)
        await self.pulse("seed_load")

    async def pulse(self, line):
        high, low = self._pulse_shape(line)
        self.model.set(line, 1)
        self.model.tick(high)
        self.model.set(line, 0)
        self.model.tick(low)

    async def set_rate(self, rate):
        if rate not in (1, 2, 3, 4):
            raise ValueError(f"mutation rate must be 1..4, not {rate!r}")
        self.model.set("rate", rate - 1)

    async def set_single_step(self, on):
        self.model.set("single", int(bool(on)))
        self.model.tick(1)

    async def wait_ga_ready(self):
        while self.model.get("ga_busy"):
            self.model.tick(1)

    async def wait_done(self):
        self.model.run_until("done", _WAIT_LIMIT)

    async def read_fitness(self):
        return self.model.get("fitness")

    async def select_unit(self, unit):
        if self.spec.hardware_simulation:
            if unit != 0:
                raise ValueError(f"{self.spec.name} has one GA unit, not unit {unit}")
            return
        self.model.set("ser_unit", unit)
        self.model.tick(1)

    async def read_ser_data(self):
        return self.model.get("ser_data")

    async def write_state(self, word):
        self.model.set("state", word)

    async def read_motor(self):
        return self.model.get("motor")

    async def observe(self):
        m = self.model
        return Observation(m.get("fitness"), m.get_signed("x"), m.get_signed("v"),
                           m.get_signed("b"), m.get("state"), m.get("motor"), m.get("done"))
