"""The bit-exact model backend: a whole system's blocks as Python models behind its ports.

A command acts at the rising edge of its line, on the next tick, as in the hardware; ticks take
no simulated time (the model counts no clocks). A simulation reset at full speed runs the whole
evaluation at once, so the wait for ``done`` returns at once. The controller is the vFPGA's
equivalent lookup table (or the RAM table's own bits), rebuilt whenever the offspring changes:
the state word is always one-hot, so the table gives exactly the motor bit the circuit computes
(:mod:`evohw.sim.vfpga.fast` is tested equal to the clear evaluator).

With the incremental evaluation the system has the unit's model
(:class:`evohw.sim.beam.incremental_unit.IncrementalUnitModel`): ``sim_resume`` evaluates the
offspring against the parent's record, ``accept`` makes the last run the parent's, and
``start_step`` shows where the last evaluation's simulation began. Its pulses (``stepped``,
``neutral``, ``resumed``) read 0: the model takes no clocks for them to be high in.
"""

from amaranth.lib import wiring

from evohw.hdl.layouts import beam_state_bits
from evohw.hdl.systems.signature import system_signature
from evohw.host.access.base import Access
from evohw.params.ga import rate_from_lines
from evohw.params.systems import evaluation_for
from evohw.sim.beam.fast import table_fitness
from evohw.sim.beam.incremental_unit import IncrementalUnitModel
from evohw.sim.beam.model import BeamModel, decode_sensor_word
from evohw.sim.ga.lfsr import LFSRModel
from evohw.sim.ga.unit import GAUnitModel
from evohw.sim.vfpga.ram_table import controller_table

__all__ = ["ModelAccess"]



class ModelAccess(Access):
    """A system (GA units + LFSR + vFPGA + beam simulator) as bit-exact models.

    Parameters
    ----------
    spec : evohw.params.systems.SystemSpec
    evaluation : str or None
        ``"incremental"`` (the system has the incremental evaluation unit) or ``"plain"``;
        None: incremental where the system allows it
        (:func:`evohw.params.systems.evaluation_for`).
    """

    def __init__(self, spec, evaluation=None):
        self.spec = spec
        self.evaluation = evaluation_for(spec, evaluation)
        self.incremental = self.evaluation == "incremental"
        self.signature = system_signature(spec, self.incremental)
        self.unit = IncrementalUnitModel(spec.beam) if self.incremental else None
        self._start_step = 0
        self._inputs = {name: 0 for name, member in self.signature.members.items()
                        if member.flow == wiring.In}
        self._before = dict(self._inputs)          # input levels at the last tick
        self.lfsr = LFSRModel()
        self.units = [GAUnitModel(spec.unit_length, spec.pos_width, self.lfsr,
                                  rate_from_chromosome=spec.rate_from_chromosome)
                      for _ in range(spec.units)]
        self.beam = BeamModel(spec.beam)
        self.ser_index = 0
        self._fitness = 0                          # of the last full-speed evaluation
        self._evaluated = False
        self._table = None
        # What each command line does at its rising edge.
        self._on_rise = {
            "seed_load": lambda: self.lfsr.load(self._inputs["seed"]),
            "ga_reset":  self._ga_reset,
            "mutate":    self._mutate,
            "replace":   self._replace,
            "sim_reset": self._sim_reset,
            "sim_resume": self._sim_resume,
            "accept":    self._accept,
            "strobe":    self._strobe,
            "ser_reset": self._ser_reset,
            "ser_clk":   self._ser_clk,
        }

    # -- the vFPGA: its equivalent table, for the current offspring ------------------------------

    @property
    def table(self):
        if self._table is None:
            config = self.spec.vfpga_config([u.offspring for u in self.units])
            self._table = controller_table(self.spec.controller, config)
        return self._table

    def _motor(self, word):
        ball, speed, beam = decode_sensor_word(word)
        return int(self.table[ball, beam, speed])

    # -- commands -----------------------------------------------------------------------------

    def _ga_reset(self):
        for unit in self.units:
            unit.reset()
        self._table = None

    def _mutate(self):
        rate = rate_from_lines(self._inputs.get("rate", 0))
        for unit in self.units:
            unit.mutate(rate)
        self._table = None

    def _replace(self):
        for unit in self.units:
            unit.replace()

    def _single(self):
        return bool(self._inputs.get("single", 0))

    def _sim_reset(self):
        self.beam.reset()
        self._evaluated = not self._single()
        self._start_step = 0
        if self._evaluated:                       # full speed: the whole evaluation, at once
            if self.unit is not None:             # the unit records the run from reset
                self._fitness = self.unit.run_from_reset(self._flat_table()).fitness
            else:
                self._fitness = table_fitness(self.spec.beam, self.table)

    def _flat_table(self):
        return self.table.reshape(-1)

    def _sim_resume(self):
        if self._single():
            raise RuntimeError(f"{self.spec.name} model: sim_resume in single-step mode (the "
                               f"unit evaluates at full speed; a replay starts with sim_reset)")
        identical = all(list(u.offspring) == list(u.parent) for u in self.units)
        outcome = self.unit.resume(self._flat_table(), identical)
        self._evaluated = True
        self._fitness, self._start_step = outcome.fitness, outcome.start_step

    def _accept(self):
        self.unit.accept()

    def _strobe(self):
        if self._single():
            self.beam.step(self._motor(self.beam.word))

    def _ser_reset(self):
        self.ser_index = 0

    def _ser_clk(self):
        self.ser_index = min(self.ser_index + 1, self.spec.unit_length)

    def load_ga_state(self, lfsr, parents, offspring):
        self.lfsr.load(lfsr)
        for unit, parent, child in zip(self.units, parents, offspring, strict=True):
            unit.parent[:] = parent
            unit.offspring[:] = child
        self._table = None
        if self.unit is not None:
            # the unit's record of the parent is rebuilt by evaluating the parent once
            config = self.spec.vfpga_config([u.parent for u in self.units])
            self.unit.run_from_reset(controller_table(self.spec.controller, config).reshape(-1))
            self.unit.accept()

    # -- the ports ------------------------------------------------------------------------------

    def set(self, port, value):
        if port not in self._inputs:
            raise ValueError(f"{self.spec.name} has no input {port!r}")
        self._inputs[port] = value

    def get(self, port):
        full_speed = self._evaluated and not self._single()
        if port in ("ga_busy", "stepped", "neutral", "resumed"):
            return 0
        if port == "start_step":
            return self._start_step
        if port == "done":
            return int(full_speed or self.beam.done)
        if port == "fitness":
            return self._fitness if full_speed else self.beam.fitness
        if port == "ser_data":
            parent = self.units[self._inputs.get("ser_unit", 0)].parent
            return int(parent[self.ser_index]) if self.ser_index < len(parent) else 0
        if port == "state":
            return self._inputs["state"] if "state" in self._inputs else self.beam.word
        if port == "motor":
            return self._motor(self.get("state"))
        if port == "plant":
            state = self.beam.state
            return beam_state_bits(state.x, state.v, state.b)
        if port in self._inputs:
            return self._inputs[port]
        raise ValueError(f"{self.spec.name} has no port {port!r}")

    async def tick(self, n=1):
        # Levels are held over the n clocks: each line that went high acts once.
        for line, act in self._on_rise.items():
            if line in self._inputs and self._inputs[line] and not self._before[line]:
                act()
        self._before = dict(self._inputs)

    async def wait_until(self, port, value):
        if self.get(port) != value:
            raise RuntimeError(f"{self.spec.name} model: {port} is {self.get(port)} and nothing "
                               f"will change it to {value} without a command")
