"""Fit the unpublished beam constants to the thesis' tables: each named calibration of
:data:`evohw.params.beam.CALIBRATIONS` from the tables it is fitted to.

Run ``python -m evohw.sim.beam.calibrate`` (``make calibrate``) to print each fit (in the form
committed in :mod:`evohw.params.beam`) and both tables, thesis ms against evohw ms;
``--calibration NAME`` for one of them, ``--check`` to fail unless the committed constants equal
the fit. Table 9-3 is the free roll from reset (motor held at 1, the beam still at +limit);
Table 9-4 is the trace with the motor driven (:data:`evohw.params.thesis.TABLE_9_4`): held at 0
(the beam falls ``step`` per ms) the beam bin turns 9->8 at 16 ms and 8->7 at 176 ms, the ball's
speed leaves the slow bin at 157 ms and the ball hits the left end-stop at 264 ms; held at 1 it
hits the right end-stop at 1096 ms. The fit is deterministic:

1. **Start x.** Only three ball-bin edges are published (-185,000, -165,000, -140,000), so the
   start position is the one free parameter for the three Table 9-3 rows that cross them (229,
   445 and 581 ms). Every integer start x from -200,000 to -185,001 is simulated (free roll:
   motor held towards +limit, which keeps the beam still at +900,000) and the one with the
   smallest worst residual on those rows wins (ties: smallest sum of squares, then the
   "roundest" number).
2. **Remaining ball edges, upper speed edge** (Table 9-3). With the trajectory fixed, each
   remaining row at t ms constrains its edge to the interval (value after t-1 steps, value after
   t steps]; the roundest number in it is taken, so those rows are reproduced exactly. The upper
   speed edge comes the same way from the row at 184 ms.
3. **Beam edges, lower speed edge, left end-stop** (Table 9-4, motor 0). The top two beam
   edges come from the beam's crossings at 16 and 176 ms (b depends on nothing else); the other
   edges continue at their spacing. The lower speed edge comes from the speed's crossing at 157
   ms, the left end-stop from the hit at 264 ms (x falls there): each the roundest number in the
   interval its event allows. The two speed edges are independent: "slow" is not symmetric.
4. **Right end-stop** (Table 9-4, motor 1): the roundest x that the free roll passes at 1096 ms.

The fit then checks that the motor-0 trace shows exactly Table 9-4's events (the ball in bin 0
throughout) and that the free roll ends at 1096 ms, after Table 9-3's last row.

That is the ``trace`` calibration. The ``evolution`` calibration is fitted to Table 9-3 alone
(the project's calibration until 2026-12-15): steps 1 and 2 as above, then the speed edges
symmetric about 0 (the lower one ``1 - upper``), the beam edges at their nominal 200,000
spacing with the top one at 880,000, and both end-stops at the roundest ``±s`` that the ball
driven left from reset (motor 0) crosses between 250 and 300 ms.

"Roundest" is the number divisible by the largest step of the 1-2-5 series (1, 2, 5, 10, 20, 50,
...); ties go to the number nearest the middle of the interval.
"""

import argparse
import sys

import numpy as np

from dataclasses import replace

from evohw.params.beam import CALIBRATIONS, DEFAULT_CALIBRATION, BeamParams, get_calibration
from evohw.params.thesis import TABLE_9_3, TABLE_9_4
from evohw.sim.beam.fast import BeamBatch
from evohw.sim.beam.model import BeamModel, freeroll_rows

__all__ = ["calibrate", "source", "residual_table", "trace_events", "table_9_4_rows",
           "roundest_in"]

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


def source(cal):
    """A calibration's entry as it is committed in params/beam.py."""
    def num(n):
        return f"{n:_}"

    def tup(values):
        return "(" + ", ".join(num(e) for e in values) + ")"
    return (f"    Calibration(\n        {cal.name!r}, {cal.fitted_to!r},\n        {cal.why!r},\n"
            + "".join(f"        {k}={tup(v) if isinstance(v, tuple) else num(v)},\n"
                      for k, v in cal.constants().items())
            + "    ),\n")


