"""The board's serial protocol (thesis Tables 8-4 and 8-5) and its extensions, as data
(docs/board.md).

A packet is ``HEADER, n, instruction, n data bytes, END``: ``n`` counts the data bytes only.
Multi-byte fields are little-endian. Every instruction has a fixed set of allowed data lengths;
a packet with another length, an unknown instruction or a wrong end byte is discarded (and
counted) by the receiver, which then looks for the next header.
"""

from dataclasses import dataclass, replace

from evohw.params.beam import DEFAULT_CALIBRATION, get_calibration
from evohw.params.systems import EVALUATIONS, get_system
from evohw.params.vfpga import VFPGA_VARIANTS, VfpgaVariant

__all__ = ["HEADER", "END", "MAX_DATA", "ECHO_MAX", "Field", "Command", "COMMANDS", "REPORTS",
           "command", "report", "START_FLAGS", "FINISHED_FLAGS", "FEATURES", "flag",
           "FLAG_REPORT_IMPROVEMENTS", "FINISHED_SUCCESS",
           "FINISHED_REPLAYABLE", "FLAG_PLAIN", "FLAG_LOG", "REPLAY_STATE", "LOG_ENTRY_BYTES",
           "LOG_ENTRIES", "LOG_FORCE_EVERY", "FEATURE_INCREMENTAL", "EVALUATIONS", "CLOCK_HZ", "BAUD",
           "board_divisor", "SIM_DIVISOR", "DEFAULT_VFPGA", "BoardSpec",
           "real_board"]

HEADER = 0xC4
END = 0xA4


@dataclass(frozen=True)
class Field:
    """One field of a packet's data: ``name``, ``size`` in bytes, ``signed``; a field of flags
    names its ``bits``, bit 0 first (the gateware sees it as a layout of those bits)."""
    name: str
    size: int
    signed: bool = False
    bits: tuple = ()

    def __post_init__(self):
        if len(self.bits) > 8 * self.size:
            raise ValueError(f"{self.name}: {len(self.bits)} flags do not fit {self.size} byte(s)")


#: "start" flags, bit 0 first: ``report_improvements``, also report every improvement of the
#: best fitness; ``plain``, evaluate every offspring from reset (the thesis' evaluation) on a
#: board built with the incremental evaluation; ``log``, the log in "log" packets (every
#: generation whose fitness differs from the best before it; the board's report period and
#: improvement flag are then not used).
START_FLAGS = ("report_improvements", "plain", "log")
#: "finished" flags: the target was reached; the vFPGA holds the best chromosome (a replay
#: shows it).
FINISHED_FLAGS = ("success", "replayable")
#: "comms test" features: the gateware has the incremental evaluation unit.
FEATURES = ("incremental",)


def flag(bits, name):
    """The value of the flag ``name`` of a flags field whose ``bits`` are named (its mask, for
    the host, which reads and writes bytes)."""
    return 1 << bits.index(name)


@dataclass(frozen=True)
class Command:
    """One instruction of a direction of the protocol: its code, name, the data layouts it may
    carry (each a tuple of fields; an empty tuple is no data) and how many free bytes may follow
    the fields (``echo``: the echoed bytes of "test comms")."""
    code: int
    name: str
    layouts: tuple = ((),)
    echo: int = 0

    def _sizes(self):
        return [sum(f.size for f in layout) for layout in self.layouts]

    @property
    def lengths(self):
        """The data lengths this instruction allows."""
        return tuple(sorted({size + k for size in self._sizes() for k in range(self.echo + 1)}))

    def layout(self, length):
        """The fields of a packet of this instruction with ``length`` data bytes (any echoed
        bytes follow them)."""
        for layout, size in zip(self.layouts, self._sizes()):
            if size <= length <= size + self.echo:
                return layout
        raise ValueError(f"instruction {self.name} ({self.code}) carries "
                         f"{' or '.join(map(str, self.lengths))} data bytes, not {length}")


_U32 = 4
#: Longest data of a host -> board packet (the echo of "test comms").
ECHO_MAX = 16

#: Host -> board (thesis Table 8-4). "start GA" with data starts a new evolution (seed, target,
#: generation limit (0: none), report period (0: none), flags); without data it resumes a
#: paused one. "graphics on" with data gives the period (every n-th step) and the longest replay
#: in ms (0: to the end).
COMMANDS = (
    Command(0, "start", ((), (Field("seed", _U32), Field("target_ms", _U32),
                              Field("max_generations", _U32), Field("report_every", _U32),
                              Field("flags", 1, bits=START_FLAGS)))),
    Command(1, "pause"),
    Command(2, "stop"),
    Command(3, "reset"),
    Command(4, "get_fitness"),
    Command(5, "get_chromosome"),
    Command(6, "get_io"),
    Command(7, "graphics_on", ((), (Field("period", 2), Field("max_ms", _U32)))),
    Command(8, "graphics_off"),
    Command(9, "test", echo=ECHO_MAX),
)

