"""The ch.9 hardware-simulation system: GA unit, controller (reducing-layer vFPGA, fixed-layer
vFPGA or RAM table) and beam simulator."""

from amaranth.hdl import Module
from amaranth.lib import wiring

from evohw.hdl.beam.simulator import BeamSimulator
from evohw.hdl.ga.lfsr import LFSR
from evohw.hdl.ga.unit import GAUnit
from evohw.hdl.systems.incremental import IncrementalEvaluation, connect_incremental
from evohw.hdl.systems.signature import hardware_simulation_signature
from evohw.hdl.vfpga.fixed import FixedLayerVFPGA
from evohw.hdl.vfpga.ram_table import RamTable
from evohw.hdl.vfpga.reducing import ReducingLayerVFPGA
from evohw.params.systems import SystemSpec, get_system, incremental_refusal
from evohw.params.vfpga import VfpgaVariant

__all__ = ["HardwareSimulationSystem", "controller_of"]


def controller_of(spec):
    """The controller block a hardware-simulation spec evolves: the reducing-layer vFPGA
    (combinational, in two stages or pipelined), the fixed-layer vFPGA or the RAM table."""
    if spec.controller == "reducing":
        return ReducingLayerVFPGA(spec.vfpga)
    if spec.controller == "fixed":
        return FixedLayerVFPGA()
    if spec.controller == "ram-table":
        return RamTable()
    raise ValueError(f"no controller block for {spec.controller!r}")


class HardwareSimulationSystem(wiring.Component):
    """Thesis Fig. 9-3: everything but the control processor, which drives the control lines.

    The GA unit's offspring configures the controller in parallel; the controller reads
    the beam simulator's 32-bit state word and drives its motor bit. With the pipelined vFPGA
    (latency 5) the simulation steps every 10 clocks; with the two-stage one (latency 1), every
    2 clocks; with a combinational controller, every clock. Either way the motor bit used for
    step t answers the state after step t-1, so all give the same trajectory and fitness.

    Parameters
    ----------
    spec : evohw.params.systems.SystemSpec
        A hardware-simulation system with one GA unit; ``spec.controller`` picks the controller
        (``ch9``: the reducing layer; ``fixed-ch9``: the fixed layer; ``ram-ch9``: the RAM
        table, :func:`controller_of`).

    Members
    -------
    seed : In(32)
        LFSR seed value; ``seed_load`` loads it.
    seed_load, ga_reset, mutate, replace : In(1)
        GA control lines (see :class:`evohw.hdl.ga.unit.GAUnit`).
    rate : In(2)
        Mutation rate minus one, set by the control program.
    sim_reset, single, strobe : In(1)
        Simulation reset, single-step mode select, single-step strobe.
    ser_reset, ser_clk : In(1)
        Serial read-back of the best chromosome.
    ga_busy : Out(1)
    done : Out(1)
        Simulation complete (end-stop or fitness at the cap).
    fitness : Out(32)
    ser_data : Out(1)
    sim_resume, accept : In(1); stepped, neutral, resumed : Out(1); start_step : Out(32)
        Only with ``incremental`` (a combinational or two-stage controller: one that answers
        by the clock of the step): the incremental evaluation unit's lines
        (:func:`evohw.hdl.systems.signature.hardware_simulation_signature`). ``start_step``
        is the step the last evaluation's simulation began at: 0 from reset, the divergence's
        step for a resumed offspring, the parent's fitness for one whose run was the parent's.
    state : Out(SensorWord)
        Observation: the vFPGA's input word.
    motor : Out(1)
        Observation: the vFPGA's motor bit.
    plant : Out(BeamState)
        Observation: the beam's state (ball position, ball speed, beam position).
    """

    def __init__(self, spec=None, *, incremental=False):
        spec = get_system("ch9") if spec is None else spec
        if not isinstance(spec, SystemSpec) or not spec.hardware_simulation \
                or spec.controller not in ("reducing", "fixed", "ram-table") or spec.units != 1:
            raise ValueError(f"spec must be a ch.9 SystemSpec (hardware simulation, one GA "
                             f"unit; reducing layer, fixed layer or RAM table), not {spec!r}")
        if incremental and not spec.can_evaluate_incrementally:
            raise ValueError(f"{spec.name}: {incremental_refusal(spec)}")
        self._spec = spec
        self._incremental = bool(incremental)
        super().__init__(hardware_simulation_signature(self._incremental))

    @property
    def spec(self):
        return self._spec

    @property
    def step_period(self):
        """System clocks per simulation step at full speed."""
        return self._spec.step_period

    @property
    def controller_latency(self):
        """Clocks from a new state word to the vFPGA's motor bit (wait at least this long
        between single-step strobes)."""
        return self._spec.controller_latency

    def elaborate(self, platform):
        m = Module()
        spec = self._spec
        m.submodules.lfsr = lfsr = LFSR(spec.pos_width)
        m.submodules.ga = ga = GAUnit(spec.unit_length, spec.pos_width)
        m.submodules.vfpga = vfpga = controller_of(spec)
        # (the two-stage system's step every 2 clocks gives the maths a register too: its
        # multipliers and sums then end there, not in the next sensor word)
        m.submodules.beam = beam = BeamSimulator(spec.beam, period=spec.step_period,
                                                 loadable=self._incremental,
                                                 registered_next=spec.vfpga is VfpgaVariant.TWO_STAGE)
        assert vfpga.latency == self.controller_latency < spec.step_period
        if self._incremental:
            m.submodules.incremental = inc = IncrementalEvaluation(
                spec.beam, latency=spec.controller_latency)
            m.d.comb += [
                inc.start_reset.eq(self.sim_reset),
                inc.start_resume.eq(self.sim_resume),
                inc.identical.eq(ga.offspring == ga.parent),
                inc.accept.eq(self.accept),
                self.stepped.eq(beam.tick), self.neutral.eq(inc.neutral),
                self.resumed.eq(inc.resumed),
            ]
            # the walk's own copy of the controller, configured with the same offspring
            m.submodules.walk_vfpga = walker = controller_of(spec)
            m.d.comb += walker.config.eq(ga.offspring)
            connect_incremental(m, inc, beam, vfpga, walker)
            done = beam.done & ~inc.busy
            # where the last evaluation began: the beam's last load (the parent's final state,
            # then the divergence if there is one), or reset
            with m.If(inc.load.valid):
                m.d.sync += self.start_step.eq(inc.load.fitness)
            with m.Elif(self.sim_reset):
                m.d.sync += self.start_step.eq(0)
        else:
            done = beam.done
        m.d.comb += vfpga.state.eq(beam.state)

        m.d.comb += [
            lfsr.seed.eq(self.seed),
            lfsr.load.eq(self.seed_load),
            lfsr.take.eq(ga.take),
            ga.rand.eq(lfsr.bits),
            ga.ga_reset.eq(self.ga_reset),
            ga.mutate.eq(self.mutate),
            ga.replace.eq(self.replace),
            ga.rate.eq(self.rate),
            ga.ser_reset.eq(self.ser_reset),
            ga.ser_clk.eq(self.ser_clk),

            vfpga.config.eq(ga.offspring),
            beam.motor.eq(vfpga.motor),
            beam.reset.eq(self.sim_reset),
            beam.single.eq(self.single),
            beam.strobe.eq(self.strobe),

            self.ga_busy.eq(ga.busy),
            self.done.eq(done),
            self.fitness.eq(beam.fitness),
            self.ser_data.eq(ga.ser_data),
            self.state.eq(beam.state),
            self.motor.eq(vfpga.motor),
            self.plant.eq(beam.plant),
        ]
        return m
