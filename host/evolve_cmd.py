"""`evohw evolve`: one evolution of a thesis system on a chosen engine, recorded in a run dir."""

import asyncio
import json
import threading
import time
from pathlib import Path

from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

from sim.systems import get_system

from .runs import RunFileError, RunRecord

__all__ = ["add_arguments", "run", "make_spec", "ENGINES"]

#: engine -> what it is
ENGINES = {
    "model": "bit-exact Python/numba models of every block",
    "rtl": "cocotb on the generated Verilog (Verilator, or --simulator icarus)",
    "verilator": "the generated Verilog, Verilated and clocked from C++ (fastest cycle-accurate)",
    "fast": "the compiled bit-exact engine (sim.engine): same log, thousands of times faster",
}


def add_arguments(parser):
    parser.add_argument("--system", choices=("ch9", "ch8"), default="ch9",
                        help="ch9: hardware simulation, reducing layer; ch8: software "
                             "simulation, fixed layer, four GA units")
    parser.add_argument("--engine", choices=tuple(ENGINES), default="model",
                        help="; ".join(f"{k}: {v}" for k, v in ENGINES.items()))
    parser.add_argument("--seed", type=int, help="seed of the GA's LFSR (required)")
    parser.add_argument("--generations", type=_positive, metavar="G",
                        help="stop after G generations even if the target is not reached")
    parser.add_argument("--target-ms", type=_positive, metavar="T",
                        help="fitness cap and target in ms (default: the system's, 300,000 "
                             "for ch9, 500,000 for ch8)")
    parser.add_argument("--vfpga", choices=("pipelined", "combinational"), default="pipelined",
                        help="ch9: the clocked vFPGA (a step every 10 clocks) or the "
                             "combinational one (a step every clock); same trajectories")
    parser.add_argument("--pulse-ms", type=int, choices=(1, 2), default=1,
                        help="ch8: motor pulse period (STEP 10,000 or 5,000 per ms)")
    parser.add_argument("--simulator", choices=("verilator", "icarus"), default="verilator",
                        help="simulator of --engine rtl")
    parser.add_argument("--out", type=Path, metavar="DIR",
                        help="run directory (default: runs/evolve-<time>-s<seed>)")
    parser.add_argument("--no-replay", action="store_true",
                        help="skip the single-step replay of the final controller")
    parser.add_argument("--json", action="store_true",
                        help="print the summary as one JSON object on the last line")
    parser.add_argument("--checkpoint-every", type=_positive, metavar="N", default=100_000,
                        help="fast engine: write checkpoint.json every N generations (and on "
                             "Ctrl-C)")
    parser.add_argument("--resume", type=Path, metavar="DIR",
                        help="fast engine: continue the interrupted run in DIR from its "
                             "checkpoint (its own options are used)")


def _positive(text):
    try:
        value = int(text)
    except ValueError:
        raise ValueError(f"expected a positive integer, got {text!r}") from None
    if value <= 0:
        raise ValueError(f"expected a positive integer, got {value}")
    return value


_positive.__name__ = "positive integer"        # argparse names the type in its error


def make_spec(system, *, vfpga="pipelined", pulse_ms=1, target_ms=None):
    """The SystemSpec the command-line options describe."""
    spec = get_system(system if system == "ch9" else f"ch8-{pulse_ms}ms")
    if spec.hardware_simulation:
        spec = spec.with_(pipelined=vfpga == "pipelined")
    if target_ms is not None:
        if target_ms > spec.beam.max_fitness:
            raise ValueError(f"--target-ms must be at most {spec.beam.max_fitness} for "
                             f"{spec.name}, got {target_ms}")
        spec = spec.with_(beam=spec.beam.with_(max_fitness=target_ms))
    return spec


class _ProgressView:
    """Generation, best fitness, cycles/s and an ETA from the progress of the best fitness."""

    def __init__(self, console, spec, engine, total_generations):
        self.spec = spec
        self.total = total_generations
        self.progress = Progress(
            TextColumn("[bold]{task.description}"), BarColumn(),
            TextColumn("gen {task.fields[gen]:>7}  best {task.fields[best]:>9} ms  "
                       "{task.fields[rate]}"),
            TimeElapsedColumn(), TextColumn("ETA {task.fields[eta]}"),
            console=console, transient=False)
        self.task = self.progress.add_task(f"{spec.name} on {engine}", total=spec.target_ms,
                                           gen=0, best=0, rate="", eta="?")
        self.t0 = time.perf_counter()
        self.last = 0.0
        self.cycles = None

    def update(self, entry, force=False):
        now = time.perf_counter()
        if not force and now - self.last < 0.2:
            return
        self.last = now
        elapsed = now - self.t0
        rate = f"{self.cycles() / elapsed / 1e6:.2f} M cycles/s" if self.cycles else ""
        if self.total:
            eta = elapsed * (self.total - entry["generation"]) / max(entry["generation"], 1)
            eta_text = f"{eta:.0f}s (generation limit)"
        else:
            # Fitness grows roughly exponentially in wall time; a linear guess on its log is
            # the honest best we can do.
            eta_text = "?"
            if 0 < entry["best"] < self.spec.target_ms and elapsed > 2:
                import math
                frac = math.log(entry["best"]) / math.log(self.spec.target_ms)
                eta_text = f"~{elapsed * (1 - frac) / max(frac, 1e-3):.0f}s"
            elif entry["best"] >= self.spec.target_ms:
                eta_text = "0s"
        self.progress.update(self.task, completed=entry["best"], gen=entry["generation"],
                             best=f"{entry['best']:,}", rate=rate, eta=eta_text)


