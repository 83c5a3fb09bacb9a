"""`evohw vfpga`: inspect virtual-FPGA chromosome files (LE table, equivalent lookup table)."""

import json
from pathlib import Path

import numpy as np

from params.vfpga import ARCHITECTURES
from sim.vfpga.analysis import describe, format_table
from sim.vfpga.codec import random_chromosome, read_chromosome, write_chromosome
from sim.vfpga.fast import equivalent_table

__all__ = ["add_arguments", "run"]


def add_arguments(parser):
    sub = parser.add_subparsers(dest="action", metavar="ACTION", required=True)
    p = sub.add_parser("show", help="print the LE table, active cone marked with *")
    p.add_argument("file", type=Path, metavar="FILE", help="chromosome file")
    p = sub.add_parser("table", help="print the 19 x 10 x 3 equivalent lookup table")
    p.add_argument("file", type=Path, metavar="FILE", help="chromosome file")
    p.add_argument("--json", action="store_true",
                   help="print the table as nested JSON lists [ball][beam][speed]")
    p = sub.add_parser("random", help="write a uniformly random chromosome file")
    p.add_argument("arch", choices=sorted(ARCHITECTURES), help="architecture")
    p.add_argument("-o", "--output", type=Path, required=True, metavar="FILE",
                   help="chromosome file to write")
    p.add_argument("--seed", type=int, default=0, help="random seed (default: 0)")


def run(args):
    if args.action == "random":
        arch = ARCHITECTURES[args.arch]
        bits = random_chromosome(arch, np.random.default_rng(args.seed))
        path = write_chromosome(args.output, arch, bits,
                                comments=[f"uniformly random, seed {args.seed}"])
        print(f"wrote {path} ({arch.name}, {arch.length} bits)")
        return 0
    arch, bits = read_chromosome(args.file)
    if args.action == "show":
        print(describe(arch, bits))
    elif args.json:
        print(json.dumps(equivalent_table(arch, bits).tolist()))
    else:
        print(format_table(equivalent_table(arch, bits)))
    return 0
