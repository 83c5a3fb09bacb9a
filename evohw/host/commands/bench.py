"""`evohw bench` (`make bench`): measured speed figures of models, simulators and engines."""

from rich.console import Console

from evohw.host.lab.benchmarks.suite import BENCHMARKS, figure_table, run_benchmark

__all__ = ["add_arguments", "run"]


def add_arguments(parser):
    parser.add_argument("names", nargs="*", metavar="NAME",
                        help="benchmarks to run (default: all): "
                             + "; ".join(f"{k}: {v[1]}" for k, v in BENCHMARKS.items()))
    parser.add_argument("--quick", action="store_true", help="smaller workloads")


def run(args):
    unknown = [n for n in args.names if n not in BENCHMARKS]
    if unknown:
        raise ValueError(f"unknown benchmark(s): {', '.join(unknown)}; "
                         f"known: {', '.join(BENCHMARKS)}")
    console = Console(width=max(Console().width, 120))
    for name in args.names or list(BENCHMARKS):
        figures, seconds = run_benchmark(name, args.quick)
        console.print(figure_table(name, figures, seconds))
    return 0
