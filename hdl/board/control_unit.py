"""The on-chip control unit: the ch.9 control program as a state machine, driven by packets."""

from amaranth.hdl import Cat, Const, Module, Signal, Value
from amaranth.lib import stream, wiring
from amaranth.lib.fifo import SyncFIFO
from amaranth.lib.wiring import In, Out

from evohw.hdl.board.packet_rx import COMMAND_DATA
from evohw.hdl.board.packet_tx import REPORT_DATA
from evohw.hdl.systems.signature import hardware_simulation_signature
from evohw.params.board import (
    COMMANDS,
    FINISHED_REPLAYABLE,
    FINISHED_SUCCESS,
    FLAG_REPORT_IMPROVEMENTS,
    command,
    report,
)
from evohw.params.ga import MAX_POINTS, RATE_THRESHOLDS_MS
from evohw.params.systems import SystemSpec

__all__ = ["ControlUnit", "pack"]


def _sized(value, width):
    """``value`` as exactly ``width`` bits: cut, or extended (by sign when signed)."""
    value = Value.cast(value)
    if len(value) >= width:
        return value[:width]
    fill = value[-1] if value.shape().signed else Const(0, 1)
    return Cat(value, *[fill] * (width - len(value)))


def pack(layout, values):
    """The data bytes of a report (a :class:`evohw.params.board.Field` layout), little-endian, from
    ``values`` (field name -> Amaranth value), as one value: byte k in bits [8k, 8k + 8)."""
    return Cat(_sized(values[f.name], 8 * f.size) for f in layout)


def _fields(layout, data):
    """``name -> slice of data`` of a command's fields (little-endian bytes)."""
    out, offset = {}, 0
    for f in layout:
        out[f.name] = data[8 * offset:8 * (offset + f.size)]
        offset += f.size
    return out


def _size(name):
    return sum(f.size for f in report(name).layouts[0])


# Where the shared states go back to (after the last frame of a replay: leave single-step
# mode, then go back to where the replay was asked for).
_RET_IDLE, _RET_PAUSED, _RET_CHECK, _RET_REPLAY, _RET_REPLAY_END = range(5)
# The report being sent.
_FITNESS, _IO, _BEAM, _FINISHED, _TEST, _CHROMOSOME = range(6)
#: Commands that act on the evolution: a flag each (a repeat before it acts is the same).
CONTROLS = ("start", "pause", "stop", "reset", "graphics_off")
#: Queries: each one answered, in order of arrival, from a queue of this depth.
QUERIES = ("get_fitness", "get_io", "test", "get_chromosome", "graphics_on")
QUEUE_DEPTH = 8


