"""`evohw vfpga study`: how robust are evolved controllers, fixed vs reducing layer, and does
evolving under faults make them more robust; and how big is an evolved controller as a circuit.

Four variants evolve on the fast engine on the ch.9 task: the reducing layer (``ch9``) and the
fixed layer (``fixed-ch9``), each without and with random faults during evaluation
(:class:`evohw.sim.engine.compiled.FaultInjection`). Seeds are tried in order from ``seed_base``; a
run that has not reached the target within ``max_generations`` is recorded and skipped, until
``runs`` controllers per variant have succeeded. For each controller:

* its fault tolerance: the fitness left by every single fault
  (:func:`evohw.sim.vfpga.faults.analyse_faults`): the share of faults that keep the target (300 s)
  and the mean and median fitness retained, overall and per fault class;
* with ``sizes``: its standalone module (:func:`evohw.sim.toolchain.formal.export_controller`; Yosys
  cells, gates, ECP5 LUT4), proven equal to the generic vFPGA, beside the generic vFPGA's own
  size measured by the same tools.

The study directory gets ``summary.json`` (everything, every controller), ``summary.md`` (the
tables), ``robustness.png`` and per controller its chromosome, fault report and Verilog. Groups
are compared with the Mann-Whitney U test (:func:`evohw.host.lab.stats.mann_whitney`).
"""

import json
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
from rich.console import Console

from evohw.host.lab.stats import mann_whitney, quartiles
from evohw.host.plots.figures import plt, save
from evohw.params.systems import get_system
from evohw.sim.engine.compiled import CompiledEvolution, FaultInjection
from evohw.sim.toolchain.formal import export_controller, generic_sizes, prove_equivalent
from evohw.sim.toolchain.synth import synthesize
from evohw.sim.vfpga.analysis import active_cone
from evohw.sim.vfpga.codec import as_chromosome, write_chromosome
from evohw.sim.vfpga.faults import FAULT_CLASSES, analyse_faults

__all__ = ["VARIANTS", "run_study", "evolve_one"]

#: variant -> (system, evolve under faults)
VARIANTS = {
    "reducing": ("ch9", False),
    "reducing+faults": ("ch9", True),
    "fixed": ("fixed-ch9", False),
    "fixed+faults": ("fixed-ch9", True),
}
#: The robustness measures compared between variants (keys of a controller's record).
MEASURES = ("keep_target", "retained_mean", "retained_median")
#: (variant a, variant b, what the comparison asks)
COMPARISONS = (
    ("fixed", "reducing", "fixed vs reducing layer"),
    ("reducing+faults", "reducing", "reducing layer: evolved under faults vs without"),
    ("fixed+faults", "fixed", "fixed layer: evolved under faults vs without"),
)


def evolve_one(system, seed, faults, max_generations):
    """One fast-engine evolution (a worker process's job): a JSON-able record with the parent
    chromosome as a string of 0/1. ``faults``: faulty runs per evaluation (0: no faults)."""
    spec = get_system(system)
    engine = CompiledEvolution(spec, seed,
                        faults=FaultInjection(per_evaluation=faults) if faults else None)
    t0 = time.perf_counter()
    engine.run(max_generations)
    stats = engine.stats
    return dict(seed=seed, success=engine.success, generations=engine.generation,
                best_ms=engine.best, wall_s=round(time.perf_counter() - t0, 3),
                faulty_runs=stats.faulty_runs, steps_simulated=stats.steps_simulated,
                bits="".join(map(str, spec.vfpga_config(engine.parent).tolist())))


def _evolve_variant(name, runs, seed_base, max_seeds, max_generations, pool, jobs, progress,
                    per_evaluation):
    """The first ``runs`` successful seeds of a variant (in seed order), and every run tried."""
    system, faulty = VARIANTS[name]
    faults = per_evaluation if faulty else 0
    tried, seed = [], seed_base
    while sum(r["success"] for r in tried) < runs and seed < seed_base + max_seeds:
        batch = list(range(seed, min(seed + jobs, seed_base + max_seeds)))
        seed = batch[-1] + 1
        args = [(system, s, faults, max_generations) for s in batch]
        records = (list(pool.map(evolve_one, *zip(*args))) if pool
                   else [evolve_one(*a) for a in args])
        for r in records:
            tried.append(r)
            progress(name, r)
    done = [r for r in tried if r["success"]][:runs]
    last = done[-1]["seed"] if len(done) == runs else None
    # Runs past the last needed success (a parallel batch) are dropped: results do not depend
    # on the number of jobs.
    tried = [r for r in tried if last is None or r["seed"] <= last]
    return done, tried


