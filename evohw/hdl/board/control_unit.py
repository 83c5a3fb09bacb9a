"""The on-chip control unit: the ch.9 control program as gateware, driven by packets."""

from amaranth.hdl import Cat, Const, Module, Mux, Signal
from amaranth.lib import data, enum, wiring
from amaranth.lib.crc import catalog
from amaranth.lib.wiring import In, Out

from evohw.hdl.board.command_queue import CommandQueue
from evohw.hdl.board.evolution_sequencer import EvolutionSequencer
from evohw.hdl.board.generation_log import GenerationLog
from evohw.hdl.board.pending_controls import CONTROLS, PendingControls
from evohw.hdl.board.protocol import (
    Report,
    command_signature,
    report_layout,
    report_signature,
    report_size,
)
from evohw.hdl.board.readback import Readback
from evohw.hdl.board.replay_stepper import ReplayStepper
from evohw.hdl.board.report_mux import ReportMux
from evohw.hdl.board.run_counters import RunCounters
from evohw.hdl.systems.signature import hardware_simulation_signature
from evohw.params.board import ECHO_MAX, LOG_ENTRIES, LOG_ENTRY_BYTES, command
from evohw.params.systems import SystemSpec

__all__ = ["ControlUnit", "Return", "CONTROLS", "QUERIES", "QUEUE_DEPTH"]

#: Queries: each one answered, in order of arrival, from a queue of this depth.
QUERIES = ("get_fitness", "get_io", "test", "get_chromosome", "graphics_on")
QUEUE_DEPTH = 8
#: Entries the generation log holds: the evolution waits for the line only when it is full.
LOG_DEPTH = 512
#: The report that answers a query ("graphics on" is answered by a replay).
ANSWERS = {"get_fitness": Report.FITNESS, "get_io": Report.IO, "test": Report.TEST,
           "get_chromosome": Report.CHROMOSOME}


def _members(view, values):
    """``(member, value)`` for each named value of ``view`` (a dict of values for a member that
    is itself a layout, as a flags field)."""
    for name, value in values.items():
        if isinstance(value, dict):
            yield from _members(view[name], value)
        else:
            yield view[name], value


class Return(enum.Enum, shape=3):
    """Where the shared states (send a report) go back to."""
    IDLE = 0
    PAUSED = 1
    CHECK = 2           # the evolution's end-of-generation check
    REPLAY = 3          # the next step of the replay
    REPLAY_END = 4      # leave single-step mode, then back to where the replay was asked for


