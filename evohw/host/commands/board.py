"""`evohw board`: an evolution on a board (real or simulated) that runs the control program in
gateware; the host talks the thesis' packet protocol and records the run like `evohw evolve`."""

import json

from evohw.host.board.link import check_port
from evohw.host.board.program import BoardError
from evohw.host.commands.options import (
    MAX_SEED,
    add_json,
    add_run_dir,
    add_system_options,
    positive,
    seed,
    spec_from_args,
)
from evohw.host.engines.recorded_run import create_run, run_recorded
from evohw.host.engines.registry import make_engine
from evohw.host.records.interrupts import INTERRUPTED_EXIT, stop_requests
from evohw.host.records.progress import EvolutionProgress
from evohw.host.records.record import LOG
from evohw.host.records.terminal import console as terminal_console
from evohw.params.board import BAUD, DEFAULT_VFPGA, EVALUATIONS, BoardSpec

__all__ = ["add_arguments", "run"]


def add_arguments(parser):
    where = parser.add_mutually_exclusive_group(required=True)
    where.add_argument("--port", metavar="URL",
                       help="the board's serial port (/dev/ttyUSB0) or a pyserial URL "
                            "(socket://HOST:PORT)")
    where.add_argument("--sim", action="store_true",
                       help="the simulated board: the gateware Verilated behind a local TCP "
                            "socket")
    parser.add_argument("--netlist", action="store_true",
                        help="with --sim: simulate the board's gate-level netlist (Yosys' "
                             "synth_ecp5 output with the ECP5 cell models) instead of its RTL; "
                             "the first build takes several minutes")
    parser.add_argument("--seed", type=seed, required=True,
                        help=f"seed of the GA's LFSR, 0..{MAX_SEED}")
    # The board's system is its bitstream's; only the target can be lowered.
    add_system_options(parser, ("calibration",),
                       help=dict(calibration="the beam constants the bitstream was built with "
                                             "(--sim: the simulated board is built with them) "
                                             "(default: the default calibration)"))
    add_system_options(parser, ("target_ms",),
                       help=dict(target_ms="stop when the best fitness reaches T ms (default: "
                                           "the board's cap, 300,000)"))
    parser.add_argument("--generations", type=positive, metavar="G",
                        help="stop after G generations after generation 0")
    parser.add_argument("--report-every", type=int, metavar="N",
                        help="a fitness report every N generations instead of the whole log in "
                             "compact log packets (1: every generation; 0: only improvements)")
    parser.add_argument("--no-report-improvements", action="store_true",
                        help="with --report-every: no extra report at each improvement of the "
                             "best")
    parser.add_argument("--graphics-period", type=positive, default=1000, metavar="N",
                        help="replay: a beam-state report every N steps (each checked against "
                             "the model; every other step by the board's running checksum) "
                             "(default: 1000)")
    parser.add_argument("--baud", type=positive, default=BAUD, help="serial speed")
    parser.add_argument("--evaluation", choices=EVALUATIONS, default="incremental",
                        help="incremental: each offspring walks the parent's visit log and is "
                             "simulated from where it differs (a board built without the unit "
                             "refuses it); plain: every offspring from reset, as the thesis' "
                             "board; the same log (default: incremental)")
    parser.add_argument("--vfpga", choices=BoardSpec.VFPGAS, default=DEFAULT_VFPGA,
                        help="the board's vFPGA, as its bitstream was built (--sim: the "
                             "simulated board is built with it): two-stage (a step every 2 "
                             "clocks, the clock with margin), combinational (a step every "
                             "clock, no timing margin) or pipelined (with --evaluation plain); "
                             f"the same log (default: {DEFAULT_VFPGA})")
    parser.add_argument("--no-replay", action="store_true",
                        help="skip the replay of the final controller on the board")
    add_run_dir(parser, "runs/evolve-<time>-s<seed>")
    add_json(parser, "the summary")