def _measure(name, record, out, sizes):
    """Fault tolerance (and size) of one evolved controller; writes its files under ``out``."""
    system, _ = VARIANTS[name]
    spec = get_system(system)
    bits = as_chromosome(record["bits"], spec.controller)
    stem = f"seed-{record['seed']}"
    out.mkdir(parents=True, exist_ok=True)
    write_chromosome(out / f"{stem}.chrom", spec.controller, bits,
                     comments=[f"study variant {name}, system {system}, seed {record['seed']}, "
                               f"{record['generations']} generations, {record['best_ms']} ms"])
    report = analyse_faults(spec.controller, bits, spec.beam)
    report.extra.update(system=system, variant=name, seed=record["seed"])
    (out / f"{stem}.faults.json").write_text(json.dumps(report.to_dict()) + "\n")
    summary = report.summary()
    cone = active_cone(spec.controller, bits)
    m = dict(seed=record["seed"], generations=record["generations"], wall_s=record["wall_s"],
             fault_free_ms=report.baseline, keep_target=summary["all"]["keep_target"],
             retained_mean=summary["all"]["retained_mean"],
             retained_median=summary["all"]["retained_median"],
             by_class={c: summary[c] for c in FAULT_CLASSES}, active_les=cone.active,
             active_inputs=len(cone.inputs))
    if sizes:
        module = f"{name.replace('+', '_')}_s{record['seed']}"
        result = export_controller(spec.controller, bits, module, out / f"{stem}.v",
                                   out / f"{stem}_gates.v", work_dir=out / f".{stem}-work")
        proof = prove_equivalent(spec.controller, bits, result.gates, module,
                                 work_dir=out / f".{stem}-work" / "equivalence")
        m.update(lut4=result.lut4, ecp5_cells=sum(result.ecp5.values()),
                 gates=result.gate_count, rtl_cells=sum(result.rtl_cells.values()),
                 proven_equivalent=proof.proven)
    return m


def _generic(arch):
    """The generic vFPGA's sizes by the same tools: ECP5 (``synth_ecp5``) and gates."""
    name = {"fixed": "vfpga_fixed", "reducing": "vfpga_reducing"}[arch]
    ecp5 = synthesize(name)
    gates = generic_sizes(arch)
    return dict(design=name, ecp5_cells=ecp5.total, lut4=ecp5.cells.get("LUT4", 0),
                gates=sum(gates.values()))


def _triple(values, spec=".3f"):
    q = quartiles(values)
    return " / ".join("-" if v is None else format(v, spec) for v in q)


def _median_range(records, key):
    """``median (q1-q3)`` of one measure over controllers."""
    q1, median, q3 = quartiles([r[key] for r in records])
    return f"{median:g} ({q1:g}-{q3:g})"


def _markdown(summary):
    v = summary["variants"]
    lines = ["# vFPGA study: fault tolerance and size of evolved controllers", "",
             f"{summary['runs']} successful controllers per variant (seeds from "
             f"{summary['seed_base']}, at most {summary['max_generations']:,} generations per "
             f"run; the +faults variants evolved with {summary['faults_per_evaluation']} random "
             f"single fault(s) per evaluation); fitness of every single fault (stuck-at-0/1 on "
             f"each LE output bit, each configuration bit flipped) from the ch.9 reset, on the "
             f"fast engine.", "",
             "| variant | runs tried | successes | generations (q1 / median / q3) | share of "
             "faults keeping 300 s | mean fitness retained | median fitness retained |",
             "|---|---|---|---|---|---|---|"]
    for name, s in v.items():
        c = s["controllers"]
        lines.append(f"| {name} | {s['tried']} | {len(c)} | "
                     f"{_triple([r['generations'] for r in c], ',.0f')} | "
                     f"{_triple([r['keep_target'] for r in c])} | "
                     f"{_triple([r['retained_mean'] for r in c])} | "
                     f"{_triple([r['retained_median'] for r in c])} |")
    lines += ["", "Per fault class, share of faults keeping 300 s (median over controllers):", "",
              "| variant | " + " | ".join(FAULT_CLASSES) + " |",
              "|---|" + "---|" * len(FAULT_CLASSES)]
    for name, s in v.items():
        cells = [format(quartiles([r["by_class"][k]["keep_target"]
                                   for r in s["controllers"]])[1] or 0, ".3f")
                 for k in FAULT_CLASSES]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    lines += ["", "Mann-Whitney U, two-sided (effect = P(a > b), 0.5 = no difference):", "",
              "| comparison | measure | median a | median b | effect | p |",
              "|---|---|---|---|---|---|"]
    for c in summary["comparisons"]:
        lines.append(f"| {c['question']} | {c['measure']} | {c['median_a']:.3f} | "
                     f"{c['median_b']:.3f} | {c['effect']:.2f} | {c['p']:.3g} |")
    if summary.get("sizes"):
        lines += ["", "Size of the specialised module (median, q1-q3 over the controllers) beside "
                  "the generic vFPGA (same tools: Yosys synth_ecp5, abc -g "
                  "AND,NAND,OR,NOR,XOR,XNOR,MUX):", "",
                  "| architecture | generic ECP5 cells | generic LUT4 | generic gates | "
                  "specialised ECP5 cells | specialised LUT4 | specialised gates | proven |",
                  "|---|---|---|---|---|---|---|---|"]
        for arch, g in summary["sizes"].items():
            c = v[arch]["controllers"]
            proven = sum(r["proven_equivalent"] for r in c)
            lines.append(f"| {arch} | {g['ecp5_cells']:,} | {g['lut4']:,} | {g['gates']:,} | "
                         f"{_median_range(c, 'ecp5_cells')} | {_median_range(c, 'lut4')} | "
                         f"{_median_range(c, 'gates')} | {proven}/{len(c)} |")
    return "\n".join(lines) + "\n"


