"""`evohw bench` (`make bench`): measured figures, printed. Speed targets live here, not in
timed tests."""

import time

from rich.console import Console
from rich.table import Table

__all__ = ["Figure", "register", "add_arguments", "run"]

_BENCHMARKS = {}


class Figure:
    """One measured figure: what, how much, in which unit, and how it was measured."""

    def __init__(self, name, value, unit, note=""):
        self.name, self.value, self.unit, self.note = name, value, unit, note


def register(name):
    """Decorator: a benchmark is a function ``(quick: bool) -> list[Figure]``."""
    def wrap(fn):
        _BENCHMARKS[name] = fn
        return fn
    return wrap


def _load():
    # Each benchmark module registers itself on import.
    from . import bench_beam  # noqa: F401
    from . import bench_systems  # noqa: F401
    from . import bench_engine  # noqa: F401
    from . import bench_lut  # noqa: F401
    from . import bench_vfpga  # noqa: F401


def add_arguments(parser):
    parser.add_argument("names", nargs="*", metavar="NAME",
                        help="benchmarks to run (default: all)")
    parser.add_argument("--quick", action="store_true", help="smaller workloads")


def run(args):
    _load()
    unknown = [n for n in args.names if n not in _BENCHMARKS]
    if unknown:
        raise ValueError(f"unknown benchmark(s): {', '.join(unknown)}; "
                         f"known: {', '.join(_BENCHMARKS)}")
    console = Console(width=max(Console().width, 120))
    for name in args.names or list(_BENCHMARKS):
        t0 = time.perf_counter()
        figures = _BENCHMARKS[name](args.quick)
        table = Table(title=f"{name} ({time.perf_counter() - t0:.1f} s)", title_justify="left")
        for col in ("figure", "value", "unit", "how"):
            table.add_column(col, justify="right" if col == "value" else "left")
        for f in figures:
            value = f"{f.value:,.0f}" if abs(f.value) >= 100 else f"{f.value:.3g}"
            table.add_row(f.name, value, f.unit, f.note)
        console.print(table)
    return 0
