"""Bit-exact model of the GA's random-number generator: a 32-bit maximal-length Galois LFSR.

Design (an open choice of SPEC section 8, made here and used by the HDL, the models and the fast
engine):

* 32 bits, polynomial x^32 + x^22 + x^2 + x + 1 (primitive: period 2^32 - 1; the test suite
  checks it), right-shifting Galois form with toggle mask ``0x80200003``.
* One LFSR step yields one random bit: the bit shifted out (the old LSB).
* A *draw* of n bits takes n consecutive steps; the first bit is the LSB of the drawn number.
  The hardware takes a whole draw in one clock (the n steps unrolled into an XOR network).
* The LFSR advances **only when the GA consumes random bits** (a draw), never on idle clocks, so
  a run's random sequence does not depend on how long each evaluation took, and the RTL and the
  model consume identical sequences generation by generation.
* Seeding: a user seed (any integer) maps to the non-zero state ``seed % (2^32 - 1) + 1``
  (:func:`state_from_seed`); the hardware loads the 32-bit state given and turns an all-zero load
  into 1, so it can never lock up.
"""

__all__ = ["WIDTH", "MASK", "PERIOD", "state_from_seed", "step", "LFSRModel"]

WIDTH = 32
MASK = 0x8020_0003           # taps 32, 22, 2, 1
PERIOD = 2**WIDTH - 1


def state_from_seed(seed):
    """The non-zero 32-bit LFSR state for a user seed (any integer)."""
    if not isinstance(seed, int) or isinstance(seed, bool):
        raise TypeError(f"seed must be an integer, not {seed!r}")
    return seed % PERIOD + 1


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
        if not 0 <= state < 2**WIDTH:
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
