"""The incremental evaluation unit: the fast engine's exact shortcuts in gateware.

An offspring's run is its parent's run until the first step at which the parent's run entered a
cell (one of the 570 reachable sensor states) that the offspring answers differently; if there
is no such cell it *is* the parent's run. The unit keeps the parent's **visit log** (each cell
in the order of its first visit, with the step, the beam state and the motor bit then), walks
an offspring along it, and either hands the parent's result back at once or restarts the beam
simulator at the divergence (docs/incremental.md).
"""

from amaranth.hdl import Cat, Module, Signal
from amaranth.lib import data, wiring
from amaranth.lib.memory import Memory
from amaranth.lib.wiring import In, Out

from evohw.hdl.layouts import BeamState, SensorWord, beam_load_signature
from evohw.hdl.vfpga.ram_table import cell_address
from evohw.params.beam import BeamParams
from evohw.params.sensors import TABLE_SIZE

__all__ = ["IncrementalEvaluation", "RecordEntry", "BANK_DEPTH", "connect_incremental"]

#: One first visit: the sensor word, the step (ms) it was entered at, the beam state then and
#: the controller's motor bit there.
RecordEntry = data.StructLayout({
    "word":  SensorWord,
    "step":  32,
    "state": BeamState,
    "motor": 1,
})

#: Entries a bank holds: every reachable cell once, in a power of two.
BANK_DEPTH = 1 << (TABLE_SIZE - 1).bit_length()


