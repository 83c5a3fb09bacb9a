"""`evohw bitstream` (`make bitstream`): the board's bitstream for a Radiona ULX3S, with its
utilisation and timing; it fails when the clock misses 25 MHz."""

import json

from evohw.hdl.board.ulx3s import DEVICES
from evohw.params.beam import CALIBRATIONS, DEFAULT_CALIBRATION
from evohw.params.board import EVALUATIONS, real_board
from evohw.sim.toolchain.bitstream import build_bitstream

__all__ = ["add_arguments", "run"]

#: The cells of the utilisation table, with what they are.
_SHOWN = (("TRELLIS_COMB", "logic cells (LUT4 + carry)"), ("TRELLIS_FF", "flip-flops"),
          ("MULT18X18D", "18x18 multipliers"), ("DP16KD", "block RAMs"),
          ("TRELLIS_IO", "I/O pins"))


def add_arguments(parser):
    parser.add_argument("--device", choices=tuple(DEVICES), default="85F",
                        help="the ULX3S's ECP5 size")
    parser.add_argument("--calibration", choices=tuple(CALIBRATIONS),
                        default=DEFAULT_CALIBRATION,
                        help="the beam constants the board's simulation unit is built with")
    parser.add_argument("--evaluation", choices=EVALUATIONS, default="incremental",
                        help="incremental: with the incremental evaluation unit (it evaluates "
                             "either way); plain: without it, every offspring from reset, the "
                             "thesis' gateware (docs/incremental.md)")
    parser.add_argument("--seed", type=int, default=1,
                        help="nextpnr's placer seed (the clock achieved varies with it)")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")


def run(args):
    result = build_bitstream(args.device, spec=real_board(calibration=args.calibration,
                                                          evaluation=args.evaluation),
                             seed=args.seed)
    if args.json:
        print(json.dumps(result.to_dict()))
        return 0
    print(f"{result.path} (ULX3S-{result.device}, LFE5U-{result.device})")
    for cell, what in _SHOWN:
        used, total = result.utilisation.get(cell, (0, 0))
        share = f"{100 * used / total:.1f} %" if total else "-"
        print(f"  {what:<28}{used:>8,} of {total:>7,}  {share}")
    print(f"  clock: {result.fmax_mhz:.2f} MHz achieved, {result.target_mhz:g} MHz required "
          f"(placer seed {result.seed})")
    print(f"  logs: {result.build_dir}/ (evohw_ulx3s.tim: nextpnr's timing report)")
    return 0
