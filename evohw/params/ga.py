"""Constants of the hardware GA (docs/ga.md): the LFSR, the GA unit's limits, the mutation rate
on its two lines and the ch.9 control program's rate schedule.

LFSR: 32 bits, polynomial x^32 + x^22 + x^2 + x + 1 (primitive: period 2^32 - 1), right-shifting
Galois form with toggle mask :data:`MASK`. One step yields one random bit (the old LSB); a draw
of n bits is n steps, the first bit the LSB of the number drawn. A user seed maps to a non-zero
state (:func:`state_from_seed`); the hardware turns an all-zero load into 1.
"""

__all__ = ["LFSR_WIDTH", "MASK", "PERIOD", "state_from_seed", "MAX_POINTS", "RATES",
           "check_unit", "check_rate", "rate_to_lines", "rate_from_lines", "rate_from_bits",
           "RATE_THRESHOLDS_MS", "ch9_rate", "mutation_probability"]

LFSR_WIDTH = 32
MASK = 0x8020_0003           # taps 32, 22, 2, 1
PERIOD = 2**LFSR_WIDTH - 1


def state_from_seed(seed):
    """The non-zero 32-bit LFSR state for a user seed (any integer)."""
    if not isinstance(seed, int) or isinstance(seed, bool):
        raise TypeError(f"seed must be an integer, not {seed!r}")
    return seed % PERIOD + 1


#: Most mutation points (positions drawn) per mutation: the rate is 1..4.
MAX_POINTS = 4
RATES = tuple(range(1, MAX_POINTS + 1))


def check_unit(length, pos_width):
    """Validate a GA unit's parameters (the gateware and the model both call this)."""
    if not isinstance(length, int) or length < 2:
        raise ValueError(f"length must be an integer >= 2, not {length!r}")
    if not isinstance(pos_width, int) or not 1 <= pos_width <= 32:
        raise ValueError(f"pos_width must be an integer in 1..32, not {pos_width!r}")
    if 2**pos_width < length:
        raise ValueError(f"pos_width {pos_width} cannot address all {length} bits")


def check_rate(rate):
    """``rate`` itself if it is a mutation rate (1..4); ValueError otherwise."""
    if rate not in RATES:
        raise ValueError(f"mutation rate must be 1..{MAX_POINTS}, not {rate!r}")
    return rate


def rate_to_lines(rate):
    """The value on the GA unit's two rate lines for a mutation rate: rate - 1."""
    return check_rate(rate) - 1


def rate_from_lines(value):
    """The mutation rate the two rate lines (or two chromosome bits) encode: value + 1."""
    return value + 1


def rate_from_bits(bits):
    """Mutation rate (1..4) encoded by a chromosome's last two bits (the ch.8 GA units):
    ``1 + bits[L-2] + 2 * bits[L-1]``."""
    return rate_from_lines(int(bits[-2]) + 2 * int(bits[-1]))


#: ch.9 rate schedule: one point fewer at each of these best fitnesses (ms), from 4 points
#: while the controller is poor to 1 once it is good.
RATE_THRESHOLDS_MS = (2_000, 20_000, 150_000)


def ch9_rate(best_ms):
    """Mutation rate (points per mutation, 1..4) of the ch.9 control program, set inversely to
    the best fitness so far."""
    return MAX_POINTS - sum(best_ms >= t for t in RATE_THRESHOLDS_MS)


def mutation_probability(length, pos_width, points, units=1):
    """Chance that at least one bit flips: 1 - (1 - L / 2^r)^(n * units).

    (Two points hitting the same bit cancel out; that second-order effect is ignored here as in
    the thesis.)"""
    return 1 - (1 - length / 2**pos_width) ** (points * units)
