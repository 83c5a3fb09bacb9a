"""`evohw sweep`: a grid of variants x seeds, one recorded run each, resumable, on local processes
or a dask cluster (docs/sweeps.md)."""

import json
import time
from pathlib import Path

from evohw.host.engines.run_options import RUN_OPTIONS
from evohw.host.lab.sweeps.runners import EVOLVE_OPTIONS, RUNNERS
from evohw.host.lab.sweeps.sweep import (
    BACKENDS,
    MANIFEST,
    SweepError,
    SweepInterrupted,
    load_sweep_file,
    make_sweep,
    parse_options,
    parse_variant,
    run_sweep,
    sweep_from_manifest,
    write_summary,
)
from evohw.host.records.interrupts import INTERRUPTED_EXIT
from evohw.host.records.terminal import console as terminal_console

__all__ = ["add_arguments", "run"]


def add_arguments(parser):
    parser.add_argument("config", nargs="?", type=Path, metavar="CONFIG",
                        help="the sweep as a TOML or JSON file (seeds, defaults, variants, out; "
                             "docs/sweeps.md)")
    parser.add_argument("--variant", action="append", metavar="NAME:KEY=VALUE,...",
                        help="a variant and its run options, e.g. step2500:step=2500 "
                             f"(repeat it; keys: runner ({', '.join(RUNNERS)}; default "
                             f"evolve), and the evolve runner's {', '.join(EVOLVE_OPTIONS)})")
    parser.add_argument("--set", action="append", metavar="KEY=VALUE,...",
                        help="options of every variant (a variant's own win)")
    parser.add_argument("--seeds", metavar="SEEDS",
                        help="seeds of every variant: 1..100, 1,2,5 or a mix")
    parser.add_argument("--out", type=Path, metavar="DIR",
                        help="sweep directory (default: the file's out, else "
                             "runs/sweep-<time>); one that holds this sweep keeps its finished "
                             "runs and resumes the others; with no CONFIG or --variant, the "
                             "sweep recorded there goes on (--seeds: with those seeds)")
    parser.add_argument("--backend", choices=BACKENDS, default="local",
                        help="local: worker processes here; dask: a dask.distributed cluster "
                             "(a LocalCluster, or --address)")
    RUN_OPTIONS["jobs"].add_to(parser, help="worker processes", default=1)
    parser.add_argument("--address", metavar="URL",
                        help="--backend dask: join the scheduler at URL (tcp://host:8786) "
                             "instead of starting a LocalCluster")
    parser.add_argument("--summary-only", nargs="?", const=True, default=None, metavar="DIR",
                        help="only redraw the summary and plots of the sweep in DIR (or --out) "
                             "from its result files")
    parser.add_argument("--json", action="store_true",
                        help="print the per-variant summary as one JSON object on the last line")


def _sweep(args):
    """The sweep the arguments describe, and its directory."""
    data = load_sweep_file(args.config) if args.config is not None else {}
    variants = {name: dict(options) for name, options in data.get("variants", {}).items()}
    for text in args.variant or ():
        name, options = parse_variant(text)
        if name in variants:
            raise ValueError(f"variant {name!r} is given twice")
        variants[name] = options
    defaults = dict(data.get("defaults", {}))
    for text in args.set or ():
        defaults.update(parse_options(text, "--set"))
    out = args.out or (Path(data["out"]) if "out" in data else None)
    if not variants:
        if out is not None and (out / MANIFEST).exists() and not defaults:
            return sweep_from_manifest(out, args.seeds), out
        raise ValueError("describe the sweep: a CONFIG file or --variant NAME:KEY=VALUE,... "
                         "(or --out DIR of a sweep to go on with, with no --set)")
    seeds = args.seeds if args.seeds is not None else data.get("seeds")
    if seeds is None:
        raise ValueError("give the seeds: --seeds 1..10 (or seeds in the CONFIG file)")
    out = out or Path("runs") / f"sweep-{time.strftime('%Y%m%dT%H%M%S')}"
    return make_sweep(variants, seeds, defaults), out


def _print_summary(console, out, summary, as_json):
    if as_json:
        print(json.dumps(dict(sweep=str(out), variants=summary["variants"])))
    else:
        console.print((out / "summary.md").read_text(), highlight=False)
        console.print(f"results and plots: {out}/")


def run(args):
    console = terminal_console(stderr=args.json, soft_wrap=True)
    if args.summary_only is not None:
        out = args.out if args.summary_only is True else Path(args.summary_only)
        if out is None:
            raise ValueError("--summary-only needs the sweep directory: --summary-only DIR")
        _print_summary(console, out, write_summary(out), args.json)
        return 0
    if args.address is not None and args.backend != "dask":
        raise ValueError("--address joins a dask scheduler: use it with --backend dask")
    sweep, out = _sweep(args)
    console.print(f"sweep directory: {out} ({len(sweep.variants)} variants x "
                  f"{len(sweep.seeds)} seeds, backend {args.backend})", highlight=False)
    try:
        summary = run_sweep(sweep, out, backend=args.backend, jobs=args.jobs,
                            address=args.address, console=console)
    except SweepInterrupted as exc:
        console.print(str(exc), highlight=False)
        return INTERRUPTED_EXIT
    except SweepError as exc:
        console.print(f"evohw sweep: {exc}", highlight=False)
        return 1
    _print_summary(console, out, summary, args.json)
    return 0
