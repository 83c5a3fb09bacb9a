"""The controller's view of the beam: three one-hot sensor fields in one 32-bit word, and the
19 x 10 x 3 table layout every controller model shares (docs/beam.md, Sensors).

Sensor word, LSB first: ball bins in bits 0-18 (bit k = ball bin k), speed bins in bits 19-21,
beam bins in bits 22-31. Each field is one-hot. The gateware's ``amaranth.lib.data`` layout
(:data:`evohw.hdl.layouts.SensorWord`) is built from :data:`FIELDS`.

A controller that sees only the sensor word is fully described by its answer to the
19 x 10 x 3 = 570 words in which each field has exactly one bit set: its *equivalent lookup
table*, a numpy array of shape :data:`TABLE_SHAPE` indexed ``[ball, beam, speed]`` and flattened
in C order (:func:`flat_index`).
"""

import numpy as np

__all__ = ["BALL_BINS", "SPEED_BINS", "BEAM_BINS", "SENSOR_BITS", "FIELDS", "BALL_OFFSET",
           "SPEED_OFFSET", "BEAM_OFFSET", "field_span", "TABLE_SHAPE", "TABLE_SIZE",
           "flat_index", "one_hot_word", "word_of", "reachable_words", "input_name"]

#: Ball-position bins (0 = far left ... 18 = far right).
BALL_BINS = 19
#: Ball-speed bins (0 = moving left, 1 = stopped or slow, 2 = moving right).
SPEED_BINS = 3
#: Beam-position bins (0 = b most negative ... 9 = b most positive, i.e. left side up).
BEAM_BINS = 10
SENSOR_BITS = BALL_BINS + SPEED_BINS + BEAM_BINS

#: field -> (offset, width) in the sensor word, LSB first.
FIELDS = {
    "ball":  (0, BALL_BINS),
    "speed": (BALL_BINS, SPEED_BINS),
    "beam":  (BALL_BINS + SPEED_BINS, BEAM_BINS),
}
BALL_OFFSET, SPEED_OFFSET, BEAM_OFFSET = (FIELDS[f][0] for f in ("ball", "speed", "beam"))

assert SENSOR_BITS == 32 and sum(w for _, w in FIELDS.values()) == SENSOR_BITS


def field_span(name):
    """(offset, width) in bits of one field of the sensor word."""
    try:
        return FIELDS[name]
    except KeyError:
        raise ValueError(f"unknown sensor field {name!r}; expected one of "
                         f"{', '.join(FIELDS)}") from None


TABLE_SHAPE = (BALL_BINS, BEAM_BINS, SPEED_BINS)
TABLE_SIZE = BALL_BINS * BEAM_BINS * SPEED_BINS          # 570


def flat_index(ball, beam, speed):
    """Position of a state in the flattened table (works on numpy arrays too; the compiled
    loops use this same function, jitted)."""
    return (ball * BEAM_BINS + beam) * SPEED_BINS + speed


def one_hot_word(ball, beam, speed):
    """The sensor word with the given bins set, unchecked (the compiled loops jit it)."""
    return (1 << (BALL_OFFSET + ball)) | (1 << (BEAM_OFFSET + beam)) \
        | (1 << (SPEED_OFFSET + speed))


def word_of(ball, beam, speed):
    """The 32-bit sensor word with the given bins set; ValueError for a bin out of range."""
    if not (0 <= ball < BALL_BINS and 0 <= beam < BEAM_BINS and 0 <= speed < SPEED_BINS):
        raise ValueError(f"bins out of range: ball {ball}, beam {beam}, speed {speed}")
    return one_hot_word(ball, beam, speed)


def reachable_words():
    """uint32 array of the 570 one-hot words, in flat table order."""
    words = np.empty(TABLE_SIZE, np.uint32)
    for ball in range(BALL_BINS):
        for beam in range(BEAM_BINS):
            for speed in range(SPEED_BINS):
                words[flat_index(ball, beam, speed)] = word_of(ball, beam, speed)
    return words


def input_name(i):
    """Readable name of sensor-word bit ``i`` (a vFPGA input): ``ball[3]``, ``speed[2]``..."""
    for name, (offset, width) in FIELDS.items():
        if offset <= i < offset + width:
            return f"{name}[{i - offset}]"
    raise ValueError(f"input index must be in 0..{SENSOR_BITS - 1}, not {i!r}")
