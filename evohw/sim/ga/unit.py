"""Bit-exact model of one hardware GA unit (mutation only), beside :mod:`evohw.hdl.ga.unit`.

Operations, in the order the control program issues them (docs/ga.md, GA unit):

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

from evohw.params.ga import check_rate, check_unit, rate_from_bits
from evohw.sim.ga.lfsr import LFSRModel

__all__ = ["GAUnitModel"]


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
        return check_rate(rate)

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
