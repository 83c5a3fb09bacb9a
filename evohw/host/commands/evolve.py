"""`evohw evolve`: one evolution of a thesis system on a chosen engine, recorded in a run dir."""

import argparse
import json
from pathlib import Path

from evohw.host.commands.options import (
    MAX_SEED,
    add_json,
    add_run_dir,
    add_system_options,
    flag,
    positive,
    spec_from_args,
)
from evohw.host.engines.program_run import WavesWindow
from evohw.host.engines.recorded_run import create_run, finished_summary, open_run, run_recorded
from evohw.host.engines.registry import (
    ENGINES,
    OptionNotTaken,
    check_engine_options,
    make_engine,
)
from evohw.host.engines.run_options import RUN_OPTIONS
from evohw.host.records.interrupts import INTERRUPTED_EXIT, stop_requests
from evohw.host.records.progress import EvolutionProgress
from evohw.host.records.record import LOG, REPLAY, WAVES
from evohw.host.records.terminal import console as terminal_console
from evohw.params.systems import EVALUATIONS, SpecOptionError, evaluation_for
from evohw.sim.toolchain.simulators import SIMULATORS

__all__ = ["add_arguments", "run"]


def add_arguments(parser):
    add_system_options(parser)
    parser.add_argument("--engine", choices=tuple(ENGINES),
                        help="; ".join(f"{k}: {v.description}" for k, v in ENGINES.items())
                             + " (default: fast)")
    RUN_OPTIONS["seed"].add_to(parser, help=f"seed of the GA's LFSR, 0..{MAX_SEED}",
                               required=True)
    RUN_OPTIONS["generations"].add_to(parser)
    parser.add_argument("--simulator", choices=SIMULATORS,
                        help="simulator of --engine rtl (default: verilator)")
    parser.add_argument("--evaluation", choices=EVALUATIONS,
                        help="model, rtl, verilator: how the system evaluates an offspring: "
                             "incremental (the incremental evaluation unit resumes it from "
                             "its parent's run; docs/incremental.md) or plain (from reset, as "
                             "in the thesis); the same log either way (default: incremental "
                             "where the controller answers within a step, plain with the "
                             "pipelined vFPGA and on ch8)")
    add_run_dir(parser, "runs/evolve-<time>-s<seed>")
    parser.add_argument("--no-replay", action="store_true",
                        help="skip the single-step replay of the final controller")
    add_json(parser, "the summary")
    RUN_OPTIONS["checkpoint_every"].add_to(parser)
    parser.add_argument("--resume", type=Path, metavar="DIR",
                        help="fast engine: continue the interrupted run in DIR from its "
                             "checkpoint (its own options are used)")
    parser.add_argument("--view", action="store_true",
                        help="serve a live page of the run on 127.0.0.1 (its URL is printed; "
                             "docs/viewer.md); it stays up after the run until Ctrl-C")
    parser.add_argument("--view-port", type=int, default=0, metavar="PORT",
                        help="port of --view (default: a free one)")
    parser.add_argument("--waves", action="store_true",
                        help="rtl, verilator: write the signals of the --waves-window "
                             "generations to waves.vcd in the run directory (verilator: every "
                             "signal of the design; rtl: the system's ports)")
    parser.add_argument("--waves-window", type=_window, metavar="FIRST:LAST",
                        help="generations to dump with --waves (default 0:0, generation 0)")
    parser.add_argument("--waves-max-clocks", type=positive, metavar="N",
                        help="stop the dump after N clocks in all (default 200,000)")


def _window(text):
    """``FIRST:LAST`` (or one generation ``G``) as a pair of generations."""
    try:
        first, _, last = text.partition(":")
        first, last = int(first), int(last or first)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected FIRST:LAST generations, got {text!r}") \
            from None
    if not 0 <= first <= last:
        raise argparse.ArgumentTypeError(f"needs 0 <= FIRST <= LAST, got {text!r}")
    return first, last


#: Options that describe a new run: with --resume the run's own are used, so none may be given.
_NEW_RUN_OPTIONS = ("system", "controller", "vfpga", "pulse_ms", "step", "target_ms",
                    "calibration", "engine", "evaluation",
                    "seed", "generations", "simulator", "out", "no_replay", "checkpoint_every",
                    "waves", "waves_window", "waves_max_clocks")


def _and(names):
    return " and ".join(names) if len(names) < 3 else f"{', '.join(names[:-1])} and {names[-1]}"


