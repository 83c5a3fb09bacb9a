"""`evohw evolve`: one evolution of a thesis system on a chosen engine, recorded in a run dir."""

import json
import signal
import threading
from pathlib import Path

from rich.console import Console

from host.commands.options import add_json, add_run_dir, positive
from host.engines import ENGINES, make_engine
from host.evolve import create_run, evolve, open_run
from host.progress import EvolutionProgress
from params.systems import CH8_PULSE_MS, system_spec
from sim.toolchain.simulators import SIMULATORS

__all__ = ["add_arguments", "run"]


def add_arguments(parser):
    parser.add_argument("--system", choices=("ch9", "ch8"), default="ch9",
                        help="ch9: hardware simulation, reducing layer; ch8: software "
                             "simulation, fixed layer, four GA units")
    parser.add_argument("--engine", choices=tuple(ENGINES), default="model",
                        help="; ".join(f"{k}: {v.description}" for k, v in ENGINES.items()))
    parser.add_argument("--seed", type=int, help="seed of the GA's LFSR (required)")
    parser.add_argument("--generations", type=positive, metavar="G",
                        help="stop after G mutate-and-evaluate generations after generation 0 "
                             "(G + 1 evaluations) even if the target is not reached")
    parser.add_argument("--target-ms", type=positive, metavar="T",
                        help="fitness cap and target in ms (default: the system's, 300,000 "
                             "for ch9, 500,000 for ch8)")
    parser.add_argument("--vfpga", choices=("pipelined", "combinational"), default="pipelined",
                        help="ch9: the clocked vFPGA (a step every 10 clocks) or the "
                             "combinational one (a step every clock); same trajectories")
    parser.add_argument("--pulse-ms", type=int, choices=CH8_PULSE_MS, default=1,
                        help="ch8: motor pulse period (STEP 10,000 or 5,000 per ms)")
    parser.add_argument("--simulator", choices=SIMULATORS, default="verilator",
                        help="simulator of --engine rtl")
    add_run_dir(parser, "runs/evolve-<time>-s<seed>")
    parser.add_argument("--no-replay", action="store_true",
                        help="skip the single-step replay of the final controller")
    add_json(parser, "the summary")
    parser.add_argument("--checkpoint-every", type=positive, metavar="N", default=100_000,
                        help="fast engine: write checkpoint.json every N generations (and on "
                             "Ctrl-C)")
    parser.add_argument("--resume", type=Path, metavar="DIR",
                        help="fast engine: continue the interrupted run in DIR from its "
                             "checkpoint (its own options are used)")
    parser.add_argument("--view", action="store_true",
                        help="serve a live page of the run on 127.0.0.1 (its URL is printed; "
                             "docs/viewer.md); it stays up after the run until Ctrl-C")
    parser.add_argument("--view-port", type=int, default=0, metavar="PORT",
                        help="port of --view (default: a free one)")


def _spec(args):
    """The spec the options describe, the target checked against the system's cap."""
    spec = system_spec(args.system, pipelined=args.vfpga == "pipelined", pulse_ms=args.pulse_ms)
    if args.target_ms is not None:
        if args.target_ms > spec.target_ms:
            raise ValueError(f"--target-ms must be at most {spec.target_ms} for {spec.name}, "
                             f"got {args.target_ms}")
        spec = spec.with_(beam=spec.beam.with_(max_fitness=args.target_ms))
    return spec


def _interrupts():
    """A flag set by Ctrl-C (SIGINT), so an engine that can stop early stops cleanly."""
    flag = threading.Event()
    try:
        signal.signal(signal.SIGINT, lambda signum, frame: flag.set())
    except ValueError:                     # not the main thread (tests): no handler
        pass
    return flag


def run(args):
    if args.resume is not None:
        record, spec, seed, engine, generations, replay = open_run(args.resume)
    else:
        if args.seed is None:
            raise ValueError("--seed is required (the seed of the GA's LFSR)")
        spec, seed = _spec(args), args.seed
        engine = make_engine(args.engine, simulator=args.simulator,
                             checkpoint_every=args.checkpoint_every)
        generations, replay = args.generations, not args.no_replay
        record = create_run(spec, seed, engine, generations=generations, replay=replay,
                            out=args.out)
    console = Console(stderr=args.json)
    console.print(f"run directory: {record.dir}")
    # Engines that checkpoint stop cleanly at Ctrl-C; the others stop as Python does.
    interrupted = _interrupts() if engine.resumable else None
    should_stop = interrupted.is_set if interrupted else None
    stop_view = None
    if args.view:
        from host.view.live import start_live_server
        url, stop_view = start_live_server(record.dir, port=args.view_port)
        console.print(f"live view: {url}")
    try:
        code = _evolve(args, console, record, spec, seed, engine, generations, replay,
                       should_stop)
        if stop_view is not None and code == 0:
            console.print(f"the page stays up at {url} - Ctrl-C to stop")
            _wait_for_interrupt(interrupted)
        return code
    finally:
        if stop_view is not None:
            stop_view()


def _wait_for_interrupt(flag):
    """Until Ctrl-C (or SIGTERM). ``flag`` is the event the run's SIGINT handler sets, if any;
    the handlers are (re)installed here so that a process started with SIGINT ignored (as a
    shell's background job) still stops."""
    flag = flag if flag is not None else threading.Event()
    for signum in (signal.SIGINT, signal.SIGTERM):
        try:
            signal.signal(signum, lambda signum, frame: flag.set())
        except ValueError:                 # not the main thread (tests): no handler
            pass
    try:
        while not flag.wait(0.5):
            pass
    except KeyboardInterrupt:
        pass


def _evolve(args, console, record, spec, seed, engine, generations, replay, should_stop):
    """Run the evolution with a progress bar and report it; the command's exit code."""
    with EvolutionProgress(console, spec, engine, generations) as view:
        summary, rows = evolve(record, spec, seed, engine, generations=generations,
                               replay=replay, on_generation=view.update,
                               should_stop=should_stop, resume=args.resume is not None)
        if summary is None:
            view.stop()
            console.print(f"interrupted: checkpoint written; continue with\n"
                          f"  evohw evolve --resume {record.dir}")
            return 130
        view.update(record.last_log_entry(), force=True)
    if args.json:
        print(json.dumps(summary))
        return 0
    cycles = summary.get("cycles")
    readback = summary.get("readback_ok")
    console.print(
        f"{'reached' if summary['success'] else 'did not reach'} {spec.target_ms:,} ms: "
        f"best {summary['best_fitness_ms']:,} ms after {summary['generations']:,} "
        f"generations, {summary['wall_s']:.1f} s"
        + (f", {cycles:,} clocks ({cycles / max(summary['wall_s'], 1e-9) / 1e6:.2f} M/s)"
           if cycles else "")
        + ("" if readback is None else
           f"; read-back {'matches' if readback else 'FAILED'} the model")
        + f"\nrecords: {record.dir}/ (log.jsonl, best.chrom, summary.json, evolution.png"
        + (", replay.jsonl, replay.png)" if rows else ")"))
    return 0
