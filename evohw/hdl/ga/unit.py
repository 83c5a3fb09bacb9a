"""One hardware GA unit: parent memory, offspring register and mutation unit (no crossover)."""

from amaranth.hdl import Cat, Module, Signal
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from evohw.params.ga import MAX_POINTS, check_unit

__all__ = ["GAUnit", "system_ga_lines"]


class GAUnit(wiring.Component):
    """Mutation-only GA unit, bit-exact with :class:`evohw.sim.ga.unit.GAUnitModel`.

    Commands are control lines acted on at their rising edge (a pulse of any length is one
    command; a command that arrives while ``busy`` is ignored):

    * ``ga_reset``: fill parent and offspring with random bits, ``pos_width`` bits per clock
      (``ceil(L / pos_width)`` clocks, ``busy``); chunk k goes to bits ``[r*k, r*k + r)``.
    * ``mutate``: offspring = parent with ``n`` positions inverted, one position drawn per clock
      (n clocks, ``busy``); a position >= L inverts nothing. n = ``rate + 1`` from the two rate
      lines, or from the parent's last two bits when ``rate_from_chromosome``; sampled at the
      command.
    * ``replace``: parent <- offspring (one clock, never busy).
    * serial read-back: ``ser_data`` is parent bit ``index``; ``ser_reset`` (level) sets the index
      to 0 and each rising edge of ``ser_clk`` advances it (bit 0 is read first).

    Random bits come from an :class:`evohw.hdl.ga.lfsr.LFSR` (``rand``, consumed on clocks with
    ``take``), so that several units can share one generator.

    Parameters
    ----------
    length : int
        Chromosome length L.
    pos_width : int
        Bits per mutation position (and per fill clock) r; 2^r >= L.
    rate_from_chromosome : bool
        Rate from the parent's last two bits (ch.8 units) instead of the ``rate`` input.

    Members
    -------
    ga_reset, mutate, replace : In(1)
        Command lines.
    rate : In(2)
        Mutation rate minus one (ignored when ``rate_from_chromosome``).
    ser_reset, ser_clk : In(1)
        Serial read-back lines.
    rand : In(pos_width)
        Random bits from the LFSR.
    take : Out(1)
        ``rand`` is consumed this clock.
    busy : Out(1)
        A multi-clock command is in progress.
    offspring : Out(length)
        The offspring register: drives the virtual FPGA's configuration in parallel.
    parent : Out(length)
        The best-chromosome memory (observation).
    ser_data : Out(1)
        Serial read-back data.
    """

    def __init__(self, length, pos_width, *, rate_from_chromosome=False):
        check_unit(length, pos_width)
        self._length = length
        self._pos_width = pos_width
        self._rate_from_chromosome = bool(rate_from_chromosome)
        super().__init__({
            "ga_reset":  In(1),
            "mutate":    In(1),
            "replace":   In(1),
            "rate":      In(2),
            "ser_reset": In(1),
            "ser_clk":   In(1),
            "rand":      In(pos_width),
            "take":      Out(1),
            "busy":      Out(1),
            "offspring": Out(length),
            "parent":    Out(length),
            "ser_data":  Out(1),
        })

    @property
    def length(self):
        return self._length

    @property
    def pos_width(self):
        return self._pos_width

    @property
    def rate_from_chromosome(self):
        return self._rate_from_chromosome

    @property
    def fill_clocks(self):
        return -(-self._length // self._pos_width)

    def _rising(self, m, line, name):
        prev = Signal(name=f"{name}_prev")
        m.d.sync += prev.eq(line)
        return line & ~prev

    def elaborate(self, platform):
        m = Module()
        L, r = self._length, self._pos_width
        reset_cmd = self._rising(m, self.ga_reset, "ga_reset")
        mutate_cmd = self._rising(m, self.mutate, "mutate")
        replace_cmd = self._rising(m, self.replace, "replace")
        ser_clk_edge = self._rising(m, self.ser_clk, "ser_clk")

        count = Signal(range(max(self.fill_clocks, MAX_POINTS)), name="count")  # clock in op
        points = Signal(range(MAX_POINTS), name="points")      # points of this mutation - 1
        rate = self.parent[L - 2:] if self._rate_from_chromosome else self.rate

        # One-hot decoder of the drawn position: all zeros for positions >= L.
        flip = Signal(L, name="flip")
        m.d.comb += flip.eq(Cat(self.rand == j for j in range(L)))

        with m.FSM(name="ga"):
            with m.State("IDLE"):
                with m.If(reset_cmd):
                    m.d.sync += count.eq(0)
                    m.next = "FILL"
                with m.Elif(mutate_cmd):
                    m.d.sync += [count.eq(0), points.eq(rate)]
                    m.next = "MUTATE"
                with m.Elif(replace_cmd):
                    m.d.sync += self.parent.eq(self.offspring)
            with m.State("FILL"):
                m.d.comb += [self.busy.eq(1), self.take.eq(1)]
                with m.Switch(count):
                    for k in range(self.fill_clocks):
                        lo, hi = k * r, min(k * r + r, L)
                        with m.Case(k):
                            m.d.sync += [self.parent[lo:hi].eq(self.rand[:hi - lo]),
                                         self.offspring[lo:hi].eq(self.rand[:hi - lo])]
                m.d.sync += count.eq(count + 1)
                with m.If(count == self.fill_clocks - 1):
                    m.next = "IDLE"
            with m.State("MUTATE"):
                m.d.comb += [self.busy.eq(1), self.take.eq(1)]
                # The first point starts from the parent, later ones accumulate.
                base = Signal(L, name="base")
                m.d.comb += base.eq(self.offspring)
                with m.If(count == 0):
                    m.d.comb += base.eq(self.parent)
                m.d.sync += [self.offspring.eq(base ^ flip), count.eq(count + 1)]
                with m.If(count == points):
                    m.next = "IDLE"

        index = Signal(range(L + 1), name="ser_index")
        with m.If(self.ser_reset):
            m.d.sync += index.eq(0)
        with m.Elif(ser_clk_edge & (index < L)):
            m.d.sync += index.eq(index + 1)
        m.d.comb += self.ser_data.eq(self.parent.bit_select(index, 1))
        return m


def system_ga_lines():
    """The GA lines every system exposes to its control program (thesis Fig. 9-3): the LFSR
    seed and its load strobe, the GA commands (reset, mutate, replace), the busy status and the
    serial read-back of the best chromosome."""
    return {
        "seed":      In(32),
        "seed_load": In(1),
        "ga_reset":  In(1),
        "mutate":    In(1),
        "replace":   In(1),
        "ser_reset": In(1),
        "ser_clk":   In(1),
        "ga_busy":   Out(1),
        "ser_data":  Out(1),
    }
