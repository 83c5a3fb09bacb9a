"""`evohw vfpga`: virtual-FPGA chromosome files: inspect them (LE table, equivalent lookup
table), export one as standalone Verilog proven equivalent, analyse its single faults, and the
fault-tolerance and size study."""

import json
from pathlib import Path

import numpy as np

from evohw.host.commands.options import MAX_SEED, add_json, add_run_dir, positive, seed
from evohw.host.engines.run_options import RUN_OPTIONS
from evohw.params.systems import SYSTEMS
from evohw.params.vfpga import ARCHITECTURES
from evohw.sim.vfpga.analysis import describe, format_table
from evohw.sim.vfpga.codec import random_chromosome, read_chromosome, write_chromosome
from evohw.sim.vfpga.fast import equivalent_table
from evohw.sim.vfpga.faults import FAULT_CLASSES, parse_classes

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
    p.add_argument("--seed", type=seed, default=0, help=f"random seed, 0..{MAX_SEED} "
                                                         f"(default: 0)")

    p = sub.add_parser("export", help="the evolved circuit as a standalone Verilog module "
                                      "(Yosys-optimised, gate netlist, sizes), proven equal to "
                                      "the generic vFPGA")
    p.add_argument("file", type=Path, metavar="CHROM", help="chromosome file")
    p.add_argument("-o", "--output", type=Path, required=True, metavar="FILE",
                   help="the Verilog module to write")
    p.add_argument("--name", help="module name (default: the output file's stem)")
    p.add_argument("--gates", type=Path, metavar="FILE",
                   help="gate netlist to write (default: <output stem>_gates.v)")
    p.add_argument("--report", type=Path, metavar="FILE",
                   help="JSON report to write (default: <output stem>.json)")
    p.add_argument("--no-prove", action="store_true",
                   help="skip the equivalence proofs (Yosys SAT)")
    p.add_argument("--no-ecp5", action="store_true",
                   help="skip the ECP5 LUT4 count (synth_ecp5)")
    add_json(p, "the report")

    p = sub.add_parser("faults", help="the fitness left by every single fault (stuck-at LE "
                                      "outputs, configuration bit flips): JSON and plot")
    p.add_argument("file", type=Path, metavar="CHROM", help="chromosome file")
    p.add_argument("--system", choices=tuple(SYSTEMS),
                   help="system whose beam evaluates the controller (default: ch9 for the "
                        "reducing layer, fixed-ch9 for the fixed layer)")
    p.add_argument("--classes", default="all", type=parse_classes,
                   help=f"fault classes, comma-separated, of {', '.join(FAULT_CLASSES)} "
                        f"(default: all)")
    add_run_dir(p, "the chromosome file's directory",
                "directory for <stem>.faults.json and <stem>.faults.png")
    p.add_argument("--no-plot", action="store_true", help="write the JSON only")
    add_json(p, "the summary")

    p = sub.add_parser("study", help="fault tolerance (fixed vs reducing, evolved with and "
                                     "without faults) and size of evolved controllers, with "
                                     "statistics over seeds")
    p.add_argument("--runs", type=positive, default=10,
                   help="successful controllers per variant (default: 10)")
    p.add_argument("--seed-base", type=int, default=1, help="first seed (default: 1)")
    p.add_argument("--max-seeds", type=positive,
                   help="seeds tried per variant at most (default: 3 x runs)")
    RUN_OPTIONS["generations"].add_to(p, help="a run that has not reached 300 s after G "
                                         "generations is skipped", default=2_000_000)
    RUN_OPTIONS["jobs"].add_to(p, help="evolutions in parallel (processes)", default=1)
    p.add_argument("--faults-per-evaluation", type=positive, default=1, metavar="K",
                   help="random single faults per evaluation of the +faults variants (the "
                        "score is the smallest of the fault-free and the K faulty fitnesses; "
                        "default: 1)")
    p.add_argument("--no-sizes", action="store_true",
                   help="skip the Verilog export and sizes (no Yosys needed)")
    add_run_dir(p, "runs/vfpga-study-<time>", "study directory")
    add_json(p, "the summary")


