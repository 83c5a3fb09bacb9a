"""The 570 reachable sensor states and the one table layout every controller model shares.

A controller that sees only the one-hot sensor word is fully described by its answer to the
19 x 10 x 3 = 570 words in which each field has exactly one bit set: its *equivalent lookup
table*. Lookup-table controllers (thesis ch. 7) are such tables; a virtual FPGA's table is built
once per chromosome so the fast engine can look the motor bit up per step.

Layout (everywhere in the project): a numpy array of shape ``TABLE_SHAPE = (19, 10, 3)`` indexed
``[ball, beam, speed]``; flattened in C order, so ``flat = (ball * 10 + beam) * 3 + speed``.
"""

import numpy as np

from hdl.layouts import BALL_BINS, BEAM_BINS, SPEED_BINS, SensorWord, field_span

__all__ = ["TABLE_SHAPE", "TABLE_SIZE", "word_of", "reachable_words", "flat_index"]

TABLE_SHAPE = (BALL_BINS, BEAM_BINS, SPEED_BINS)
TABLE_SIZE = BALL_BINS * BEAM_BINS * SPEED_BINS          # 570

_BALL, _ = field_span(SensorWord, "ball")
_SPEED, _ = field_span(SensorWord, "speed")
_BEAM, _ = field_span(SensorWord, "beam")


def word_of(ball, beam, speed):
    """The 32-bit sensor word with the given bins set (layout :data:`hdl.layouts.SensorWord`)."""
    if not (0 <= ball < BALL_BINS and 0 <= beam < BEAM_BINS and 0 <= speed < SPEED_BINS):
        raise ValueError(f"bins out of range: ball {ball}, beam {beam}, speed {speed}")
    return (1 << (_BALL + ball)) | (1 << (_BEAM + beam)) | (1 << (_SPEED + speed))


def flat_index(ball, beam, speed):
    """Position of a state in the flattened table (works on numpy arrays too)."""
    return (ball * BEAM_BINS + beam) * SPEED_BINS + speed


def reachable_words():
    """uint32 array of the 570 one-hot words, in flat table order."""
    words = np.empty(TABLE_SIZE, np.uint32)
    for ball in range(BALL_BINS):
        for beam in range(BEAM_BINS):
            for speed in range(SPEED_BINS):
                words[flat_index(ball, beam, speed)] = word_of(ball, beam, speed)
    return words
