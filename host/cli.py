"""The `evohw` command line."""

import argparse
import sys

from . import bench, evolve_cmd, experiment, freeroll, lut_cmd, verilog_cmd
from . import synth, vfpga_cmd

__all__ = ["main", "build_parser"]

_COMMANDS = {
    "freeroll": (freeroll, "the discretised free roll from reset, like thesis Table 9-3"),
    "evolve": (evolve_cmd, "evolve a controller on one of the thesis' systems"),
    "experiment": (experiment, "many seeded runs of a thesis experiment on the fast engine, "
                               "with statistics and plots"),
    "verilog": (verilog_cmd, "write the systems' Verilog for a real FPGA under build/verilog/"),
    "vfpga": (vfpga_cmd, "virtual-FPGA chromosome files: LE table, equivalent lookup table"),
    "synth": (synth, "Yosys synth_ecp5 of the designs, cell counts"),
    "bench": (bench, "measured speed figures of models, simulators and engines"),
    "lut": (lut_cmd, "evolve lookup-table controllers (pendulum, beam) with the software GA"),
}


class _HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """argparse's "(default: ...)", only where there is a default and the help does not already
    name it."""

    def _get_help_string(self, action):
        text = action.help or ""
        if "(default" in text or action.default in (None, False, argparse.SUPPRESS):
            return text
        return super()._get_help_string(action)


def build_parser():
    parser = argparse.ArgumentParser(
        prog="evohw",
        description="Evolvable robotic controllers in synthesizable hardware.",
        formatter_class=_HelpFormatter)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name, (module, help_text) in _COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text,
                           formatter_class=_HelpFormatter)
        module.add_arguments(p)
        p.set_defaults(handler=module.run)
    return parser


def main(argv=None):
    args = build_parser().parse_args(argv)
    try:
        return args.handler(args)
    except KeyboardInterrupt:
        print("evohw: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:             # `evohw ... | head`: the reader went away, not an error
        sys.stderr.close()
        return 0
    except (ValueError, OSError) as exc:
        print(f"evohw {args.command}: error: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
