"""The ch.8 software-simulation system: four GA units on one LFSR and the fixed-layer vFPGA."""

from amaranth.hdl import Cat, Module, Signal
from amaranth.lib import wiring

from evohw.hdl.ga.lfsr import LFSR
from evohw.hdl.ga.unit import GAUnit
from evohw.hdl.systems.signature import software_simulation_signature
from evohw.hdl.vfpga.fixed import FixedLayerVFPGA
from evohw.params.systems import SystemSpec, get_system

__all__ = ["SoftwareSimulationSystem"]


class SoftwareSimulationSystem(wiring.Component):
    """Thesis ch. 8: the GA and the vFPGA in hardware; the control program runs the beam
    simulation, writing the 32-bit state word and reading the motor bit every 1-ms step.

    Four GA units, one per vFPGA layer, each holding its layer's 176 configuration bits plus two
    bits that encode its own mutation rate (1..4), share one LFSR: a ``ga_reset`` or ``mutate``
    command runs on unit 0, then 1, 2, 3, one after the other (``ga_busy`` meanwhile), so they
    draw from the random sequence in that fixed order. ``replace`` acts on all units at once.

    Parameters
    ----------
    spec : evohw.params.systems.SystemSpec
        A ch.8 system (software simulation, four fixed-layer GA units).

    Members
    -------
    seed : In(32)
    seed_load, ga_reset, mutate, replace : In(1)
    ser_unit : In(2)
        The GA unit the serial read-back lines talk to.
    ser_reset, ser_clk : In(1)
    state : In(SensorWord)
        The state word written by the control program.
    ga_busy : Out(1)
    ser_data : Out(1)
    motor : Out(1)
        The vFPGA's answer to ``state`` (combinational).
    """

    def __init__(self, spec=None):
        spec = get_system("ch8-1ms") if spec is None else spec
        if not isinstance(spec, SystemSpec) or spec.hardware_simulation \
                or spec.controller != "fixed" or spec.units != 4:
            raise ValueError(f"spec must be a ch.8 SystemSpec (software simulation, four "
                             f"fixed-layer GA units), not {spec!r}")
        self._spec = spec
        super().__init__(software_simulation_signature(spec.units))

    @property
    def spec(self):
        return self._spec

    def elaborate(self, platform):
        m = Module()
        spec = self._spec
        m.submodules.lfsr = lfsr = LFSR(spec.pos_width)
        units = []
        for k in range(spec.units):
            unit = GAUnit(spec.unit_length, spec.pos_width, rate_from_chromosome=True)
            m.submodules[f"ga{k}"] = unit
            units.append(unit)
        m.submodules.vfpga = vfpga = FixedLayerVFPGA()

        m.d.comb += [
            lfsr.seed.eq(self.seed),
            lfsr.load.eq(self.seed_load),
            lfsr.take.eq(Cat(u.take for u in units).any()),   # one unit draws at a time
            vfpga.config.eq(Cat(u.offspring[:spec.config_bits] for u in units)),
            vfpga.state.eq(self.state),
            self.motor.eq(vfpga.motor),
        ]
        for k, unit in enumerate(units):
            selected = self.ser_unit == k
            m.d.comb += [
                unit.rand.eq(lfsr.bits),
                unit.replace.eq(self.replace),
                unit.ser_reset.eq(self.ser_reset & selected),
                unit.ser_clk.eq(self.ser_clk & selected),
            ]
        m.d.comb += self.ser_data.eq(Cat(u.ser_data for u in units).bit_select(self.ser_unit, 1))

        # Sequencer: a reset or mutate command is issued to unit 0, then to each next unit once
        # the one before has finished.
        command_prev = Signal(2, name="command_prev")
        m.d.sync += command_prev.eq(Cat(self.ga_reset, self.mutate))
        reset_cmd = self.ga_reset & ~command_prev[0]
        mutate_cmd = self.mutate & ~command_prev[1]
        is_mutate = Signal(name="is_mutate")
        current = Signal(range(spec.units), name="current")
        with m.FSM(name="sequencer"):
            with m.State("IDLE"):
                with m.If(reset_cmd | mutate_cmd):
                    m.d.sync += [is_mutate.eq(mutate_cmd & ~reset_cmd), current.eq(0)]
                    m.next = "ISSUE"
            with m.State("ISSUE"):           # the command line of unit `current` is high
                m.d.comb += self.ga_busy.eq(1)
                for k, unit in enumerate(units):
                    with m.If(current == k):
                        m.d.comb += [unit.ga_reset.eq(~is_mutate), unit.mutate.eq(is_mutate)]
                m.next = "WAIT"
            with m.State("WAIT"):             # unit `current` is busy with it
                m.d.comb += self.ga_busy.eq(1)
                busy = Cat(u.busy for u in units).bit_select(current, 1)
                with m.If(~busy):
                    with m.If(current == spec.units - 1):
                        m.next = "IDLE"
                    with m.Else():
                        m.d.sync += current.eq(current + 1)
                        m.next = "ISSUE"
        return m
