"""The bit-exact model of the RAM-table controller (:class:`evohw.hdl.vfpga.ram_table.RamTable`),
and the equivalent table of any controller by name.

The RAM table is not a virtual FPGA: its configuration *is* its table, 570 motor bits, bit ``i``
the motor bit of flat cell ``i`` (:func:`evohw.params.sensors.flat_index`). A sensor word is looked
up by decoding each field to a bin, the field's lowest set bit (bin 0 if none is set:
:func:`evohw.params.controllers.field_bin`), so a reachable (one-hot) word reads exactly its cell.
"""

import numpy as np

from evohw.params.controllers import RAM_TABLE, field_bin, get_controller, is_vfpga
from evohw.params.sensors import FIELDS, TABLE_SHAPE, TABLE_SIZE, flat_index, reachable_words
from evohw.sim.vfpga.codec import as_chromosome
from evohw.sim.vfpga.fast import equivalent_table

__all__ = ["cell_of_word", "cells_of_words", "motor", "motors", "table_of", "controller_table",
           "unreachable_words", "random_vectors"]


def cell_of_word(word):
    """The table cell a sensor word reads (any 32-bit word)."""
    if not 0 <= int(word) < 1 << 32:
        raise ValueError(f"sensor word must be a 32-bit unsigned integer, got {word!r}")
    return flat_index(field_bin(word, "ball"), field_bin(word, "beam"), field_bin(word, "speed"))


def _field_bins(words, field):
    offset, width = FIELDS[field]
    bits = (words >> np.uint64(offset)) & np.uint64((1 << width) - 1)
    low = bits & (~bits + np.uint64(1))                    # the lowest set bit (0 if none)
    out = np.zeros(words.shape, np.int64)
    for k in range(width):
        out[low == np.uint64(1 << k)] = k
    return out


def cells_of_words(words):
    """int64 cells of many 32-bit sensor words (vectorised :func:`cell_of_word`)."""
    words = np.asarray(words)
    if words.dtype.kind not in "iu" or words.size and (words.min() < 0
                                                       or words.max() >= 1 << 32):
        raise ValueError("words: expected 32-bit unsigned integers")
    words = words.astype(np.uint64)
    return flat_index(_field_bins(words, "ball"), _field_bins(words, "beam"),
                      _field_bins(words, "speed"))


def motor(bits, word):
    """The RAM table's motor bit for one sensor word."""
    return int(as_chromosome(bits, RAM_TABLE)[cell_of_word(word)])


def motors(bits, words):
    """uint8 motor bits of the RAM table ``bits`` for many sensor words."""
    return as_chromosome(bits, RAM_TABLE)[cells_of_words(words)].astype(np.uint8)


def table_of(bits):
    """The RAM table's equivalent lookup table: its bits, shape (19, 10, 3)."""
    return as_chromosome(bits, RAM_TABLE).reshape(TABLE_SHAPE).copy()


def controller_table(controller, bits):
    """The equivalent lookup table (uint8 (19, 10, 3), ``[ball, beam, speed]``) of any
    controller's configuration: a vFPGA's (:func:`evohw.sim.vfpga.fast.equivalent_table`) or the RAM
    table's own bits."""
    controller = get_controller(controller)
    if is_vfpga(controller):
        return equivalent_table(controller, bits)
    return table_of(bits)


def _one_hot_fields(word):
    for offset, width in FIELDS.values():
        f = (word >> offset) & ((1 << width) - 1)
        if f == 0 or f & (f - 1):
            return False
    return True


def unreachable_words(rng, n):
    """``n`` seeded sensor words that are not one-hot per field: half uniformly random 32-bit
    words, half a reachable word with one field emptied or given extra bits (the cases the
    priority rule decides)."""
    fields = list(FIELDS.values())
    reachable = reachable_words()
    words = []
    while len(words) < n:
        if len(words) < n - n // 2:
            w = int(rng.integers(0, 1 << 32, dtype=np.uint64))
        else:
            w = int(reachable[rng.integers(TABLE_SIZE)])
            offset, width = fields[rng.integers(len(fields))]
            if rng.integers(3) == 0:
                w &= ~(((1 << width) - 1) << offset)             # the field empty
            else:                                                # one to three more bits
                for _ in range(rng.integers(1, 4)):
                    w |= 1 << (offset + int(rng.integers(width)))
        if not _one_hot_fields(w):
            words.append(w)
    return np.array(words, np.uint32)


def random_vectors(seed, n_unreachable=1000):
    """``(bits, words)``: a random table from ``seed`` and the words that test it, the 570
    reachable words (flat order) then :func:`unreachable_words` (the same for every tier)."""
    rng = np.random.default_rng(seed)
    bits = rng.integers(0, 2, RAM_TABLE.length, dtype=np.uint8)
    return bits, np.concatenate([reachable_words(), unreachable_words(rng, n_unreachable)])


assert TABLE_SIZE == RAM_TABLE.length