def check_options(args):
    """Refuse options that do not apply to the chosen system, engine or mode (naming them), and
    fill in the defaults of those that do."""
    given = [k for k in _NEW_RUN_OPTIONS if getattr(args, k) not in (None, False)]
    if args.resume is not None:
        if given:
            raise ValueError(f"{', '.join(map(flag, given))}: not with --resume (a resumed run "
                             f"keeps the options it was started with)")
        return
    args.system = args.system or "ch9"
    args.engine = args.engine or "fast"
    args.spec = spec_from_args(args)
    if args.system == "ch9":
        args.controller = args.spec.controller
    if args.engine == "board" and args.spec.controller != "reducing":
        raise ValueError(f"--controller {args.controller}: the board's gateware holds the "
                         f"reducing-layer vFPGA only (--engine model, fast, verilator or "
                         f"rtl run the {args.controller} controller)")
    if (args.waves_window is not None or args.waves_max_clocks is not None) and not args.waves:
        raise ValueError("--waves-window and --waves-max-clocks shape --waves; give --waves too")
    try:                                 # the engines' own rule: which engine takes which option
        check_engine_options(args.engine, simulator=args.simulator, waves=args.waves or None,
                             checkpoint_every=args.checkpoint_every, evaluation=args.evaluation)
    except OptionNotTaken as exc:
        raise ValueError(f"{flag(exc.option)}: applies to --engine {_and(exc.takers)}, not to "
                         f"--engine {exc.engine}") from None
    if args.evaluation is not None:
        try:                             # what the system allows (incremental needs the unit)
            evaluation_for(args.spec, args.evaluation)
        except SpecOptionError as exc:
            raise ValueError(exc.worded("--evaluation")) from None
    if args.seed is None:
        raise ValueError("--seed is required (the seed of the GA's LFSR)")


def run(args):
    check_options(args)
    if args.resume is not None:
        finished = finished_summary(args.resume)
        if finished is not None:
            print(f"{args.resume}: this run is finished (best {finished['best_fitness_ms']:,} ms "
                  f"after {finished['generations']:,} generations); nothing to resume")
            return 0
        record, spec, seed, engine, generations, replay = open_run(args.resume)
    else:
        spec, seed = args.spec, args.seed
        engine = make_engine(args.engine, simulator=args.simulator,
                             checkpoint_every=args.checkpoint_every, evaluation=args.evaluation)
        generations, replay = args.generations, not args.no_replay
        record = create_run(spec, seed, engine, generations=generations, replay=replay,
                            out=args.out)
        if args.waves:
            first, last = args.waves_window or (0, 0)
            engine.waves = WavesWindow(record.path(WAVES), first, last,
                                       args.waves_max_clocks or 200_000)
    console = terminal_console(stderr=args.json, soft_wrap=True)
    console.print(f"run directory: {record.dir}")
    engine.on_note = console.print
    stop_view = None
    with stop_requests() as stop:
        if args.view:
            from evohw.host.view.live import start_live_server
            url, stop_view = start_live_server(record.dir, port=args.view_port)
            console.print(f"live view: {url}")
        try:
            code = _evolve(args, console, record, spec, seed, engine, generations, replay,
                           stop.is_set)
            if stop_view is not None and code == 0:
                console.print(f"the page stays up at {url} - Ctrl-C to stop")
                _wait_for_interrupt(stop)
            return code
        finally:
            if stop_view is not None:
                stop_view()


def _wait_for_interrupt(flag):
    """Until Ctrl-C (or SIGTERM) sets ``flag``."""
    try:
        while not flag.wait(0.5):
            pass
    except KeyboardInterrupt:
        pass


def _evolve(args, console, record, spec, seed, engine, generations, replay, should_stop):
    """Run the evolution with a progress bar and report it; the command's exit code."""
    with EvolutionProgress(console, spec, engine, generations) as view:
        summary, rows = run_recorded(record, spec, seed, engine, generations=generations,
                               replay=replay, on_generation=view.update,
                               should_stop=should_stop, resume=args.resume is not None)
        view.update(record.last_log_entry(), force=True)
    if summary.get("interrupted"):
        console.print(
            f"interrupted at generation {summary['generations']:,} (best "
            f"{summary['best_fitness_ms']:,} ms): best.chrom, summary.json and evolution.png "
            f"written to {record.dir}/\n"
            + (f"continue with\n  evohw evolve --resume {record.dir}" if summary.get("resumable")
               else f"the {engine.name} engine cannot load a GA state into the hardware, so "
                    f"this run cannot be resumed; the same --seed repeats it"))
        if args.json:
            print(json.dumps(summary))
        return INTERRUPTED_EXIT
    # A stop asked for after the last safe point: the run is complete, and the exit code says
    # that it was asked to stop all the same (as any program stopped by Ctrl-C does). With
    # --view, Ctrl-C after the run is how the page is closed: not an interruption.
    code = INTERRUPTED_EXIT if should_stop() and not args.view else 0
    if args.json:
        print(json.dumps(summary))
        return code
    cycles = summary.get("cycles")
    readback = summary.get("readback_ok")
    console.print(
        f"{'reached' if summary['success'] else 'did not reach'} {spec.target_ms:,} ms: "
        f"best {summary['best_fitness_ms']:,} ms after {summary['generations']:,} "
        f"generations, {summary['wall_s']:.1f} s"
        + (f" (+ {summary['compile_s']:.1f} s compiling)" if summary.get("compile_s", 0) >= 1
           else "")
        + (f", {cycles:,} clocks ({cycles / max(summary['wall_s'], 1e-9) / 1e6:.2f} M/s)"
           if cycles else "")
        + ("" if readback is None else
           f"; read-back {'matches' if readback else 'FAILED'} the model")
        + f"\nrecords: {record.dir}/ ({LOG}, best.chrom, summary.json, evolution.png"
        + (f", {REPLAY}, replay.png)" if rows else ")"))
    if code:
        console.print("stopped when the run had already finished: its records are complete")
    return code
