"""Argument types and options shared by the ``evohw`` commands."""

import argparse
from pathlib import Path

from evohw.host.engines.run_options import MAX_RUNS, MAX_SEED, RUN_OPTIONS, check_seed_range
from evohw.params.beam import CALIBRATIONS, DEFAULT_CALIBRATION, STEPS
from evohw.params.systems import (
    CH8_PULSE_MS,
    CH9_CONTROLLERS,
    SPEC_OPTIONS,
    SpecOptionError,
    system_spec,
    with_target,
)
from evohw.params.vfpga import VFPGA_VARIANTS

__all__ = ["positive", "number_in", "seed", "MAX_SEED", "MAX_RUNS", "check_seeds", "add_run_dir",
           "add_json", "add_system_options", "spec_from_args", "flag"]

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


#: argparse type: a seed, as every run takes it (:data:`RUN_OPTIONS`).
seed = RUN_OPTIONS["seed"].parse
#: Refuse consecutive seeds that leave the range or exceed MAX_RUNS (the run options' rule).
check_seeds = check_seed_range


def add_run_dir(parser, default, what="run directory"):
    """``--out DIR``: where the command's records go (``default`` describes the default)."""
    parser.add_argument("--out", type=Path, metavar="DIR", help=f"{what} (default: {default})")


def add_json(parser, what):
    """``--json``: print ``what`` as one JSON object on the last line."""
    parser.add_argument("--json", action="store_true",
                        help=f"print {what} as one JSON object on the last line")


def flag(name):
    """The command-line flag of an option (``target_ms`` -> ``--target-ms``)."""
    return "--" + name.replace("_", "-")


#: The help of each system option (:func:`evohw.params.systems.system_spec` checks them all).
_SYSTEM_HELP = {
    "system": dict(choices=("ch9", "ch8"),
                   help="ch9: hardware simulation, reducing layer; ch8: software simulation, "
                        "fixed layer, four GA units (default: ch9)"),
    "controller": dict(choices=tuple(CH9_CONTROLLERS),
                       help="ch9: what the GA evolves: the reducing-layer vFPGA (383 bits), the "
                            "fixed-layer vFPGA (704 bits) or the RAM table (570 bits, one motor "
                            "bit per sensor state; docs/systems.md) (default: reducing)"),
    "vfpga": dict(choices=VFPGA_VARIANTS,
                  help="ch9, reducing controller: how the vFPGA is clocked: every layer "
                       "registered (a step every 10 clocks), layer 3 registered (a step every 2 "
                       "clocks) or unclocked (a step every clock); same trajectories (default: "
                       "pipelined, the thesis' ch.9 system; the other controllers are "
                       "combinational)"),
    "pulse_ms": dict(type=int, choices=CH8_PULSE_MS,
                     help="ch8: motor pulse period (STEP 10,000 or 5,000 per ms; default 1)"),
    "step": dict(type=int, choices=STEPS,
                 help="beam movement per ms at full motor speed, instead of the system's "
                      "(ch9: 1250; ch8: set by --pulse-ms)"),
    "calibration": dict(choices=tuple(CALIBRATIONS),
                        help="the named beam constants: "
                             + "; ".join(f"{c.name}: fitted to {c.fitted_to}"
                                         for c in CALIBRATIONS.values())
                             + f" (docs/beam.md, Calibration; default: {DEFAULT_CALIBRATION})"),
    "target_ms": dict(type=positive, metavar="T",
                      help="fitness cap and target in ms (default: the system's, 300,000 for "
                           "ch9, 500,000 for ch8)"),
}


def add_system_options(parser, options=SPEC_OPTIONS, *, help=None):
    """The options that choose a system (all of :data:`SPEC_OPTIONS`, or ``options``), each
    defaulting to None so that :func:`spec_from_args` can tell which were given."""
    for name in options:
        kwargs = dict(_SYSTEM_HELP[name])
        if help and name in help:
            kwargs["help"] = help[name]
        parser.add_argument(flag(name), dest=name, **kwargs)


def spec_from_args(args, base=None):
    """The system spec the command line's system options describe, through the one function
    that checks them (:func:`evohw.params.systems.system_spec`), its errors worded with the
    flags. ``base``: a spec fixed elsewhere (the board's, from its bitstream), of which only the
    target can be lowered."""
    try:
        if base is not None:
            return with_target(base, getattr(args, "target_ms", None))
        given = {name: getattr(args, name) for name in SPEC_OPTIONS if hasattr(args, name)}
        given["system"] = given.get("system") or "ch9"
        return system_spec(**given)
    except SpecOptionError as exc:
        raise ValueError(exc.worded(flag(exc.option))) from None
