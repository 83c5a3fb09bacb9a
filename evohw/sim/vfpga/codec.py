"""Chromosome codec of the two virtual FPGAs: decode/encode, per-layer parts, files
(docs/vfpga.md, Chromosome bit order and Chromosome files; the layouts are
:mod:`evohw.params.vfpga`).

A chromosome is a numpy ``uint8`` array of 0/1 of length ``L`` (704 for the fixed-layer design,
383 for the reducing-layer one). Element ``i`` is *chromosome bit i*; in hardware it is bit ``i``
(LSB = 0) of the ``config`` port, so :func:`bits_to_int` gives the value to drive.

Bit order (the same rule for both architectures)
-------------------------------------------------
Layers are stored one after the other, layer 1 first. Inside a layer the logic elements (LEs)
follow each other, LE 0 first, each taking ``le_bits`` consecutive bits. Inside an LE, LSB
first: the selection of multiplexer 0, then of multiplexer 1 (then 2), each ``sel_bits`` wide,
then the function code, ``func_bits`` wide. A field's value is ``sum(bit[k] << k)``.

Fixed layer (704 bits): 4 layers x 16 LEs x 11 bits; layer ``k`` (1-based) occupies
bits ``[176 (k-1), 176 k)``. Layer 1 LE: A = input ``sel0`` (5 bits), B = input ``sel1``
(5 bits), 1 function bit (0 ``A``, 1 ``NOT B``). Layers 2-4 LE: A, B = previous-layer outputs
(4 bits each), 3 function bits (:data:`FIXED_FUNCTIONS`). Motor = XOR of the 16 layer-4 outputs.

Reducing layer (383 bits): layer 1 has 16 LEs of three 5-bit selections (15 bits,
bits 0-239): LE ``j`` outputs the 3-bit group ``(in[sel0], in[sel1], in[sel2])`` with ``sel0``
driving group bit 0. Layers 2-5 (8, 4, 2, 1 LEs; bits 240-327, 328-363, 364-377, 378-382):
groups A, B of the previous layer (4, 3, 2, 1 selection bits) and a 3-bit function
(:data:`REDUCING_FUNCTIONS`) on 3-bit groups. The 3-bit output is layer 5's group; the motor
direction is its MSB (bit 2).

Chromosome file (text, written and read by :func:`write_chromosome` / :func:`read_chromosome`)::

    evohw-chromosome 1
    arch fixed
    # any comment line
    part 1 0123...   (hex of the part's bits, bit i <-> 2**i, MSB-first digits, fixed width)
    part 2 ...

The fixed-layer design is stored as its four 176-bit layer parts (44 hex digits each), the
reducing-layer design as one 383-bit part (96 hex digits). The same format holds the RAM-table
controller (``arch ram-table``, :mod:`evohw.params.controllers`): one 570-bit part (143 hex digits),
bit i the motor bit of table cell i; :func:`decode` and :func:`encode` are for the vFPGAs only.
"""

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from evohw.params.controllers import CONTROLLERS, get_controller
from evohw.params.vfpga import get_architecture

__all__ = [
    "LogicElement", "bits_to_int", "int_to_bits", "as_chromosome", "random_chromosome",
    "decode", "encode", "split_layers", "join_layers", "format_chromosome",
    "parse_chromosome", "write_chromosome", "read_chromosome",
]


@dataclass(frozen=True)
class LogicElement:
    """One decoded LE: ``layer`` (1-based), ``index`` in the layer, the mux ``selects`` (indices
    of signals of the layer before: inputs 0-31 for layer 1) and the function code
    (``None`` for the routing-only layer 1 of the reducing design)."""

    layer: int
    index: int
    selects: tuple
    function: int | None = None


def bits_to_int(bits):
    """The integer whose bit ``i`` is ``bits[i]`` (the value of the ``config`` port)."""
    bits = np.asarray(bits, dtype=np.uint8)
    return int.from_bytes(np.packbits(bits[::-1]).tobytes(), "big") >> (-len(bits) % 8)


