"""Fit the unpublished beam constants to the thesis' free-roll table (Table 9-3).

Run ``python -m sim.beam.calibrate`` to print the fitted constants (in the form committed in
:mod:`params.beam`) and the residual table. The fit is deterministic:

1. **Start x.** Only three ball-bin edges are published (-185,000, -165,000, -140,000), so the
   start position is the one free parameter for the three rows that cross them (229, 445 and
   581 ms). Every integer start x left of -185,000 is simulated (free roll: motor held towards
   +limit, which keeps the beam still at +900,000) and the one with the smallest worst residual
   on those rows wins (ties: smallest sum of squares, then the "roundest" number).
2. **Remaining ball edges, speed threshold.** With the trajectory fixed, each remaining row
   constrains its edge to an interval (value after t-1 steps, value after t steps]; we take the
   roundest number in it, so those rows are reproduced exactly. The speed bins are symmetric:
   edges (1 - T, T), so "stopped or slow" is |v| < T.
3. **End-stops.** The left end-stop is the roundest x that a ball driven left from reset reaches
   between 250 and 300 ms (the thesis: "roughly 250-300 ms"); the right one is its mirror image.
"""

import argparse
import sys

import numpy as np

from params.beam import BeamParams
from params.thesis import TABLE_9_3
from sim.beam.fast import BeamBatch
from sim.beam.model import BeamModel, freeroll_rows

__all__ = ["Calibration", "calibrate", "residual_table", "roundest_in"]

_FIXED_EDGES = (-185_000, -165_000, -140_000)
_UNCONSTRAINED = dict(stop_left=-2**23, stop_right=2**23)   # no end-stop during the fit
_HORIZON = 1200                                             # ms: Table 9-3 ends at 1085