class IncrementalEvaluation(wiring.Component):
    """Records each run's first visits and evaluates an offspring against its parent's record.

    Two banks of :data:`RecordEntry` in one block RAM: the parent's record and the one being
    written. ``start_reset`` begins a run from reset (generation 0, a replay, the plain mode):
    the unit records its first visits. ``start_resume`` evaluates the offspring configured in
    the controller now:

    * ``identical`` (the offspring is the parent): the beam simulator is loaded with the
      parent's final state, so it shows the parent's fitness and ``done`` on the next clock;
      nothing is walked or simulated (``neutral`` pulses).
    * Otherwise the unit walks the parent's record, one entry a clock: it presents the entry's
      sensor word to the controller (``word``) and compares the motor bit with the recorded
      one, copying each equal entry into the other bank. At the first difference (the
      earliest-visited differing cell, by construction) it loads the beam simulator with the
      recorded state and step there and records the rest of the run (``resumed`` pulses);
      with no difference the parent's final state stays loaded (``neutral`` pulses).

    ``accept`` makes the run just evaluated the parent's: the written bank becomes the parent's
    (unless nothing was written: an identical or neutral offspring shares the parent's record)
    and the beam's state now becomes the parent's final state.

    Latency: for an identical offspring ``neutral`` pulses with ``start_resume`` and ``done``
    is high on the next clock. Otherwise ``neutral`` pulses 4 + L + n clocks after
    ``start_resume`` for a neutral offspring (n the entries of the parent's record, L the
    controller's ``latency``; ``done`` follows a clock later), and ``resumed`` 5 + L + n clocks
    after it for one that diverges at entry n; a resumed run then takes a step every L + 1
    clocks from the divergence (the beam simulator's period). The walk is the whole overhead:
    a generation costs at most 576 + L clocks more than the steps it simulates. (The walk is a
    pipeline of 3 + L stages, an entry a clock: the block RAM's output is registered before the
    controller, the entry is carried beside the controller's L registers, and the comparison
    is registered after it, for timing.)
    ``busy`` is high from the clock after ``start_resume`` to the end of the walk, and for the
    clock after each recorded step (its first visit is written then); the beam simulator's
    ``done`` means the evaluation's only while it is low, so a simulated run is done a clock
    after the beam. The walk runs while the
    beam simulator is frozen in the parent's final (done) state, so no step is taken during it.

    Reset: no parent (``start_resume`` before any ``accept`` runs from reset and records).

    Parameters
    ----------
    params : BeamParams
        The beam constants (its start state is the no-parent case's).
    latency : int
        Clocks from a sensor word to the controllers' motor bit (0: combinational; 1: the
        two-stage reducing layer). Both copies must have it, and the beam simulator must step
        every ``latency + 1`` clocks: a pipelined controller answers a new word every clock,
        so the walk still compares an entry a clock.
    peek : bool
        Add ``peek_addr`` and ``peek_data``: a combinational read port on the record, for
        testbenches that read it back (not in the board: it would take the record out of
        block RAM).

    Members
    -------
    start_reset, start_resume, identical, accept : In(1)
        Control lines, one clock each (``identical`` is sampled with ``start_resume``).
    sensor_word : In(SensorWord)
        The beam simulator's sensor word.
    step : In(1)
        The beam simulator takes a step on this clock (its motor is sampled).
    plant : In(BeamState); fitness : In(32)
        The beam simulator's state and step count.
    motor : In(1)
        The controller's answer to ``sensor_word`` (the beam's own controller).
    walk_motor : In(1)
        The walk's controller's answer to ``word`` (of ``latency`` clocks before): a second copy
        of the controller, configured
        with the same offspring, so that the beam's loop (state, controller, next state: the
        system's longest path) has no multiplexer in it.
    word : Out(SensorWord)
        The walk's controller's input: the sensor word of the entry being compared.
    load : Out(beam_load_signature())
        Load the beam simulator with a recorded state after its steps.
    busy : Out(1)
        The walk is in progress.
    neutral, resumed : Out(1)
        One clock per offspring: its run is the parent's / resumes at a recorded step.
    parent_bank : Out(1)
        The parent's bank (observation).
    parent_cells : Out(range(TABLE_SIZE + 1))
        Entries in the parent's record (observation).
    walked : Out(range(TABLE_SIZE + 1))
        Entries the last walk compared (observation).
    peek_addr : In(range(2 * BANK_DEPTH)); peek_data : Out(RecordEntry)
        Only with ``peek``: entry ``peek_addr % BANK_DEPTH`` of bank ``peek_addr // BANK_DEPTH``
        (combinational).
    """

    def __init__(self, params=None, *, latency=0, peek=False):
        self._params = BeamParams.ensure(params)
        if isinstance(latency, bool) or not isinstance(latency, int) or not 0 <= latency <= 8:
            raise ValueError(f"latency must be an integer in 0..8 clocks, not {latency!r}")
        self._latency = latency
        self._peek = bool(peek)
        peek_ports = {"peek_addr": In(range(2 * BANK_DEPTH)),
                      "peek_data": Out(RecordEntry)} if peek else {}
        #: The two banks: entry i of bank k at address ``k * BANK_DEPTH + i``.
        self._record = Memory(shape=RecordEntry, depth=2 * BANK_DEPTH, init=[])
        super().__init__({
            "start_reset":  In(1),
            "start_resume": In(1),
            "identical":    In(1),
            "accept":       In(1),
            "sensor_word":  In(SensorWord),
            "step":         In(1),
            "plant":        In(BeamState),
            "fitness":      In(32),
            "motor":        In(1),
            "walk_motor":   In(1),
            "word":         Out(SensorWord),
            "load":         Out(beam_load_signature()),
            "busy":         Out(1),
            "neutral":      Out(1),
            "resumed":      Out(1),
            "parent_bank":  Out(1),
            "parent_cells": Out(range(TABLE_SIZE + 1)),
            "walked":       Out(range(TABLE_SIZE + 1)),
            **peek_ports,
        })

    @property
    def params(self):
        return self._params

    @property
    def latency(self):
        """The controllers' latency the walk allows for."""
        return self._latency

    @property
    def record(self):
        """The record memory (for tests that read it back)."""
        return self._record

    def elaborate(self, platform):
        m = Module()
        p = self._params
        m.submodules.record = record = self._record
        rd = record.read_port()
        wr = record.write_port()
        if self._peek:
            peek = record.read_port(domain="comb")
            m.d.comb += [peek.addr.eq(self.peek_addr), self.peek_data.eq(peek.data)]
        index_bits = (BANK_DEPTH - 1).bit_length()

        bank = Signal(name="parent_bank")            # the parent's bank; the other is written
        count_p = Signal(range(TABLE_SIZE + 1), name="count_parent")
        count_o = Signal(range(TABLE_SIZE + 1), name="count_written")
        k = Signal(range(TABLE_SIZE + 1), name="walk_index")    # the next entry to read
        in_flight = Signal(name="in_flight")         # rd.data is an entry of the walk
        # The entry read, registered: the block RAM's output is slow (about 6 ns on an ECP5),
        # and the controller and the comparison follow it in the same clock.
        staged = Signal(name="staged")               # entry_q is the walk's next entry
        entry_q = Signal(RecordEntry, name="entry_q")
        compared = Signal(name="compared")           # entry_q2 was compared: match_q
        entry_q2 = Signal(RecordEntry, name="entry_q2")
        match_q = Signal(name="match_q")
        # The entry beside the walk's controller's registers: delayed[i] was presented i clocks
        # ago, so delayed[-1] is the entry walk_motor answers.
        delayed = [(entry_q, staged)]
        for i in range(1, self._latency + 1):
            delayed.append((Signal(RecordEntry, name=f"entry_d{i}"),
                            Signal(name=f"staged_d{i}")))
        answered, answered_valid = delayed[-1]
        visited = Signal(TABLE_SIZE, name="visited")             # of the run being written
        recording = Signal(name="recording")
        wrote = Signal(name="wrote")                 # this evaluation has a record of its own
        has_parent = Signal(name="has_parent")
        final = Signal(RecordEntry, name="parent_final")         # the parent's last state

        entry = rd.data
        m.d.comb += [self.parent_cells.eq(count_p), self.parent_bank.eq(bank),
                     rd.addr.eq(Cat(k[:index_bits], bank)),
                     wr.addr.eq(Cat(count_o[:index_bits], ~bank))]

        # Each step of the run being written is a request, registered, then checked against
        # the visited cells and written a clock later (the beam's state, its cell and the
        # visited cells' look-up in one clock were too slow); requests are handled in order,
        # so each sees the marks of all before it.
        request = Signal(RecordEntry, name="request")
        request_cell = Signal(range(TABLE_SIZE), name="request_cell")
        requested = Signal(name="requested")
        m.d.sync += [requested.eq(recording & self.step),
                     request.word.eq(self.sensor_word), request.step.eq(self.fitness),
                     request.state.eq(self.plant), request.motor.eq(self.motor),
                     request_cell.eq(cell_address(m, self.sensor_word, "request"))]
        walk_cell = cell_address(m, entry_q2.word, "walk")

        def load(state, fitness):
            return [self.load.valid.eq(1), self.load.state.eq(state),
                    self.load.fitness.eq(fitness)]

        def forget():                                # a new run's record is empty
            return [visited.eq(0), count_o.eq(0), requested.eq(0)]

        # Recording: the first visit of each cell while the run being written steps.
        with m.If(requested & ~visited.bit_select(request_cell, 1)):
            m.d.comb += [wr.en.eq(1), wr.data.eq(request)]
            m.d.sync += [count_o.eq(count_o + 1), visited.bit_select(request_cell, 1).eq(1)]
        # the run's last request is still to be written: its evaluation is not over
        m.d.comb += self.busy.eq(requested)

        with m.If(self.accept):
            m.d.sync += [has_parent.eq(1), final.state.eq(self.plant),
                         final.step.eq(self.fitness)]
            with m.If(wrote):
                m.d.sync += [bank.eq(~bank), count_p.eq(count_o)]

        m.d.comb += self.word.eq(entry_q.word)
        with m.FSM(name="incremental"):
            with m.State("IDLE"):
                with m.If(self.start_reset):
                    m.d.sync += [*forget(), recording.eq(1), wrote.eq(1)]
                with m.Elif(self.start_resume):
                    m.d.sync += [*forget(), recording.eq(0), k.eq(0), in_flight.eq(0),
                                 compared.eq(0), *(valid.eq(0) for _, valid in delayed)]
                    with m.If(~has_parent):          # nothing to walk: a run from reset
                        m.d.comb += load(BeamState.const(dict(x=p.start_x, v=p.start_v,
                                                              b=p.start_b)), 0)
                        m.d.sync += [recording.eq(1), wrote.eq(1)]
                    with m.Else():
                        # The parent's final state: the beam shows the parent's result and
                        # takes no step while the walk runs.
                        m.d.comb += load(final.state, final.step)
                        m.d.sync += wrote.eq(0)
                        with m.If(self.identical):
                            m.d.sync += self.walked.eq(0)
                            m.d.comb += self.neutral.eq(1)
                        with m.Else():
                            m.next = "WALK"

            with m.State("WALK"):
                # A walk of 3 + L stages, an entry a clock: read (rd.data), registered (entry_q,
                # presented to the controller), carried L clocks beside the controller's
                # registers (entry_d1 ...), compared (entry_q2 and match_q, acted on). Every
                # action hangs on a registered comparison: the controller's answer only
                # reaches match_q's input in its clock.
                m.d.comb += self.busy.eq(1)
                issue = k < count_p
                m.d.sync += [in_flight.eq(issue), staged.eq(in_flight), entry_q.eq(entry),
                             compared.eq(answered_valid),
                             match_q.eq(self.walk_motor == answered.motor)]
                for (before, before_valid), (after, after_valid) in zip(delayed, delayed[1:]):
                    m.d.sync += [after.eq(before), after_valid.eq(before_valid)]
                in_pipeline = in_flight | staged
                for _, valid in delayed[1:]:
                    in_pipeline = in_pipeline | valid
                with m.If(issue):
                    m.d.sync += k.eq(k + 1)
                with m.If(compared & ~match_q):
                    # The divergence: entry_q2 is kept, and the beam is loaded from it next.
                    m.next = "RESUME"
                with m.Else():
                    m.d.sync += entry_q2.eq(answered)
                    with m.If(compared):
                        # The offspring's run passes this cell as the parent's did: the entry
                        # is the offspring's too.
                        m.d.comb += [wr.en.eq(1), wr.data.eq(entry_q2)]
                        m.d.sync += [count_o.eq(count_o + 1),
                                     visited.bit_select(walk_cell, 1).eq(1)]
                    with m.Elif(~issue & ~in_pipeline):   # all agree: the parent's run
                        m.d.comb += self.neutral.eq(1)
                        m.d.sync += self.walked.eq(count_p)
                        m.next = "IDLE"

            with m.State("RESUME"):                  # simulate from the divergence on
                m.d.comb += [self.busy.eq(1), *load(entry_q2.state, entry_q2.step),
                             self.resumed.eq(1)]
                m.d.sync += [recording.eq(1), wrote.eq(1), self.walked.eq(count_o + 1)]
                m.next = "IDLE"
        return m


def connect_incremental(m, unit, beam, controller, walker):
    """Wire ``unit`` to a loadable :class:`evohw.hdl.beam.simulator.BeamSimulator`, the
    combinational controller that drives it and ``walker``, a second copy of that controller
    (same configuration) for the walk: the unit sees the beam's state, steps and motor bits and
    loads it, and asks the walker about the recorded words."""
    m.d.comb += [
        unit.sensor_word.eq(beam.state), unit.step.eq(beam.tick), unit.plant.eq(beam.plant),
        unit.fitness.eq(beam.fitness), unit.motor.eq(controller.motor),
        walker.state.eq(unit.word), unit.walk_motor.eq(walker.motor),
    ]
    wiring.connect(m, unit.load, beam.load)