def _tail_log(path, view, stop):
    """Follow a log.jsonl written by another process (the cocotb simulator) for the display."""
    position, last = 0, None
    while not stop.is_set():
        try:
            with open(path) as f:
                f.seek(position)
                for line in f:
                    if line.endswith("\n"):
                        last = json.loads(line)
                        position = f.tell()
        except (OSError, ValueError):
            pass
        if last is not None:
            view.update(last)
        stop.wait(0.3)


def _run_rtl(spec, args, record, view):
    from sim.runner import run_bench
    from .backend_verilator import system_component
    component, name = system_component(spec)
    stop = threading.Event()
    tail = threading.Thread(target=_tail_log, args=(record.path("log.jsonl"), view, stop),
                            daemon=True)
    tail.start()
    try:
        run_bench(component, name=name, design_key=spec.to_dict(),
                  bench_module="sim.benches.system_bench", simulator=args.simulator,
                  config=dict(spec=spec.to_dict(), seed=args.seed, run_dir=str(record.dir),
                              max_generations=args.generations, replay=not args.no_replay))
    finally:
        stop.set()
        tail.join()
    summary = record.summary()
    rows = None
    if record.path("replay.jsonl").exists():
        rows = [json.loads(line) for line in record.path("replay.jsonl").read_text().splitlines()]
    return summary, rows


def _backend(spec, engine):
    if engine == "model":
        from .backend_model import ModelSystem
        return ModelSystem(spec)
    if engine == "verilator":
        from .backend_verilator import VerilatedSystem
        return VerilatedSystem(spec)
    raise ValueError(f"unknown engine {engine!r}")


def _interrupts():
    """A flag set by Ctrl-C (SIGINT), so the engine can checkpoint and stop cleanly."""
    import signal
    flag = threading.Event()

    def handler(signum, frame):
        flag.set()

    try:
        signal.signal(signal.SIGINT, handler)
    except ValueError:                     # not the main thread (tests): no handler
        pass
    return flag


def _open_resume(args):
    record = RunRecord.open(args.resume)
    config = record.config["config"]
    if config.get("engine") != "fast":
        raise ValueError(f"{args.resume}: only fast-engine runs can be resumed "
                         f"(this one ran on {config.get('engine')!r})")
    from sim.systems import SystemSpec
    spec = SystemSpec.from_dict(config["spec"])
    args.engine, args.seed = "fast", record.config["seed"]
    args.generations, args.no_replay = config.get("generations"), not config.get("replay", True)
    args.checkpoint_every = config.get("checkpoint_every") or args.checkpoint_every
    return record, spec


def run(args):
    from .evolve import run_evolution, run_fast
    from .plots import plot_evolution, plot_replay
    if args.resume is not None:
        record, spec = _open_resume(args)
    else:
        if args.seed is None:
            raise ValueError("--seed is required (the seed of the GA's LFSR)")
        spec = make_spec(args.system, vfpga=args.vfpga, pulse_ms=args.pulse_ms,
                         target_ms=args.target_ms)
        config = dict(system=spec.name, engine=args.engine, simulator=args.simulator,
                      generations=args.generations, replay=not args.no_replay,
                      checkpoint_every=args.checkpoint_every, spec=spec.to_dict())
        record = RunRecord.create("evolve", config, seed=args.seed, out=args.out)
    console = Console(stderr=args.json)
    console.print(f"run directory: {record.dir}")
    view = _ProgressView(console, spec, args.engine, args.generations)
    with view.progress:
        if args.engine == "rtl":
            summary, rows = _run_rtl(spec, args, record, view)
        elif args.engine == "fast":
            stop = _interrupts()
            _, summary, rows = run_fast(
                spec, args.seed, record=record, max_generations=args.generations,
                replay=not args.no_replay, on_generation=view.update,
                checkpoint_every=args.checkpoint_every, should_stop=stop.is_set,
                resume=args.resume is not None)
            if summary is None:
                view.progress.stop()
                console.print(f"interrupted: checkpoint written; continue with\n"
                              f"  evohw evolve --resume {record.dir}")
                return 130
        else:
            hw = _backend(spec, args.engine)
            if hw.cycles is not None:
                view.cycles = lambda: hw.cycles
            _, summary, rows = asyncio.run(run_evolution(
                hw, spec, seed=args.seed, record=record, max_generations=args.generations,
                replay=not args.no_replay, on_generation=view.update))
        log = record.read_log()
        view.update(log[-1], force=True)
    summary["engine"] = args.engine
    plot_evolution(record.path("evolution.png"), [(f"seed {args.seed}", log)],
                   target_ms=spec.target_ms, title=f"{spec.name}: best fitness vs generation")
    if rows:
        plot_replay(record.path("replay.png"), rows,
                    title=f"{spec.name}, seed {args.seed}: replay of the final controller "
                          f"({summary['best_fitness_ms']:,} ms)",
                    stops=(spec.beam.stop_left, spec.beam.stop_right))
    record.finish(summary)
    if args.json:
        print(json.dumps(summary))
    else:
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
