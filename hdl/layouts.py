"""Bit layouts shared by the hardware, the models and the test benches."""

from amaranth.hdl import Shape
from amaranth.lib import data

__all__ = ["SensorWord", "BALL_BINS", "SPEED_BINS", "BEAM_BINS", "SENSOR_BITS", "field_span"]

#: Ball-position bins (0 = far left ... 18 = far right).
BALL_BINS = 19
#: Ball-speed bins (0 = moving left, 1 = stopped or slow, 2 = moving right).
SPEED_BINS = 3
#: Beam-position bins (0 = b most negative ... 9 = b most positive, i.e. left side up).
BEAM_BINS = 10
SENSOR_BITS = BALL_BINS + SPEED_BINS + BEAM_BINS

#: The 32-bit controller input word. Each field is one-hot (exactly one bit set).
#: Bit order, LSB first: ball bins in bits 0-18 (bit k = ball bin k), speed bins in bits 19-21
#: (bit 19 + k = speed bin k), beam bins in bits 22-31 (bit 22 + k = beam bin k).
#: Every part (HDL, models, codecs, benches, lookup tables) uses this one layout.
SensorWord = data.StructLayout({
    "ball":  BALL_BINS,
    "speed": SPEED_BINS,
    "beam":  BEAM_BINS,
})

assert SensorWord.size == SENSOR_BITS == 32


def field_span(layout, name):
    """(offset, width) in bits of one field of a struct layout."""
    f = layout[name]
    return f.offset, Shape.cast(f.shape).width
