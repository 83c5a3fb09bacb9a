"""Bit-exact model of one hardware GA unit (mutation only), beside :mod:`hdl.ga_unit`.

Operations, in the order the control program issues them (SPEC section 3):

* ``reset``: fill the parent with random bits from the LFSR, ``draw`` bits per clock, chunk k
  going to bits ``[draw*k, draw*k + draw)`` (the last chunk's surplus bits are drawn and
  dropped); the offspring becomes a copy of the parent.
* ``mutate``: offspring = parent with ``n`` positions inverted, n = the mutation rate (1..4);
  each position is one ``draw``-bit number from the LFSR; a position >= L inverts nothing, and
  a position drawn twice is inverted twice. The rate is taken either from the unit's ``rate``
  input or from the parent's own last two bits (``rate = 1 + bits[L-2] + 2 * bits[L-1]``).
* ``replace``: parent <- offspring.
* serial read-back: the parent's bits in order, bit 0 first.
"""

import numpy as np

from .lfsr_model import LFSRModel

__all__ = ["MAX_POINTS", "rate_from_bits", "check_unit", "GAUnitModel", "mutation_probability"]

MAX_POINTS = 4


def rate_from_bits(bits):
    """Mutation rate (1..4) encoded by a chromosome's last two bits (the ch.8 GA units)."""
    return 1 + int(bits[-2]) + 2 * int(bits[-1])


def mutation_probability(length, pos_width, points, units=1):
    """Chance that at least one bit flips: 1 - (1 - L / 2^r)^(n * units) (SPEC section 3).

    (Two points hitting the same bit cancel out; that second-order effect is ignored here as in
    the thesis.)"""
    return 1 - (1 - length / 2**pos_width) ** (points * units)


def check_unit(length, pos_width):
    """Validate a GA unit's parameters (shared by the model and :class:`hdl.ga_unit.GAUnit`)."""
    if not isinstance(length, int) or length < 2:
        raise ValueError(f"length must be an integer >= 2, not {length!r}")
    if not isinstance(pos_width, int) or not 1 <= pos_width <= 32:
        raise ValueError(f"pos_width must be an integer in 1..32, not {pos_width!r}")
    if 2**pos_width < length:
        raise ValueError(f"pos_width {pos_width} cannot address all {length} bits")


class GAUnitModel:
    """One GA unit: parent memory, offspring register, mutation unit.

    Parameters
    ----------
    length : int
        Chromosome length L in bits.
    pos_width : int
        Bits per mutation position r (positions 0 .. 2^r - 1); also the bits drawn per clock.
    lfsr : LFSRModel
        The random source (shared between units in the four-unit system).
    rate_from_chromosome : bool
        Take the rate from the parent's last two bits instead of the ``rate`` argument.
    """

    def __init__(self, length, pos_width, lfsr=None, *, rate_from_chromosome=False):
        check_unit(length, pos_width)
        self.length = length
        self.pos_width = pos_width
        self.rate_from_chromosome = rate_from_chromosome
        self.lfsr = LFSRModel() if lfsr is None else lfsr
        self.parent = np.zeros(length, np.uint8)
        self.offspring = np.zeros(length, np.uint8)
        self.last_positions = []

    @property
    def fill_clocks(self):
        """Clocks (draws) a reset takes."""
        return -(-self.length // self.pos_width)

    def reset(self):
        for k in range(self.fill_clocks):
            chunk = self.lfsr.draw(self.pos_width)
            lo = k * self.pos_width
            hi = min(lo + self.pos_width, self.length)
            self.parent[lo:hi] = [(chunk >> j) & 1 for j in range(hi - lo)]
        self.offspring[:] = self.parent

    def rate(self, rate=None):
        """The number of points the next mutation will use."""
        if self.rate_from_chromosome:
            return rate_from_bits(self.parent)
        if rate not in (1, 2, 3, 4):
            raise ValueError(f"mutation rate must be 1..4, not {rate!r}")
        return rate

    def mutate(self, rate=None):
        n = self.rate(rate)
        self.offspring[:] = self.parent
        self.last_positions = [self.lfsr.draw(self.pos_width) for _ in range(n)]
        for pos in self.last_positions:
            if pos < self.length:
                self.offspring[pos] ^= 1
        return self.last_positions

    def replace(self):
        self.parent[:] = self.offspring
