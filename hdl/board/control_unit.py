"""The on-chip control unit: the ch.9 control program as a state machine, driven by packets."""

from amaranth.hdl import Cat, Const, Module, Mux, Signal
from amaranth.lib import data, enum, wiring
from amaranth.lib.crc import catalog
from amaranth.lib.wiring import In, Out

from evohw.hdl.board.command_queue import CommandQueue
from evohw.hdl.board.generation_log import GenerationLog
from evohw.hdl.board.protocol import (
    Report,
    command_signature,
    report_layout,
    report_signature,
    report_size,
)
from evohw.hdl.board.readback import Readback
from evohw.hdl.board.report_mux import ReportMux
from evohw.hdl.systems.signature import hardware_simulation_signature
from evohw.params.board import (
    ECHO_MAX,
    LOG_ENTRIES,
    LOG_ENTRY_BYTES,
    LOG_FORCE_EVERY,
    command,
)
from evohw.params.ga import MAX_POINTS, RATE_THRESHOLDS_MS
from evohw.params.systems import SystemSpec

__all__ = ["ControlUnit", "Return", "CONTROLS", "QUERIES", "QUEUE_DEPTH"]

#: Commands that act on the evolution: a flag each (a repeat before it acts is the same).
CONTROLS = ("start", "pause", "stop", "reset", "graphics_off")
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
    """Where the shared states (send a report, the replay) go back to."""
    IDLE = 0
    PAUSED = 1
    CHECK = 2
    REPLAY = 3          # the next step of the replay
    REPLAY_END = 4      # leave single-step mode, then back to where the replay was asked for