def run(args):
    if args.report_every is not None and args.report_every < 0:
        raise ValueError(f"--report-every must be >= 0, got {args.report_every}")
    if args.port is not None:
        check_port(args.port)                  # before a run directory is made
    engine = make_engine("board", port=args.port, sim=args.sim, baud=args.baud,
                         **({} if args.calibration is None else
                            dict(calibration=args.calibration)),
                         report_every=args.report_every,
                         report_improvements=not args.no_report_improvements,
                         graphics_period=args.graphics_period, evaluation=args.evaluation,
                         vfpga=args.vfpga, netlist=args.netlist)
    spec = spec_from_args(args, base=engine.board.system_spec())
    replay = not args.no_replay
    record = create_run(spec, args.seed, engine, generations=args.generations, replay=replay,
                        out=args.out)
    console = terminal_console(stderr=args.json, soft_wrap=True)
    console.print(f"run directory: {record.dir}")
    # Ctrl-C or SIGTERM: the evolution stops at its next generation, or the replay at its
    # next state (the evolution's records are written before the replay starts); a second
    # one stops at once.
    with stop_requests() as stop:
        try:
            with EvolutionProgress(console, spec, engine, args.generations) as view:
                summary, _ = run_recorded(record, spec, args.seed, engine,
                                    generations=args.generations, replay=replay,
                                    on_generation=view.update, should_stop=stop.is_set)
        except KeyboardInterrupt:
            record.flush_log()                 # what the log has so far, at least
            raise
        except (BoardError, OSError) as exc:   # the board or its link failed
            record.flush_log()
            raise ValueError(_failed(exc, record)) from None
        stopped = stop.is_set()
    code = INTERRUPTED_EXIT if stopped else 0 if summary["readback_ok"] else 1
    if args.json:
        print(json.dumps(summary))
        return code
    if stopped:
        console.print(_stopped(summary, record))
        return code
    console.print(
        f"{'reached' if summary['success'] else 'did not reach'} {summary['target_ms']:,} ms: "
        f"best {summary['best_fitness_ms']:,} ms after {summary['generations']:,} generations, "
        f"{summary['wall_s']:.1f} s ({summary['cycles']:,} board clocks, "
        f"{summary.get('board_seconds', 0):.1f} s at 25 MHz"
        + (f"; the simulated board's serial line runs at {engine.board.divisor} clocks a bit, "
           f"a real board's at 25, so its clocks are not quite a real board's"
           if args.sim else "")
        + "); read-back "
        f"{'matches' if summary['readback_ok'] else 'DIFFERS FROM'} the model"
        + ("; the replay matches the model" if summary.get("replay_ok") else "")
        + f"\nrecords: {record.dir}/")
    return code


def _failed(exc, record):
    """The message of a board run that failed: what went wrong, and what was kept."""
    try:
        replay = record.summary().get("replay")
    except (OSError, ValueError):
        replay = None
    if replay == "failed":
        return (f"the replay failed: {exc}\nthe evolution had ended: its log, read-back "
                f"chromosome (best.chrom) and summary are in {record.dir}/ (the summary "
                f"says replay: failed)")
    return f"{exc} (the records so far are in {record.dir}/)"


def _stopped(summary, record):
    """What a stopped board run kept."""
    if summary.get("replay") == "stopped":
        what = (f"stopped during the replay; the evolution had ended (best "
                f"{summary['best_fitness_ms']:,} ms after {summary['generations']:,} "
                f"generations, read-back {'matches' if summary['readback_ok'] else 'DIFFERS'})")
    else:
        what = (f"stopped at generation {summary['generations']:,} (best "
                f"{summary['best_fitness_ms']:,} ms)")
    return (f"{what}: {LOG}, best.chrom and summary.json written to {record.dir}/; a board "
            f"run cannot be resumed (the hardware cannot load a GA state): the same --seed "
            f"repeats it")
