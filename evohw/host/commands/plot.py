"""`evohw plot`: redraw a run directory's plots from its records, or export its log as CSV."""

import sys
from pathlib import Path

import numpy as np

from evohw.host.engines.recorded_run import plot_run
from evohw.host.records.record import RunRecord, check_export_target

__all__ = ["add_arguments", "run"]


def add_arguments(parser):
    parser.add_argument("run_dir", type=Path, metavar="RUN_DIR",
                        help="a run directory of evohw evolve or evohw board")
    parser.add_argument("--csv", type=Path, metavar="FILE",
                        help="also write the per-generation log as CSV to FILE ('-': standard "
                             "output)")


def run(args):
    check_export_target(args.run_dir, args.csv, "--csv")       # before anything is redrawn
    record = RunRecord.open(args.run_dir)
    if "spec" not in record.config["config"]:
        raise ValueError(f"{args.run_dir}: a {record.config['kind']!r} run directory; evohw plot "
                         f"redraws the runs of evohw evolve and evohw board")
    written = plot_run(record)
    if args.csv is not None:
        write_csv(record, args.csv)
        if str(args.csv) != "-":
            written.append(args.csv)
    if str(args.csv) != "-":
        print("written: " + ", ".join(str(p) for p in written))
    return 0


def write_csv(record, out):
    """The log's columns as CSV (a header row, one row per generation; an empty rate is
    generation 0's, which has none)."""
    columns = record.read_log_columns()
    names = [n for n in columns if columns[n].ndim == 1]
    names += [f"{n}_{k}" for n in columns if columns[n].ndim == 2
              for k in range(columns[n].shape[1])]
    flat = [columns[n] for n in columns if columns[n].ndim == 1]
    flat += [columns[n][:, k] for n in columns if columns[n].ndim == 2
             for k in range(columns[n].shape[1])]
    table = np.column_stack(flat) if flat else np.zeros((0, 0))
    kinds = ["%.6g" if c.dtype.kind == "f" else "%d" for c in flat]
    target = None if str(out) == "-" else open(out, "w")
    try:
        np.savetxt(target or sys.stdout, table, fmt=kinds, delimiter=",",
                   header=",".join(names), comments="")
    finally:
        if target is not None:
            target.close()
