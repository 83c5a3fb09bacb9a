"""`evohw bitstream` (`make bitstream`): the board's bitstream for one of the boards of
:data:`evohw.hdl.board.targets.TARGETS` (the Radiona ULX3S by default), with its utilisation and
timing; it fails when the clock misses the core's (25 MHz; 24 MHz on the OrangeCrab), naming the
clocks, the critical path and what to try (docs/board.md, Timing margin)."""

import json

from evohw.hdl.board.targets import TARGETS, get_target
from evohw.params.beam import CALIBRATIONS, DEFAULT_CALIBRATION
from evohw.params.board import DEFAULT_VFPGA, EVALUATIONS, BoardSpec
from evohw.sim.toolchain.bitstream import build_bitstream

__all__ = ["add_arguments", "run"]

#: The cells of the utilisation table, with what they are.
_SHOWN = (("TRELLIS_COMB", "logic cells (LUT4 + carry)"), ("TRELLIS_FF", "flip-flops"),
          ("MULT18X18D", "18x18 multipliers"), ("DP16KD", "block RAMs"),
          ("TRELLIS_IO", "I/O pins"))


def add_arguments(parser):
    parser.add_argument("--board", choices=tuple(TARGETS), default="ulx3s",
                        help="the board (docs/board.md, Boards); default: ulx3s")
    parser.add_argument("--device", choices=sorted({d for t in TARGETS.values()
                                                    for d in t.devices}),
                        help="the board's ECP5 size (default: the board's first: "
                             + ", ".join(f"{t.name} {t.default_device}"
                                         for t in TARGETS.values()) + ")")
    parser.add_argument("--calibration", choices=tuple(CALIBRATIONS),
                        default=DEFAULT_CALIBRATION,
                        help="the beam constants the board's simulation unit is built with")
    parser.add_argument("--evaluation", choices=EVALUATIONS, default="incremental",
                        help="incremental: with the incremental evaluation unit (it evaluates "
                             "either way); plain: without it, every offspring from reset, the "
                             "thesis' gateware (docs/incremental.md)")
    parser.add_argument("--vfpga", choices=BoardSpec.VFPGAS, default=DEFAULT_VFPGA,
                        help="two-stage: layer 3 registered, a step every 2 clocks, the clock "
                             "with margin (with either evaluation); combinational: a step per "
                             "clock, no timing margin (it can miss the clock); pipelined: the "
                             "layers registered, a step every 10 clocks (with --evaluation "
                             f"plain) (default: {DEFAULT_VFPGA})")
    parser.add_argument("--seed", type=int, default=1,
                        help="nextpnr's placer seed (the clock achieved varies with it)")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")


def run(args):
    target = get_target(args.board)
    device = args.device or target.default_device
    target.platform(device)                    # a board without that size: named before a build
    spec = target.spec(calibration=args.calibration, evaluation=args.evaluation,
                       vfpga=args.vfpga)            # (a ValueError for pipelined + incremental)
    result = build_bitstream(device, board=target.name, seed=args.seed, spec=spec)
    if args.json:
        print(json.dumps(result.to_dict()))
        return 0
    print(f"{result.path} ({target.title}, {target.platform(device).device})")
    for cell, what in _SHOWN:
        used, total = result.utilisation.get(cell, (0, 0))
        share = f"{100 * used / total:.1f} %" if total else "-"
        print(f"  {what:<28}{used:>8,} of {total:>7,}  {share}")
    margin = result.fmax_mhz / result.target_mhz - 1
    print(f"  clock: {result.fmax_mhz:.2f} MHz achieved, {result.target_mhz:g} MHz required, "
          f"{100 * margin:.0f} % to spare (placer seed {result.seed})")
    path = result.critical_path
    if path:
        print(f"  critical path: {path['ns']:.2f} ns, {path['logic_levels']} logic levels "
              f"({path['logic_ns']:.2f} ns logic, {path['routing_ns']:.2f} ns routing), from "
              f"{path['from']} to {path['to']}")
    print(f"  logs: {result.build_dir}/ ({result.path.stem}.tim: nextpnr's timing report)")
    return 0
