"""Fast (numba, bit-sliced) evaluators of the virtual FPGAs, tested equal to
:mod:`evohw.sim.vfpga.model`.

The sensor words are transposed into bit planes: plane ``i`` holds input ``i`` of 64 words per
``uint64`` lane, so one LE is evaluated for 64 words with one bitwise operation (the 3-bit sum
of the reducing layer is a ripple adder on planes). For one chromosome the 570 reachable words
are 9 lanes: the whole equivalent lookup table costs a few thousand operations.

Public entry points: :func:`outputs` / :func:`motors` for any 32-bit words,
:func:`equivalent_table` for one chromosome and :func:`equivalent_tables` for many. The first
three take optional stuck-at fault masks (:mod:`evohw.sim.vfpga.sites`), the model of the
fault-injection gateware.
"""

import numpy as np
from numba import njit

from evohw.params.sensors import TABLE_SHAPE, TABLE_SIZE, reachable_words
from evohw.params.vfpga import FIXED, MOTOR_BIT, get_architecture
from evohw.sim.vfpga.codec import as_chromosome
from evohw.sim.vfpga.sites import as_mask

__all__ = ["word_planes", "outputs", "motors", "equivalent_table", "equivalent_tables"]

# Layer kinds of the generic kernel.
_FIXED_L1, _FIXED_FN, _ROUTE, _GROUP_FN = 0, 1, 2, 3
_ONE = np.uint64(1)


def _specs(arch):
    """int64[n_layers, 6]: les, muxes, sel_bits, func_bits, offset, kind."""
    rows = []
    for n, la in enumerate(arch.layers):
        if arch is FIXED:
            kind = _FIXED_L1 if n == 0 else _FIXED_FN
        else:
            kind = _ROUTE if n == 0 else _GROUP_FN
        rows.append((la.les, la.muxes, la.sel_bits, la.func_bits, la.offset, kind))
    return np.array(rows, np.int64)


_SPECS = {}


def _specs_of(arch):
    if arch.name not in _SPECS:
        _SPECS[arch.name] = _specs(arch)
    return _SPECS[arch.name]


