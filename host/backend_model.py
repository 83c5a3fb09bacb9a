"""The bit-exact model backend of the control program: the hardware's blocks as Python models.

Each command acts at once (a command takes no simulated time here); the simulation-complete wait
runs a whole evaluation. The controller is the vFPGA's equivalent lookup table, rebuilt whenever
the offspring changes: the state word is always one-hot, so the table gives exactly the motor
bit the circuit computes (:mod:`sim.vfpga_fast` is tested equal to the clear evaluator).
"""

import numpy as np

from sim.beam_fast import table_fitness
from sim.beam_model import BeamModel, decode_sensor_word
from sim.ga_model import GAUnitModel
from sim.lfsr_model import LFSRModel
from sim.vfpga_fast import equivalent_table

from .control import Hardware, Observation

__all__ = ["ModelSystem"]


class ModelSystem(Hardware):
    """A whole system (GA units + LFSR + vFPGA + beam simulator) as bit-exact models."""

    def __init__(self, spec):
        self.spec = spec
        self.lfsr = LFSRModel()
        self.units = [GAUnitModel(spec.unit_length, spec.pos_width, self.lfsr,
                                  rate_from_chromosome=spec.rate_from_chromosome)
                      for _ in range(spec.units)]
        self.beam = BeamModel(spec.beam)
        self.rate = 1
        self.single = False
        self.state_word = self.beam.word
        self.unit = 0
        self.ser_index = 0
        self._table = None
        self.fitness = 0

    # The vFPGA: its equivalent table, for the current offspring.
    @property
    def table(self):
        if self._table is None:
            config = self.spec.vfpga_config([u.offspring for u in self.units])
            self._table = equivalent_table(self.spec.arch, config)
        return self._table

    def _motor(self, word):
        ball, speed, beam = decode_sensor_word(word)
        return int(self.table[ball, beam, speed])

    async def load_seed(self, state):
        self.lfsr.load(state)

    async def pulse(self, line):
        if line == "ga_reset":
            for unit in self.units:
                unit.reset()
            self._table = None
        elif line == "mutate":
            for unit in self.units:
                unit.mutate(self.rate)
            self._table = None
        elif line == "replace":
            for unit in self.units:
                unit.replace()
        elif line == "sim_reset":
            self.beam.reset()
            self.fitness = 0
            if not self.single:             # full speed: the whole evaluation, at once
                self.fitness = table_fitness(self.spec.beam, self.table)
        elif line == "strobe":
            if self.single:
                self.beam.step(self._motor(self.beam.word))
                self.fitness = self.beam.fitness
        elif line == "ser_reset":
            self.ser_index = 0
        elif line == "ser_clk":
            self.ser_index = min(self.ser_index + 1, self.spec.unit_length)
        else:
            raise ValueError(f"unknown control line {line!r}")

    async def set_rate(self, rate):
        if rate not in (1, 2, 3, 4):
            raise ValueError(f"mutation rate must be 1..4, not {rate!r}")
        self.rate = rate

    async def set_single_step(self, on):
        self.single = bool(on)

    async def wait_ga_ready(self):
        return

    async def wait_done(self):
        return

    async def read_fitness(self):
        return self.fitness

    async def select_unit(self, unit):
        if not 0 <= unit < len(self.units):
            raise ValueError(f"no GA unit {unit}")
        self.unit = unit

    async def read_ser_data(self):
        parent = self.units[self.unit].parent
        return int(parent[self.ser_index]) if self.ser_index < len(parent) else 0

    async def write_state(self, word):
        self.state_word = word

    async def read_motor(self):
        return self._motor(self.state_word)

    async def observe(self):
        s = self.beam.state
        return Observation(self.beam.fitness, s.x, s.v, s.b, self.beam.word,
                           self._motor(self.beam.word), int(self.beam.done))