def roundest_in(lo, hi):
    """The roundest integer in the half-open interval (lo, hi]: the one divisible by the largest
    number of the 1-2-5 series (1, 2, 5, 10, 20, 50, ...); ties go to the one nearest the middle.
    """
    if hi <= lo:
        raise ValueError(f"empty interval ({lo}, {hi}]")
    unit, best = 1, None
    while unit <= max(abs(lo), abs(hi)) * 10:
        for m in (1, 2, 5):
            q = unit * m
            first = (lo // q + 1) * q
            if first <= hi:
                mid = (lo + hi) / 2
                best = min(range(first, hi + 1, q), key=lambda c: (abs(c - mid), c))
        unit *= 10
    return best


def _roundness(n):
    """Size of the largest 1-2-5 step that divides n (bigger is rounder)."""
    best, unit = 1, 1
    while unit <= abs(n) or unit == 1:
        for m in (1, 2, 5):
            if n % (unit * m) == 0:
                best = unit * m
        unit *= 10
        if unit > 10**12:
            break
    return best


def _free_roll_traces(start_xs, horizon=_HORIZON, motor=1):
    batch = BeamBatch(len(start_xs), BeamParams(**_UNCONSTRAINED))
    batch.reset(start_x=np.asarray(start_xs, np.int64))
    traces = batch.run(np.full((len(start_xs), horizon), motor, np.uint8))
    # Prepend the reset state so that column t is the state after t steps.
    return {k: np.concatenate([np.asarray(start, np.int64)[:, None], traces[k]], axis=1)
            for k, start in (("x", start_xs), ("v", np.zeros(len(start_xs))),
                             ("b", np.full(len(start_xs), 900_000)))}


def _first_at_or_above(trace, edge):
    """First column index where the trace is >= edge (per row), or -1."""
    hit = trace >= edge
    return np.where(hit.any(axis=1), hit.argmax(axis=1), -1)


class Calibration:
    """Result of :func:`calibrate`: the fitted constants and the rows they reproduce."""

    def __init__(self, start_x, ball_edges, speed_edges, stop_left, stop_right):
        self.start_x = start_x
        self.ball_edges = tuple(ball_edges)
        self.speed_edges = tuple(speed_edges)
        self.stop_left = stop_left
        self.stop_right = stop_right

    def params(self, **overrides):
        return BeamParams(start_x=self.start_x, ball_edges=self.ball_edges,
                          speed_edges=self.speed_edges, stop_left=self.stop_left,
                          stop_right=self.stop_right, **overrides)

    def as_source(self):
        """The constants as they are committed in sim/beam_params.py."""
        def num(n):
            return f"{n:_}"
        edges = ", ".join(num(e) for e in self.ball_edges)
        return (f"CALIBRATED_START_X = {num(self.start_x)}\n"
                f"CALIBRATED_BALL_EDGES = ({edges})\n"
                f"CALIBRATED_SPEED_EDGES = ({num(self.speed_edges[0])}, "
                f"{num(self.speed_edges[1])})\n"
                f"CALIBRATED_STOP_LEFT = {num(self.stop_left)}\n"
                f"CALIBRATED_STOP_RIGHT = {num(self.stop_right)}\n")


def calibrate():
    """Run the fit described in the module docstring; returns a :class:`Calibration`."""
    table = {(ball, speed, beam): ms for ball, speed, beam, ms in TABLE_9_3}
    fixed_times = [table[(k + 1, 2, 9)] for k in range(len(_FIXED_EDGES))]

    # 1. start x: all integers between the left end of the reachable free roll and -185,000.
    #    Left of the unstable equilibrium (about -210,000) the ball rolls left, not right.
    candidates = np.arange(-200_000, _FIXED_EDGES[0], dtype=np.int64)
    xs = _free_roll_traces(candidates)["x"]
    crossings = np.stack([_first_at_or_above(xs, e) for e in _FIXED_EDGES], axis=1)
    residuals = crossings - np.array(fixed_times)
    valid = (crossings >= 0).all(axis=1)
    worst = np.where(valid, np.abs(residuals).max(axis=1), 2**62)
    squares = (residuals.astype(np.int64) ** 2).sum(axis=1)
    order = sorted(np.flatnonzero(worst == worst.min()),
                   key=lambda i: (squares[i], -_roundness(int(candidates[i]))))
    start_x = int(candidates[order[0]])

    # 2. the free edges and the speed threshold, from the chosen trajectory.
    tr = _free_roll_traces([start_x])
    x, v = tr["x"][0], tr["v"][0]
    ball_edges = list(_FIXED_EDGES)
    for ball in range(len(_FIXED_EDGES) + 1, 19):
        t = table[(ball, 2, 9)]
        ball_edges.append(roundest_in(int(x[t - 1]), int(x[t])))
    t = table[(0, 2, 9)]
    threshold = roundest_in(int(v[t - 1]), int(v[t]))
    speed_edges = (1 - threshold, threshold)

    # 3. end-stops: drive left from reset; the roundest x crossed between 250 and 300 ms.
    left = _free_roll_traces([start_x], horizon=300, motor=0)["x"][0]
    # x falls monotonically here; a stop s is hit at the first t with x[t] < s.
    stop_left = -roundest_in(-int(left[250]), -int(left[300]))
    stop_right = -stop_left
    cal = Calibration(start_x, ball_edges, speed_edges, stop_left, stop_right)
    last_ms = max(ms for *_, ms in TABLE_9_3)
    if int(x[last_ms]) > stop_right:
        raise RuntimeError("right end-stop would end the free roll before the last table row")
    return cal


def residual_table(params=None):
    """Rows of (ball, speed, beam, thesis ms, our ms, residual) for every row of Table 9-3.

    ``our ms`` is None where the free roll never shows that state.
    """
    ours = {(r["ball"], r["speed"], r["beam"]): r["ms"] for r in freeroll_rows(params)}
    rows = []
    for ball, speed, beam, ms in TABLE_9_3:
        got = ours.get((ball, speed, beam))
        rows.append((ball, speed, beam, ms, got, None if got is None else got - ms))
    return rows


def _hit_time_left(params):
    model = BeamModel(params)
    while not model.done:
        model.step(0)
    return model.fitness


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m sim.beam.calibrate", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--check", action="store_true",
                        help="exit non-zero unless the committed constants equal the fit")
    args = parser.parse_args(argv)
    cal = calibrate()
    print("# fitted constants (sim/beam_params.py)")
    print(cal.as_source())
    print("| ball | speed | beam | thesis ms | ours ms | residual |")
    print("|---|---|---|---|---|---|")
    worst = 0
    for ball, speed, beam, ms, got, res in residual_table(cal.params()):
        print(f"| {ball} | {speed} | {beam} | {ms} | {got} | {res:+d} |")
        worst = max(worst, abs(res))
    print(f"\nworst residual: {worst} ms; ball driven left from reset hits the left end-stop "
          f"after {_hit_time_left(cal.params())} ms")
    if args.check:
        committed = BeamParams()
        if cal.params() != committed:
            print("committed constants differ from the fit", file=sys.stderr)
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
