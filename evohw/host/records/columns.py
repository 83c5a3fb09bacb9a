"""Column files: appendable, crash-safe, compressed chunks of numeric columns.

The per-generation logs and the replays of runs are long (millions of generations, 300,000
states) and numeric; as JSON lines they take hundreds of megabytes and seconds to parse. A
column file is a sequence of chunks, each written with one ``write`` and self-checking::

    b"EVC1" | header length (u32) | payload length (u32) | CRC-32 of header + payload (u32)
    header: JSON {"rows": n, "columns": [[name, kind, width, type], ...], "none0": [name, ...]}
    payload: zlib of the columns one after the other, little-endian

Column kinds: ``"i"`` integers stored as differences from the row before (the first row as
it is), so counters and slowly changing values compress to almost nothing; ``"r"`` integers as
they are (chosen when the differences would be larger: an offspring's fitness); ``"u"`` floats
that are whole microseconds (the wall times, rounded to them), as integer differences; ``"f"``
other floats as float64. Every kind gives back exactly the values written. Each column is
stored in the narrowest integer type that holds it (the fourth entry of its header entry, a
numpy type code). A width above 1 is a 2-d column (ch.8's four rates). A column listed in
``none0`` stores None as 0 (the rate of generation 0). A chunk cut short by a crash fails its
length or checksum: the reader stops before it and says where (a viewer or a resumed run then
knows the file is half-written); nothing before it is lost.
"""

import json
import struct
import zlib
from pathlib import Path

import numpy as np

__all__ = ["MAGIC", "ColumnFileError", "ColumnRows", "encode_chunk", "entries_to_columns",
           "append_chunk", "read_columns", "columns_to_entries", "concat_columns"]

MAGIC = b"EVC1"
_HEAD = struct.Struct("<4sIII")


class ColumnFileError(ValueError):
    """A column file is not one, or is corrupt before its end."""


def entries_to_columns(entries):
    """Columns (name -> numpy array) of a list of dicts with the same numeric keys; None
    values become 0 (their column is marked, see the module docstring). Returns ``(columns,
    none0)``."""
    columns, none0 = {}, []
    for key in entries[0]:
        values = [e.get(key) for e in entries]
        if any(v is None for v in values):
            none0.append(key)
        width = max((len(v) for v in values if isinstance(v, (list, tuple))), default=None)
        if width is not None:
            values = [v if isinstance(v, (list, tuple)) else [0] * width for v in values]
        else:
            values = [0 if v is None else v for v in values]
        columns[key] = np.asarray(values)
    return columns, none0


class ColumnRows(list):
    """Rows (a dict per entry) made from columns of integers, keeping the columns beside them:
    a writer takes ``columns`` as they are, exactly what :func:`entries_to_columns` of the rows
    gives. Turning a 300,000-state replay back into columns took about a second, a sixth of
    `evohw evolve --engine fast --seed 1`. For reading: rows changed afterwards would not be
    in ``columns``."""

    def __init__(self, columns):
        names = list(columns)
        values = {n: np.asarray(columns[n]).tolist() for n in names}
        super().__init__(dict(zip(names, row)) for row in zip(*values.values()))
        # (from the Python values, as entries_to_columns makes them: the same dtypes)
        self.columns = {n: np.asarray(v) for n, v in values.items()}


_INT_TYPES = ("<i1", "<i2", "<i4", "<i8")


def _narrowest(data):
    """The smallest little-endian integer type that holds every value of ``data``."""
    if data.size == 0:
        return "<i1"
    lo, hi = int(data.min()), int(data.max())
    for code in _INT_TYPES:
        info = np.iinfo(code)
        if info.min <= lo and hi <= info.max:
            return code
    return "<i8"


def _delta(data):
    return np.diff(data, axis=0, prepend=np.zeros((1, *data.shape[1:]), data.dtype))


def encode_chunk(columns, none0=()):
    """The bytes of one chunk holding ``columns`` (name -> array of equal length)."""
    rows = {len(v) for v in columns.values()}
    if len(rows) != 1:
        raise ValueError(f"columns of different lengths: {sorted(rows)}")
    spec, parts = [], []
    for name, values in columns.items():
        values = np.asarray(values)
        width = 1 if values.ndim == 1 else values.shape[1]
        if values.dtype.kind == "f":
            micro = np.round(values * 1e6)
            # Whole microseconds (wall times are rounded to them) as integer deltas; any
            # other float as it is: the file gives back exactly what was written.
            if np.isfinite(micro).all() and np.abs(micro).max(initial=0) < 2**52 \
                    and np.array_equal(micro / 1e6, values):
                kind, data = "u", _delta(micro.astype("<i8"))
            else:
                kind, data = "f", values.astype("<f8")
        else:
            raw = values.astype("<i8")
            delta = _delta(raw)
            # Counters and slowly changing values shrink as differences; values that jump
            # about (an offspring's fitness) do not, and stay as they are.
            if 2 * np.abs(delta[1:]).max(initial=0) <= np.abs(raw).max(initial=0):
                kind, data = "i", delta
            else:
                kind, data = "r", raw
        code = "<f8" if kind == "f" else _narrowest(data)
        spec.append([name, kind, width, code])
        parts.append(np.ascontiguousarray(data.astype(code)).tobytes())
    header = json.dumps(dict(rows=rows.pop(), columns=spec, none0=list(none0)),
                        separators=(",", ":")).encode()
    payload = zlib.compress(b"".join(parts), 6)
    crc = zlib.crc32(header + payload)
    return _HEAD.pack(MAGIC, len(header), len(payload), crc) + header + payload


