"""Allocation-free bit-sliced virtual-FPGA tables for the fast evolution engine.

The engine needs, once per offspring, the controller's motor bit for all 570 reachable sensor
states. Like :mod:`evohw.sim.vfpga.fast` (against which this is tested), the states are bit-sliced:
input ``i`` is a 570-bit mask of the states whose word has bit ``i`` set, held in 9 ``uint64``
lanes, so one LE is a handful of word operations for all states at once. Unlike it, this works
in preallocated buffers on a decoded chromosome, and returns the motor bits as a *plane* (bit
``c`` of lane ``c // 64`` is the motor bit of flat cell ``c``) that the engine compares and looks
up without unpacking.

Decoded form (bit orders of :mod:`evohw.sim.vfpga.codec`), as int64 arrays ``sel`` (64, 3) and
``func`` (64,): the reducing layer uses rows 0-15 for layer 1 (three input selections each) and rows
16-30 for layers 2-5 (8, 4, 2, 1 LEs; selections A, B of groups of the layer before); the fixed
layer uses rows ``16 * (layer - 1) + j``.

:func:`motor_plane_faulty` also takes stuck-at fault masks (one ``uint8`` per LE output bit, the
sites of :mod:`evohw.sim.vfpga.sites`: site ``3 row + k`` for the reducing layer, ``row`` for the
fixed one), tested against :func:`evohw.sim.vfpga.fast.equivalent_table` with the same masks.
"""

import numpy as np
from numba import njit

from evohw.params.sensors import TABLE_SIZE, reachable_words
from evohw.params.vfpga import FIXED, MOTOR_BIT, REDUCING
from evohw.sim.vfpga.fast import _bool_fn, _field

__all__ = ["LANES", "ARCH_CODES", "decoded_buffers", "input_planes", "decode", "motor_plane",
           "motor_plane_faulty", "fault_masks", "plane_bit"]

LANES = (TABLE_SIZE + 63) // 64            # 9
#: Controller codes of the compiled kernels: the two vFPGAs and the RAM table (whose plane is its
#: configuration itself, bit c the motor bit of cell c).
ARCH_CODES = {"reducing": 0, "fixed": 1, "ram-table": 2}

_R_LAYERS = np.array([(la.les, la.muxes, la.sel_bits, la.func_bits, la.offset)
                      for la in REDUCING.layers], np.int64)
_F_LAYERS = np.array([(la.les, la.muxes, la.sel_bits, la.func_bits, la.offset)
                      for la in FIXED.layers], np.int64)
assert MOTOR_BIT == 2


def decoded_buffers():
    """Fresh (sel, func, work) buffers for :func:`decode` and :func:`motor_plane`."""
    return (np.zeros((64, 3), np.int64), np.zeros(64, np.int64),
            np.zeros((2, 16, 3, LANES), np.uint64))


def fault_masks():
    """Fresh zero (stuck0, stuck1) masks for :func:`motor_plane_faulty`, long enough for either
    architecture (64 fixed-layer sites, 93 reducing-layer sites)."""
    return np.zeros(96, np.uint8), np.zeros(96, np.uint8)


