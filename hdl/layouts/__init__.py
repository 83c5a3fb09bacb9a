"""The sensor word as an ``amaranth.lib.data`` layout, built from :mod:`evohw.params.sensors`."""

from amaranth.lib import data

from evohw.params.sensors import FIELDS, SENSOR_BITS

__all__ = ["SensorWord"]

#: The 32-bit controller input word (docs/beam.md, Sensors): ball bins in bits 0-18, speed bins
#: in bits 19-21, beam bins in bits 22-31, each field one-hot.
SensorWord = data.StructLayout({name: width for name, (_, width) in FIELDS.items()})

assert SensorWord.size == SENSOR_BITS
assert all(SensorWord[name].offset == offset for name, (offset, _) in FIELDS.items())
