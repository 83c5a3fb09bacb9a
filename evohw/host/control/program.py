"""The control program (the thesis' NIOS program), written once over a system's lines.

:class:`ControlProgram` runs the evolution on a :class:`evohw.host.control.lines.SystemLines`, which
speaks the control-line protocol over any backend (:mod:`evohw.host.access`): the bit-exact model,
cocotb on the RTL, the Verilated model driven directly. So the same code, and for the same seed
the same per-generation log, comes out of every backend.

Per generation (docs/systems.md, Control program)::

    mutate -> reset simulation -> run -> read fitness -> replace if fitness >= best
           -> (ch.9) set the rate from the best fitness -> report

On a system with the incremental evaluation unit (its lines ``sim_resume`` and ``accept``),
every offspring after generation 0 is evaluated with ``sim_resume`` instead of a reset: the
unit hands back the parent's result or simulates from the divergence (docs/incremental.md),
and each accepted run is made the parent's with ``accept``. Generation 0 and the replay run
from reset. The program counts the steps simulated (from ``start_step``) and the offspring
whose run was the parent's (neutral) or resumed, as the fast engine's shortcuts do.

Generation 0 evaluates the random chromosome the GA reset made (offspring = parent), so the
best fitness starts from a measured value; a run of G generations is generation 0 and G
mutate-and-evaluate generations (G + 1 evaluations). At the target the program reads the
chromosome back serially, checks it against a shadow copy of the GA it kept from its own
commands (the model's parent), and replays the final run state by state.
"""

import time

import numpy as np

from evohw.host.control.lines import Observation, SystemLines
from evohw.params.ga import ch9_rate, rate_from_bits, state_from_seed
from evohw.sim.beam.model import BeamModel
from evohw.sim.ga.lfsr import LFSRModel
from evohw.sim.ga.unit import GAUnitModel

__all__ = ["ControlProgram", "ReadbackMismatch", "LOG_FIELDS", "comparable"]

#: Fields of a log entry that must agree between backends (all but the wall time).
LOG_FIELDS = ("generation", "fitness", "accepted", "best", "rate")


def comparable(entries):
    """Log entries without their wall-clock fields: equal across backends for one seed."""
    return [{k: e[k] for k in LOG_FIELDS} for e in entries]


class ReadbackMismatch(RuntimeError):
    """The chromosome read back from the hardware is not the model's parent."""