def _table_9_4(motor):
    """Table 9-4's events with the motor held at ``motor``: (ball, speed, beam, ms) rows, the
    bins None for the end-stop."""
    return [tuple(e[1:]) for e in TABLE_9_4 if e[0] == motor]


def _event_ms(motor, bins):
    return next(ms for ball, speed, beam, ms in _table_9_4(motor) if (ball, speed, beam) == bins)


def calibrate(name=DEFAULT_CALIBRATION):
    """Run the fit of calibration ``name`` described in the module docstring; returns a
    :class:`evohw.params.beam.Calibration` (its name and descriptions the committed entry's)."""
    committed = get_calibration(name)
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

    # 2. Table 9-3: the free ball edges and the upper speed edge, from the chosen free roll.
    #    A rising value enters the bin above edge e at t: x[t - 1] < e <= x[t].
    tr = _free_roll_traces([start_x])
    x, v = tr["x"][0], tr["v"][0]
    ball_edges = list(_FIXED_EDGES)
    for ball in range(len(_FIXED_EDGES) + 1, 19):
        t = table[(ball, 2, 9)]
        ball_edges.append(roundest_in(int(x[t - 1]), int(x[t])))
    t = table[(0, 2, 9)]
    speed_hi = roundest_in(int(v[t - 1]), int(v[t]))
    if name == "evolution":
        return _fit_from_table_9_3_alone(committed, start_x, ball_edges, speed_hi, x)

    # 3. Table 9-4, motor 0. A falling value leaves the bin above edge e at t: x[t] < e <= x[t-1].
    left = _free_roll_traces([start_x], horizon=400, motor=0)
    xl, vl, bl = left["x"][0], left["v"][0], left["b"][0]
    t9, t8 = _event_ms(0, (0, 1, 8)), _event_ms(0, (0, 0, 7))
    top = roundest_in(int(bl[t9]), int(bl[t9 - 1]))
    spacing = top - roundest_in(int(bl[t8]), int(bl[t8 - 1]))
    beam_edges = [top - spacing * k for k in reversed(range(9))]
    t = _event_ms(0, (0, 0, 8))
    speed_lo = roundest_in(int(vl[t]), int(vl[t - 1]))
    t = _event_ms(0, (None, None, None))
    stop_left = roundest_in(int(xl[t]), int(xl[t - 1]))

    # 4. Table 9-4, motor 1: the right end-stop is passed at t: x[t - 1] <= stop < x[t].
    t = _event_ms(1, (None, None, None))
    stop_right = roundest_in(int(x[t - 1]) - 1, int(x[t]) - 1)

    cal = replace(committed, start_x=start_x, ball_edges=tuple(ball_edges),
                  speed_edges=(speed_lo, speed_hi), beam_edges=tuple(beam_edges),
                  stop_left=stop_left, stop_right=stop_right)
    params = BeamParams().calibrated(name).with_(**cal.constants())
    if trace_events(params, 0) != _table_9_4(0):
        raise RuntimeError(f"the fit misses Table 9-4 (motor 0): {trace_events(params, 0)}")
    if not set(_table_9_4(1)) <= set(trace_events(params, 1)):
        raise RuntimeError("the fit misses Table 9-4 (motor 1)")
    return cal


def _fit_from_table_9_3_alone(committed, start_x, ball_edges, speed_hi, x):
    """The rest of the ``evolution`` fit: symmetric speed edges, nominal beam edges, symmetric
    end-stops from the ball driven left (module docstring)."""
    left = _free_roll_traces([start_x], horizon=300, motor=0)["x"][0]
    # x falls monotonically here; a stop s is hit at the first t with x[t] < s.
    stop = roundest_in(-int(left[250]), -int(left[300]))
    last_ms = max(ms for *_, ms in TABLE_9_3)
    if int(x[last_ms]) > stop:
        raise RuntimeError("the right end-stop would end the free roll before Table 9-3's last "
                           "row")
    return replace(committed, start_x=start_x, ball_edges=tuple(ball_edges),
                   speed_edges=(1 - speed_hi, speed_hi),
                   beam_edges=tuple(880_000 - 200_000 * k for k in reversed(range(9))),
                   stop_left=-stop, stop_right=stop)


