"""`evohw verilog` (`make verilog`): the systems' Verilog for a real FPGA, under build/verilog/."""

from pathlib import Path

from hdl.export import BUILD_DIR, write_verilog
from sim.systems import get_system

__all__ = ["add_arguments", "run", "DESIGNS"]

#: file stem -> (description, factory of the Amaranth toplevel)
DESIGNS = {
    "system_ch9": ("ch.9 system, clocked (pipelined) reducing-layer vFPGA, 5 MHz steps",
                   lambda: _ch9(pipelined=True)),
    "system_ch9_comb": ("ch.9 system, combinational reducing-layer vFPGA, a step per clock",
                        lambda: _ch9(pipelined=False)),
    "system_ch8": ("ch.8 system: four GA units, fixed-layer vFPGA (state word from the CPU)",
                   lambda: _ch8()),
}


def _ch9(pipelined):
    from hdl.system_ch9 import HardwareSimulationSystem
    return HardwareSimulationSystem(get_system("ch9").with_(pipelined=pipelined))


def _ch8():
    from hdl.system_ch8 import SoftwareSimulationSystem
    return SoftwareSimulationSystem(get_system("ch8-1ms"))


def add_arguments(parser):
    parser.add_argument("designs", nargs="*", metavar="DESIGN",
                        help=f"designs to write (default: all of {', '.join(DESIGNS)})")
    parser.add_argument("--out", type=Path, default=BUILD_DIR / "verilog",
                        help="output directory")


def run(args):
    unknown = [d for d in args.designs if d not in DESIGNS]
    if unknown:
        raise ValueError(f"unknown design(s) {', '.join(unknown)}; known: {', '.join(DESIGNS)}")
    for name in args.designs or DESIGNS:
        description, factory = DESIGNS[name]
        path = write_verilog(factory(), name, args.out / f"{name}.v")
        print(f"{path}  ({path.stat().st_size:,} bytes): {description}")
    return 0