class ControlUnit(wiring.Component):
    """The control program of the ch.9 system (docs/systems.md, Control program), in gateware.

    Per generation: mutate (rate from the best fitness, :func:`evohw.params.ga.ch9_rate`), simulation
    reset, wait for done, read the fitness, replace if it is >= the best, report, until the
    target, the generation limit or a stop. Generation 0 evaluates the random parent of the GA
    reset. For the same seed it issues the same GA commands in the same order as the Python
    control program (:class:`evohw.host.control.program.ControlProgram`), so both write the same
    per-generation log. Between generations (and while idle or paused) it serves the host's
    commands (:mod:`evohw.params.board`, docs/board.md): the fitness, the chromosome by the serial
    read-back, the vFPGA's inputs and outputs, the comms test, and the single-step replay with
    a beam-state packet per step ("graphics on": at once when idle, after the evolution when it
    arrives during one). Queries wait in a queue and each is answered, in order; a query that
    finds the queue full is discarded (``overflow``). Reports are produced a byte at a time as
    the transmitter asks for them.

    Parameters
    ----------
    spec : evohw.params.systems.SystemSpec
        The system it drives: hardware simulation, one GA unit (its controller latency sets
        how long it lets the controller settle).

    Members
    -------
    system : In(hardware_simulation_signature())
        The system's control and status lines (connect to the system component).
    packet, code, length, data : In
        A command from :class:`evohw.hdl.board.packet_rx.PacketReceiver`.
    tx_start, tx_code, tx_length : Out; tx_data : Out(stream.Signature(8));
    tx_index, tx_busy : In
        A report to :class:`evohw.hdl.board.packet_tx.PacketTransmitter`.
    framing_errors, bad_packets : In(16)
        The receiver's error counters (sent in the comms-test reply).
    overflow : Out(1)
        One clock per query discarded because the queue was full.
    running, paused, finished, replaying : Out(1)
        Status (for the LEDs).
    """

    def __init__(self, spec):
        if not isinstance(spec, SystemSpec) or not spec.hardware_simulation or spec.units != 1:
            raise ValueError(f"spec must be a hardware-simulation SystemSpec with one GA unit, "
                             f"not {spec!r}")
        self._spec = spec
        super().__init__({
            "system":         In(hardware_simulation_signature()),
            "packet":         In(1),
            "code":           In(4),
            "length":         In(range(COMMAND_DATA + 1)),
            "data":           In(8 * COMMAND_DATA),
            "tx_start":       Out(1),
            "tx_code":        Out(4),
            "tx_length":      Out(range(REPORT_DATA + 1)),
            "tx_data":        Out(stream.Signature(8)),
            "tx_index":       In(range(REPORT_DATA + 1)),
            "tx_busy":        In(1),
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
        chrom_bits = self._spec.unit_length

        # --- the evolution's registers --------------------------------------------------------
        seed = Signal(32, name="seed")
        target = Signal(32, name="target")
        max_gen = Signal(32, name="max_generations")
        report_every = Signal(32, name="report_every")
        report_improvements = Signal(name="report_improvements")
        generation = Signal(32, name="generation")
        fitness = Signal(32, name="fitness")           # the last offspring's
        best = Signal(32, name="best")
        accepted = Signal(name="accepted")
        improved = Signal(name="improved")
        rate = Signal(range(MAX_POINTS + 1), name="rate")   # of the last mutation; 0: none
        since_report = Signal(32, name="since_report")
        cycles = Signal(64, name="cycles")
        counting = Signal(name="counting")
        success = Signal(name="success")
        wait = Signal(range(2 * settle + 1), name="wait")   # clocks left in a waiting state
        ret = Signal(range(5), name="ret")             # where a shared state returns to
        replay_home = Signal.like(ret, name="replay_home")
        kind = Signal(range(6), name="kind")           # the report being sent
        single = Signal(name="single")
        period = Signal(16, name="period")
        max_ms = Signal(32, name="max_ms")
        until_frame = Signal(16, name="until_frame")
        bit = Signal(range(8 * REPORT_DATA + 1), name="bit")    # read-back position
        byte = Signal(8, name="byte")                  # read-back byte being gathered
        m.d.comb += [sys_.single.eq(single), sys_.seed.eq(seed)]
        with m.If(counting):
            m.d.sync += cycles.eq(cycles + 1)
        with m.If(wait != 0):
            m.d.sync += wait.eq(wait - 1)

        # ch.9 rate schedule: one point fewer at each threshold of the best fitness.
        next_rate = Signal(range(MAX_POINTS + 1), name="next_rate")
        m.d.comb += next_rate.eq(MAX_POINTS - sum((best >= t) for t in RATE_THRESHOLDS_MS))
        m.d.comb += sys_.rate.eq(next_rate - 1)

        # --- commands: controls as flags (set below, after the states), queries queued -------
        codes = {c.name: c.code for c in COMMANDS}
        pending = {name: Signal(name=f"pending_{name}") for name in CONTROLS}
        start_data = Signal(name="start_data")          # the pending start carries data
        start_args = Signal.like(self.data, name="start_args")
        start_fields = _fields(command("start").layout(17), start_args)
        m.submodules.queries = queue = SyncFIFO(
            width=len(self.code) + len(self.length) + len(self.data), depth=QUEUE_DEPTH)
        head_code = queue.r_data[:len(self.code)]
        head_length = queue.r_data[len(self.code):len(self.code) + len(self.length)]
        head_data = queue.r_data[len(self.code) + len(self.length):]
        head = {name: queue.r_rdy & (head_code == codes[name]) for name in QUERIES}
        echo_tx = Signal(8 * 16, name="echo_tx")        # the echo being sent
        # "graphics on" taken from the queue: the replay to do, with its period and length.
        graphics = Signal(name="graphics")
        graphics_fields = _fields(command("graphics_on").layout(6), head_data)

        # --- reports: the byte the transmitter asks for -----------------------------------------
        reports = {
            _FITNESS: ("fitness", dict(generation=generation, fitness=fitness, best=best,
                                       accepted=accepted, rate=rate)),
            _IO: ("io", dict(state=sys_.state.as_value(), motor=sys_.motor, done=sys_.done,
                             fitness=sys_.fitness)),
            _BEAM: ("beam", dict(ms=sys_.fitness, x=sys_.x, v=sys_.v, b=sys_.b,
                                 state=sys_.state.as_value(), motor=sys_.motor,
                                 done=sys_.done)),
            _FINISHED: ("finished", dict(generation=generation, best=best, cycles=cycles,
                                         flags=Cat(success, accepted))),
        }
        assert (FINISHED_SUCCESS, FINISHED_REPLAYABLE) == (1, 2)   # the flags' bits above
        with m.Switch(kind):
            for k, (name, values) in reports.items():
                with m.Case(k):
                    m.d.comb += [self.tx_data.valid.eq(1), self.tx_data.payload.eq(
                        pack(report(name).layouts[0], values).word_select(self.tx_index, 8))]
            with m.Case(_TEST):
                m.d.comb += [self.tx_data.valid.eq(1), self.tx_data.payload.eq(
                    Cat(self.framing_errors, self.bad_packets, echo_tx)
                    .word_select(self.tx_index, 8))]
            # _CHROMOSOME: the read-back states offer each byte as it is gathered

        def send(k, then):
            """Send report ``k`` once the transmitter is free, then go to ``then``."""
            name = {_TEST: "test", _CHROMOSOME: "chromosome", **{
                key: r[0] for key, r in reports.items()}}[k]
            m.d.sync += [kind.eq(k), self.tx_code.eq(report(name).code), ret.eq(then)]
            m.d.sync += self.tx_length.eq(_size(name))
            m.next = "SEND"

        def serve(home):
            """Answer the query at the head of the queue (from the idle, paused or check
            state)."""
            with m.If(head["get_fitness"]):
                m.d.comb += queue.r_en.eq(1)
                send(_FITNESS, home)
            with m.Elif(head["get_io"]):
                m.d.comb += queue.r_en.eq(1)
                send(_IO, home)
            with m.Elif(head["test"]):
                m.d.comb += queue.r_en.eq(1)
                m.d.sync += echo_tx.eq(head_data)
                send(_TEST, home)
                m.d.sync += self.tx_length.eq(_size("test") + head_length)
            with m.Elif(head["get_chromosome"]):         # the parent is stable between
                m.d.comb += queue.r_en.eq(1)            # generations
                m.d.sync += [ret.eq(home), kind.eq(_CHROMOSOME),
                             self.tx_code.eq(report("chromosome").code),
                             self.tx_length.eq(_size("chromosome"))]
                m.next = "READBACK"
            with m.Elif(head["graphics_on"]):
                m.d.comb += queue.r_en.eq(1)
                m.d.sync += [graphics.eq(1), period.eq(1), max_ms.eq(0)]
                with m.If(head_length != 0):
                    m.d.sync += [period.eq(graphics_fields["period"]),
                                 max_ms.eq(graphics_fields["max_ms"])]
            if home != _RET_CHECK:                      # a replay waits for the evolution's end
                with m.Elif(graphics):
                    m.d.sync += [graphics.eq(0), replay_home.eq(home)]
                    with m.If(accepted):                # the vFPGA holds the best
                        m.next = "REPLAY"

        clear = [generation.eq(0), fitness.eq(0), best.eq(0), accepted.eq(0), rate.eq(0),
                 success.eq(0), single.eq(0), counting.eq(0), graphics.eq(0)]

        with m.FSM(name="control") as fsm:
            with m.State("IDLE"):
                m.d.sync += [pending["pause"].eq(0), pending["stop"].eq(0),
                             pending["graphics_off"].eq(0)]
                with m.If(pending["reset"]):
                    m.d.sync += [pending["reset"].eq(0), *clear, self.finished.eq(0)]
                with m.Elif(pending["start"]):
                    m.d.sync += pending["start"].eq(0)
                    with m.If(start_data):                # a new evolution; resuming is ignored
                        m.d.sync += [*clear, self.finished.eq(0), cycles.eq(0),
                                     counting.eq(1), since_report.eq(0),
                                     seed.eq(start_fields["seed"]),
                                     target.eq(start_fields["target_ms"]),
                                     max_gen.eq(start_fields["max_generations"]),
                                     report_every.eq(start_fields["report_every"]),
                                     report_improvements.eq(start_fields["flags"]
                                                            & FLAG_REPORT_IMPROVEMENTS)]
                        m.next = "SEED"
                with m.Else():
                    serve(_RET_IDLE)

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
                    with m.If(better & (generation != 0)):
                        m.next = "REPLACE"
                    with m.Else():
                        m.next = "REPORT"
            with m.State("REPLACE"):
                m.d.comb += sys_.replace.eq(1)
                m.next = "REPORT"
            with m.State("REPORT"):
                # every report_every-th generation (generation 0 starts the count)
                periodic = (report_every != 0) & (since_report + 1 >= report_every)
                with m.If(periodic | (generation == 0)):
                    m.d.sync += since_report.eq(0)
                with m.Else():
                    m.d.sync += since_report.eq(since_report + 1)
                with m.If((generation == 0) | periodic | (report_improvements & improved)):
                    send(_FITNESS, _RET_CHECK)
                with m.Else():
                    m.next = "CHECK"
            with m.State("CHECK"):
                with m.If(pending["reset"]):
                    m.next = "IDLE"
                with m.Elif(best >= target):
                    m.d.sync += success.eq(1)
                    m.next = "FINISH"
                with m.Elif(((max_gen != 0) & (generation >= max_gen)) | pending["stop"]):
                    m.next = "FINISH"
                with m.Elif(pending["pause"]):
                    m.d.sync += [pending["pause"].eq(0), counting.eq(0)]
                    m.next = "PAUSED"
                with m.Elif(queue.r_rdy):
                    serve(_RET_CHECK)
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
                with m.If(pending["reset"]):
                    m.next = "IDLE"
                with m.Elif(pending["stop"]):
                    m.next = "FINISH"
                with m.Elif(pending["start"]):
                    m.d.sync += pending["start"].eq(0)
                    with m.If(~start_data):               # "start" without data resumes
                        m.d.sync += counting.eq(1)
                        m.next = "CHECK"
                with m.Else():
                    serve(_RET_PAUSED)
            with m.State("FINISH"):
                m.d.sync += [pending["stop"].eq(0), counting.eq(0), self.finished.eq(1)]
                send(_FINISHED, _RET_IDLE)

            # -- the serial read-back of the best chromosome, a byte at a time -----------------
            with m.State("READBACK"):
                m.d.comb += sys_.ser_reset.eq(1)
                m.d.sync += [bit.eq(0), byte.eq(0)]
                with m.If(~self.tx_busy):
                    m.d.comb += self.tx_start.eq(1)
                    m.next = "READ_BIT"
            with m.State("READ_BIT"):                    # bits past the chromosome are 0
                m.d.sync += byte.bit_select(bit[:3], 1).eq(sys_.ser_data & (bit < chrom_bits))
                m.next = "SER_CLK"
            with m.State("SER_CLK"):
                m.d.comb += sys_.ser_clk.eq(bit < chrom_bits)
                m.d.sync += bit.eq(bit + 1)
                m.next = "READ_BIT"
                with m.If(bit[:3] == 7):
                    m.next = "OFFER"
            with m.State("OFFER"):                       # the byte gathered, to the transmitter
                m.d.comb += [self.tx_data.valid.eq(1), self.tx_data.payload.eq(byte)]
                with m.If(self.tx_data.ready):
                    m.d.sync += byte.eq(0)
                    m.next = "READ_BIT"
                    with m.If(bit == 8 * _size("chromosome")):
                        m.next = "SENT"
                with m.Elif(~self.tx_busy):              # cannot happen; never wait forever
                    m.next = "SENT"

            # -- the single-step replay, a beam-state packet per step ----------------------------
            with m.State("REPLAY"):
                m.d.sync += [single.eq(1), wait.eq(1), until_frame.eq(0)]
                m.next = "REPLAY_RESET"
            with m.State("REPLAY_RESET"):
                with m.If(wait == 0):
                    m.d.comb += sys_.sim_reset.eq(1)
                    m.d.sync += wait.eq(settle)
                    m.next = "REPLAY_LOOK"
            with m.State("REPLAY_LOOK"):
                with m.If(wait == 0):
                    last = sys_.done | ((max_ms != 0) & (sys_.fitness >= max_ms)) \
                        | pending["graphics_off"] | pending["reset"] | pending["stop"]
                    with m.If(last | (until_frame == 0)):
                        m.d.sync += until_frame.eq(period - 1)
                        send(_BEAM, _RET_REPLAY)
                        with m.If(last):
                            m.d.sync += [pending["graphics_off"].eq(0),
                                         ret.eq(_RET_REPLAY_END)]
                    with m.Else():
                        m.d.sync += until_frame.eq(until_frame - 1)
                        m.next = "REPLAY_STEP"
            with m.State("REPLAY_STEP"):                  # one step, then let it settle
                m.d.comb += sys_.strobe.eq(1)
                m.d.sync += wait.eq(2 * settle - 1)
                m.next = "REPLAY_LOOK"

            # -- shared: send the report chosen, then return -----------------------------------
            with m.State("SEND"):
                with m.If(~self.tx_busy):
                    m.d.comb += self.tx_start.eq(1)
                    m.next = "SENT"
            with m.State("SENT"):                          # until the transmitter is done
                with m.If(~self.tx_busy & ~self.tx_start):
                    with m.Switch(ret):
                        with m.Case(_RET_CHECK):
                            m.next = "CHECK"
                        with m.Case(_RET_PAUSED):
                            m.next = "PAUSED"
                        with m.Case(_RET_REPLAY):
                            m.next = "REPLAY_STEP"
                        with m.Case(_RET_REPLAY_END):
                            m.d.sync += single.eq(0)
                            m.next = "IDLE"
                            with m.If(replay_home == _RET_PAUSED):
                                m.next = "PAUSED"
                        with m.Default():
                            m.next = "IDLE"

            m.d.comb += [
                self.running.eq(~fsm.ongoing("IDLE") & ~fsm.ongoing("PAUSED") & counting),
                self.paused.eq(fsm.ongoing("PAUSED")),
                self.replaying.eq(single),
            ]

        # A control arriving sets its flag after the states above have cleared what they
        # acted on, so a control that arrives on the clock its like is acted on is not lost.
        with m.If(self.packet):
            for name in CONTROLS:
                with m.If(self.code == codes[name]):
                    m.d.sync += pending[name].eq(1)
                    if name == "start":
                        m.d.sync += [start_data.eq(self.length != 0),
                                     start_args.eq(self.data)]
            is_query = Cat(self.code == codes[name] for name in QUERIES).any()
            m.d.comb += [queue.w_data.eq(Cat(self.code, self.length, self.data)),
                         queue.w_en.eq(is_query),
                         self.overflow.eq(is_query & ~queue.w_rdy)]
        return m
