"""A system's controller chromosome as a task of the software GA (thesis ch. 7 GA, the open
question of software vs hardware GA on the same simulation and controller).

The chromosome is the one the hardware GA evolves (383 bits for the reducing layer, 704 for the
fixed layer, 570 for the RAM table); its fitness is the ch.9 evaluation from reset, in ms, capped
at the system's target: exactly what the hardware (and the fast engine) measures, since a
controller's trajectory depends only on its equivalent table (:func:`table_fitness` of
:func:`evohw.sim.vfpga.fast.equivalent_tables`). The task follows the protocol of the software GA
(``shape``, ``cut_axes``, ``levels``, ``evaluate``, ``goal``, ``seconds``).
"""

import numpy as np

from evohw.params.controllers import get_controller, is_vfpga
from evohw.params.sensors import TABLE_SIZE
from evohw.sim.beam.fast import table_fitness
from evohw.sim.lut.beam import BeamTask
from evohw.sim.vfpga.fast import equivalent_tables

__all__ = ["ChromosomeTask"]


class ChromosomeTask:
    """The ch.9 task of a :class:`evohw.params.systems.SystemSpec` with a hardware simulation.

    Members
    -------
    shape : (L,)
        One chromosome: L bits (0/1, uint8).
    cut_axes : 1
        Two-point crossover cuts the bit string.
    levels : 2
        Genes are bits (bit-flip mutation).
    goal : int64 (1,)
        The system's target (ms): a chromosome that reaches it solves the task.
    """

    cut_axes = 1
    levels = 2
    #: the run record's kind (:class:`evohw.host.records.record.RunRecord`)
    record_kind = "swga"

    def __init__(self, spec):
        if not spec.hardware_simulation or spec.units != 1:
            raise ValueError(f"{spec.name}: the software GA runs on a ch.9 system (one "
                             f"controller, the simulation from reset)")
        self.spec = spec
        self.controller = get_controller(spec.controller)
        self.shape = (self.controller.length,)
        self.goal = np.array([spec.target_ms], np.int64)
        self._known = {}                    # packed table -> fitness (ms)

    def describe(self):
        return dict(plant="beam", task="ch9", system=self.spec.name,
                    controller=self.controller.name, length=self.controller.length,
                    target_ms=self.spec.target_ms, spec=self.spec.to_dict())

    def tables(self, population):
        """The equivalent tables, uint8 (P, 570), of a population (P, L)."""
        population = np.asarray(population, np.uint8)
        if population.ndim != 2 or population.shape[1] != self.controller.length:
            raise ValueError(f"a {self.controller.name} population has shape (P, "
                             f"{self.controller.length}), got {population.shape}")
        if is_vfpga(self.controller):
            return equivalent_tables(self.controller.name, population).reshape(-1, TABLE_SIZE)
        return population                   # the RAM table's chromosome is its table

    def evaluate(self, population):
        """ms balanced from reset, int64 (P, 1). A table met before is not simulated again (a
        converged population breeds many children with their parents' tables; the fitness is
        a function of the table), so this counts as an evaluation but costs a lookup."""
        tables = self.tables(population)
        out = np.empty((len(tables), 1), np.int64)
        for i, table in enumerate(tables):
            key = np.packbits(table).tobytes()
            fitness = self._known.get(key)
            if fitness is None:
                fitness = self._known[key] = table_fitness(self.spec.beam, table)
            out[i, 0] = fitness
        return out

    # scores are ms, as the beam's lookup-table task's
    seconds = staticmethod(BeamTask.seconds)
    start_seconds = staticmethod(BeamTask.start_seconds)