def input_planes():
    """uint64[32, LANES]: bit c of ``planes[i]`` is bit i of the sensor word of flat cell c."""
    words = reachable_words()
    planes = np.zeros((32, LANES), np.uint64)
    for c, w in enumerate(words.tolist()):
        for i in range(32):
            if (w >> i) & 1:
                planes[i, c // 64] |= np.uint64(1) << np.uint64(c % 64)
    return planes


@njit(cache=True)
def decode(arch, bits, sel, func):
    """Decode a chromosome (arch 0: reducing, 1: fixed) into ``sel`` and ``func``."""
    layers = _R_LAYERS if arch == 0 else _F_LAYERS
    row = 0
    for n in range(layers.shape[0]):
        les, muxes, sel_bits, func_bits, offset = layers[n]
        le_bits = muxes * sel_bits + func_bits
        for j in range(les):
            o = offset + j * le_bits
            for m in range(muxes):
                sel[row, m] = _field(bits, o + m * sel_bits, sel_bits)
            func[row] = _field(bits, o + muxes * sel_bits, func_bits)
            row += 1


@njit(cache=True, inline="always")
def _stick(group, k, site, stuck0, stuck1):
    """Hold bit plane ``group[k]`` at 0 / 1 where the fault masks say so (stuck-at-1 wins)."""
    if stuck0[site]:
        group[k, :] = 0
    if stuck1[site]:
        group[k, :] = ~np.uint64(0)


@njit(cache=True)
def _reducing(sel, func, planes, work, out, faulty, stuck0, stuck1):
    prev, cur = work[0], work[1]
    for j in range(16):                          # layer 1: three inputs per 3-bit group
        for k in range(3):
            prev[j, k, :] = planes[sel[j, k]]
            if faulty:
                _stick(prev[j], k, 3 * j + k, stuck0, stuck1)
    row, width = 16, 8
    while width >= 1:
        for j in range(width):
            f = func[row + j]
            a, b = sel[row + j, 0], sel[row + j, 1]
            for ln in range(LANES):
                a0, a1, a2 = prev[a, 0, ln], prev[a, 1, ln], prev[a, 2, ln]
                b0, b1, b2 = prev[b, 0, ln], prev[b, 1, ln], prev[b, 2, ln]
                if f == 0:                       # A
                    r0, r1, r2 = a0, a1, a2
                elif f == 1:                     # NOT A
                    r0, r1, r2 = ~a0, ~a1, ~a2
                elif f == 2:                     # A + B, the carry out of bit 2 dropped
                    c0 = a0 & b0
                    c1 = (a1 & b1) | (c0 & (a1 ^ b1))
                    r0, r1, r2 = a0 ^ b0, a1 ^ b1 ^ c0, a2 ^ b2 ^ c1
                elif f == 3:                     # AND
                    r0, r1, r2 = a0 & b0, a1 & b1, a2 & b2
                elif f == 4:                     # OR
                    r0, r1, r2 = a0 | b0, a1 | b1, a2 | b2
                elif f == 5:                     # NAND
                    r0, r1, r2 = ~(a0 & b0), ~(a1 & b1), ~(a2 & b2)
                elif f == 6:                     # NOR
                    r0, r1, r2 = ~(a0 | b0), ~(a1 | b1), ~(a2 | b2)
                else:                            # XOR
                    r0, r1, r2 = a0 ^ b0, a1 ^ b1, a2 ^ b2
                cur[j, 0, ln], cur[j, 1, ln], cur[j, 2, ln] = r0, r1, r2
            if faulty:
                for k in range(3):
                    _stick(cur[j], k, 3 * (row + j) + k, stuck0, stuck1)
        prev, cur = cur, prev
        row += width
        width //= 2
    out[:] = prev[0, 2, :]                       # the motor is output bit 2


@njit(cache=True)
def _fixed(sel, func, planes, work, out, faulty, stuck0, stuck1):
    prev, cur = work[0], work[1]
    for j in range(16):                          # layer 1: A, or NOT B
        if func[j] == 0:
            prev[j, 0, :] = planes[sel[j, 0]]
        else:
            prev[j, 0, :] = ~planes[sel[j, 1]]
        if faulty:
            _stick(prev[j], 0, j, stuck0, stuck1)
    for layer in range(1, 4):
        for j in range(16):
            row = 16 * layer + j
            f, a, b = func[row], sel[row, 0], sel[row, 1]
            for ln in range(LANES):
                cur[j, 0, ln] = _bool_fn(f, prev[a, 0, ln], prev[b, 0, ln])
            if faulty:
                _stick(cur[j], 0, row, stuck0, stuck1)
        prev, cur = cur, prev
    out[:] = 0
    for j in range(16):                          # the motor is the XOR of the 16 outputs
        for ln in range(LANES):
            out[ln] ^= prev[j, 0, ln]


_NO_FAULT = np.zeros(96, np.uint8)


@njit(cache=True)
def _table_plane(bits, out):
    """The RAM table's plane: its configuration bits packed, bit c of lane c // 64 = bit c."""
    out[:] = 0
    for c in range(TABLE_SIZE):
        out[c >> 6] |= np.uint64(bits[c]) << np.uint64(c & 63)


@njit(cache=True)
def motor_plane(arch, bits, planes, sel, func, work, out):
    """The motor bits of all 570 cells of chromosome ``bits`` into ``out`` (uint64[LANES]).
    Bits beyond cell 569 are unspecified. Arch 2, the RAM table: the bits themselves."""
    if arch == 2:
        _table_plane(bits, out)
        return
    decode(arch, bits, sel, func)
    if arch == 0:
        _reducing(sel, func, planes, work, out, False, _NO_FAULT, _NO_FAULT)
    else:
        _fixed(sel, func, planes, work, out, False, _NO_FAULT, _NO_FAULT)


@njit(cache=True)
def motor_plane_faulty(arch, bits, planes, sel, func, work, out, stuck0, stuck1):
    """:func:`motor_plane` of the circuit with the LE output bits set in ``stuck0`` /
    ``stuck1`` (uint8 per site, :func:`fault_masks`) held at 0 / 1."""
    decode(arch, bits, sel, func)
    if arch == 0:
        _reducing(sel, func, planes, work, out, True, stuck0, stuck1)
    else:
        _fixed(sel, func, planes, work, out, True, stuck0, stuck1)


@njit(cache=True, inline="always")
def plane_bit(plane, cell):
    return np.int64((plane[cell >> 6] >> np.uint64(cell & 63)) & np.uint64(1))
