"""`evohw verilog` (`make verilog`): the designs' Verilog for a real FPGA, under build/verilog/."""

from pathlib import Path

from evohw.hdl.designs import DESIGNS, get_design
from evohw.hdl.export import BUILD_DIR, write_verilog
from evohw.params.beam import CALIBRATIONS, DEFAULT_CALIBRATION
from evohw.params.systems import SystemSpec

__all__ = ["add_arguments", "run"]

#: Written when no design is named: the whole systems.
SYSTEMS = [name for name, d in DESIGNS.items() if isinstance(d.default, SystemSpec)]


def add_arguments(parser):
    parser.add_argument("designs", nargs="*", metavar="DESIGN",
                        help=f"designs to write, of {', '.join(DESIGNS)} (default: "
                             f"{', '.join(SYSTEMS)})")
    parser.add_argument("--out", type=Path, default=BUILD_DIR / "verilog",
                        help="output directory")
    parser.add_argument("--calibration", choices=tuple(CALIBRATIONS),
                        help=f"the beam constants the gateware is built with (default: "
                             f"{DEFAULT_CALIBRATION})")


def run(args):
    designs = [get_design(name) for name in args.designs or SYSTEMS]
    for design in designs:
        path = write_verilog(design.build(design.calibrated(args.calibration)), design.name,
                             args.out / f"{design.name}.v")
        print(f"{path}  ({path.stat().st_size:,} bytes): {design.description}")
    return 0
