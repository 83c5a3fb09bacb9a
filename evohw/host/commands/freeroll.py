"""`evohw freeroll`: the discretised free roll from reset (thesis Table 9-3), model or RTL."""

import json
from pathlib import Path

from evohw.host.lab.studies.freeroll import (
    compare_rows,
    model_trace,
    plot_against_continuous,
    rtl_free_roll,
)
from evohw.params.beam import CALIBRATIONS, DEFAULT_CALIBRATION, BeamParams
from evohw.params.thesis import TABLE_9_3
from evohw.sim.beam.model import freeroll_rows
from evohw.sim.toolchain.simulators import SIMULATORS

__all__ = ["add_arguments", "run"]


def add_arguments(parser):
    parser.add_argument("--json", action="store_true",
                        help="print a JSON array of {ms, ball, speed, beam}, one per change")
    parser.add_argument("--engine", choices=("model", "rtl"), default="model",
                        help="clear model, or the generated Verilog under cocotb (default: model)")
    parser.add_argument("--simulator", choices=SIMULATORS, default="verilator",
                        help="simulator for --engine rtl (default: verilator)")
    parser.add_argument("--calibration", choices=tuple(CALIBRATIONS),
                        default=DEFAULT_CALIBRATION,
                        help="the named beam constants (docs/beam.md, Calibration)")
    parser.add_argument("--plot", metavar="PNG", type=Path,
                        help="also write a plot of the integer free roll against the "
                             "continuous model (with and without the small-angle approximation)")


def _print_table(rows, notes):
    thesis = {(b, s, m): ms for b, s, m, ms in TABLE_9_3}
    print(f"{'ball':>4} {'speed':>5} {'beam':>4} {'ms':>6} {'thesis':>7} {'diff':>5}")
    for r in rows:
        t = thesis.get((r["ball"], r["speed"], r["beam"]))
        diff = "" if t is None else f"{r['ms'] - t:+d}"
        print(f"{r['ball']:>4} {r['speed']:>5} {r['beam']:>4} {r['ms']:>6} "
              f"{'' if t is None else t:>7} {diff:>5}")
    for line in notes:
        print(line)


def run(args):
    params = BeamParams().calibrated(args.calibration)
    notes = []
    if args.engine == "rtl":
        result = rtl_free_roll(params, args.simulator)
        rows, xs = result["rows"], result["x"]
        same = compare_rows(rows, params)
        notes.append(f"# {args.simulator}: {result['cycles']} clocks in {result['wall_s']:.3f} s "
                     f"({result['cycles'] / max(result['wall_s'], 1e-9):,.0f} clocks/s, one "
                     f"Python wake per clock); RTL table "
                     f"{'equals' if same else 'DIFFERS FROM'} the model's")
        if not same:
            raise SystemExit("evohw freeroll: the RTL free roll differs from the model")
        label = f"integer RTL ({args.simulator})"
    else:
        rows, xs, label = freeroll_rows(params), None, "integer model"
    if args.plot:
        path = plot_against_continuous(args.plot, params, xs or model_trace(params), label)
        notes.append(f"# plot written to {path}")
    if args.json:
        print(json.dumps(rows))
    else:
        _print_table(rows, notes)
    return 0