class ControlProgram:
    """Runs an evolution on a system's lines.

    Parameters
    ----------
    access : evohw.host.access.base.Access
        The system under one backend; the program talks to it through
        :class:`evohw.host.control.lines.SystemLines`.
    spec : evohw.params.systems.SystemSpec
    seed : int
        User seed; the LFSR starts at ``state_from_seed(seed)``.
    target_ms : int
        Stop when the best fitness reaches this (default: the system's cap).
    max_generations : int or None
        Stop after this many mutate-and-evaluate generations after generation 0 even if the
        target is not met.
    on_generation : callable(dict) or None
        Called with each log entry as it is made.
    should_stop : callable() -> bool, or None
        Asked after every generation; when it says yes the evolution ends there (a safe point:
        the GA holds a whole generation's state) and :attr:`interrupted` is set.
    """

    def __init__(self, access, spec, *, seed, target_ms=None, max_generations=None,
                 on_generation=None, should_stop=None):
        self.lines = SystemLines(access, spec)
        self.spec = spec
        self.seed = seed
        self.target_ms = spec.target_ms if target_ms is None else target_ms
        if not 0 < self.target_ms <= spec.target_ms:
            raise ValueError(f"target_ms must be in 1..{spec.target_ms} for {spec.name}, "
                             f"not {self.target_ms}")
        self.max_generations = max_generations
        self.on_generation = on_generation
        self.should_stop = should_stop
        self.interrupted = False
        self._wall_before = 0.0                # wall time of earlier sessions of a resumed run
        # The shadow GA: what the hardware's GA must hold, given the commands we sent.
        self.shadow_lfsr = LFSRModel()
        self.shadow = [GAUnitModel(spec.unit_length, spec.pos_width, self.shadow_lfsr,
                                   rate_from_chromosome=spec.rate_from_chromosome)
                       for _ in range(spec.units)]
        self.log = []
        self.best = None
        self.incremental = self.lines.has("sim_resume")
        #: steps simulated, and offspring whose run was the parent's or was resumed (None:
        #: unknown, a run resumed from a checkpoint that did not keep them)
        self.counters = dict(steps_simulated=0, neutral_offspring=0, resumed_offspring=0)

    # -- GA commands, mirrored on the shadow ----------------------------------------------------

    async def _ga_reset(self):
        await self.lines.pulse("ga_reset")
        await self.lines.wait_ga_ready()
        for unit in self.shadow:
            unit.reset()

    async def _mutate(self, rate):
        if not self.spec.rate_from_chromosome:
            await self.lines.set_rate(rate)
        await self.lines.pulse("mutate")
        await self.lines.wait_ga_ready()
        for unit in self.shadow:
            unit.mutate(rate)

    async def _replace(self):
        await self.lines.pulse("replace")
        for unit in self.shadow:
            unit.replace()

    def _rate(self):
        """The rate the next mutation uses (ch.8: the units' own encoded rates)."""
        if self.spec.rate_from_chromosome:
            return [rate_from_bits(u.parent) for u in self.shadow]
        return ch9_rate(self.best)

    # -- evaluation ---------------------------------------------------------------------------

    async def evaluate(self, trace=None, *, resume=False):
        """One fitness evaluation of the current offspring, from the reset state or (with
        ``resume``, on a system with the incremental evaluation unit) against the parent's
        record; the steps it simulated are counted.

        ch.9: the hardware simulates; we wait for completion. ch.8: this program simulates the
        beam in 1-ms steps, writing the state word and reading the motor bit each step.
        ``trace`` (a list) receives the rows of the software simulation (ch.8 only).
        """
        if self.spec.hardware_simulation:
            await self.lines.pulse("sim_resume" if resume else "sim_reset")
            await self.lines.wait_done()
            fitness = await self.lines.read_fitness()
            start = await self.lines.read_start_step() if resume else 0
            self._count(fitness - start, resume)
            return fitness
        beam = BeamModel(self.spec.beam)
        while True:
            await self.lines.write_state(beam.word)
            motor = await self.lines.read_motor()
            if trace is not None:
                s = beam.state
                trace.append(Observation(beam.fitness, s.x, s.v, s.b, beam.word, motor,
                                         int(beam.done)).row())
            if beam.done:
                self._count(beam.fitness, False)
                return beam.fitness
            beam.step(motor)

    def _count(self, simulated, resumed):
        if self.counters is None:
            return
        self.counters["steps_simulated"] += simulated
        if resumed:
            self.counters["resumed_offspring" if simulated else "neutral_offspring"] += 1

    async def _accept(self, generation):
        """The offspring just evaluated is the new parent: the unit's record too (generation 0
        included), then the GA's."""
        if self.incremental:
            await self.lines.pulse("accept")
        if generation:
            await self._replace()

    # -- the evolution --------------------------------------------------------------------------

    def _record(self, generation, fitness, accepted, rate, t0):
        entry = dict(generation=generation, fitness=int(fitness), accepted=bool(accepted),
                     best=int(self.best), rate=rate,
                     wall_s=round(self._wall_before + time.perf_counter() - t0, 6))
        self.log.append(entry)
        if self.on_generation is not None:
            self.on_generation(entry)
        return entry

    def _finished(self):
        generation = self.log[-1]["generation"]
        return (self.best >= self.target_ms
                or (self.max_generations is not None and generation >= self.max_generations))

    async def evolve(self, resume_from=None):
        """Run generations until the target (or ``max_generations``, or ``should_stop``);
        returns the log. ``resume_from`` is ``(state, log)`` of an interrupted run
        (:meth:`state_dict` and its log entries): the GA state is loaded into the backend,
        which must be able to take it (the model), and the run goes on from there."""
        t0 = time.perf_counter()
        if resume_from is not None:
            self._load_state(*resume_from)
        else:
            state = state_from_seed(self.seed)
            await self.lines.load_seed(state)
            self.shadow_lfsr.load(state)
            await self._ga_reset()
            self.best = await self.evaluate()                # generation 0: the random parent
            await self._accept(0)
            self._record(0, self.best, True, None, t0)
        generation = self.log[-1]["generation"]
        while not self._finished():
            if self.should_stop is not None and self.should_stop():
                self.interrupted = True
                break
            generation += 1
            rate = self._rate()
            await self._mutate(rate)
            fitness = await self.evaluate(resume=self.incremental)
            accepted = fitness >= self.best                  # equal fitness is accepted too
            if accepted:
                await self._accept(generation)
                self.best = fitness
            self._record(generation, fitness, accepted, rate, t0)
        return self.log

    # -- checkpoints ------------------------------------------------------------------------------

    def state_dict(self):
        """The GA state after the last generation, JSON-ready: with the log it is all a backend
        that can load a GA state (the model) needs to go on exactly."""
        return dict(seed=self.seed, generation=self.log[-1]["generation"], best=int(self.best),
                    log_entries=len(self.log), lfsr=int(self.shadow_lfsr.state),
                    parents=["".join(map(str, u.parent)) for u in self.shadow],
                    offspring=["".join(map(str, u.offspring)) for u in self.shadow],
                    wall_s=self.log[-1]["wall_s"], counters=self.counters)

    def _load_state(self, state, log):
        if state["seed"] != self.seed or len(state["parents"]) != len(self.shadow):
            raise ValueError("the checkpoint is of another run")
        if len(log) != state["log_entries"] or log[-1]["generation"] != state["generation"]:
            raise ValueError(f"the checkpoint expects {state['log_entries']} log entries up to "
                             f"generation {state['generation']}")
        self.shadow_lfsr.load(state["lfsr"])
        for unit, parent, offspring in zip(self.shadow, state["parents"], state["offspring"]):
            if len(parent) != unit.length or len(offspring) != unit.length:
                raise ValueError(f"a unit of {len(parent)} bits, expected {unit.length}")
            unit.parent[:] = [int(c) for c in parent]
            unit.offspring[:] = [int(c) for c in offspring]
        self.lines.access.load_ga_state(self.shadow_lfsr.state,
                                        [u.parent for u in self.shadow],
                                        [u.offspring for u in self.shadow])
        self.best = int(state["best"])
        counters = state.get("counters")
        self.counters = dict(counters) if isinstance(counters, dict) else None
        self.log = list(log)
        self._wall_before = float(state["wall_s"])

    @property
    def success(self):
        return self.best is not None and self.best >= self.target_ms

    # -- after the evolution ----------------------------------------------------------------------

    async def read_back(self):
        """Read every unit's parent serially and check it against the shadow GA.

        Returns the list of unit chromosomes (uint8 arrays); raises :class:`ReadbackMismatch`.
        """
        units = []
        for k, shadow in enumerate(self.shadow):
            await self.lines.select_unit(k)
            await self.lines.pulse("ser_reset")
            bits = np.zeros(self.spec.unit_length, np.uint8)
            for i in range(self.spec.unit_length):
                bits[i] = await self.lines.read_ser_data()
                await self.lines.pulse("ser_clk")
            if not np.array_equal(bits, shadow.parent):
                first = int(np.flatnonzero(bits != shadow.parent)[0])
                raise ReadbackMismatch(f"unit {k}: read-back differs from the model's parent "
                                       f"first at bit {first}")
            units.append(bits)
        return units

    async def replay(self):
        """Re-run the best chromosome state by state and return the rows (dicts).

        The vFPGA is configured by the offspring, which equals the parent (the best) only when
        the last offspring was accepted, as it is when the target was reached; otherwise there
        is nothing to replay and this says so.
        """
        if not self.log or not self.log[-1]["accepted"]:
            raise RuntimeError("the last offspring was rejected: the vFPGA is not configured "
                               "with the best chromosome, nothing to replay")
        rows = []
        if not self.spec.hardware_simulation:
            await self.evaluate(trace=rows)
            return rows
        await self.lines.set_single_step(True)
        await self.lines.pulse("sim_reset")
        while True:
            obs = await self.lines.observe()
            rows.append(obs.row())
            if obs.done:
                break
            await self.lines.pulse("strobe")
        await self.lines.set_single_step(False)
        return rows