class ControlUnit(wiring.Component):
    """The control program of the ch.9 system (docs/systems.md, Control program), in gateware.

    Per generation: mutate (rate from the best fitness, :func:`evohw.params.ga.ch9_rate`),
    simulation reset, wait for done, read the fitness, replace if it is >= the best, report,
    until the target, the generation limit or a stop. Generation 0 evaluates the random parent
    of the GA reset. For the same seed it issues the same GA commands in the same order as the
    Python control program (:class:`evohw.host.control.program.ControlProgram`), so both write
    the same per-generation log. Between generations (and while idle or paused) it serves the
    host's commands (:mod:`evohw.params.board`, docs/board.md): the fitness, the chromosome by
    the serial read-back, the vFPGA's inputs and outputs, the comms test, and the single-step
    replay with a beam-state packet per step ("graphics on": at once when idle, after the
    evolution when it arrives during one). Queries wait in a
    :class:`~evohw.hdl.board.command_queue.CommandQueue` and each is answered, in order; a
    query that finds the queue full is discarded (``overflow``). Reports are produced a byte
    at a time as the transmitter asks for them
    (:class:`~evohw.hdl.board.report_mux.ReportMux`; the chromosome's by the
    :class:`~evohw.hdl.board.readback.Readback`).

    With ``incremental`` the system has the incremental evaluation unit
    (:class:`evohw.hdl.systems.incremental.IncrementalEvaluation`): generation 0 is evaluated
    from reset, every later offspring with ``sim_resume`` (unless the start asked for
    :data:`~evohw.params.board.FLAG_PLAIN`), and every accepted run becomes the parent's
    record (``accept``). The per-generation log is the same either way. The "finished" report
    counts the steps simulated and the offspring found neutral or resumed.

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

        m.submodules.queue = queue = CommandQueue([command(q).code for q in QUERIES],
                                                  QUEUE_DEPTH)
        m.submodules.report = report = ReportMux()
        m.submodules.readback = readback = Readback(self._spec.unit_length,
                                                    report_size("chromosome"))
        m.submodules.log = log = GenerationLog(LOG_DEPTH)
        # The replay's running checksum over every step's state (params.board.REPLAY_STATE).
        replay_state = Cat(sys_.plant, sys_.state, sys_.motor, Const(0, 7), sys_.done,
                           Const(0, 7))
        m.submodules.replay_crc = replay_crc = catalog.CRC32_ETHERNET(
            data_width=len(replay_state)).create()
        m.d.comb += replay_crc.data.eq(replay_state)
        wiring.connect(m, log.bytes, report.log)
        wiring.connect(m, wiring.flipped(self.commands), queue.commands)
        wiring.connect(m, report.data, wiring.flipped(self.reports.data))
        wiring.connect(m, readback.bytes, report.chromosome)
        m.d.comb += [sys_.ser_clk.eq(readback.ser_clk), readback.ser_data.eq(sys_.ser_data)]

        # --- the evolution's registers --------------------------------------------------------
        run = Signal.like(self.commands.payload.data.start, name="run")   # the start's fields
        generation = Signal(32, name="generation")
        fitness = Signal(32, name="fitness")           # the last offspring's
        best = Signal(32, name="best")
        accepted = Signal(name="accepted")
        improved = Signal(name="improved")
        rate = Signal(range(MAX_POINTS + 1), name="rate")   # of the last mutation; 0: none
        since_report = Signal(32, name="since_report")
        cycles = Signal(64, name="cycles")
        steps = Signal(64, name="steps")               # steps simulated
        neutral = Signal(32, name="neutral_offspring")
        resumed = Signal(32, name="resumed_offspring")
        counting = Signal(name="counting")
        success = Signal(name="success")
        wait = Signal(range(2 * settle + 1), name="wait")   # clocks left in a waiting state
        ret = Signal(Return, name="ret")               # where a shared state returns to
        replay_home = Signal(Return, name="replay_home")
        single = Signal(name="single")
        period = Signal(16, name="period")
        max_ms = Signal(32, name="max_ms")
        until_frame = Signal(16, name="until_frame")
        m.d.comb += [sys_.single.eq(single), sys_.seed.eq(run.seed)]
        with m.If(counting):
            m.d.sync += cycles.eq(cycles + 1)
        incremental = Signal(name="incremental")       # this evolution's evaluation
        evaluating = Signal(name="evaluating")         # an offspring's evaluation: its steps
        if self._incremental:
            m.d.comb += incremental.eq(~run.flags.plain)
            # counted a clock late: the pulses end long combinational paths (the walk's
            # comparison), the counters' adders must not lengthen them
            pulses = Signal(3, name="counter_pulses")
            m.d.sync += pulses.eq(Cat(sys_.stepped, sys_.neutral, sys_.resumed)
                                  & Cat(evaluating, evaluating, evaluating))
            with m.If(counting & pulses[0]):
                m.d.sync += steps.eq(steps + 1)
            with m.If(counting & pulses[1]):
                m.d.sync += neutral.eq(neutral + 1)
            with m.If(counting & pulses[2]):
                m.d.sync += resumed.eq(resumed + 1)
        with m.If(wait != 0):
            m.d.sync += wait.eq(wait - 1)

        # ch.9 rate schedule: one point fewer at each threshold of the best fitness.
        next_rate = Signal(range(MAX_POINTS + 1), name="next_rate")
        m.d.comb += next_rate.eq(MAX_POINTS - sum((best >= t) for t in RATE_THRESHOLDS_MS))
        m.d.comb += sys_.rate.eq(next_rate - 1)

        # --- the controls: a flag each, set when one arrives (at the end) ---------------------
        pending = Signal(data.StructLayout({name: 1 for name in CONTROLS}), name="pending")
        start_data = Signal(name="start_data")          # the pending start carries data
        start = Signal.like(run, name="start_args")

        # --- the reports: read where they are, as the transmitter asks ------------------------
        kind = Signal(Report, name="kind")             # the report the states below send
        # The generation log is sent whenever the transmitter is free and the states below
        # are not sending (they wait for the log to be empty, so reports keep their order).
        log_start = Signal(name="log_start")
        draining = Signal(name="draining")             # a log packet is being sent
        log_idle = Signal(name="log_idle")             # nothing of the log waits or is sent
        sending = Signal(Report, name="sending")       # the report on the line
        m.d.comb += [log_idle.eq((log.level == 0) & ~draining),
                     sending.eq(Mux(log_start | draining, Report.LOG, kind))]
        with m.If(log_start):
            m.d.sync += draining.eq(1)
        with m.Elif(draining & ~self.reports.busy):
            m.d.sync += draining.eq(0)
        echo = Signal(data.ArrayLayout(8, ECHO_MAX), name="echo_tx")    # the echo being sent
        echo_length = Signal(range(ECHO_MAX + 1), name="echo_length")
        sources = {
            "fitness":  dict(generation=generation, fitness=fitness, best=best,
                             accepted=accepted, rate=rate),
            "io":       dict(state=sys_.state, motor=sys_.motor, done=sys_.done,
                             fitness=sys_.fitness),
            "beam":     dict(ms=sys_.fitness, x=sys_.plant.x, v=sys_.plant.v, b=sys_.plant.b,
                             state=sys_.state,
                             motor=sys_.motor, done=sys_.done, checksum=replay_crc.crc),
            "finished": dict(generation=generation, best=best, cycles=cycles,
                             flags=dict(success=success, replayable=accepted), steps=steps,
                             neutral=neutral,
                             resumed=resumed),
            "test":     dict(framing_errors=self.framing_errors, bad_packets=self.bad_packets,
                             features=dict(incremental=int(self._incremental)),
                             echo=echo),
        }
        m.d.comb += [target.eq(value) for name, fields in sources.items()
                     for target, value in _members(getattr(report, name), fields)]
        assert all(set(fields) == set(report_layout(name).members)
                   for name, fields in sources.items())
        m.d.comb += [report.kind.eq(sending), report.echo_length.eq(echo_length),
                     report.index.eq(self.reports.index), self.reports.code.eq(sending),
                     self.reports.length.eq(report.length),
                     report.log_length.eq(LOG_ENTRY_BYTES
                                          * Mux(log.level > LOG_ENTRIES, LOG_ENTRIES,
                                                log.level)),
                     # the chromosome is read back as the transmitter starts
                     readback.start.eq(self.reports.start & (sending == Report.CHROMOSOME)),
                     readback.cancel.eq(~self.reports.busy)]

        # --- the queries: the head of the queue, answered from the idle, paused and check
        # states (``serve``, returning to ``home``) by a report or, for "graphics on", a replay
        # (when the evolution is over and the queue is empty).
        serve = Signal(name="serve")
        home = Signal(Return, name="home")
        query = queue.head.payload
        answer = Signal(name="answer")                  # the head is answered by a report
        graphics = Signal(name="graphics")              # a replay was asked for
        replay = Signal(name="replay")                  # ... and begins now
        m.d.comb += answer.eq(queue.head.valid
                              & Cat(query.code == command(q).code for q in ANSWERS).any())
        with m.If(serve & queue.head.valid):
            m.d.comb += queue.head.ready.eq(1)
            with m.Switch(query.code):
                for q, k in ANSWERS.items():
                    with m.Case(command(q).code):
                        m.d.sync += [kind.eq(k), ret.eq(home)]
                        if k is Report.TEST:
                            m.d.sync += [echo.eq(query.data.bytes), echo_length.eq(query.length)]
                with m.Case(command("graphics_on").code):
                    m.d.sync += [graphics.eq(1), period.eq(1), max_ms.eq(0)]
                    with m.If(query.length != 0):
                        m.d.sync += [period.eq(query.data.graphics_on.period),
                                     max_ms.eq(query.data.graphics_on.max_ms)]
        with m.Elif(serve & graphics):
            m.d.sync += [graphics.eq(0), replay_home.eq(home)]
            m.d.comb += replay.eq(accepted)            # the vFPGA holds the best

        clear = [generation.eq(0), fitness.eq(0), best.eq(0), accepted.eq(0), rate.eq(0),
                 success.eq(0), single.eq(0), counting.eq(0), graphics.eq(0)]

        with m.FSM(name="control") as fsm:
            with m.State("IDLE"):
                m.d.sync += [pending.pause.eq(0), pending.stop.eq(0),
                             pending.graphics_off.eq(0)]
                with m.If(pending.reset):
                    m.d.sync += [pending.reset.eq(0), *clear, self.finished.eq(0)]
                with m.Elif(pending.start):
                    m.d.sync += pending.start.eq(0)
                    with m.If(start_data):                # a new evolution; resuming is ignored
                        m.d.sync += [*clear, self.finished.eq(0), cycles.eq(0), steps.eq(0),
                                     neutral.eq(0), resumed.eq(0), counting.eq(1),
                                     since_report.eq(0), run.eq(start)]
                        m.next = "SEED"
                with m.Else():
                    m.d.comb += [serve.eq(1), home.eq(Return.IDLE)]
                    with m.If(answer):
                        m.next = "SEND"
                    with m.Elif(replay):
                        m.next = "REPLAY"

            # -- one evolution ---------------------------------------------------------------
            with m.State("SEED"):                           # load the LFSR, then the GA reset
                with m.If(~sys_.ga_busy):
                    m.d.comb += sys_.seed_load.eq(1)
                    m.next = "GA_RESET"
            with m.State("GA_RESET"):
                m.d.comb += sys_.ga_reset.eq(1)
                m.d.sync += wait.eq(1)
                m.next = "GA_WAIT"
            with m.State("GA_WAIT"):                        # the command line is low again
                with m.If((wait == 0) & ~sys_.ga_busy):
                    m.next = "EVALUATE"
            with m.State("EVALUATE"):
                # generation 0 from reset; later offspring against the parent's visit log
                if self._incremental:
                    with m.If(incremental & (generation != 0)):
                        m.d.comb += sys_.sim_resume.eq(1)
                    with m.Else():
                        m.d.comb += sys_.sim_reset.eq(1)
                else:
                    m.d.comb += sys_.sim_reset.eq(1)
                m.d.sync += wait.eq(settle)
                m.next = "EVAL_WAIT"
            with m.State("EVAL_WAIT"):
                with m.If((wait == 0) & sys_.done):
                    # equal fitness is accepted too; generation 0 always is
                    better = (generation == 0) | (sys_.fitness >= best)
                    m.d.sync += [fitness.eq(sys_.fitness), accepted.eq(better),
                                 improved.eq((generation != 0) & (sys_.fitness > best))]
                    with m.If(better):
                        m.d.sync += best.eq(sys_.fitness)
                        if self._incremental:              # its run is the parent's now
                            m.d.comb += sys_.accept.eq(1)
                    if not self._incremental:              # every run from reset
                        m.d.sync += steps.eq(steps + sys_.fitness)
                    with m.If(better & (generation != 0)):
                        m.next = "REPLACE"
                    with m.Else():
                        m.next = "REPORT"
            with m.State("REPLACE"):
                m.d.comb += sys_.replace.eq(1)
                m.next = "REPORT"
            with m.State("REPORT"):
                # The log: each generation whose offspring scored otherwise than the best
                # before it, and one at least every LOG_FORCE_EVERY generations.
                equal = (generation != 0) & accepted & ~improved
                forced = generation[:LOG_FORCE_EVERY.bit_length() - 1] == 0
                periodic = (run.report_every != 0) & (since_report + 1 >= run.report_every)
                with m.If(run.flags.log):
                    with m.If(equal & ~forced):
                        m.next = "CHECK"
                    with m.Else():
                        m.d.comb += [log.entry.valid.eq(1),
                                     log.entry.payload.generation.eq(generation),
                                     log.entry.payload.fitness.eq(fitness)]
                        with m.If(log.entry.ready):        # (full: wait for the line)
                            m.next = "CHECK"
                with m.Else():     # a report every report_every-th generation (0 counts)
                    with m.If(periodic | (generation == 0)):
                        m.d.sync += since_report.eq(0)
                    with m.Else():
                        m.d.sync += since_report.eq(since_report + 1)
                    with m.If((generation == 0) | periodic
                              | (run.flags.report_improvements & improved)):
                        m.d.sync += [kind.eq(Report.FITNESS), ret.eq(Return.CHECK)]
                        m.next = "SEND"
                    with m.Else():
                        m.next = "CHECK"
            with m.State("CHECK"):
                with m.If(pending.reset):
                    m.next = "IDLE"
                with m.Elif(best >= run.target_ms):
                    m.d.sync += success.eq(1)
                    m.next = "FINISH"
                with m.Elif(((run.max_generations != 0) & (generation >= run.max_generations))
                            | pending.stop):
                    m.next = "FINISH"
                with m.Elif(pending.pause):
                    m.d.sync += [pending.pause.eq(0), counting.eq(0)]
                    m.next = "PAUSED"
                with m.Elif(queue.head.valid):           # (a replay waits for the end)
                    m.d.comb += [serve.eq(1), home.eq(Return.CHECK)]
                    with m.If(answer):
                        m.next = "SEND"
                with m.Else():
                    m.next = "MUTATE"
            with m.State("MUTATE"):
                with m.If(~sys_.ga_busy):
                    m.d.comb += sys_.mutate.eq(1)
                    m.d.sync += [generation.eq(generation + 1), rate.eq(next_rate),
                                 wait.eq(1)]
                    m.next = "MUTATE_WAIT"
            with m.State("MUTATE_WAIT"):
                with m.If((wait == 0) & ~sys_.ga_busy):
                    m.next = "EVALUATE"
            with m.State("PAUSED"):
                with m.If(pending.reset):
                    m.next = "IDLE"
                with m.Elif(pending.stop):
                    m.next = "FINISH"
                with m.Elif(pending.start):
                    m.d.sync += pending.start.eq(0)
                    with m.If(~start_data):               # "start" without data resumes
                        m.d.sync += counting.eq(1)
                        m.next = "CHECK"
                with m.Else():
                    m.d.comb += [serve.eq(1), home.eq(Return.PAUSED)]
                    with m.If(answer):
                        m.next = "SEND"
                    with m.Elif(replay):
                        m.next = "REPLAY"
            with m.State("FINISH"):                        # once the log is on the line
                with m.If(log_idle):
                    m.d.sync += [pending.stop.eq(0), counting.eq(0), self.finished.eq(1),
                                 kind.eq(Report.FINISHED), ret.eq(Return.IDLE)]
                    m.next = "SEND"

            # -- the single-step replay, a beam-state packet per step ----------------------------
            with m.State("REPLAY"):
                m.d.comb += replay_crc.start.eq(1)
                m.d.sync += [single.eq(1), wait.eq(1), until_frame.eq(0)]
                m.next = "REPLAY_RESET"
            with m.State("REPLAY_RESET"):
                with m.If(wait == 0):
                    m.d.comb += sys_.sim_reset.eq(1)
                    m.d.sync += wait.eq(settle)
                    m.next = "REPLAY_LOOK"
            with m.State("REPLAY_LOOK"):
                with m.If(wait == 0):                     # this step's state, settled
                    m.d.comb += replay_crc.valid.eq(1)
                    last = sys_.done | ((max_ms != 0) & (sys_.fitness >= max_ms)) \
                        | pending.graphics_off | pending.reset | pending.stop
                    with m.If(last | (until_frame == 0)):
                        m.d.sync += [until_frame.eq(period - 1), kind.eq(Report.BEAM),
                                     ret.eq(Return.REPLAY)]
                        m.next = "SEND"
                        with m.If(last):
                            m.d.sync += [pending.graphics_off.eq(0),
                                         ret.eq(Return.REPLAY_END)]
                    with m.Else():
                        m.d.sync += until_frame.eq(until_frame - 1)
                        m.next = "REPLAY_STEP"
            with m.State("REPLAY_STEP"):                  # one step, then let it settle
                m.d.comb += sys_.strobe.eq(1)
                m.d.sync += wait.eq(2 * settle - 1)
                m.next = "REPLAY_LOOK"

            # -- shared: send the report chosen, then return -----------------------------------
            with m.State("SEND"):                 # once the transmitter and the log are free
                with m.If(kind == Report.CHROMOSOME):      # the parent is stable between
                    m.d.comb += sys_.ser_reset.eq(1)       # generations: read it back
                with m.If(~self.reports.busy & log_idle):
                    m.d.comb += self.reports.start.eq(1)
                    m.next = "SENT"
            with m.State("SENT"):                          # until the transmitter is done
                with m.If(~self.reports.busy):
                    with m.Switch(ret):
                        with m.Case(Return.CHECK):
                            m.next = "CHECK"
                        with m.Case(Return.PAUSED):
                            m.next = "PAUSED"
                        with m.Case(Return.REPLAY):
                            m.next = "REPLAY_STEP"
                        with m.Case(Return.REPLAY_END):
                            m.d.sync += single.eq(0)
                            m.next = "IDLE"
                            with m.If(replay_home == Return.PAUSED):
                                m.next = "PAUSED"
                        with m.Default():
                            m.next = "IDLE"

            m.d.comb += evaluating.eq(fsm.ongoing("EVALUATE") | fsm.ongoing("EVAL_WAIT"))
            m.d.comb += log_start.eq(~self.reports.busy & ~draining & (log.level != 0)
                                     & ~fsm.ongoing("SEND") & ~fsm.ongoing("SENT"))
            m.d.comb += [
                self.running.eq(~fsm.ongoing("IDLE") & ~fsm.ongoing("PAUSED") & counting),
                self.paused.eq(fsm.ongoing("PAUSED")),
                self.replaying.eq(single),
            ]

        with m.If(log_start):                     # a log packet (the states never send then)
            m.d.comb += self.reports.start.eq(1)

        # A control arriving sets its flag after the states above have cleared what they
        # acted on, so a control that arrives on the clock its like is acted on is not lost.
        received = self.commands.payload
        with m.If(self.commands.valid):
            for name in CONTROLS:
                with m.If(received.code == command(name).code):
                    m.d.sync += pending[name].eq(1)
            with m.If(received.code == command("start").code):
                m.d.sync += [start_data.eq(received.length != 0),
                             start.eq(received.data.start)]
        m.d.comb += self.overflow.eq(queue.overflow)
        return m