def run(args):
    if args.action == "random":
        arch = ARCHITECTURES[args.arch]
        bits = random_chromosome(arch, np.random.default_rng(args.seed))
        path = write_chromosome(args.output, arch, bits,
                                comments=[f"uniformly random, seed {args.seed}"])
        print(f"wrote {path} ({arch.name}, {arch.length} bits)")
        return 0
    if args.action == "export":
        return _export(args)
    if args.action == "faults":
        return _faults(args)
    if args.action == "study":
        return _study(args)
    arch, bits = read_chromosome(args.file)
    if args.action == "show":
        print(describe(arch, bits))
    elif args.json:
        print(json.dumps(equivalent_table(arch, bits).tolist()))
    else:
        print(format_table(equivalent_table(arch, bits)))
    return 0


def _export(args):
    # The toolchain glue imports Amaranth and Yosys wrappers: loaded only for this action.
    from evohw.host.artefacts.export import export_chromosome
    report = export_chromosome(args.file, args.output, name=args.name, gates=args.gates,
                               prove=not args.no_prove, ecp5=not args.no_ecp5,
                               report=args.report)
    if args.json:
        print(json.dumps(report))
        return 0
    generic = report["generic_ecp5"]
    print(f"wrote {report['verilog']} (module {report['name']}: {report['rtl_cell_count']} "
          f"Yosys cells) and {report['gates']} ({report['gate_count']} gates)")
    if "ecp5_LUT4" in report:
        print(f"ECP5: {report['ecp5_LUT4']} LUT4, {report['ecp5_cell_count']} cells "
              f"(generic {report['arch']}-layer vFPGA: {generic['LUT4']:,} LUT4, "
              f"{generic['cells']:,} cells)")
    for proof in report["proofs"]:
        print(f"proven: {proof['what']} ({proof['file']}, {proof['seconds']:.1f} s)")
    print(f"report: {report['report']}")
    return 0


def _faults(args):
    # matplotlib and the beam kernels load only for this action.
    from evohw.host.artefacts.faults import fault_analysis
    report, paths = fault_analysis(args.file, system=args.system, classes=args.classes,
                                   out_dir=args.out, plot=not args.no_plot)
    summary = report.summary()
    if args.json:
        print(json.dumps(dict(baseline_ms=report.baseline, target_ms=report.target,
                              seconds=round(report.seconds, 3), summary=summary,
                              **{k: str(v) for k, v in paths.items()})))
        return 0
    print(f"{args.file}: {report.arch.name} layer, fault-free {report.baseline:,} ms; "
          f"{len(report.faults)} single faults, {report.runs} distinct faulty tables run "
          f"({report.seconds:.2f} s)")
    print(f"{'class':<8}{'faults':>8}{'keep 300 s':>12}{'unchanged':>11}"
          f"{'retained q1 / median / q3':>28}{'mean':>7}")
    for kind, s in summary.items():
        print(f"{kind:<8}{s['faults']:>8}{s['keep_target']:>12.3f}{s['table_unchanged']:>11.3f}"
              f"{s['retained_q1']:>12.3f} /{s['retained_median']:>6.3f} /{s['retained_q3']:>6.3f}"
              f"{s['retained_mean']:>7.3f}")
    print("wrote " + ", ".join(str(p) for p in paths.values()))
    return 0


def _study(args):
    # The study evolves, exports and plots: its libraries load only for this action.
    from evohw.host.lab.studies.robustness import run_study
    out, summary = run_study(args.out, runs=args.runs, seed_base=args.seed_base,
                             max_seeds=args.max_seeds, max_generations=args.generations,
                             jobs=args.jobs, sizes=not args.no_sizes,
                             faults_per_evaluation=args.faults_per_evaluation)
    if args.json:
        print(json.dumps({k: v for k, v in summary.items() if k != "variants"}))
    else:
        print((out / "summary.md").read_text())
        print(f"records and plots: {out}/")
    return 0
