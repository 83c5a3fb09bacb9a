"""The incremental evaluation unit on a test rig: a loadable beam simulator and a RAM-table
controller set from a port (and the walk's copy of it), without the GA. The unit's testbenches
(amaranth.sim and cocotb) drive it as the control unit does."""

from amaranth.hdl import Module, Signal
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from evohw.hdl.beam.simulator import BeamSimulator
from evohw.hdl.layouts import BeamState, beam_load_signature
from evohw.hdl.systems.incremental import (BANK_DEPTH, IncrementalEvaluation, RecordEntry,
                                           connect_incremental)
from evohw.hdl.vfpga.ram_table import RamTable
from evohw.params.beam import BeamParams
from evohw.params.sensors import TABLE_SIZE

__all__ = ["IncrementalRig"]


class IncrementalRig(wiring.Component):
    """:class:`evohw.hdl.systems.incremental.IncrementalEvaluation` between a loadable beam
    simulator and a RAM table whose 570 bits are a port.

    Parameters
    ----------
    params : BeamParams
    latency : int
        The controllers' latency: each RAM table's motor bit is delayed by ``latency``
        registers (as a pipelined controller answers a word ``latency`` clocks late, a word a
        clock), the beam simulator steps every ``latency + 1`` clocks (with its next state
        registered when that is 2 or more, as the two-stage system's) and the unit is built
        for it. 0: the combinational table.
    unit_latency : int, optional
        The latency the unit is built for, when not ``latency`` (a test's deliberate
        mismatch: the walk then compares each entry with another entry's answer).

    Members
    -------
    table : In(570)
        The controller's table (bit i: the motor bit of cell i), for both copies.
    start_reset, start_resume, identical, accept : In(1)
        The unit's control lines; ``start_reset`` resets the beam simulator too.
    done : Out(1)
        The evaluation is over (the beam's ``done`` while the unit is not busy).
    fitness : Out(32); plant : Out(BeamState)
        The beam simulator's.
    neutral, resumed : Out(1); load : Out(beam_load_signature());
    walked, parent_cells : Out(range(571)); parent_bank : Out(1)
        The unit's.
    peek_addr : In(range(2 * BANK_DEPTH)); peek_data : Out(RecordEntry)
        A combinational read of the unit's record.
    """

    def __init__(self, params=None, *, latency=0, unit_latency=None):
        self._params = BeamParams.ensure(params)
        self._unit = IncrementalEvaluation(
            self._params, latency=latency if unit_latency is None else unit_latency, peek=True)
        self._latency = latency
        super().__init__({
            "table":        In(TABLE_SIZE),
            "start_reset":  In(1),
            "start_resume": In(1),
            "identical":    In(1),
            "accept":       In(1),
            "done":         Out(1),
            "fitness":      Out(32),
            "plant":        Out(BeamState),
            "neutral":      Out(1),
            "resumed":      Out(1),
            "load":         Out(beam_load_signature()),
            "walked":       Out(range(TABLE_SIZE + 1)),
            "parent_cells": Out(range(TABLE_SIZE + 1)),
            "parent_bank":  Out(1),
            "peek_addr":    In(range(2 * BANK_DEPTH)),
            "peek_data":    Out(RecordEntry),
        })

    @property
    def params(self):
        return self._params

    @property
    def latency(self):
        return self._latency

    def elaborate(self, platform):
        m = Module()
        m.submodules.beam = beam = BeamSimulator(self._params, period=self._latency + 1,
                                                 loadable=True,
                                                 registered_next=self._latency > 0)
        m.submodules.table = table = _Delayed(RamTable(), self._latency)
        m.submodules.walker = walker = _Delayed(RamTable(), self._latency)
        m.submodules.unit = unit = self._unit
        connect_incremental(m, unit, beam, table, walker)
        m.d.comb += [
            table.config.eq(self.table), walker.config.eq(self.table),
            table.state.eq(beam.state), beam.motor.eq(table.motor),
            beam.reset.eq(self.start_reset),
            unit.start_reset.eq(self.start_reset), unit.start_resume.eq(self.start_resume),
            unit.identical.eq(self.identical), unit.accept.eq(self.accept),
            unit.peek_addr.eq(self.peek_addr), self.peek_data.eq(unit.peek_data),
            self.done.eq(beam.done & ~unit.busy), self.fitness.eq(beam.fitness),
            self.plant.eq(beam.plant),
        ]
        for name in ("neutral", "resumed", "walked", "parent_cells", "parent_bank"):
            m.d.comb += getattr(self, name).eq(getattr(unit, name))
        for name in beam_load_signature().members:      # the unit's load lines, observed
            m.d.comb += getattr(self.load, name).eq(getattr(unit.load, name))
        return m


class _Delayed(wiring.Component):
    """A combinational controller whose motor bit is registered ``latency`` times: the answer
    to the word of ``latency`` clocks before, as a pipelined controller gives it."""

    def __init__(self, controller, latency):
        self._controller = controller
        self.latency = latency
        super().__init__({"state": In(controller.state.shape()),
                          "config": In(len(controller.config)), "motor": Out(1)})

    def elaborate(self, platform):
        m = Module()
        m.submodules.controller = c = self._controller
        m.d.comb += [c.state.eq(self.state), c.config.eq(self.config)]
        motor = c.motor
        for i in range(self.latency):
            delayed = Signal(name=f"motor_d{i + 1}")
            m.d.sync += delayed.eq(motor)
            motor = delayed
        m.d.comb += self.motor.eq(motor)
        return m