def trace_events(params=None, motor=1):
    """The discretised trace from reset with the motor held at ``motor``, as (ball, speed, beam,
    ms) rows (:func:`evohw.sim.beam.model.freeroll_rows`), followed by (None, None, None, ms) when
    the ball passes an end-stop at ms."""
    params = BeamParams.ensure(params)
    rows = freeroll_rows(params, motor=motor)
    events = [(r["ball"], r["speed"], r["beam"], r["ms"]) for r in rows]
    model = BeamModel(params)
    while not model.done:
        model.step(motor)
    if model.finished:
        events.append((None, None, None, model.fitness))
    return events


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


def _describe(motor, bins, before):
    if bins == (None, None, None):
        return "left end-stop" if motor == 0 else "right end-stop"
    if before is None:
        return "reset: ball {}, speed {}, beam {}".format(*bins)
    names = ("ball", "speed", "beam")
    changes = [f"{n} {a}→{b}" for n, a, b in zip(names, before, bins) if a != b]
    return ", ".join(changes)


def table_9_4_rows(params=None):
    """Rows of (motor, event, thesis ms, our ms, difference) for every event of Table 9-4.

    ``our ms`` is the time the trace with the motor held shows that event (None if never).
    """
    rows = []
    for motor in (0, 1):
        ours = {tuple(e[:3]): e[3] for e in trace_events(params, motor)}
        thesis = _table_9_4(motor)
        full = [tuple(e[:3]) for e in trace_events(params, motor)]
        for ball, speed, beam, ms in thesis:
            bins = (ball, speed, beam)
            k = full.index(bins) if bins in full else -1
            before = full[k - 1] if k > 0 and bins != (None, None, None) else None
            if bins == (18, 2, 9):
                name = "ball 17→18 (Table 9-3's last row)"
            else:
                name = _describe(motor, bins, before)
            got = ours.get(bins)
            rows.append((motor, name, ms, got, None if got is None else got - ms))
    return rows


def _signed(n):
    return "–" if n is None else "0" if n == 0 else f"{n:+d}"


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m evohw.sim.beam.calibrate",
                                     description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--calibration", choices=tuple(CALIBRATIONS),
                        help="fit this calibration only (default: every one)")
    parser.add_argument("--check", action="store_true",
                        help="exit non-zero unless the committed constants equal the fit")
    args = parser.parse_args(argv)
    code = 0
    for name in [args.calibration] if args.calibration else CALIBRATIONS:
        cal = calibrate(name)
        params = BeamParams().with_(**cal.constants())
        print(f"# calibration {name!r}, fitted to {cal.fitted_to} (params/beam.py)")
        print(source(cal))
        print("Table 9-3: free roll from reset, motor held at 1 (the beam still at +limit)\n")
        print("| ball | speed | beam | thesis ms | evohw ms | difference |")
        print("|---|---|---|---|---|---|")
        worst = 0
        for ball, speed, beam, ms, got, res in residual_table(params):
            print(f"| {ball} | {speed} | {beam} | {ms} | {got} | {_signed(res)} |")
            worst = max(worst, abs(res))
        print(f"\nworst difference: {worst} ms\n")
        print("Table 9-4: from reset with the motor held (0: the beam falls, 1: the free "
              "roll)\n")
        print("| motor | event | thesis ms | evohw ms | difference |")
        print("|---|---|---|---|---|")
        for motor, event, ms, got, res in table_9_4_rows(params):
            print(f"| {motor} | {event} | {ms} | {got} | {_signed(res)} |")
        print()
        if args.check and cal.constants() != get_calibration(name).constants():
            print(f"committed constants of {name!r} differ from the fit", file=sys.stderr)
            code = 1
    return code


if __name__ == "__main__":
    sys.exit(main())