#: Board -> host (thesis Table 8-5). The fitness packet carries the generation (an extension);
#: "comms test" answers with the receiver's error counters, then the echoed bytes.
REPORTS = (
    Command(0, "fitness", ((Field("generation", _U32), Field("fitness", _U32),
                            Field("best", _U32), Field("accepted", 1), Field("rate", 1)),)),
    Command(1, "io", ((Field("state", _U32), Field("motor", 1), Field("done", 1),
                       Field("fitness", _U32)),)),
    Command(2, "chromosome", ((Field("bits", 48),),)),
    Command(3, "beam", ((Field("ms", _U32), Field("x", _U32, True), Field("v", _U32, True),
                         Field("b", _U32, True), Field("state", _U32), Field("motor", 1),
                         Field("done", 1), Field("checksum", _U32)),)),
    Command(4, "finished", ((Field("generation", _U32), Field("best", _U32),
                             Field("cycles", 8), Field("flags", 1, bits=FINISHED_FLAGS),
                             Field("steps", 8),
                             Field("neutral", _U32), Field("resumed", _U32)),)),
    Command(5, "test", ((Field("framing_errors", 2), Field("bad_packets", 2),
                         Field("features", 1, bits=FEATURES)),), echo=ECHO_MAX),
    # The per-generation log, compact (start flag FLAG_LOG): 1 to LOG_ENTRIES entries of the
    # generation's low 24 bits and its fitness; a generation whose offspring scored the best
    # fitness before it is left out (the host knows that entry: accepted, best unchanged).
    Command(6, "log", tuple(tuple(f for k in range(n)
                                  for f in (Field(f"generation{k}", 3), Field(f"fitness{k}", 3)))
                            for n in range(1, 9))),
)
#: Bytes of one log entry, and the entries a log packet carries at most.
LOG_ENTRY_BYTES = 6
LOG_ENTRIES = 8

#: The replay's running checksum: CRC-32 (zlib's, :data:`amaranth.lib.crc.catalog.CRC32_ETHERNET`)
#: over every step's state from 0 ms on, each as the 18 bytes of ``REPLAY_STATE``
#: (x, v, b, the sensor word, motor, done; little-endian): the host checks every step of the
#: replay against the model's, whichever steps it asked to see.
REPLAY_STATE = "<iiiIBB"


#: The longest data of any packet either way (the chromosome: 383 bits in 48 bytes).
MAX_DATA = max(max(c.lengths) for c in (*COMMANDS, *REPORTS))
assert MAX_DATA == 48
#: The "start" flags' values (:data:`START_FLAGS`), for the host.
FLAG_REPORT_IMPROVEMENTS, FLAG_PLAIN, FLAG_LOG = (flag(START_FLAGS, n) for n in START_FLAGS)
#: A log entry is sent at least every this many generations (the host unwraps the
#: generation's 24 bits from the last one it has).
LOG_FORCE_EVERY = 1 << 23
#: The "comms test" feature's value (:data:`FEATURES`), for the host.
FEATURE_INCREMENTAL = flag(FEATURES, "incremental")
#: The "finished" flags' values (:data:`FINISHED_FLAGS`), for the host.
FINISHED_SUCCESS, FINISHED_REPLAYABLE = (flag(FINISHED_FLAGS, n) for n in FINISHED_FLAGS)


def _by_name(table, name):
    for c in table:
        if c.name == name:
            return c
    raise ValueError(f"no instruction {name!r}; expected one of "
                     f"{', '.join(c.name for c in table)}")


def command(name):
    """A host -> board instruction by name."""
    return _by_name(COMMANDS, name)


def report(name):
    """A board -> host instruction by name."""
    return _by_name(REPORTS, name)


#: The ULX3S's oscillator, the board clock.
CLOCK_HZ = 25_000_000
#: The default serial speed of a real board: 1 Mbaud, exact from the 25 MHz clock (25 clocks a
#: bit) and from the ULX3S's FT231X USB-UART (3 MHz / 3). The next faster rates it makes
#: (1.5, 2, 3 Mbaud) are more than 2 % from any divisor of 25 MHz.
BAUD = 1_000_000
#: Clocks per bit of the simulated board's UART (small: simulation time is clocks).
SIM_DIVISOR = 4


#: The board's vFPGA unless one is asked for: the two-stage reducing layer, the incremental
#: board that meets its clock with margin on every board, device and placer seed (the
#: combinational one evolves in fewer clocks but has none; docs/board.md, Timing).
DEFAULT_VFPGA = VfpgaVariant.TWO_STAGE