def append_chunk(path, columns, none0=()):
    """Append one chunk to the file at ``path`` (created if missing) in one write, flushed."""
    data = encode_chunk(columns, none0)
    with open(path, "ab") as f:
        f.write(data)
        f.flush()


def _decode(header, payload):
    raw = zlib.decompress(payload)
    rows, at, out = header["rows"], 0, {}
    for name, kind, width, *code in header["columns"]:
        code = code[0] if code else ("<f8" if kind == "f" else "<i8")
        count = rows * width
        data = np.frombuffer(raw, code, count, at).astype("<f8" if kind == "f" else "<i8")
        at += count * np.dtype(code).itemsize
        if width > 1:
            data = data.reshape(rows, width)
        if kind == "i":
            data = np.cumsum(data, axis=0)
        elif kind == "u":
            data = np.cumsum(data, axis=0) / 1e6
        out[name] = data
    return out


def read_columns(path, offset=0):
    """The chunks of a column file from byte ``offset`` on.

    Returns ``(chunks, end, problem)``: the decoded chunks (a list of (columns, none0)), the
    offset after the last complete chunk (where reading can go on later), and None or a
    sentence saying why reading stopped early (a chunk cut short or corrupt). Raises
    :class:`ColumnFileError` when the file is not a column file."""
    path = Path(path)
    data = path.read_bytes()[offset:]
    chunks, at, problem = [], 0, None
    if offset == 0 and data and not data.startswith(MAGIC[:len(data)]):
        raise ColumnFileError(f"{path}: not an evohw column file")
    while at < len(data):
        if len(data) - at < _HEAD.size:
            problem = f"{path}: the last chunk is cut short at byte {offset + at}"
            break
        magic, header_len, payload_len, crc = _HEAD.unpack_from(data, at)
        if magic != MAGIC:
            if offset + at == 0:
                raise ColumnFileError(f"{path}: not an evohw column file")
            problem = f"{path}: corrupt at byte {offset + at} (no chunk starts there)"
            break
        end = at + _HEAD.size + header_len + payload_len
        if end > len(data):
            problem = f"{path}: the last chunk is cut short at byte {offset + at}"
            break
        body = data[at + _HEAD.size:end]
        if zlib.crc32(body) != crc:
            problem = f"{path}: the chunk at byte {offset + at} fails its checksum"
            break
        header = json.loads(body[:header_len])
        chunks.append((_decode(header, body[header_len:]), header["none0"]))
        at = end
    return chunks, offset + at, problem


def concat_columns(chunks):
    """One set of columns (name -> array) and the names storing None as 0, from chunks."""
    if not chunks:
        return {}, []
    names = list(chunks[0][0])
    columns = {n: np.concatenate(_same_width([c[n] for c, _ in chunks]), axis=0) for n in names}
    none0 = sorted({n for _, marked in chunks for n in marked})
    return columns, none0


def _same_width(parts):
    """A column's parts with the same shape: a chunk in which every value of a list column
    was None stores it 1-d (its width was unknown); it widens to rows of 0 (None)."""
    widths = {p.shape[1] for p in parts if p.ndim == 2}
    if not widths:
        return parts
    if len(widths) > 1:
        raise ValueError(f"a column with rows of different widths: {sorted(widths)}")
    width = widths.pop()
    return [p if p.ndim == 2 else np.zeros((len(p), width), p.dtype) for p in parts]


def columns_to_entries(columns, none0=(), *, bools=()):
    """Dicts (one per row) of columns; ``bools`` columns as bool, a 2-d column as lists, and
    in ``none0`` columns a 0 (or a row of 0s) as None."""
    names = list(columns)
    lists = {}
    for n in names:
        values = columns[n]
        if n in bools:
            values = values.astype(bool)
        lists[n] = values.tolist()
    out = []
    for row in zip(*(lists[n] for n in names)):
        entry = dict(zip(names, row))
        for n in none0:
            v = entry[n]
            if v == 0 or (isinstance(v, list) and not any(v)):
                entry[n] = None
        out.append(entry)
    return out
