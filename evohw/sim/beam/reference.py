"""Hand-made controllers used as known-good references in tests and comparisons."""

import numpy as np

from evohw.params.beam import BeamParams

__all__ = ["bin_centres", "linear_table"]


def bin_centres(edges, outer):
    """A representative value per bin: midpoints between edges, and ``outer`` beyond the ends."""
    e = np.asarray(edges, np.float64)
    return np.concatenate([[e[0] - outer], (e[1:] + e[:-1]) / 2, [e[-1] + outer]])


def linear_table(params=None, *, speed_gain=100_000, beam_gain=0.2):
    """A 1-bit equivalent table (shape (19, 10, 3), [ball, beam, speed]) of the linear law
    ``motor = 1 iff x + speed_gain * (speed bin - 1) + beam_gain * b < 0`` evaluated at the bin
    centres. With the defaults it balances the ball from the ch.9 reset state to the 300 s cap.
    """
    p = BeamParams() if params is None else params
    x = bin_centres(p.ball_edges, 10_000)[:, None, None]
    b = bin_centres(p.beam_edges, 20_000)[None, :, None]
    v = (np.arange(3) - 1.0)[None, None, :] * speed_gain
    return (x + v + beam_gain * b < 0).astype(np.uint8)
