"""The GA's random-number generator: a 32-bit Galois LFSR that yields a whole draw per clock."""

from amaranth.hdl import Cat, Module, Mux, Signal
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from evohw.params.ga import LFSR_WIDTH as WIDTH
from evohw.params.ga import MASK

__all__ = ["LFSR"]


class LFSR(wiring.Component):
    """Maximal-length LFSR, bit-exact with :class:`evohw.sim.ga.lfsr.LFSRModel`.

    ``bits`` always shows the next ``draw`` random bits (the outputs of the next ``draw`` LFSR
    steps, first bit in the LSB); a clock with ``take`` high consumes them, advancing the
    register by ``draw`` steps at once. Idle clocks do not advance it.

    Parameters
    ----------
    draw : int
        Random bits per draw (the GA's position width, 1..32).

    Members
    -------
    seed : In(32)
        State to load.
    load : In(1)
        Load ``seed`` this clock (an all-zero seed loads 1). Wins over ``take``.
    take : In(1)
        Consume ``bits`` this clock.
    bits : Out(draw)
        The next draw.
    state : Out(32)
        The register (observation).
    """

    def __init__(self, draw):
        if not isinstance(draw, int) or not 1 <= draw <= WIDTH:
            raise ValueError(f"draw must be an integer in 1..{WIDTH}, not {draw!r}")
        self._draw = draw
        super().__init__({
            "seed":  In(WIDTH),
            "load":  In(1),
            "take":  In(1),
            "bits":  Out(draw),
            "state": Out(WIDTH, init=1),
        })

    @property
    def draw(self):
        return self._draw

    def elaborate(self, platform):
        m = Module()
        # Unroll `draw` Galois steps: out = s[0]; s = (s >> 1) ^ (MASK if out else 0).
        # Each intermediate state is a named signal, so the netlist shares it.
        s = self.state
        outs = []
        for j in range(self._draw):
            outs.append(s[0])
            after = Signal(WIDTH, name=f"after_{j + 1}")
            m.d.comb += after.eq((s >> 1) ^ Mux(s[0], MASK, 0))
            s = after
        m.d.comb += self.bits.eq(Cat(*outs))

        with m.If(self.load):
            m.d.sync += self.state.eq(Mux(self.seed == 0, 1, self.seed))
        with m.Elif(self.take):
            m.d.sync += self.state.eq(s)
        return m