def _plot(path, summary):
    names = list(summary["variants"])
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, key, label in zip(axes, ("keep_target", "retained_mean"),
                              ("share of single faults keeping 300 s",
                               "mean fitness retained under a single fault")):
        data = [[r[key] for r in summary["variants"][n]["controllers"]] for n in names]
        ax.boxplot(data, showfliers=False)
        for i, d in enumerate(data, start=1):
            jitter = np.random.default_rng(i).uniform(-0.12, 0.12, len(d))
            ax.plot(np.full(len(d), i) + jitter, d, "o", ms=4, alpha=0.7)
        ax.set_xticks(range(1, len(names) + 1), names, rotation=15)
        ax.set_ylabel(label)
        ax.set_ylim(0, 1)
    fig.suptitle("Fault tolerance of evolved controllers (one dot per controller)")
    return save(fig, path)


def run_study(out=None, *, runs=10, seed_base=1, max_seeds=None, max_generations=2_000_000,
              jobs=1, sizes=True, variants=tuple(VARIANTS), faults_per_evaluation=1,
              console=None):
    """Run the study into directory ``out``; returns ``(out, summary)``. See the module
    docstring; ``max_seeds`` (default ``3 runs``) bounds the seeds tried per variant;
    ``faults_per_evaluation`` is the faulty runs per evaluation of the ``+faults`` variants
    (:class:`~evohw.sim.engine.compiled.FaultInjection`)."""
    for name in variants:
        if name not in VARIANTS:
            raise ValueError(f"unknown variant {name!r}; expected some of {', '.join(VARIANTS)}")
    if min(runs, jobs, max_generations, faults_per_evaluation) < 1:
        raise ValueError("runs, jobs, max_generations and faults_per_evaluation must be at "
                         "least 1")
    out = Path(out) if out else Path("runs") / f"vfpga-study-{time.strftime('%Y%m%dT%H%M%S')}"
    if (out / "summary.json").exists():
        raise FileExistsError(f"{out} already holds a study; choose another --out")
    console = console or Console(stderr=True)
    max_seeds = 3 * runs if max_seeds is None else max_seeds
    t0 = time.perf_counter()

    def progress(name, r):
        state = (f"{r['generations']:,} generations, {r['wall_s']:.1f} s" if r["success"]
                 else f"not reached in {r['generations']:,} generations ({r['best_ms']:,} ms)")
        console.print(f"[{time.perf_counter() - t0:7.1f} s] {name} seed {r['seed']}: {state}")

    summary = dict(runs=runs, seed_base=seed_base, max_seeds=max_seeds,
                   max_generations=max_generations, faults_per_evaluation=faults_per_evaluation,
                   variants={}, comparisons=[])
    pool = ProcessPoolExecutor(max_workers=jobs) if jobs > 1 else None
    try:
        for name in variants:
            done, tried = _evolve_variant(name, runs, seed_base, max_seeds, max_generations,
                                          pool, jobs, progress, faults_per_evaluation)
            controllers = [_measure(name, r, out / name, sizes) for r in done]
            summary["variants"][name] = dict(
                system=VARIANTS[name][0], faults=VARIANTS[name][1], tried=len(tried),
                failed_seeds=[r["seed"] for r in tried if not r["success"]],
                controllers=controllers)
            console.print(f"{name}: {len(done)} controllers measured")
    finally:
        if pool:
            pool.shutdown()
    v = summary["variants"]
    for a, b, question in COMPARISONS:
        if a in v and b in v:
            for key in MEASURES:
                xa = [r[key] for r in v[a]["controllers"]]
                xb = [r[key] for r in v[b]["controllers"]]
                test = mann_whitney(xa, xb)
                summary["comparisons"].append(dict(
                    a=a, b=b, question=question, measure=key, median_a=quartiles(xa)[1],
                    median_b=quartiles(xb)[1], **test))
    if sizes:
        summary["sizes"] = {arch: _generic(arch) for arch in ("reducing", "fixed") if arch in v}
        for a, b, question in COMPARISONS:
            if a in v and b in v:
                for key in ("lut4", "gates"):
                    xa = [r[key] for r in v[a]["controllers"]]
                    xb = [r[key] for r in v[b]["controllers"]]
                    summary["comparisons"].append(dict(
                        a=a, b=b, question=question, measure=key, median_a=quartiles(xa)[1],
                        median_b=quartiles(xb)[1], **mann_whitney(xa, xb)))
    summary["wall_s"] = round(time.perf_counter() - t0, 1)
    out.mkdir(parents=True, exist_ok=True)
    (out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    (out / "summary.md").write_text(_markdown(summary))
    _plot(out / "robustness.png", summary)
    return out, summary
