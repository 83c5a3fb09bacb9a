"""Bit-exact model of the GA's random-number generator, the 32-bit Galois LFSR of
:mod:`evohw.params.ga` (docs/ga.md, LFSR).

* One LFSR step yields one random bit: the bit shifted out (the old LSB).
* A *draw* of n bits takes n consecutive steps; the first bit is the LSB of the drawn number.
  The hardware takes a whole draw in one clock (the n steps unrolled into an XOR network).
* The LFSR advances **only when the GA consumes random bits** (a draw), never on idle clocks, so
  a run's random sequence does not depend on how long each evaluation took, and the RTL and the
  model consume identical sequences generation by generation.
"""

from evohw.params.ga import LFSR_WIDTH, MASK

__all__ = ["step", "LFSRModel"]


def step(state):
    """One LFSR step: returns ``(next_state, output_bit)``."""
    bit = state & 1
    state >>= 1
    if bit:
        state ^= MASK
    return state, bit


class LFSRModel:
    """The LFSR with a count of the bits drawn so far (useful for lockstep checks)."""

    def __init__(self, state=1):
        self.load(state)

    def load(self, state):
        """Load a raw 32-bit state as the hardware does (0 becomes 1)."""
        if not 0 <= state < 2**LFSR_WIDTH:
            raise ValueError(f"LFSR state must be a 32-bit unsigned integer, not {state!r}")
        self.state = state or 1
        self.drawn = 0

    def draw(self, n):
        """Take n random bits; the first bit is the LSB of the result."""
        value = 0
        for j in range(n):
            self.state, bit = step(self.state)
            value |= bit << j
        self.drawn += n
        return value