@njit(cache=True)
def _planes(words):
    lanes = (words.size + 63) // 64
    p = np.zeros((32, lanes), np.uint64)
    for w in range(words.size):
        x = np.uint64(words[w])
        shift = np.uint64(w % 64)
        for i in range(32):
            p[i, w // 64] |= ((x >> np.uint64(i)) & _ONE) << shift
    return p


def word_planes(words):
    """uint64[32, lanes]: bit ``w % 64`` of ``planes[i, w // 64]`` is input ``i`` of word w."""
    words = np.asarray(words)
    if words.ndim != 1 or words.dtype.kind not in "iu" or words.size and (
            words.min() < 0 or words.max() >= 1 << 32):
        raise ValueError("words: expected a 1-d array of 32-bit unsigned integers")
    return _planes(words.astype(np.uint32))


@njit(cache=True, inline="always")
def _field(bits, offset, width):
    v = 0
    for k in range(width):
        v |= np.int64(bits[offset + k]) << k
    return v


@njit(cache=True, inline="always")
def _bool_fn(f, a, b):
    # Fixed-layer codes: 0 A, 1 NOT A, 2 B, 3 NOT B, 4 AND, 5 OR, 6 NAND, 7 NOR.
    if f == 0:
        return a
    if f == 1:
        return ~a
    if f == 2:
        return b
    if f == 3:
        return ~b
    if f == 4:
        return a & b
    if f == 5:
        return a | b
    if f == 6:
        return ~(a & b)
    return ~(a | b)


# Reducing-layer codes 0 A, 1 NOT A, 3 AND, 4 OR, 5 NAND, 6 NOR act bit by bit, as fixed codes
# 0, 1, 4, 5, 6, 7 do on single bits (2, the sum, and 7, XOR, are handled apart).
_GROUP_TO_BIT_CODE = np.array([0, 1, -1, 4, 5, 6, 7, -1], np.int64)


@njit(cache=True, inline="always")
def _group_bit_fn(f, a, b):
    if f == 7:
        return a ^ b
    return _bool_fn(_GROUP_TO_BIT_CODE[f], a, b)


@njit(cache=True)
def _run(bits, specs, planes, stuck0, stuck1):
    """Final-layer signals uint64[les, 3, lanes] (group bit k in [:, k]) for one chromosome,
    with the LE output bits set in the fault masks ``stuck0`` / ``stuck1`` (uint8 per site,
    :mod:`evohw.sim.vfpga.sites`) held at 0 / 1."""
    lanes = planes.shape[1]
    prev = np.zeros((32, 3, lanes), np.uint64)
    prev[:, 0, :] = planes
    group_bits = 1 if specs[0, 5] == _FIXED_L1 else 3
    r = 0                                   # LE index, layer by layer (the fault sites)
    for layer in range(specs.shape[0]):
        les, muxes, sel_bits, func_bits, offset, kind = specs[layer]
        le_bits = muxes * sel_bits + func_bits
        cur = np.zeros((les, 3, lanes), np.uint64)
        for j in range(les):
            o = offset + j * le_bits
            s0 = _field(bits, o, sel_bits)
            s1 = _field(bits, o + sel_bits, sel_bits)
            f = _field(bits, o + muxes * sel_bits, func_bits)
            if kind == _ROUTE:
                s2 = _field(bits, o + 2 * sel_bits, sel_bits)
                cur[j, 0, :] = prev[s0, 0, :]
                cur[j, 1, :] = prev[s1, 0, :]
                cur[j, 2, :] = prev[s2, 0, :]
            elif kind == _FIXED_L1:
                for ln in range(lanes):
                    cur[j, 0, ln] = prev[s0, 0, ln] if f == 0 else ~prev[s1, 0, ln]
            elif kind == _FIXED_FN:
                for ln in range(lanes):
                    cur[j, 0, ln] = _bool_fn(f, prev[s0, 0, ln], prev[s1, 0, ln])
            else:
                for ln in range(lanes):
                    if f == 2:       # 3-bit sum, carry out of bit 2 dropped
                        a0, a1, a2 = prev[s0, 0, ln], prev[s0, 1, ln], prev[s0, 2, ln]
                        b0, b1, b2 = prev[s1, 0, ln], prev[s1, 1, ln], prev[s1, 2, ln]
                        c0 = a0 & b0
                        c1 = (a1 & b1) | (c0 & (a1 ^ b1))
                        cur[j, 0, ln] = a0 ^ b0
                        cur[j, 1, ln] = a1 ^ b1 ^ c0
                        cur[j, 2, ln] = a2 ^ b2 ^ c1
                    else:
                        for k in range(3):
                            cur[j, k, ln] = _group_bit_fn(f, prev[s0, k, ln], prev[s1, k, ln])
            for k in range(group_bits):     # stuck-at-0, then stuck-at-1 (which wins)
                site = r * group_bits + k
                if stuck0[site]:
                    cur[j, k, :] = 0
                if stuck1[site]:
                    cur[j, k, :] = ~np.uint64(0)
            r += 1
        prev = cur
    return prev


@njit(cache=True)
def _unpack(final, group_bits, n, out):
    """Per-word outputs: XOR of all final bits (fixed) or the 3-bit group (reducing)."""
    for w in range(n):
        ln, shift = w // 64, np.uint64(w % 64)
        v = 0
        if group_bits == 1:
            for j in range(final.shape[0]):
                v ^= np.int64((final[j, 0, ln] >> shift) & _ONE)
        else:
            for k in range(3):
                v |= np.int64((final[0, k, ln] >> shift) & _ONE) << k
        out[w] = v


@njit(cache=True)
def _tables(chromosomes, specs, planes, group_bits, n, stuck0, stuck1, out):
    for c in range(chromosomes.shape[0]):
        _unpack(_run(chromosomes[c], specs, planes, stuck0, stuck1), group_bits, n, out[c])


def outputs(arch, bits, words, *, stuck0=None, stuck1=None):
    """uint8 outputs of one chromosome for any 32-bit words: the motor bit (fixed layer) or the
    3-bit output (reducing layer); equal to :func:`evohw.sim.vfpga.model.evaluate` per word, with
    the same optional fault masks (:mod:`evohw.sim.vfpga.sites`)."""
    arch = get_architecture(arch)
    bits = as_chromosome(bits, arch)
    words = np.asarray(words)
    planes = word_planes(words)
    out = np.empty(words.size, np.uint8)
    _unpack(_run(bits, _specs_of(arch), planes, as_mask(stuck0, arch, "stuck0"),
                 as_mask(stuck1, arch, "stuck1")), arch.group_bits, words.size, out)
    return out


def motors(arch, bits, words, *, stuck0=None, stuck1=None):
    """uint8 motor-direction bits for any 32-bit words (reducing layer: output bit 2)."""
    arch = get_architecture(arch)
    out = outputs(arch, bits, words, stuck0=stuck0, stuck1=stuck1)
    return out if arch is FIXED else (out >> MOTOR_BIT) & 1


_REACHABLE = {}


def _reachable_planes():
    if "planes" not in _REACHABLE:
        _REACHABLE["planes"] = word_planes(reachable_words())
    return _REACHABLE["planes"]


def equivalent_tables(arch, chromosomes, *, full_output=False):
    """Equivalent lookup tables of many chromosomes: uint8 ``(n, 19, 10, 3)`` indexed
    ``[c, ball, beam, speed]`` (see :mod:`evohw.params.sensors`).

    Parameters
    ----------
    arch : Architecture or str
    chromosomes : array-like, shape (n, L), of 0/1
    full_output : bool
        Reducing layer only: the 3-bit outputs instead of the motor bit.
    """
    arch = get_architecture(arch)
    chrom = np.asarray(chromosomes)
    if chrom.ndim != 2 or chrom.shape[1] != arch.length:
        raise ValueError(f"{arch.name} chromosomes: expected a 2-d array (n, {arch.length}), "
                         f"got shape {chrom.shape}")
    if chrom.dtype.kind not in "biu" or ((chrom != 0) & (chrom != 1)).any():
        raise ValueError(f"{arch.name} chromosomes: expected only 0 and 1 (integers)")
    chrom = np.ascontiguousarray(chrom, dtype=np.uint8)
    out = np.empty((len(chrom), TABLE_SIZE), np.uint8)
    none = as_mask(None, arch)
    _tables(chrom, _specs_of(arch), _reachable_planes(), arch.group_bits, TABLE_SIZE, none,
            none, out)
    if arch is not FIXED and not full_output:
        out = (out >> MOTOR_BIT) & 1
    return out.reshape((len(chrom), *TABLE_SHAPE))


def equivalent_table(arch, bits, *, full_output=False, stuck0=None, stuck1=None):
    """The controller's equivalent lookup table: uint8 ``(19, 10, 3)`` indexed
    ``[ball, beam, speed]``, the motor bit for each of the 570 reachable one-hot words; with
    fault masks (:mod:`evohw.sim.vfpga.sites`), that of the faulty circuit."""
    arch = get_architecture(arch)
    out = np.empty(TABLE_SIZE, np.uint8)
    _unpack(_run(as_chromosome(bits, arch), _specs_of(arch), _reachable_planes(),
                 as_mask(stuck0, arch, "stuck0"), as_mask(stuck1, arch, "stuck1")),
            arch.group_bits, TABLE_SIZE, out)
    if arch is not FIXED and not full_output:
        out = (out >> MOTOR_BIT) & 1
    return out.reshape(TABLE_SHAPE)
