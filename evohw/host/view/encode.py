"""numpy columns as compact JSON: base64 of little-endian typed arrays (the page decodes them
into JavaScript typed arrays; a 300 s replay is 5 MB instead of 25 MB of JSON numbers)."""

import base64

import numpy as np

__all__ = ["DTYPES", "encode_array", "decode_array", "encode_columns"]

#: numpy dtype -> the page's name for it (util.js decodes exactly these)
DTYPES = {np.dtype(np.int32): "i4", np.dtype(np.uint8): "u1", np.dtype(np.float32): "f4",
          np.dtype(np.float64): "f8"}


def encode_array(array):
    """``{"dtype", "length", "b64"}`` of a 1-d array of one of :data:`DTYPES`."""
    array = np.asarray(array)
    if array.ndim != 1 or array.dtype not in DTYPES:
        raise TypeError(f"cannot encode a {array.dtype} array of shape {array.shape} (1-d "
                        f"{', '.join(map(str, DTYPES))} only)")
    data = array.astype(array.dtype.newbyteorder("<"), copy=False).tobytes()
    return dict(dtype=DTYPES[array.dtype], length=int(array.size),
                b64=base64.b64encode(data).decode("ascii"))


def decode_array(encoded):
    """The inverse of :func:`encode_array` (for tests and tools)."""
    names = {v: k for k, v in DTYPES.items()}
    dtype = names[encoded["dtype"]].newbyteorder("<")
    return np.frombuffer(base64.b64decode(encoded["b64"]), dtype).astype(dtype.newbyteorder("="))


def encode_columns(columns):
    """``{name: encoded array}`` of a dict of columns."""
    return {name: encode_array(values) for name, values in columns.items()}
