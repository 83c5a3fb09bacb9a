"""The `evohw` command line.

Each command is a module of :mod:`evohw.host.commands` with ``add_arguments(parser)`` and
``run(args)``. Only the module of the command being run is imported (by name, from
:data:`COMMANDS`), so ``evohw --help`` answers at once and a command loads only the libraries it
needs (numba, Amaranth, cocotb and matplotlib each take a large fraction of a second).
"""

import argparse
import importlib
import signal
import sys

from evohw.host.records.interrupts import INTERRUPTED_EXIT

__all__ = ["main", "build_parser", "COMMANDS", "bounded"]

#: command -> (module, one-line help)
COMMANDS = {
    "freeroll": ("evohw.host.commands.freeroll",
                 "the discretised free roll from reset, like thesis Table 9-3"),
    "evolve": ("evohw.host.commands.evolve", "evolve a controller on one of the thesis' systems"),
    "board": ("evohw.host.commands.board",
              "evolve on a board (or the simulated one) that runs the control program in "
              "gateware"),
    "experiment": ("evohw.host.commands.experiment",
                   "many seeded runs of a thesis experiment on the fast engine, with statistics "
                   "and plots"),
    "sweep": ("evohw.host.commands.sweep",
              "a grid of variants x seeds, one recorded run each, resumable, on local processes "
              "or a dask cluster"),
    "verilog": ("evohw.host.commands.verilog",
                "write the systems' Verilog for a real FPGA under build/verilog/"),
    "vfpga": ("evohw.host.commands.vfpga",
              "virtual-FPGA chromosome files: inspect, export as Verilog, fault analysis"),
    "synth": ("evohw.host.commands.synth", "Yosys synth_ecp5 of the designs, cell counts"),
    "bitstream": ("evohw.host.commands.bitstream",
                  "the board's bitstream for a ULX3S or another ECP5 board, with utilisation "
                  "and timing"),
    "bench": ("evohw.host.commands.bench",
              "measured speed figures of models, simulators and engines"),
    "lut": ("evohw.host.commands.lut",
            "evolve lookup-table controllers (pendulum, beam) with the software GA"),
    "plot": ("evohw.host.commands.plot", "redraw a run directory's plots; --csv exports its log"),
    "swga": ("evohw.host.commands.swga", "the ch.7 software GA (population, crossover) on a ch.9 "
                                   "controller chromosome, to compare with the hardware GA"),
    "clean": ("evohw.host.commands.clean", "prune the simulator builds under build/ that are no "
                                     "longer needed"),
    "results": ("evohw.host.commands.results",
                "measure the figures the docs publish and rewrite their tables in this "
                "checkout's README.md and docs/ (docs/results.md)"),
    "view": ("evohw.host.commands.view",
             "a run directory as a local web page (live while it runs), HTML file or GIF"),
}


class _HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """argparse's "(default: ...)", only where there is a default and the help does not already
    name it."""

    def _get_help_string(self, action):
        text = action.help or ""
        if "default" in text or action.default in (None, False, argparse.SUPPRESS):
            return text
        return super()._get_help_string(action)


def build_parser(commands=None):
    """The parser; the arguments of ``commands`` (default: all) are added, the other commands
    are listed by name and help only."""
    parser = argparse.ArgumentParser(
        prog="evohw",
        description="Evolvable robotic controllers in synthesizable hardware.",
        formatter_class=_HelpFormatter)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name, (module_name, help_text) in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text,
                           formatter_class=_HelpFormatter)
        if commands is None or name in commands:
            module = importlib.import_module(module_name)
            module.add_arguments(p)
            p.set_defaults(handler=module.run)
    return parser


def _command(argv):
    """The command named in ``argv`` (its first word that is not an option), if any."""
    return next((a for a in argv if not a.startswith("-")), None)


def _terminate(signum, frame):
    raise KeyboardInterrupt


def _sigterm_as_ctrl_c():
    """SIGTERM stops a command as Ctrl-C does (exit 130) where the command does not take
    either itself (the long runs do: they stop at their next safe point); so `evohw
    bitstream` and `evohw synth` end their tools and say so instead of dying at once.
    Returns the handler to put back (None: nothing changed)."""
    try:
        if signal.getsignal(signal.SIGTERM) is signal.SIG_DFL:
            return signal.signal(signal.SIGTERM, _terminate)
    except ValueError:                  # not the main thread
        pass
    return None


def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    command = _command(argv)
    args = build_parser([command] if command in COMMANDS else ()).parse_args(argv)
    previous = _sigterm_as_ctrl_c()
    try:
        return args.handler(args)
    except KeyboardInterrupt:
        print("evohw: interrupted", file=sys.stderr)
        return INTERRUPTED_EXIT
    except BrokenPipeError:             # `evohw ... | head`: the reader went away, not an error
        from evohw.host.records.terminal import mute
        mute(sys.stdout)                # (the flush at exit would fail again, with a message)
        return 0
    except (ValueError, OSError) as exc:
        print(f"evohw {args.command}: error: {bounded(str(exc))}", file=sys.stderr)
        return 1
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


#: An error message's lines are cut to about this many characters: a message may quote what
#: it refuses (a line of a chromosome file), and a file's line can be 100 KB.
MESSAGE_LINE = 300


def bounded(message, most=MESSAGE_LINE):
    """``message`` with each line longer than ``most`` characters cut, saying how long it
    was."""
    return "\n".join(line if len(line) <= most else
                     f"{line[:most]}... (cut to {most} of its {len(line):,} characters)"
                     for line in message.split("\n"))


if __name__ == "__main__":
    sys.exit(main())
