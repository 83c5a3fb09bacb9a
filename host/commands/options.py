"""Argument types and options shared by the ``evohw`` commands."""

import argparse
from pathlib import Path

from evohw.params.ga import PERIOD

__all__ = ["positive", "number_in", "seed", "MAX_SEED", "check_seeds", "add_run_dir", "add_json"]

#: Seeds are 0..MAX_SEED: the LFSR has PERIOD non-zero states, one per seed, so no two seeds
#: in the range start the same run (and every command takes the same range).
MAX_SEED = PERIOD - 1


def positive(text):
    """argparse type: an integer >= 1."""
    try:
        value = int(text)
    except ValueError:
        raise ValueError(f"expected a positive integer, got {text!r}") from None
    if value <= 0:
        raise ValueError(f"expected a positive integer, got {value}")
    return value


positive.__name__ = "positive integer"        # argparse names the type in its error


def number_in(lo, hi=float("inf"), *, lo_open=False, what="a number"):
    """argparse type: a float in [lo, hi] (``lo_open``: in (lo, hi])."""
    def parse(text):
        try:
            value = float(text)
        except ValueError:
            value = None
        if value is None or not (lo < value if lo_open else lo <= value) or value > hi:
            bounds = f"{'(' if lo_open else '['}{lo:g}, {hi:g}]" if hi != float("inf") \
                else f"{'>' if lo_open else '>='} {lo:g}"
            raise argparse.ArgumentTypeError(f"expected {what} {bounds}, got {text!r}")
        return value
    return parse


def seed(text):
    """argparse type: a seed, an integer in 0..MAX_SEED."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer seed, got {text!r}") from None
    if not 0 <= value <= MAX_SEED:
        raise argparse.ArgumentTypeError(f"seeds are integers 0..{MAX_SEED}, got {value}")
    return value


def check_seeds(option, first, count):
    """Refuse a run of ``count`` consecutive seeds from ``first`` that leaves the range."""
    if first + count - 1 > MAX_SEED:
        raise ValueError(f"{option} {first} with {count} runs reaches seed {first + count - 1}; "
                         f"seeds are integers 0..{MAX_SEED}")


def add_run_dir(parser, default, what="run directory"):
    """``--out DIR``: where the command's records go (``default`` describes the default)."""
    parser.add_argument("--out", type=Path, metavar="DIR", help=f"{what} (default: {default})")


def add_json(parser, what):
    """``--json``: print ``what`` as one JSON object on the last line."""
    parser.add_argument("--json", action="store_true",
                        help=f"print {what} as one JSON object on the last line")
