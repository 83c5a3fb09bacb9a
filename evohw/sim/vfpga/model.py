"""Clear reference evaluators of the two virtual FPGAs: sensor word + chromosome -> output.

Written for clarity, one LE at a time; :mod:`evohw.sim.vfpga.fast` is the fast engine, tested equal
to this. The bit orders are those of :mod:`evohw.sim.vfpga.codec`. The evaluators take optional
stuck-at fault masks (``stuck0``, ``stuck1``; the sites of :mod:`evohw.sim.vfpga.sites`): the model
of the fault-injection gateware.
"""

import numpy as np

from evohw.params.sensors import reachable_words
from evohw.params.vfpga import FIXED, REDUCING, get_architecture
from evohw.sim.vfpga.codec import decode, random_chromosome
from evohw.sim.vfpga.sites import as_mask

__all__ = ["fixed_function", "reducing_function", "layer_values", "evaluate", "motor",
           "evaluate_words", "random_vectors", "MOTOR_BIT"]

#: The reducing-layer design's motor direction is bit 2 (the MSB) of its 3-bit output.
MOTOR_BIT = 2
_MASK3 = 0b111

# Indexed by function code (evohw.sim.vfpga.codec.FIXED_FUNCTIONS, REDUCING_FUNCTIONS).
_FIXED_FNS = (
    lambda a, b: a,                 # 000 A
    lambda a, b: 1 - a,             # 001 NOT A
    lambda a, b: b,                 # 010 B
    lambda a, b: 1 - b,             # 011 NOT B
    lambda a, b: a & b,             # 100 AND
    lambda a, b: a | b,             # 101 OR
    lambda a, b: 1 - (a & b),       # 110 NAND
    lambda a, b: 1 - (a | b),       # 111 NOR
)
_REDUCING_FNS = (
    lambda a, b: a,                 # 000 A
    lambda a, b: ~a & _MASK3,       # 001 NOT A
    lambda a, b: (a + b) & _MASK3,  # 010 A + B, the carry out of bit 2 dropped
    lambda a, b: a & b,             # 011 AND
    lambda a, b: a | b,             # 100 OR
    lambda a, b: ~(a & b) & _MASK3,  # 101 NAND
    lambda a, b: ~(a | b) & _MASK3,  # 110 NOR
    lambda a, b: a ^ b,             # 111 XOR
)


def fixed_function(layer, code, a, b):
    """One fixed-layer LE on bits ``a``, ``b``: layer 1 codes 0 A, 1 NOT B; layers 2-4 the
    eight codes of docs/vfpga.md, Fixed layer."""
    if layer == 1:
        return a if code == 0 else 1 - b
    return _FIXED_FNS[code](a, b)


def reducing_function(code, a, b):
    """One reducing-layer LE on 3-bit groups ``a``, ``b`` (docs/vfpga.md; SUM drops its
    carry)."""
    return _REDUCING_FNS[code](a, b)


def layer_values(arch, bits, word, *, stuck0=None, stuck1=None):
    """Every LE's output for one 32-bit sensor word: a list per layer (bits for the fixed
    layer, 3-bit group values for the reducing layer), layer 1 first; with fault masks, the
    faulty outputs."""
    arch = get_architecture(arch)
    return _layer_values(arch, decode(arch, bits), word, _masks(arch, stuck0, stuck1))


def _masks(arch, stuck0, stuck1):
    """Per LE, the (stuck-at-0, stuck-at-1) bits of its output group as integers."""
    s0, s1 = as_mask(stuck0, arch, "stuck0"), as_mask(stuck1, arch, "stuck1")
    g = arch.group_bits
    return [(sum(int(s0[g * r + k]) << k for k in range(g)),
             sum(int(s1[g * r + k]) << k for k in range(g))) for r in range(len(s0) // g)]


def _layer_values(arch, layers, word, masks=None):
    word = int(word)
    if not 0 <= word < 1 << 32:
        raise ValueError(f"sensor word must be a 32-bit unsigned integer, not {word!r}")
    prev = [(word >> i) & 1 for i in range(32)]
    values = []
    r = 0                                       # LE index, layer by layer (the fault sites)
    for n, les in enumerate(layers, start=1):
        out = []
        for le in les:
            if arch is FIXED:
                a, b = prev[le.selects[0]], prev[le.selects[1]]
                value = fixed_function(n, le.function, a, b)
            elif n == 1:
                # Group bit k is input selects[k].
                value = sum(prev[s] << k for k, s in enumerate(le.selects))
            else:
                value = reducing_function(le.function, prev[le.selects[0]],
                                          prev[le.selects[1]])
            if masks is not None:
                # Stuck-at-0 bits cleared, then stuck-at-1 bits set (stuck-at-1 wins).
                stuck0, stuck1 = masks[r]
                value = (value & ~stuck0) | stuck1
            out.append(value)
            r += 1
        values.append(out)
        prev = out
    return values


def evaluate(arch, bits, word, *, stuck0=None, stuck1=None):
    """The design's output for one sensor word: the motor bit (fixed layer: XOR of the 16
    layer-4 outputs) or the 3-bit output group (reducing layer); with fault masks, that of
    the faulty circuit."""
    arch = get_architecture(arch)
    return _output(arch, layer_values(arch, bits, word, stuck0=stuck0, stuck1=stuck1)[-1])


def _output(arch, last):
    if arch is REDUCING:
        return last[0]
    out = 0
    for v in last:
        out ^= v
    return out


def motor(arch, bits, word):
    """The motor-direction bit for one sensor word (reducing layer: bit :data:`MOTOR_BIT` of
    the output)."""
    arch = get_architecture(arch)
    out = evaluate(arch, bits, word)
    return (out >> MOTOR_BIT) & 1 if arch is REDUCING else out


def evaluate_words(arch, bits, words, *, stuck0=None, stuck1=None):
    """:func:`evaluate` for many words (the chromosome decoded once): a list of ints."""
    arch = get_architecture(arch)
    layers = decode(arch, bits)
    masks = None if stuck0 is None and stuck1 is None else _masks(arch, stuck0, stuck1)
    return [_output(arch, _layer_values(arch, layers, w, masks)[-1]) for w in words]


def random_vectors(arch, seed, n_random=1000):
    """The seeded stimulus every tier checks: ``(bits, words)`` with a uniformly random
    chromosome and, as uint32, the 570 reachable words (flat table order) followed by
    ``n_random`` uniformly random 32-bit words (not one-hot)."""
    rng = np.random.default_rng(seed)
    bits = random_chromosome(arch, rng)
    extra = rng.integers(0, 1 << 32, n_random, dtype=np.uint64).astype(np.uint32)
    return bits, np.concatenate([reachable_words(), extra])