def int_to_bits(value, length):
    """The inverse of :func:`bits_to_int`: ``length`` bits, bit ``i`` = ``(value >> i) & 1``."""
    value = int(value)
    if length < 0 or value < 0 or value >> length:
        raise ValueError(f"value {value:#x} does not fit in {length} bits")
    raw = np.frombuffer(value.to_bytes((length + 7) // 8, "little"), dtype=np.uint8)
    return np.unpackbits(raw, bitorder="little")[:length].copy()


def as_chromosome(bits, arch):
    """Validate a chromosome: array-like of 0/1, or a string of '0'/'1' characters (bit 0
    first). Returns a fresh ``uint8`` array.

    Raises
    ------
    ValueError
        The length is not the architecture's (or the RAM table's, :mod:`evohw.params.controllers`),
        or an element is not 0 or 1.
    """
    arch = get_controller(arch)
    if isinstance(bits, str):
        bad = sorted(set(bits) - {"0", "1"})
        if bad:
            raise ValueError(f"{arch.name} chromosome string: expected only '0' and '1', "
                             f"found {''.join(bad)!r}")
        bits = [int(c) for c in bits]
    arr = np.asarray(bits)
    if arr.ndim != 1 or arr.shape[0] != arch.length:
        raise ValueError(f"{arch.name} chromosome: expected {arch.length} bits, "
                         f"got shape {arr.shape}")
    if arr.dtype.kind not in "biu" or ((arr != 0) & (arr != 1)).any():
        bad = arr[(arr != 0) & (arr != 1)] if arr.dtype.kind in "biuf" else arr
        raise ValueError(f"{arch.name} chromosome: expected only 0 and 1 (integers), "
                         f"found {bad.ravel()[:4].tolist()!r}")
    return arr.astype(np.uint8)


def random_chromosome(arch, rng):
    """Uniformly random chromosome (``rng``: a ``np.random.Generator``)."""
    return rng.integers(0, 2, get_controller(arch).length, dtype=np.uint8)


def _field(bits, offset, width):
    return int(sum(int(bits[offset + k]) << k for k in range(width)))


def decode(arch, bits):
    """The logic elements of a chromosome: a list (per layer) of lists of :class:`LogicElement`.
    """
    arch = get_architecture(arch)
    bits = as_chromosome(bits, arch)
    layers = []
    for n, layer in enumerate(arch.layers, start=1):
        les = []
        for j in range(layer.les):
            o = layer.le_offset(j)
            selects = tuple(_field(bits, o + m * layer.sel_bits, layer.sel_bits)
                            for m in range(layer.muxes))
            func = (_field(bits, o + layer.muxes * layer.sel_bits, layer.func_bits)
                    if layer.func_bits else None)
            les.append(LogicElement(n, j, selects, func))
        layers.append(les)
    return layers


def encode(arch, layers):
    """The chromosome of decoded logic elements (the inverse of :func:`decode`).

    Raises ValueError when the shape differs from the architecture's or a field is out of range.
    """
    arch = get_architecture(arch)
    if len(layers) != len(arch.layers):
        raise ValueError(f"{arch.name}: expected {len(arch.layers)} layers, got {len(layers)}")
    bits = np.zeros(arch.length, np.uint8)
    for n, (layer, les) in enumerate(zip(arch.layers, layers), start=1):
        if len(les) != layer.les:
            raise ValueError(f"{arch.name} layer {n}: expected {layer.les} LEs, got {len(les)}")
        for j, le in enumerate(les):
            if len(le.selects) != layer.muxes:
                raise ValueError(f"{arch.name} layer {n} LE {j}: expected {layer.muxes} "
                                 f"selections, got {le.selects!r}")
            fields = [(s, layer.sel_bits, "selection") for s in le.selects]
            if layer.func_bits:
                fields.append((le.function, layer.func_bits, "function"))
            elif le.function is not None:
                raise ValueError(f"{arch.name} layer {n} LE {j}: this layer has no function, "
                                 f"got {le.function!r}")
            o = layer.le_offset(j)
            for value, width, what in fields:
                if not isinstance(value, (int, np.integer)) or not 0 <= value < (1 << width):
                    raise ValueError(f"{arch.name} layer {n} LE {j}: {what} must be an integer "
                                     f"in 0..{(1 << width) - 1}, got {value!r}")
                bits[o:o + width] = int_to_bits(value, width)
                o += width
    return bits


def split_layers(bits, arch="fixed"):
    """The chromosome as its parts: for the fixed layer, four 176-bit arrays (layer 1 first)."""
    arch = get_controller(arch)
    bits = as_chromosome(bits, arch)
    return [bits[k * arch.part_bits:(k + 1) * arch.part_bits].copy() for k in range(arch.parts)]


def join_layers(parts, arch="fixed"):
    """The inverse of :func:`split_layers`; every part is validated."""
    arch = get_controller(arch)
    if len(parts) != arch.parts:
        raise ValueError(f"{arch.name} chromosome: expected {arch.parts} parts of "
                         f"{arch.part_bits} bits, got {len(parts)} parts")
    out = []
    for k, part in enumerate(parts, start=1):
        arr = np.asarray(part)
        if arr.shape != (arch.part_bits,):
            raise ValueError(f"{arch.name} part {k}: expected {arch.part_bits} bits, "
                             f"got shape {arr.shape}")
        out.append(arr)
    return as_chromosome(np.concatenate(out), arch)


_MAGIC = "evohw-chromosome 1"


def format_chromosome(arch, bits, comments=()):
    """The text of a chromosome file (see the module docstring)."""
    arch = get_controller(arch)
    lines = [_MAGIC, f"arch {arch.name}", *(f"# {c}" for c in comments)]
    digits = (arch.part_bits + 3) // 4
    for k, part in enumerate(split_layers(bits, arch), start=1):
        lines.append(f"part {k} {bits_to_int(part):0{digits}x}")
    return "\n".join(lines) + "\n"


def parse_chromosome(text, source="<text>"):
    """``(architecture, bits)`` from the text of a chromosome file.

    Raises ValueError naming the source, the line and what was expected.
    """
    lines = [(n, line.strip()) for n, line in enumerate(text.splitlines(), start=1)]
    lines = [(n, line) for n, line in lines if line and not line.startswith("#")]
    if not lines or lines[0][1] != _MAGIC:
        raise ValueError(f"{source}: expected a first line {_MAGIC!r}")
    if len(lines) < 2 or lines[1][1].split()[:1] != ["arch"] or len(lines[1][1].split()) != 2:
        raise ValueError(f"{source}: expected a line 'arch NAME' after {_MAGIC!r}")
    try:
        arch = get_controller(lines[1][1].split()[1])
    except ValueError as exc:
        raise ValueError(f"{source} line {lines[1][0]}: {exc}") from None
    digits = (arch.part_bits + 3) // 4
    parts = {}
    for n, line in lines[2:]:
        words = line.split()
        if len(words) != 3 or words[0] != "part" or not words[1].isdigit():
            raise ValueError(f"{source} line {n}: expected 'part K HEX', got {line!r}")
        k, digits_text = int(words[1]), words[2]
        if not 1 <= k <= arch.parts or k in parts:
            raise ValueError(f"{source} line {n}: part number must be a new one in "
                             f"1..{arch.parts}, got {k}")
        if set(digits_text.lower()) - set("0123456789abcdef"):
            raise ValueError(f"{source} line {n}: part {k} is not hex digits: {digits_text!r}")
        if len(digits_text) != digits:
            others = [a.name for a in CONTROLLERS.values()
                      if a.name != arch.name and (a.part_bits + 3) // 4 == len(digits_text)]
            if others:
                raise ValueError(f"{source} line {n}: the header says arch {arch.name}, but "
                                 f"part {k} is the size of a {others[0]} part ({len(digits_text)} "
                                 f"hex digits, {arch.name} has {digits}): a chromosome of the "
                                 f"other architecture, or the wrong header")
            raise ValueError(f"{source} line {n}: expected {digits} hex digits for part {k}, "
                             f"got {digits_text!r}")
        value = int(digits_text, 16)
        if value >> arch.part_bits:
            raise ValueError(f"{source} line {n}: part {k} has bits above bit "
                             f"{arch.part_bits - 1}")
        parts[k] = int_to_bits(value, arch.part_bits)
    if len(parts) != arch.parts:
        missing = sorted(set(range(1, arch.parts + 1)) - set(parts))
        raise ValueError(f"{source}: {arch.name} needs parts 1..{arch.parts}; missing "
                         f"{', '.join(map(str, missing))}")
    return arch, join_layers([parts[k] for k in sorted(parts)], arch)


def write_chromosome(path, arch, bits, comments=()):
    """Write a chromosome file; returns the path."""
    path = Path(path)
    path.write_text(format_chromosome(arch, bits, comments))
    return path


def read_chromosome(path):
    """``(architecture, bits)`` from a chromosome file."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise ValueError(f"{path}: not a chromosome file (binary data; a chromosome file is "
                         f"text starting with {_MAGIC!r})") from None
    return parse_chromosome(text, source=str(path))
