"""Seeded stimulus and golden outputs for the beam-simulator benches (amaranth.sim and cocotb).

One clock-by-clock vector set drives every tier, so the tiers test the same thing: per clock, a
``reset`` bit and a ``motor`` bit in, and the expected ``x, v, b, word, fitness, done`` after the
clock edge, computed by the clear model :class:`evohw.sim.beam.model.BeamModel`. In fast mode with
``period == 1`` every clock without reset is a step (which the hardware suppresses once done).
"""

from dataclasses import dataclass

import numpy as np

from evohw.sim.beam.model import BeamModel

__all__ = ["OUTPUTS", "BeamVectors", "beam_vectors", "balancing_motor", "first_mismatch"]

#: Observed outputs, in the order the benches record them.
OUTPUTS = ("x", "v", "b", "word", "fitness", "done")


def balancing_motor(x, v, b):
    """A simple linear state-feedback law that balances the ball (used to make long runs).

    Tilt the beam against ``x + v/2 + b/5``: motor 1 raises the left side, rolling the ball right.
    """
    return int(x + v // 2 + b // 5 < 0)


@dataclass
class BeamVectors:
    seed: int
    reset: np.ndarray     # uint8 per clock
    motor: np.ndarray     # uint8 per clock
    expected: dict        # OUTPUTS -> int64 array per clock (state after the clock edge)

    def __len__(self):
        return len(self.reset)


def beam_vectors(params, seed, cycles, *, reset_every=700, noise=0.05):
    """Build a vector set.

    The motor alternates between stretches of two kinds, chosen at random: random direction held
    for a random number of ms (a ball that soon falls off), and :func:`balancing_motor` with each
    bit flipped with probability ``noise`` (long balanced runs that reach the middle bins, every
    speed bin and the fitness cap when it is small). A reset is issued after a random 0-3 clocks
    once the model is done (so the frozen state is checked too), and at random about every
    ``reset_every`` clocks mid-run.
    """
    rng = np.random.default_rng(seed)
    model = BeamModel(params)
    reset = np.zeros(cycles, np.uint8)
    motor = np.zeros(cycles, np.uint8)
    expected = {k: np.zeros(cycles, np.int64) for k in OUTPUTS}
    balancing, stretch, held, wait = False, 0, 0, None
    for t in range(cycles):
        if stretch == 0:
            balancing, stretch = bool(rng.integers(2)), int(rng.integers(50, 800))
        stretch -= 1
        if not balancing and (t == 0 or rng.random() < 1 / 40):
            held = int(rng.integers(2))
        s = model.state
        motor[t] = (balancing_motor(s.x, s.v, s.b) ^ (rng.random() < noise)) if balancing else held

        if model.done:
            wait = int(rng.integers(4)) if wait is None else wait - 1
            do_reset = wait <= 0
        else:
            do_reset = rng.random() < 1 / reset_every
        if do_reset:
            reset[t], wait = 1, None
            model.reset()
        else:
            model.step(int(motor[t]))
        s = model.state
        for k, value in zip(OUTPUTS, (s.x, s.v, s.b, model.word, model.fitness, model.done)):
            expected[k][t] = value
    return BeamVectors(seed, reset, motor, expected)


def first_mismatch(expected, observed, *, seed=None):
    """None if every output matches on every clock; otherwise a message naming the first clock
    and output that differs (with the seed, so the failure can be replayed)."""
    first = None
    for k in OUTPUTS:
        exp, obs = np.asarray(expected[k], np.int64), np.asarray(observed[k], np.int64)
        if exp.shape != obs.shape:
            return f"{k}: expected {exp.shape[0]} clocks, observed {obs.shape[0]} (seed {seed})"
        diff = np.flatnonzero(exp != obs)
        if diff.size and (first is None or diff[0] < first[0]):
            first = (int(diff[0]), k, int(exp[diff[0]]), int(obs[diff[0]]), diff.size)
    if first is None:
        return None
    t, k, e, o, n = first
    return (f"seed {seed}: first mismatch at clock {t} on {k}: model {e}, rtl {o} "
            f"({n} clocks differ on {k})")
