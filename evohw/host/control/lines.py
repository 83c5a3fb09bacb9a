"""The control-line protocol of a system, written once over an
:class:`evohw.host.access.base.Access` (docs/systems.md, Control lines).

The lines come from the system's ``wiring.Signature``; a line the system does not have, or one
used in the wrong direction, is refused with its name. Pulse shapes: a command line is high for
one clock and low for one; after ``sim_reset`` it stays low for the controller's latency + 1
clocks (``sim_resume`` too), and a single-step ``strobe`` is high and low for that long each, so that a pipelined
controller has answered the new state before anything samples its motor bit.
"""

from dataclasses import dataclass

from amaranth.hdl import Shape
from amaranth.lib import wiring

from evohw.hdl.layouts import beam_state_of
from evohw.params.ga import rate_to_lines
from evohw.sim.beam.model import decode_sensor_word

__all__ = ["SystemLines", "Observation"]


@dataclass
class Observation:
    """What the observation ports show (one replay row)."""
    ms: int
    x: int
    v: int
    b: int
    word: int
    motor: int
    done: int

    def row(self):
        ball, speed, beam = decode_sensor_word(self.word)
        return dict(ms=self.ms, x=self.x, v=self.v, b=self.b, ball=ball, speed=speed,
                    beam=beam, motor=self.motor, done=self.done)


class SystemLines:
    """A system's control and status lines as the control program uses them.

    Parameters
    ----------
    access : evohw.host.access.base.Access
    spec : evohw.params.systems.SystemSpec
    """

    def __init__(self, access, spec):
        self.access = access
        self.spec = spec
        self.controller_latency = spec.controller_latency
        self._shapes = {name: (member.flow, Shape.cast(member.shape))
                        for name, member in access.signature.members.items()}

    @property
    def cycles(self):
        """Clocks the backend has simulated (None for a backend without clocks)."""
        return self.access.cycles

    def has(self, port):
        return port in self._shapes

    def _port(self, port, flow=None):
        try:
            port_flow, shape = self._shapes[port]
        except KeyError:
            raise ValueError(f"{self.spec.name} has no line {port!r}") from None
        if flow is not None and port_flow != flow:
            raise ValueError(f"{self.spec.name}: {port!r} is not an "
                             f"{'input' if flow == wiring.In else 'output'}")
        return shape

    def _set(self, port, value):
        shape = self._port(port, wiring.In)
        if not 0 <= value < 1 << shape.width:
            raise ValueError(f"{self.spec.name}: {value!r} does not fit the {shape.width}-bit "
                             f"line {port!r}")
        self.access.set(port, value)

    def _get(self, port):
        shape = self._port(port)
        value = self.access.get(port)
        if shape.signed and value >> (shape.width - 1):
            value -= 1 << shape.width
        return value

    def pulse_shape(self, line):
        """(clocks high, clocks low) of a pulse on ``line``."""
        settle = self.controller_latency + 1
        if line == "strobe":
            return settle, settle
        if line in ("sim_reset", "sim_resume"):
            return 1, settle
        return 1, 1

    async def pulse(self, line):
        """One command: ``line`` high, then low."""
        if self._port(line, wiring.In).width != 1:
            raise ValueError(f"{self.spec.name}: {line!r} is not a one-bit command line")
        high, low = self.pulse_shape(line)
        self._set(line, 1)
        await self.access.tick(high)
        self._set(line, 0)
        await self.access.tick(low)

    async def load_seed(self, state):
        """Load the 32-bit LFSR state."""
        self._set("seed", state)
        await self.pulse("seed_load")

    async def set_rate(self, rate):
        """ch.9: the mutation rate (1..4) on the two rate lines."""
        self._set("rate", rate_to_lines(rate))

    async def set_single_step(self, on):
        """ch.9: single-step mode (on) or full speed (off)."""
        self._set("single", int(bool(on)))
        await self.access.tick(1)

    async def wait_ga_ready(self):
        await self.access.wait_until("ga_busy", 0)

    async def wait_done(self):
        """ch.9: return once the simulation is complete."""
        await self.access.wait_until("done", 1)

    async def read_fitness(self):
        return self._get("fitness")

    async def read_start_step(self):
        """Incremental evaluation: the step the last evaluation's simulation began at."""
        return self._get("start_step")

    async def select_unit(self, unit):
        """The GA unit the serial read-back lines talk to (a system with one unit has no
        select line: only unit 0 exists)."""
        units = self.spec.units
        if not 0 <= unit < units:
            raise ValueError(f"{self.spec.name} has {units} GA unit(s), not unit {unit}")
        if self.has("ser_unit"):
            self._set("ser_unit", unit)
            await self.access.tick(1)

    async def read_ser_data(self):
        return self._get("ser_data")

    async def write_state(self, word):
        """ch.8: the 32-bit state word on the vFPGA's inputs."""
        self._set("state", word)
        await self.access.settle()

    async def read_motor(self):
        return self._get("motor")

    async def observe(self):
        """ch.9: the observation ports."""
        x, v, b = beam_state_of(self._get("plant"))
        return Observation(self._get("fitness"), x, v, b, self._get("state"), self._get("motor"),
                           self._get("done"))