class ControlUnit(wiring.Component):
    """The control program of the ch.9 system (docs/systems.md, Control program), in gateware.

    The evolution itself, a generation at a time, is an
    :class:`~evohw.hdl.board.evolution_sequencer.EvolutionSequencer`: for the same seed it
    issues the same GA commands in the same order as the Python control program
    (:class:`evohw.host.control.program.ControlProgram`), so both write the same
    per-generation log. This unit is the host's side around it: the controls (a flag each,
    :class:`~evohw.hdl.board.pending_controls.PendingControls`), the queries, the reports and
    the replay. Between generations (and while idle or paused) it serves the host's commands
    (:mod:`evohw.params.board`, docs/board.md): the fitness, the chromosome by the serial
    read-back, the vFPGA's inputs and outputs, the comms test, and the single-step replay
    with a beam-state packet per step
    (:class:`~evohw.hdl.board.replay_stepper.ReplayStepper`; "graphics on": at once when
    idle, after the evolution when it arrives during one). Queries wait in a
    :class:`~evohw.hdl.board.command_queue.CommandQueue` and each is answered, in order; a
    query that finds the queue full is discarded (``overflow``). Reports are produced a byte
    at a time as the transmitter asks for them
    (:class:`~evohw.hdl.board.report_mux.ReportMux`; the chromosome's by the
    :class:`~evohw.hdl.board.readback.Readback`); the compact log's packets go out whenever
    the line is free.

    With ``incremental`` the system has the incremental evaluation unit
    (:class:`evohw.hdl.systems.incremental.IncrementalEvaluation`): generation 0 is evaluated
    from reset, every later offspring with ``sim_resume`` (unless the start's flags ask for
    ``plain``), and every accepted run becomes the parent's record (``accept``). The
    per-generation log is the same either way. The "finished" report counts the steps
    simulated and the offspring found neutral or resumed
    (:class:`~evohw.hdl.board.run_counters.RunCounters`).

    Parameters
    ----------
    spec : evohw.params.systems.SystemSpec
        The system it drives: hardware simulation, one GA unit (its controller latency sets
        how long it lets the controller settle).
    incremental : bool
        The system has the incremental evaluation's lines.

    Members
    -------
    system : In(hardware_simulation_signature())
        The system's control and status lines (connect to the system component).
    commands : In(evohw.hdl.board.protocol.command_signature())
        The commands, from :class:`evohw.hdl.board.packet_rx.PacketReceiver`.
    reports : Out(evohw.hdl.board.protocol.report_signature())
        The reports, to :class:`evohw.hdl.board.packet_tx.PacketTransmitter`.
    framing_errors, bad_packets : In(16)
        The receiver's error counters (sent in the comms-test reply).
    overflow : Out(1)
        One clock per query discarded because the queue was full.
    running, paused, finished, replaying : Out(1)
        Status (for the LEDs).
    """

    def __init__(self, spec, *, incremental=False):
        if not isinstance(spec, SystemSpec) or not spec.hardware_simulation or spec.units != 1:
            raise ValueError(f"spec must be a hardware-simulation SystemSpec with one GA unit, "
                             f"not {spec!r}")
        self._spec = spec
        self._incremental = bool(incremental)
        super().__init__({
            "system":         In(hardware_simulation_signature(self._incremental)),
            "commands":       In(command_signature()),
            "reports":        Out(report_signature()),
            "framing_errors": In(16),
            "bad_packets":    In(16),
            "overflow":       Out(1),
            "running":        Out(1),
            "paused":         Out(1),
            "finished":       Out(1),
            "replaying":      Out(1),
        })

    @property
    def spec(self):
        return self._spec

    def elaborate(self, platform):
        m = Module()
        sys_ = self.system
        settle = self._spec.controller_latency + 1       # clocks a controller needs to answer
        m.submodules.controls = controls = PendingControls()
        m.submodules.queue = queue = CommandQueue([command(q).code for q in QUERIES],
                                                  QUEUE_DEPTH)
        m.submodules.evolution = evo = EvolutionSequencer(settle=settle,
                                                          incremental=self._incremental)
        m.submodules.counters = counters = RunCounters(incremental=self._incremental)
        m.submodules.replay = replay = ReplayStepper(settle=settle)
        m.submodules.log = log = GenerationLog(LOG_DEPTH)
        # the received commands to the controls' flags and to the query queue
        m.d.comb += [controls.commands.valid.eq(self.commands.valid),
                     controls.commands.payload.eq(self.commands.payload)]
        wiring.connect(m, wiring.flipped(self.commands), queue.commands)
        wiring.connect(m, evo.log, log.entry)
        pending = controls.pending
        counting = Signal(name="counting")
        m.d.comb += [
            evo.run_args.eq(controls.start), evo.pending.eq(pending),
            evo.queued.eq(queue.head.valid), evo.ga_busy.eq(sys_.ga_busy),
            evo.done.eq(sys_.done), evo.sim_fitness.eq(sys_.fitness),
            sys_.seed.eq(evo.seed), sys_.rate.eq(evo.rate), sys_.seed_load.eq(evo.seed_load),
            sys_.ga_reset.eq(evo.ga_reset), sys_.mutate.eq(evo.mutate),
            sys_.replace.eq(evo.replace), sys_.sim_reset.eq(evo.sim_reset | replay.sim_reset),
            sys_.single.eq(replay.single), sys_.strobe.eq(replay.strobe),
            counters.counting.eq(counting), counters.evaluating.eq(evo.evaluating),
            replay.done.eq(sys_.done), replay.fitness.eq(sys_.fitness),
            replay.stop_now.eq(pending.graphics_off | pending.reset | pending.stop),
        ]
        if self._incremental:
            m.d.comb += [sys_.sim_resume.eq(evo.sim_resume), sys_.accept.eq(evo.accept),
                         counters.pulse_stepped.eq(sys_.stepped),
                         counters.pulse_neutral.eq(sys_.neutral),
                         counters.pulse_resumed.eq(sys_.resumed)]
        else:
            m.d.comb += [counters.add.eq(evo.add_steps), counters.amount.eq(sys_.fitness)]

        kind = Signal(Report, name="kind")             # the report the states below send
        ret = Signal(Return, name="ret")               # where SENT returns to
        serve, home, answer, start_replay = self._queries(m, queue, kind, ret, evo.accepted,
                                                          replay)
        log_idle = self._reports(m, kind, evo, counters, replay, log)
        m.d.comb += evo.answer.eq(answer)

        def reset_all():                               # what a reset or a new evolution clears
            m.d.comb += [evo.clear.eq(1), replay.clear.eq(1)]
            m.d.sync += [counting.eq(0), self.finished.eq(0)]

        with m.FSM(name="control") as fsm:
            with m.State("IDLE"):
                m.d.comb += [controls.clear.pause.eq(1), controls.clear.stop.eq(1),
                             controls.clear.graphics_off.eq(1)]
                with m.If(pending.reset):
                    m.d.comb += controls.clear.reset.eq(1)
                    reset_all()
                with m.Elif(pending.start):
                    m.d.comb += controls.clear.start.eq(1)
                    with m.If(controls.start_data):       # a new evolution; resuming is ignored
                        reset_all()
                        m.d.comb += [counters.clear.eq(1), evo.begin.eq(1)]
                        m.d.sync += counting.eq(1)
                        m.next = "EVOLVING"
                with m.Else():
                    m.d.comb += [serve.eq(1), home.eq(Return.IDLE)]
                    with m.If(answer):
                        m.next = "SEND"
                    with m.Elif(start_replay):
                        m.next = "REPLAYING"
            with m.State("EVOLVING"):                       # the sequencer runs; its requests
                with m.If(evo.report):
                    m.d.sync += [kind.eq(Report.FITNESS), ret.eq(Return.CHECK)]
                    m.next = "SEND"
                with m.If(evo.serve):
                    m.d.comb += [serve.eq(1), home.eq(Return.CHECK)]
                    with m.If(answer):
                        m.next = "SEND"
                with m.If(evo.pause):
                    m.d.comb += controls.clear.pause.eq(1)
                    m.d.sync += counting.eq(0)
                    m.next = "PAUSED"
                with m.If(evo.finish):
                    m.next = "FINISH"
                with m.If(evo.abort):
                    m.next = "IDLE"
            with m.State("PAUSED"):
                with m.If(pending.reset):
                    m.next = "IDLE"
                with m.Elif(pending.stop):
                    m.next = "FINISH"
                with m.Elif(pending.start):
                    m.d.comb += controls.clear.start.eq(1)
                    with m.If(~controls.start_data):      # "start" without data resumes
                        m.d.sync += counting.eq(1)
                        m.d.comb += evo.proceed.eq(1)
                        m.next = "EVOLVING"
                with m.Else():
                    m.d.comb += [serve.eq(1), home.eq(Return.PAUSED)]
                    with m.If(answer):
                        m.next = "SEND"
                    with m.Elif(start_replay):
                        m.next = "REPLAYING"
            with m.State("FINISH"):                        # once the log is on the line
                with m.If(log_idle):
                    m.d.comb += controls.clear.stop.eq(1)
                    m.d.sync += [counting.eq(0), self.finished.eq(1),
                                 kind.eq(Report.FINISHED), ret.eq(Return.IDLE)]
                    m.next = "SEND"
            with m.State("REPLAYING"):                     # the stepper runs; its reports
                with m.If(replay.send):
                    m.d.sync += [kind.eq(Report.BEAM), ret.eq(Return.REPLAY)]
                    with m.If(replay.last):
                        m.d.comb += controls.clear.graphics_off.eq(1)
                        m.d.sync += ret.eq(Return.REPLAY_END)
                    m.next = "SEND"
            self._send_states(m, kind, ret, log_idle, evo, replay)
            m.d.comb += [
                self.running.eq(~fsm.ongoing("IDLE") & ~fsm.ongoing("PAUSED") & counting),
                self.paused.eq(fsm.ongoing("PAUSED")),
                self.replaying.eq(replay.single),
                # the log's packets go out between the states' reports
                self._log_held.eq(fsm.ongoing("SEND") | fsm.ongoing("SENT")),
            ]
        m.d.comb += self.overflow.eq(queue.overflow)
        return m

    def _send_states(self, m, kind, ret, log_idle, evo, replay):
        """SEND and SENT: the report chosen, once the transmitter and the log are free; then
        back to where ``ret`` says."""
        with m.State("SEND"):
            with m.If(kind == Report.CHROMOSOME):      # the parent is stable between
                m.d.comb += self.system.ser_reset.eq(1)   # generations: read it back
            with m.If(~self.reports.busy & log_idle):
                m.d.comb += self.reports.start.eq(1)
                m.next = "SENT"
        with m.State("SENT"):                          # until the transmitter is done
            with m.If(~self.reports.busy):
                with m.Switch(ret):
                    with m.Case(Return.CHECK):
                        m.d.comb += evo.proceed.eq(1)
                        m.next = "EVOLVING"
                    with m.Case(Return.PAUSED):
                        m.next = "PAUSED"
                    with m.Case(Return.REPLAY):
                        m.d.comb += replay.proceed.eq(1)
                        m.next = "REPLAYING"
                    with m.Case(Return.REPLAY_END):
                        m.d.comb += replay.end.eq(1)
                        m.next = "IDLE"
                        with m.If(self._replay_home == Return.PAUSED):
                            m.next = "PAUSED"
                    with m.Default():
                        m.next = "IDLE"

    def _queries(self, m, queue, kind, ret, accepted, replay):
        """The head of the query queue, answered from the idle, paused and check states
        (``serve``, returning to ``home``) by a report or, for "graphics on", a replay (when
        the evolution is over and the queue is empty: ``start_replay``)."""
        serve = Signal(name="serve")
        home = Signal(Return, name="home")
        query = queue.head.payload
        answer = Signal(name="answer")                  # the head is answered by a report
        graphics = Signal(name="graphics")              # a replay was asked for
        start_replay = Signal(name="start_replay")      # ... and begins now
        self._replay_home = Signal(Return, name="replay_home")
        self._echo = Signal(data.ArrayLayout(8, ECHO_MAX), name="echo_tx")
        self._echo_length = Signal(range(ECHO_MAX + 1), name="echo_length")
        m.d.comb += answer.eq(queue.head.valid
                              & Cat(query.code == command(q).code for q in ANSWERS).any())
        with m.If(serve & queue.head.valid):
            m.d.comb += queue.head.ready.eq(1)
            with m.Switch(query.code):
                for q, k in ANSWERS.items():
                    with m.Case(command(q).code):
                        m.d.sync += [kind.eq(k), ret.eq(home)]
                        if k is Report.TEST:
                            m.d.sync += [self._echo.eq(query.data.bytes),
                                         self._echo_length.eq(query.length)]
                with m.Case(command("graphics_on").code):
                    m.d.sync += [graphics.eq(1), replay.period.eq(1), replay.max_ms.eq(0)]
                    with m.If(query.length != 0):
                        m.d.sync += [replay.period.eq(query.data.graphics_on.period),
                                     replay.max_ms.eq(query.data.graphics_on.max_ms)]
        with m.Elif(serve & graphics):
            m.d.sync += [graphics.eq(0), self._replay_home.eq(home)]
            m.d.comb += start_replay.eq(accepted)      # the vFPGA holds the best
        with m.If(replay.clear):                        # (a reset or a new evolution)
            m.d.sync += graphics.eq(0)
        m.d.comb += replay.begin.eq(start_replay)
        return serve, home, answer, start_replay

    def _reports(self, m, kind, evo, counters, replay, log):
        """What each report carries, the byte source for the transmitter, the chromosome's
        read-back, the replay's checksum and the log's packets between the other reports.
        Returns ``log_idle``: nothing of the log waits or is sent."""
        sys_ = self.system
        m.submodules.report = report = ReportMux()
        m.submodules.readback = readback = Readback(self._spec.unit_length,
                                                    report_size("chromosome"))
        # The replay's running checksum over every step's state (params.board.REPLAY_STATE).
        replay_state = Cat(sys_.plant, sys_.state, sys_.motor, Const(0, 7), sys_.done,
                           Const(0, 7))
        m.submodules.replay_crc = replay_crc = catalog.CRC32_ETHERNET(
            data_width=len(replay_state)).create()
        m.d.comb += [replay_crc.data.eq(replay_state), replay_crc.start.eq(replay.crc_start),
                     replay_crc.valid.eq(replay.crc_valid)]
        wiring.connect(m, log.bytes, report.log)
        wiring.connect(m, report.data, wiring.flipped(self.reports.data))
        wiring.connect(m, readback.bytes, report.chromosome)
        m.d.comb += [sys_.ser_clk.eq(readback.ser_clk), readback.ser_data.eq(sys_.ser_data)]

        # The generation log is sent whenever the transmitter is free and the states are not
        # sending (they wait for the log to be empty, so reports keep their order).
        self._log_held = Signal(name="log_held")      # the states send (SEND, SENT)
        log_start = Signal(name="log_start")
        draining = Signal(name="draining")             # a log packet is being sent
        log_idle = Signal(name="log_idle")
        sending = Signal(Report, name="sending")       # the report on the line
        m.d.comb += [log_idle.eq((log.level == 0) & ~draining),
                     log_start.eq(~self.reports.busy & ~draining & (log.level != 0)
                                  & ~self._log_held),
                     sending.eq(Mux(log_start | draining, Report.LOG, kind))]
        with m.If(log_start):
            m.d.sync += draining.eq(1)
            m.d.comb += self.reports.start.eq(1)    # a log packet (the states never send then)
        with m.Elif(draining & ~self.reports.busy):
            m.d.sync += draining.eq(0)
        sources = {
            "fitness":  dict(generation=evo.generation, fitness=evo.fitness, best=evo.best,
                             accepted=evo.accepted, rate=evo.rate_points),
            "io":       dict(state=sys_.state, motor=sys_.motor, done=sys_.done,
                             fitness=sys_.fitness),
            "beam":     dict(ms=sys_.fitness, x=sys_.plant.x, v=sys_.plant.v, b=sys_.plant.b,
                             state=sys_.state, motor=sys_.motor, done=sys_.done,
                             checksum=replay_crc.crc),
            "finished": dict(generation=evo.generation, best=evo.best, cycles=counters.cycles,
                             flags=dict(success=evo.success, replayable=evo.accepted),
                             steps=counters.steps, neutral=counters.neutral,
                             resumed=counters.resumed),
            "test":     dict(framing_errors=self.framing_errors, bad_packets=self.bad_packets,
                             features=dict(incremental=int(self._incremental)),
                             echo=self._echo),
        }
        assert all(set(fields) == set(report_layout(name).members)
                   for name, fields in sources.items())
        m.d.comb += [target.eq(value) for name, fields in sources.items()
                     for target, value in _members(getattr(report, name), fields)]
        m.d.comb += [report.kind.eq(sending), report.echo_length.eq(self._echo_length),
                     report.index.eq(self.reports.index), self.reports.code.eq(sending),
                     self.reports.length.eq(report.length),
                     report.log_length.eq(LOG_ENTRY_BYTES
                                          * Mux(log.level > LOG_ENTRIES, LOG_ENTRIES,
                                                log.level)),
                     # the chromosome is read back as the transmitter starts
                     readback.start.eq(self.reports.start & (sending == Report.CHROMOSOME)),
                     readback.cancel.eq(~self.reports.busy)]
        return log_idle