def board_divisor(baud=BAUD, clock_hz=CLOCK_HZ):
    """Clocks per bit for a serial speed; ValueError if the error would exceed 2 %."""
    divisor = round(clock_hz / baud)
    if divisor < 4 or abs(clock_hz / divisor - baud) / baud > 0.02:
        raise ValueError(f"{baud} baud cannot be made from a {clock_hz} Hz clock within 2 %")
    return divisor


@dataclass(frozen=True)
class BoardSpec:
    """One build of the board's gateware.

    Members
    -------
    divisor : int
        UART clocks per bit (:func:`board_divisor` for a real board's baud rate).
    timeout : int
        Clocks of silence that abandon a packet begun (0: never).
    system : str
        The system it evolves: ``"ch9"``.
    calibration : str
        The beam constants its simulation unit is built with
        (:data:`evohw.params.beam.CALIBRATIONS`).
    evaluation : str
        ``"incremental"``: built with the incremental evaluation unit, which evaluates either
        way (the "start" flag :data:`FLAG_PLAIN` picks plain); ``"plain"``: without it, every
        offspring from reset (:data:`EVALUATIONS`).
    vfpga : evohw.params.vfpga.VfpgaVariant
        (or its word) ``"two-stage"`` (:data:`DEFAULT_VFPGA`): layer 3 registered, a step every 2 clocks, the
        loop through the vFPGA cut in two (with either evaluation); ``"combinational"``: the
        reducing layer unclocked, a simulation step per clock (no timing margin);
        ``"pipelined"``: every layer registered, a step every 10 clocks (only with
        ``evaluation="plain"``). The same evolution each way (docs/board.md, The bitstream).
        :attr:`VFPGAS` lists them.
    """
    divisor: int = SIM_DIVISOR
    timeout: int = 64 * SIM_DIVISOR
    system: str = "ch9"
    calibration: str = DEFAULT_CALIBRATION
    evaluation: str = "incremental"
    vfpga: VfpgaVariant = DEFAULT_VFPGA

    #: The variants' words (:data:`evohw.params.vfpga.VFPGA_VARIANTS`), as every ``--vfpga``.
    VFPGAS = VFPGA_VARIANTS

    def __post_init__(self):
        if not isinstance(self.divisor, int) or self.divisor < 4:
            raise ValueError(f"divisor must be an integer >= 4, not {self.divisor!r}")
        if not isinstance(self.timeout, int) or self.timeout < 0:
            raise ValueError(f"timeout must be a non-negative integer, not {self.timeout!r}")
        if self.system != "ch9":
            raise ValueError(f"the board evolves the ch9 system, not {self.system!r}")
        get_calibration(self.calibration)          # a ValueError naming the known ones
        if self.evaluation not in EVALUATIONS:
            raise ValueError(f"unknown evaluation {self.evaluation!r}; expected one of "
                             f"{', '.join(EVALUATIONS)}")
        object.__setattr__(self, "vfpga", VfpgaVariant.of(self.vfpga))   # names the words
        if not self.vfpga.steps_as_it_answers and self.incremental:
            raise ValueError("the incremental evaluation needs a vFPGA that answers within a "
                             "step (combinational or two-stage); build the pipelined vFPGA "
                             "with evaluation 'plain'")

    @property
    def incremental(self):
        """The gateware has the incremental evaluation unit."""
        return self.evaluation == "incremental"

    def system_spec(self):
        """The system's spec: ch.9 with the board's vFPGA and calibration."""
        spec = get_system(self.system).with_(vfpga=self.vfpga)
        return spec.with_(beam=spec.beam.calibrated(self.calibration))

    def with_(self, **changes):
        return replace(self, **changes)

    def to_dict(self):
        return dict(divisor=self.divisor, timeout=self.timeout, system=self.system,
                    calibration=self.calibration, evaluation=self.evaluation,
                    vfpga=self.vfpga.value)

    @classmethod
    def from_dict(cls, d):
        # a spec written before the vFPGA was an option is of the combinational board, the
        # only one there was then (not of today's default)
        return cls(**{"vfpga": "combinational", **d})


def real_board(baud=BAUD, clock_hz=CLOCK_HZ, calibration=DEFAULT_CALIBRATION,
               evaluation="incremental", vfpga=DEFAULT_VFPGA):
    """The spec of a real board: the divisor of the baud rate, a packet timeout of 10 ms."""
    return BoardSpec(divisor=board_divisor(baud, clock_hz), timeout=clock_hz // 100,
                     calibration=calibration, evaluation=evaluation, vfpga=vfpga)
