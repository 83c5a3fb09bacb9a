"""The catalogue of published results: every result the docs publish, the command a reader
would run to see it, the parameter groups and code it depends on, and the producer that
measures it (:data:`RESULTS`, in the order ``evohw results`` runs them; :data:`QUICK`, the
quick set)."""

import json
import math
import re
import shutil
import statistics
import time
from pathlib import Path

from evohw.host.records.files import write_json_atomic
from evohw.params.paths import SOURCE_CHECKOUT
from evohw.host.lab.results.freshness import (
    EVOLUTION,
    Result,
    default_calibration,
    results_dir,
)

__all__ = ["MAKE_TARGETS", "TABLE_7_4_RUNS", "STUDY_SWEEP", "TUNING_SWEEPS", "COMPARISON_SWEEPS",
           "MARGIN_SEEDS", "REQUIRED_MARGIN", "RESULTS", "QUICK", "duration"]

def _fmt(value, spec=None):
    """A figure as a table cell: thousands separators for large values, three significant
    digits for small ones (the benchmarks' own convention, ``figure_table``)."""
    if value is None:
        return "–"
    if isinstance(value, str):
        return value
    if value != value or value in (float("inf"), float("-inf")):
        return "not reached"           # a benchmark's median over unsolved runs
    if spec:
        return format(value, spec)
    if isinstance(value, int) or abs(value) >= 100:
        return f"{value:,.0f}"
    return f"{value:.3g}"


def _bench(name, quick):
    def produce(context):
        from evohw.host.lab.benchmarks.suite import run_benchmark
        figures, _ = run_benchmark(name, quick)
        rows = [[f.name, _fmt(float(f.value)), f.unit, f.note] for f in figures]
        # (JSON has no infinity: an unsolved median is recorded as null)
        raw = [dict(name=f.name, value=float(f.value) if math.isfinite(f.value) else None,
                    unit=f.unit, note=f.note) for f in figures]
        return dict(tables=[dict(columns=["figure", "value", "unit", "how"], rows=rows)],
                    figures=raw)
    return produce


def _triple(q, spec):
    return " / ".join(_fmt(v, spec) for v in q)


def _experiment(name, runs, plots=None):
    """An experiment's summary as a table; ``plots`` ({the experiment's plot: the docs'
    file}) are copied into docs/, so the published plots are of the same runs."""
    def produce(context):
        from evohw.host.lab.studies.experiment import run_experiment
        out, summary = run_experiment(name, runs=runs, jobs=context.jobs,
                                      out=context.folder(f"experiment-{name}-{runs}"),
                                      backend=context.backend, address=context.address,
                                      console=context.console)
        for source, target in (plots or {}).items():
            shutil.copyfile(out / source, results_dir().parent / target)
        rows = []
        for label, s in summary["variants"].items():
            rows.append([label, f"{s['successes']}/{s['runs']}",
                         _triple(s["generations_q1_median_q3"], ",.0f"),
                         _triple(s["wall_s_q1_median_q3"], ".2f"),
                         _fmt(s["lut_7_starts_s_q1_median_q3"][1], ".1f")])
        columns = ["variant", "reach the target", "generations to it (q1 / median / q3)",
                   "wall s per run (q1 / median / q3)", "ch. 7 task, median s of 420"]
        figures = [dict(variant=label, **{k: v for k, v in s.items() if k != "seeds"})
                   for label, s in summary["variants"].items()]
        return dict(tables=[dict(columns=columns, rows=rows)], figures=figures)
    return produce


#: The seed `make sim` evolves unless given another (the Makefile's SEED): the first one,
#: chosen by nobody; the record says where it stands among :data:`MAKE_SIM_PEERS`.
MAKE_SIM_SEED = 1
#: The seeds `make sim`'s seed is ranked among, on the fast engine at the same calibration.
MAKE_SIM_PEERS = range(1, 31)


def _make_sim(context):
    """`make sim`'s run (seed 1 to 300 s on the Verilated ch.9 system with the incremental
    evaluation unit), timed as a command; its log checked against the fast engine's generation
    by generation, and the seed placed among seeds 1-30 (the fast engine, the same
    calibration), so that a reader knows whether it is typical. Its replay's plot is the
    README's picture (docs/sim_replay.png)."""
    import subprocess
    import sys

    from evohw.host.control.program import comparable
    from evohw.host.records.record import RunRecord
    from evohw.params.systems import system_spec
    from evohw.sim.engine.compiled import CompiledEvolution
    out = context.folder("make-sim")
    if out.exists():                   # a run directory is never reused; a rerun starts afresh
        shutil.rmtree(out)
    seed = MAKE_SIM_SEED
    command = [sys.executable, "-m", "evohw", "evolve", "--system", "ch9", "--engine",
               "verilator", "--seed", str(seed), "--vfpga", "combinational", "--json",
               "--out", str(out)]
    t0 = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True, check=True)
    whole = time.perf_counter() - t0
    summary = json.loads(done.stdout.strip().splitlines()[-1])
    # the README's picture is this run's replay, so it shows the seed the table gives
    shutil.copyfile(out / "replay.png", results_dir().parent / "sim_replay.png")
    # the run's log against the fast engine's, and the seed among its peers
    spec = system_spec("ch9", vfpga="combinational")
    generations = {}
    for peer in MAKE_SIM_PEERS:
        engine = CompiledEvolution(spec, peer)
        engine.run()
        generations[peer] = engine.generation
        if peer == seed:
            log_equal = comparable(RunRecord.open(out).read_log()) == comparable(engine.log)
            fast_counts = (engine.stats.steps_simulated, engine.stats.neutral)
    if not log_equal:
        raise AssertionError(f"make sim: seed {seed}'s log differs from the fast engine's")
    ranked = sorted(generations.values())
    place = 1 + sum(g < generations[seed] for g in ranked)
    q1, median, q3 = statistics.quantiles(ranked, n=4, method="inclusive")
    ordinal = {1: "st", 2: "nd", 3: "rd"}.get(place if place < 20 else place % 10, "th")
    clocks = summary.get("cycles")
    counts = (summary["steps_simulated"], summary["neutral_offspring"])
    rows = [["seed (`make sim SEED=N` runs another)", str(seed)],
            ["generations to 300 s (Verilated RTL)", _fmt(summary["generations"])],
            [f"seed {seed} among seeds {MAKE_SIM_PEERS[0]}-{MAKE_SIM_PEERS[-1]}",
             f"{place}{ordinal} fastest of {len(ranked)}: median {_fmt(median)} generations "
             f"(quartiles {_fmt(q1)}-{_fmt(q3)}; fastest {_fmt(ranked[0])}, slowest "
             f"{_fmt(ranked[-1])}; fast engine)"],
            ["log against the fast engine's", f"equal, generation by generation "
                                              f"({_fmt(summary['evaluations'])} entries)"],
            ["evaluation", f"incremental: {_fmt(counts[0])} steps simulated of "
                           f"{_fmt(summary['simulated_ms'])} ms evaluated, {_fmt(counts[1])} "
                           f"neutral offspring"
                           + (" (the fast engine's)" if counts == fast_counts else
                              f" (the fast engine: {fast_counts})")],
            ["wall time of the evolution", f"{summary['wall_s']:.1f} s"],
            ["the whole command (read-back, 300 s replay, plots)", f"{whole:.1f} s"]]
    if clocks:
        rows += [["clocks simulated", _fmt(clocks)],
                 ["clock rate", f"{clocks / summary['wall_s'] / 1e6:.2f} M clocks/s"]]
    if "readback_ok" in summary:
        rows.append(["serial read-back", "matched the model's parent"
                     if summary["readback_ok"] else "DIFFERED from the model's parent"])
    return dict(tables=[dict(columns=["figure", "value"], rows=rows)],
                figures=dict(summary, command_wall_s=round(whole, 2), seed=seed,
                             log_equal_to_fast=log_equal, place=place,
                             peers={str(k): v for k, v in generations.items()},
                             peers_median=median, peers_quartiles=[q1, q3]))


#: The make targets timed in a fresh clone, in the order a new user meets them.
MAKE_TARGETS = (("make setup", ["make", "setup"]), ("make sim", ["make", "sim"]),
                ("make check", ["make", "check"]),
                ("make test", ["make", "test"]), ("make test-gates", ["make", "test-gates"]),
                ("make bench BENCH_ARGS=--quick", ["make", "bench", "BENCH_ARGS=--quick"]))

# pytest's last line: "=== 926 passed, 1 skipped in 682.17s (0:11:22) ==="
_PYTEST_TALLY = re.compile(r"=+ ((?:\d+ \w+(?:, )?)+) in [\d.]+s")
# evohw evolve's (make sim's): "reached 300,000 ms: best 300,000 ms after 20,370 generations"
_EVOLVE_OUTCOME = re.compile(r"(reached [\d,]+ ms: best [\d,]+ ms after [\d,]+ generations)")


def _make_targets(context):
    """The make targets a new user runs, timed in a fresh clone of this commit (its own
    virtual environment and an empty ``build/``, as `.ci/run` has them)."""
    import subprocess
    work = context.folder("make-targets")
    clone = work / "clone"
    if clone.exists():                 # a half-made clone is never resumed
        shutil.rmtree(clone)
    work.mkdir(parents=True, exist_ok=True)
    subprocess.run(["git", "clone", "--quiet", str(SOURCE_CHECKOUT), str(clone)], check=True)
    simulators = {tool: shutil.which(tool) is not None for tool in ("iverilog", "chromium")}
    rows, raw = [], []
    try:
        for label, command in MAKE_TARGETS:
            _say(context, label)
            log = work / f"{command[1]}.log"
            t0 = time.perf_counter()
            with open(log, "w") as f:
                done = subprocess.run(command, cwd=clone, stdout=f, stderr=subprocess.STDOUT)
            seconds = time.perf_counter() - t0
            tally = (_PYTEST_TALLY.findall(log.read_text())
                     or _EVOLVE_OUTCOME.findall(log.read_text()))
            if done.returncode:
                raise RuntimeError(f"{label} failed in the fresh clone (exit "
                                   f"{done.returncode}); its output is {log}")
            rows.append([f"`{label}`", duration(seconds), tally[-1] if tally else ""])
            raw.append(dict(command=label, seconds=round(seconds, 1),
                            tests=tally[-1] if tally else None))
    finally:
        shutil.rmtree(clone, ignore_errors=True)     # its venv and builds: about 2 GB
    present = ", ".join(f"{t} {'installed' if ok else 'absent'}" for t, ok in simulators.items())
    return dict(tables=[dict(columns=["command", "wall time", "tests"], rows=rows)],
                figures=dict(targets=raw, tools=simulators, note=present))


def _beside_thesis(got, thesis_ms, worst, calibration):
    """evohw's ms as a cell beside the thesis' (its difference where there is one; "not
    reached" for None), keeping the largest difference of each calibration in ``worst``."""
    if got is None:
        return "not reached"
    worst[calibration] = max(worst[calibration], abs(got - thesis_ms))
    return _fmt(got, ",") + ("" if got == thesis_ms else f" ({got - thesis_ms:+d})")


def _freeroll(context):
    """Thesis Table 9-3 beside the model's free roll under each calibration."""
    from evohw.params.beam import CALIBRATIONS, BeamParams
    from evohw.params.thesis import TABLE_9_3
    from evohw.sim.beam.model import freeroll_rows
    evohw = {}
    for cal in CALIBRATIONS:
        evohw[cal] = {(r["ball"], r["speed"], r["beam"]): r["ms"]
                      for r in freeroll_rows(BeamParams().calibrated(cal))}
    rows, worst = [], {cal: 0 for cal in CALIBRATIONS}
    for ball, speed, beam, ms in TABLE_9_3:
        row = [str(ball), str(speed), str(beam), _fmt(ms, ",")]
        for cal in CALIBRATIONS:
            got = evohw[cal].get((ball, speed, beam))
            row.append(_beside_thesis(got, ms, worst, cal))
        rows.append(row)
    columns = ["ball", "speed", "beam", "thesis ms",
               *(f"evohw ms, `{cal}`" for cal in CALIBRATIONS)]
    return dict(tables=[dict(columns=columns, rows=rows)],
                figures=dict(worst_difference_ms=worst))


def _table_9_4_event(motor, bins, before):
    """The name of a Table 9-4 event: the bins that change in it."""
    if bins == (None, None, None):
        return "left end-stop" if motor == 0 else "right end-stop"
    if before is None:
        return ("reset: ball {}, speed {}, beam {}".format(*bins) if motor == 0 else
                "ball {}→{} (Table 9-3's last row)".format(bins[0] - 1, bins[0]))
    return ", ".join(f"{name} {a}→{b}" for name, a, b in zip(("ball", "speed", "beam"), before,
                                                          bins) if a != b)


def _table_9_4_ms(events, bins, before):
    """When a trace shows a Table 9-4 event: the first ms at which the bins that change in it
    have their new values (the end-stop: when it ends), None if never."""
    if bins == (None, None, None):
        return next((ms for *b, ms in events if b == [None] * 3), None)
    changed = [i for i in range(3) if before is None or bins[i] != before[i]]
    return next((ms for *b, ms in events
                 if b[0] is not None and all(b[i] == bins[i] for i in changed)), None)


def _table_9_4(context):
    """Thesis Table 9-4 (the trace with the motor held) beside the model's under each
    calibration."""
    from evohw.params.beam import CALIBRATIONS, BeamParams
    from evohw.params.thesis import TABLE_9_4
    from evohw.sim.beam.calibrate import trace_events
    traces = {(cal, motor): trace_events(BeamParams().calibrated(cal), motor)
              for cal in CALIBRATIONS for motor in (0, 1)}
    rows, worst = [], {cal: 0 for cal in CALIBRATIONS}
    previous = {}
    for motor, ball, speed, beam, thesis_ms in TABLE_9_4:
        bins, before = (ball, speed, beam), previous.get(motor)
        previous[motor] = bins
        row = [str(motor), _table_9_4_event(motor, bins, before), _fmt(thesis_ms, ",")]
        for cal in CALIBRATIONS:
            got = _table_9_4_ms(traces[cal, motor], bins, before)
            row.append(_beside_thesis(got, thesis_ms, worst, cal))
        rows.append(row)
    columns = ["motor", "event", "thesis ms", *(f"evohw ms, `{cal}`" for cal in CALIBRATIONS)]
    return dict(tables=[dict(columns=columns, rows=rows)],
                figures=dict(worst_difference_ms=worst))


def _markdown_table(text):
    """``{"columns", "rows"}`` of a Markdown table (a study's own rendering)."""
    lines = [line.strip().strip("|").split("|") for line in text.strip().splitlines()]
    return dict(columns=[c.strip() for c in lines[0]],
                rows=[[c.strip() for c in row] for row in lines[2:]])


def _table_7_4(context):
    """Thesis Table 7-4 beside evohw's lookup tables, 10 seeds a cell, default calibration."""
    from evohw.host.lab.studies.thesis_figures import table_7_4, table_7_4_markdown
    cells = []
    for cell in table_7_4(runs=TABLE_7_4_RUNS, on_cell=lambda c: _say(
            context, f"table-7-4: {c['pulse_ms']} ms, {c['speeds']} speeds done")):
        cells.append(cell)
    return dict(tables=[_markdown_table(table_7_4_markdown(cells))],
                figures=dict(cells=[{k: c[k] for k in ("pulse_ms", "speeds", "reached",
                                                       "generations_mean", "evohw_solved")}
                                    for c in cells]))


#: Seeds per cell of Table 7-4, and the ch.9 seeds and generation cap of its 30-seed figures.
TABLE_7_4_RUNS = 10
CH9_SEEDS, CH9_CAP = range(1, 31), 2_000_000


def _ch9_generations(context):
    """The ch.9 evolution's generations to 300 s over seeds 1-30 under each calibration, beside
    the thesis' mean of about 100,000: its mean is set against evohw's mean (over the runs
    that got there) and evohw's median (a run that did not counted as beyond the cap)."""
    from evohw.host.lab.stats import quartiles
    from evohw.host.lab.studies.thesis_figures import ch9_generations
    from evohw.params.beam import CALIBRATIONS
    from evohw.params.thesis import CH9_GENERATIONS
    stats = {}
    for cal in CALIBRATIONS:
        _say(context, f"ch9-generations: {cal}, seeds {CH9_SEEDS[0]}-{CH9_SEEDS[-1]}")
        stats[cal] = ch9_generations(CH9_SEEDS, CH9_CAP, calibration=cal)

    def every(cal):                      # a run that did not get there counts beyond the cap
        return sorted(g if g is not None else float("inf")
                      for g in stats[cal]["generations"].values())

    def quartile_cell(cal):
        return " / ".join(_fmt(v) for v in quartiles(every(cal)))

    def fastest(cal):
        gens = {s: g for s, g in stats[cal]["generations"].items() if g is not None}
        seed = min(gens, key=gens.get)
        return f"{_fmt(gens[seed])} (seed {seed})"

    def failed(cal):
        missing = [s for s, g in stats[cal]["generations"].items() if g is None]
        return ", ".join(f"seed {s}" for s in missing) or "none"

    rows = [
        ["runs reaching 300 s", "", *(f"{stats[c]['successes']}/{stats[c]['runs']} within "
                                      f"{_fmt(CH9_CAP)}" for c in CALIBRATIONS)],
        ["runs that did not", "", *(failed(c) for c in CALIBRATIONS)],
        ["generations to 300 s, mean (of the runs that got there)",
         f"about {CH9_GENERATIONS:,}", *(_fmt(stats[c]["mean"]) for c in CALIBRATIONS)],
        ["q1 / median / q3 (every run; one that did not get there counts beyond the cap)", "",
         *(quartile_cell(c) for c in CALIBRATIONS)],
        ["fastest", "", *(fastest(c) for c in CALIBRATIONS)],
        ["slowest that got there", "", *(_fmt(stats[c]["max"]) for c in CALIBRATIONS)],
        ["seed 1", "", *(_fmt(stats[c]["generations"][1]) for c in CALIBRATIONS)],
    ]
    columns = ["figure", "thesis", *(f"evohw `{c}`, seeds {CH9_SEEDS[0]}-{CH9_SEEDS[-1]}"
                                     for c in CALIBRATIONS)]
    return dict(tables=[dict(columns=columns, rows=rows)],
                figures={c: dict(generations=stats[c]["generations"], mean=stats[c]["mean"],
                                 median_all=quartiles(every(c))[1],
                                 successes=stats[c]["successes"]) for c in CALIBRATIONS})


def _ch8_generations(context):
    """Why the ch.8 task is easy here: per pulse period and reconstruction of the beam, the
    share of random circuits and tables that solve it, and the GA's generations."""
    from evohw.host.lab.studies.ch8_generations import RECONSTRUCTIONS, analyse, markdown
    from evohw.params.systems import CH8_PULSE_MS
    findings = []
    for pulse in CH8_PULSE_MS:
        for name in RECONSTRUCTIONS:
            _say(context, f"ch8-generations: {pulse} ms, {name}")
            findings.append(analyse(pulse, name))
    return dict(tables=[_markdown_table(markdown(findings))],
                figures=dict(findings=[dict(system=f.system, reconstruction=f.reconstruction,
                                            share=f.random_share, generations=list(f.generations))
                                       for f in findings]))


def _open_questions(calibration):
    """The study of the thesis' open questions (docs/study.md) under ``calibration``: its sweep
    over seeds 1-30, its ECDFs and tables written into docs/study/, its two tables as the
    record."""
    def produce(context):
        from evohw.host.lab.studies.open_questions import (comparisons, comparisons_markdown,
                                                       study_markdown, study_rows, write_report)
        out = _run_sweep_file(context, STUDY_SWEEP, f"study-{calibration}", seeds="1..30",
                              calibration=calibration)
        suffix = "" if calibration == default_calibration() else f"-{calibration}"
        write_report(out, results_dir().parent / "study", suffix=suffix)
        rows = study_rows(out)
        raw = [dict(variant=r["name"], step=r["step"], runs=r["runs"], successes=r["successes"],
                    evaluations=r["evaluations"]) for r in rows]
        return dict(tables=[_markdown_table(study_markdown(rows)),
                            _markdown_table(comparisons_markdown(comparisons(rows)))],
                    figures=raw)
    return produce


#: The study's sweep (docs/study.md).
STUDY_SWEEP = "docs/study/open-questions.toml"


def _synth(context):
    """`make synth`: Yosys synth_ecp5 of the designs, nextpnr-ecp5 of the systems."""
    from evohw.sim.toolchain.synth import CELL_GROUPS, place_and_route, synthesize
    rows, raw = [], []
    for names, pnr in ((("vfpga_fixed", "vfpga_reducing", "vfpga_reducing_pipelined"), False),
                       (("beam_simulator", "system_ch9", "system_ch9_comb", "system_ch8"), True)):
        for name in names:
            _say(context, f"synth_ecp5 {name}" + (", nextpnr-ecp5 3 seeds" if pnr else ""))
            r = synthesize(name)
            if pnr:
                place_and_route(r, seeds=range(1, 4))
            raw.append(r.to_dict())
            rows.append([name, _fmt(r.total), *(_fmt(r.group(t)) for _, t in CELL_GROUPS),
                         _fmt(r.comb) if pnr else "", f"{r.fmax_median:.1f}" if pnr else ""])
    columns = ["design", "cells", *(h for h, _ in CELL_GROUPS), "packed logic cells",
               "Fmax (MHz, median of 3 seeds)"]
    return dict(tables=[dict(columns=columns, rows=rows)], figures=raw)


def _study(faults_per_evaluation):
    def produce(context):
        from evohw.host.lab.studies.robustness import run_study
        from evohw.host.lab.stats import quartiles
        out = context.folder(f"vfpga-study-k{faults_per_evaluation}")
        if (out / "summary.json").exists():
            summary = json.loads((out / "summary.json").read_text())
        else:
            _, summary = run_study(out, runs=10, jobs=context.jobs,
                                   faults_per_evaluation=faults_per_evaluation)
        rows = []
        for name, s in summary["variants"].items():
            c = s["controllers"]
            rows.append([name, f"{s['tried']} ({len(s['failed_seeds'])})",
                         " / ".join(_fmt(v, ".3f") for v in
                                    quartiles([r["keep_target"] for r in c])),
                         " / ".join(_fmt(v, ".3f") for v in
                                    quartiles([r["retained_mean"] for r in c]))])
        tables = [dict(columns=["variant", "runs tried (failed)",
                                "keep 300 s (q1 / median / q3)",
                                "mean fitness retained (q1 / median / q3)"], rows=rows)]
        tables.append(dict(columns=["comparison", "measure", "median a", "median b", "p"],
                           rows=[[c["question"], c["measure"], _fmt(c["median_a"], ".3f"),
                                  _fmt(c["median_b"], ".3f"), _fmt(c["p"], ".2g")]
                                 for c in summary["comparisons"]]))
        if summary.get("sizes"):
            size_rows = []
            for arch, g in summary["sizes"].items():
                c = summary["variants"][arch]["controllers"]
                cells = []
                for key in ("ecp5_cells", "lut4", "gates"):
                    q1, m, q3 = quartiles([r[key] for r in c])
                    cells.append(f"{m:g} ({q1:g}–{q3:g})")
                size_rows.append([arch, f"{g['ecp5_cells']:,} / {g['lut4']:,} / {g['gates']:,}",
                                  *cells])
            tables.append(dict(columns=["architecture",
                                        "generic vFPGA: ECP5 cells / LUT4 / gates",
                                        "evolved: ECP5 cells", "LUT4", "gates"],
                               rows=size_rows))
        return dict(tables=tables, figures={k: v for k, v in summary.items()})
    return produce


def _run_sweep_file(context, file, folder, seeds=None, **options):
    """Run (or resume) the sweep of the checkout's ``file`` in the producer's ``folder``, with
    ``seeds`` (``--seeds``, default the file's) and ``options`` over its defaults (``--set``);
    returns the sweep directory."""
    from evohw.host.lab.sweeps.sweep import load_sweep_file, make_sweep, run_sweep
    data = load_sweep_file(results_dir().parent.parent / file)
    sweep = make_sweep(data["variants"], seeds or data["seeds"],
                       {**data.get("defaults", {}), **options})
    out = context.folder(folder)
    sets = (f" --seeds {seeds}" if seeds else "") \
        + "".join(f" --set {k}={v}" for k, v in options.items())
    _say(context, f"evohw sweep {file}{sets} --jobs {context.jobs} --out {out}")
    run_sweep(sweep, out, backend=context.backend, jobs=context.jobs, address=context.address,
              console=context.console)
    return out


#: The peers' tuning sweeps (docs/peers.md, Tuning): the tree GP's, then every other peer's.
TUNING_SWEEPS = ("docs/peers/gp-tuning.toml", "docs/peers/tuning.toml")


def _peers_tuning(context):
    """Each peer's library example settings against one change of each main parameter: 3
    seeds, 30,000 evaluations a run (the sweeps of :data:`TUNING_SWEEPS`)."""
    import numpy as np

    from evohw.host.lab.sweeps.sweep import read_results
    rows, raw = [], []
    for file in TUNING_SWEEPS:
        out = _run_sweep_file(context, file, Path(file).stem)
        manifest, results = read_results(out)
        for name, by_seed in results.items():
            variant = manifest["config"]["variants"][name]
            options = {k: v for k, v in variant["options"].items() if k != "budget"}
            done = [r for r in by_seed.values() if r is not None]
            best = [r["best_fitness_ms"] / 1000 for r in done]
            # evaluations to 300 s of each seed; a run that missed it counts as beyond the
            # budget (the comparison's convention), so the median ranks it last
            needed = [r["evaluations"] if r["success"] else math.inf for r in done]
            rows.append([variant["runner"], name,
                         ", ".join(f"{k} {v}" for k, v in options.items()) or "the example's",
                         f"{sum(r['success'] for r in done)}/{len(done)}",
                         ", ".join(map(_needed_cell, needed)),
                         _needed_cell(float(np.median(needed))),
                         ", ".join(f"{b:.1f}" for b in best)])
            raw.append(dict(variant=name, runner=variant["runner"], options=options,
                            seeds=list(by_seed), best_fitness_ms=[r["best_fitness_ms"]
                                                                  for r in done],
                            success=[r["success"] for r in done],
                            evaluations=[r["evaluations"] for r in done]))
    columns = ["peer", "variant", "changed from the example", "reached 300 s",
               "evaluations to 300 s, seeds 1-3", "median", "best fitness of seeds 1-3, s"]
    return dict(tables=[dict(columns=columns, rows=rows)], figures=raw)


def _needed_cell(evaluations):
    """Evaluations to 300 s as a cell; a run (or median) beyond the budget is "–"."""
    return _fmt(evaluations) if evaluations < math.inf else "–"


#: The comparison's sweeps (docs/peers.md, Running them): the peers' (the libraries' example
#: settings, then the tuned ones) and the study's hardware-GA methods, last.
COMPARISON_SWEEPS = ("docs/peers/defaults.toml", "docs/peers/slow.toml",
                     "docs/peers/one-plus-one.toml", "docs/peers/tuned.toml",
                     "docs/peers/hardware-ga.toml")


def _peers_comparison(calibration, stem, title):
    """Every method of the comparison (:data:`COMPARISON_SWEEPS`) over seeds 1-30 under
    ``calibration``: its table and test table as the record, and its ECDFs and table written
    into docs/peers/ (``ecdf-<stem>.png``, ``ecdf-<stem>-easy.png``, ``<stem>.md``), so that
    the published figures are of the same runs."""
    def produce(context):
        from evohw.host.lab.studies.peers_comparison import (comparison_rows, method_table,
                                                 questions_table, write_report)
        outs = [_run_sweep_file(context, file, f"{Path(file).stem}-{calibration}",
                                seeds="1..30", calibration=calibration)
                for file in COMPARISON_SWEEPS]
        peers, study = outs[:-1], outs[-1]
        write_report(peers, study, results_dir().parent / "peers", stem=stem, title=title)
        rows = comparison_rows(peers, study)
        raw = [dict(label=r["label"], variant=r["name"], runs=r["runs"],
                    evaluations=r["evaluations"], wall_s=r["wall_s"]) for r in rows]
        return dict(tables=[method_table(rows), questions_table(rows)], figures=raw)
    return produce


#: The lookup-table GA runs of thesis ch. 7 on the beam: (speeds, pulse ms, start set).
_LUT_CASES = ((2, 4, "12"), (3, 4, "12"), (5, 4, "12"), (11, 4, "12"), (2, 4, "6"),
              (3, 4, "6"), (5, 4, "6"), (11, 4, "6"), (2, 8, "12"), (11, 8, "12"),
              (2, 8, "hardware"))


def _lut_runs(context):
    """`evohw lut` on the beam, seeds 1-5 a case: solved, median generations and wall time
    (a median over unsolved runs is none)."""
    import statistics
    import subprocess
    import sys
    rows, raw = [], []
    for speeds, pulse_ms, start in _LUT_CASES:
        out = context.folder(f"lut-{speeds}-{pulse_ms}-{start}")
        if out.exists():                # `evohw lut` refuses a finished set's folder
            shutil.rmtree(out)
        where = ["--start", "hardware"] if start == "hardware" else (
            ["--spread", "6"] if start == "6" else [])
        command = [sys.executable, "-m", "evohw", "lut", "--plant", "beam", "--speeds",
                   str(speeds), "--pulse-ms", str(pulse_ms), "--seed", "1", "--runs", "5",
                   *where, "--no-plots", "--json", "--out", str(out)]
        _say(context, " ".join(command[3:-2]))
        done = subprocess.run(command, capture_output=True, text=True, check=True)
        summary = json.loads(done.stdout.strip().splitlines()[-1])
        runs = sorted(summary["runs"], key=lambda r: (not r["success"], r["generations"]))
        solved = sum(r["success"] for r in runs)
        middle = runs[len(runs) // 2]        # the median run, unsolved ones last
        task = {"12": "±12°", "6": "±6° (420 s)", "hardware": "ch. 9 task (300 s)"}[start]
        rows.append([str(speeds), f"{pulse_ms} ms", task, f"{solved}/{len(runs)}",
                     f"{middle['generations']:,} / {middle['wall_s']:.1f} s"
                     if middle["success"] else "–"])
        raw.append(dict(speeds=speeds, pulse_ms=pulse_ms, start=start, solved=solved,
                        runs=[{k: r[k] for k in ("seed", "success", "generations", "wall_s",
                                                 "best_fitness_s") if k in r} for r in runs],
                        median_generations=statistics.median_low(r["generations"]
                                                                 for r in runs)))
    columns = ["speeds", "pulse", "task", "solved", "median generations / wall (per run)"]
    return dict(tables=[dict(columns=columns, rows=rows)], figures=raw)


def _tables_vs_vfpgas(context):
    """Every kind of controller on the same plant, on both tasks: lookup tables evolved on the
    ch. 7 and the ch. 9 task (seed 1 each), the vFPGAs of the experiments, a hand-made linear
    table (``compare_tables`` and ``evaluate_bit_tables`` of :mod:`evohw.sim.lut.beam`)."""
    import statistics
    import subprocess
    import sys

    import numpy as np

    from evohw.params.beam import DEFAULT_CALIBRATION, BeamParams, step_for_pulse
    from evohw.sim.beam.reference import linear_table
    from evohw.sim.lut.beam import compare_tables, evaluate_bit_tables
    from evohw.sim.lut.tables import level_moves
    params = BeamParams().calibrated(DEFAULT_CALIBRATION)
    rows = []
    for speeds, pulse_ms, start in ((2, 8, "lut"), (11, 8, "lut"), (2, 4, "lut"),
                                    (2, 8, "hardware")):
        out = context.folder(f"tables-lut-{speeds}-{pulse_ms}-{start}")
        if out.exists():
            shutil.rmtree(out)
        _say(context, f"evohw lut --speeds {speeds} --pulse-ms {pulse_ms} --start {start}")
        subprocess.run([sys.executable, "-m", "evohw", "lut", "--plant", "beam", "--speeds",
                        str(speeds), "--pulse-ms", str(pulse_ms), "--start", start, "--seed",
                        "1", "--runs", "1", "--no-plots", "--json", "--out", str(out)],
                       capture_output=True, text=True, check=True)
        levels = np.load(out / "s1" / "best_table.npy")
        moves = level_moves(speeds, step_for_pulse(pulse_ms))[levels]
        [row] = compare_tables({"": moves}, params)
        task = "ch. 7" if start == "lut" else "ch. 9"
        rows.append([f"LUT evolved on {task}, {speeds} speeds, {pulse_ms} ms (seed 1)",
                     f"{row['lut_s']:.1f}", f"{row['hardware_s']:.1f}"])
    for name, runs, label in (("ch9", 10, "reducing"), ("fixed-vs-reducing", 5, "fixed")):
        summary = _experiment(name, runs)(context)["figures"]
        [v] = [f for f in summary if f["variant"] == label]
        quality = statistics.median(
            r["lut_7_starts_s"] for r in _experiment_runs(context, name, runs, label)
            if r["success"])
        rows.append([f"{label}-layer vFPGA evolved on ch. 9 (median of {v['successes']})",
                     f"{quality:.1f}", f"300.0 ({v['successes']} of {v['runs']} reached it)"])
    bits = linear_table(params)
    lin = [evaluate_bit_tables(bits, params, step=step_for_pulse(ms)) for ms in (8, 4)]
    rows.append(["hand-made linear table, 8 ms / 4 ms",
                 " / ".join(f"{float(e['lut_ms']) / 1000:.1f}" for e in lin),
                 " / ".join(f"{float(e['hardware_ms']) / 1000:.1f}" for e in lin)])
    columns = ["controller", "ch. 7 task, 7 starts (s, max 420)",
               "ch. 9 task from reset (s, max 300)"]
    return dict(tables=[dict(columns=columns, rows=rows)], figures=rows)


def _experiment_runs(context, name, runs, label):
    """The per-run results of an experiment the producers ran (its summary.json)."""
    summary = json.loads((context.work / f"experiment-{name}-{runs}" / "summary.json")
                         .read_text())
    return summary["runs"][label]


def _bitstream_figures(r, seconds):
    """A :class:`~evohw.sim.toolchain.bitstream.BitstreamResult` as a record's figures."""
    figures = r.to_dict()
    for key in ("path", "build_dir"):        # the checkout's own paths, not this machine's
        figures[key] = _in_checkout(figures[key])
    return dict(figures, seconds=round(seconds, 1), met=True)


def _timing_build(board, device, seed, spec, build_dir, placed_from=None):
    """One build of a timing record, in a pool's worker: the whole flow, or (``placed_from``,
    the figures of the same board's build with another seed) only nextpnr and ecppack again
    on that build's netlist. A missed clock is a figure (``met`` false), not an error. A stop
    (the pool terminating the worker) ends it quietly, after its tools are stopped."""
    from evohw.sim.toolchain.bitstream import (
        BitstreamResult,
        TimingNotMet,
        build_bitstream,
        place_again,
    )
    t0 = time.perf_counter()
    try:
        if placed_from is None:
            r = build_bitstream(device, board=board, seed=seed, spec=spec, build_dir=build_dir)
        else:
            first = BitstreamResult(**{k: v for k, v in placed_from.items()
                                       if k not in ("seconds", "met", "placed_from")})
            first.build_dir = SOURCE_CHECKOUT / first.build_dir \
                if not Path(first.build_dir).is_absolute() else Path(first.build_dir)
            r = place_again(first, seed, build_dir, vfpga=spec.vfpga)
    except TimingNotMet as missed:
        return dict(board=board, device=device, seed=seed, fmax_mhz=missed.fmax_mhz,
                    target_mhz=missed.target_mhz, critical_path=missed.critical_path,
                    met=False, build_dir=_in_checkout(build_dir),
                    seconds=round(time.perf_counter() - t0, 1))
    except KeyboardInterrupt:
        raise SystemExit(130) from None
    figures = _bitstream_figures(r, time.perf_counter() - t0)
    if placed_from is not None:
        figures["placed_from"] = placed_from["build_dir"]
    return figures


def _in_checkout(path):
    """``path`` relative to the source checkout when it is inside it."""
    path = Path(path)
    try:
        return str(path.relative_to(SOURCE_CHECKOUT))
    except ValueError:
        return str(path)


#: Placer seeds of the timing records (docs/board.md, Timing margin).
MARGIN_SEEDS = (1, 2, 3, 4, 5)
#: The least margin of the worst placer seed over the core's clock that a board offered by
#: default must keep (docs/board.md, Timing margin).
REQUIRED_MARGIN = 0.10


def _every_board_and_device():
    from evohw.hdl.board.targets import TARGETS
    return tuple((t.name, d) for t in TARGETS.values() for d in t.devices)


def _timing_over_seeds(name, builds, evaluation=None, vfpga=None):
    """The producer of a timing record: each ``(board, device)`` of ``builds()`` built over
    the placer seeds :data:`MARGIN_SEEDS`, its clock against the core's. Each board's first
    seed is a whole build; its other seeds place and route that build's netlist again
    (:func:`evohw.sim.toolchain.bitstream.place_again`). ``context.jobs`` builds run at once.
    A rerun at the same commit keeps the builds it has (their figures in the producer's
    folder) and makes the rest."""

    def produce(context):
        from multiprocessing import Pool

        from evohw.hdl.board.targets import get_target
        from evohw.sim.toolchain import bitstream as _flow     # imported before the workers fork
        options = {k: v for k, v in (("evaluation", evaluation), ("vfpga", vfpga)) if v}
        kept = context.folder(name)
        kept.mkdir(parents=True, exist_ok=True)
        boards = builds()
        jobs = max(1, context.jobs)
        said = "".join(f" --{k} {v}" for k, v in options.items())
        _say(context, f"evohw bitstream --board B --device D{said} --seed S for "
                      f"{len(boards)} boards and devices, S = "
                      f"{', '.join(map(str, MARGIN_SEEDS))} ({jobs} at a time)")

        def spec_of(board):
            return get_target(board).spec(**options)

        def where(board, device, seed):
            return _flow.default_build_dir(board, device, spec_of(board)) / f"seed{seed}"

        def kept_figures(board, device, seed):
            path = kept / f"{board}-{device}-seed{seed}.json"
            return json.loads(path.read_text()) if path.exists() else None

        def keep(figures):
            path = kept / f"{figures['board']}-{figures['device']}-seed{figures['seed']}.json"
            write_json_atomic(path, figures)
            _say(context, f"{figures['board']} {figures['device']} seed {figures['seed']}: "
                          f"{figures['fmax_mhz']:.2f} MHz"
                          f"{'' if figures['met'] else ' (MISSED)'}, "
                          f"{duration(figures['seconds'])}")
            return figures

        first_seed, *other_seeds = MARGIN_SEEDS
        results = {}
        # (leaving the block terminates the workers: a stop does not wait for their builds)
        with Pool(jobs) as pool:
            firsts = {}
            for board, device in boards:
                figures = kept_figures(board, device, first_seed)
                if figures is not None and figures["met"] and not (
                        SOURCE_CHECKOUT / figures["build_dir"]).exists():
                    figures = None                  # its netlist is gone: build it again
                firsts[board, device] = figures if figures is not None else pool.apply_async(
                    _timing_build, (board, device, first_seed, spec_of(board),
                                    where(board, device, first_seed)))
            pending, alike = [], []
            for (board, device), first in firsts.items():
                if not isinstance(first, dict):
                    first = keep(first.get())
                results[board, device, first_seed] = first
                die = get_target(board).same_die.get(device)
                if die and (board, die, first_seed) in results and _placed_alike(
                        first, results[board, die, first_seed]):
                    alike.append((board, device, die))   # its other seeds are its die's
                    continue
                for seed in other_seeds:
                    figures = kept_figures(board, device, seed)
                    if figures is not None:
                        results[board, device, seed] = figures
                    elif not first["met"]:          # no routed netlist to place again
                        pending.append(((board, device, seed), pool.apply_async(
                            _timing_build, (board, device, seed, spec_of(board),
                                            where(board, device, seed)))))
                    else:
                        pending.append(((board, device, seed), pool.apply_async(
                            _timing_build, (board, device, seed, spec_of(board),
                                            where(board, device, seed), first))))
            for key, build in pending:
                results[key] = keep(build.get())
        for board, device, die in alike:
            for seed in other_seeds:
                results[board, device, seed] = dict(results[board, die, seed], device=device,
                                                    placed_as=die, seconds=0.0)
        return _timing_tables(boards, results)

    return produce


def _placed_alike(a, b):
    """Whether two builds' placed and routed designs (their ``.config``) are the same but for
    the part's name: two sizes of one die (``BoardTarget.same_die``)."""
    from evohw.sim.toolchain.bitstream import bitstream_name

    def design(figures):
        config = f"{bitstream_name(figures['board'])}.config"
        return [line for line in (SOURCE_CHECKOUT / figures["build_dir"] / config).read_text()
                .splitlines() if not line.startswith((".device", ".comment Part:"))]
    return a["met"] and b["met"] and design(a) == design(b)


def _timing_tables(boards, results):
    """The timing record's tables: a row a board and device (its clock by seed, the worst and
    its margin), and the worst seed's critical path."""
    from evohw.hdl.board.targets import get_target
    rows, paths, raw = [], [], []
    for board, device in boards:
        seeds = [results[board, device, seed] for seed in MARGIN_SEEDS]
        raw += seeds
        worst = min(seeds, key=lambda f: f["fmax_mhz"])
        built = next((f for f in seeds if f.get("utilisation")), {"utilisation": {}})
        u = built["utilisation"]
        margin = worst["fmax_mhz"] / worst["target_mhz"] - 1
        rows.append([get_target(board).title, device,
                     *(_fmt(u.get(c, (0, 0))[0]) for c in ("TRELLIS_COMB", "TRELLIS_FF")),
                     ", ".join(f"{f['fmax_mhz']:.2f}" + ("" if f["met"] else " (missed)")
                               for f in seeds),
                     f"{worst['fmax_mhz']:.2f}", f"{worst['target_mhz']:g}",
                     f"{100 * margin:.0f} %"
                     + ("" if margin >= REQUIRED_MARGIN else " (below 10 %)")])
        path = worst.get("critical_path") or {}
        die = seeds[-1].get("placed_as")
        paths.append([get_target(board).title, device, worst["seed"],
                      f"{path.get('ns', 0):.2f}", f"{path.get('routing_ns', 0):.2f}",
                      path.get("logic_levels", "–"), f"`{path.get('from', '–')}`",
                      f"`{path.get('to', '–')}`",
                      f"seed 1: {duration(seeds[0]['seconds'])}; seeds 2-5 placed as the "
                      f"{die} (the same die, the same seed 1 placement)" if die else
                      duration(statistics.median(f["seconds"] for f in seeds))])
    columns = ["board", "device", "logic cells", "flip-flops",
               "clock by placer seed 1-5 (MHz)", "worst (MHz)", "required (MHz)",
               "margin of the worst"]
    path_columns = ["board", "device", "worst seed", "critical path (ns)", "of it routing (ns)",
                    "logic levels", "from", "to", "build (median)"]
    return dict(tables=[dict(columns=columns, rows=rows),
                        dict(columns=path_columns, rows=paths)], figures=raw)


def _say(context, text):
    if context.console is not None:
        context.console.print(f"  {text}")


#: The code of the experiments, the bitstreams and the peers' sweeps (Result.code, .files).
_EXPERIMENT = ("evohw.host.lab.studies.experiment",)
_BITSTREAM = ("evohw.sim.toolchain.bitstream",)
_PEERS = ("evohw.host.lab.sweeps.sweep", "evohw.host.lab.studies.peers_comparison")
_PEER_FILES = ("docs/peers/*.toml", "evohw/host/lab/peers/*.py", "evohw/host/lab/sweeps/*.py")
#: The make targets' times measure everything: the package, the tests and the build files.
_EVERYTHING = ("Makefile", "pyproject.toml", ".ci/run", "tests/*", "evohw/*")

_RESULTS = (
    Result("freeroll", "evohw freeroll; evohw freeroll --calibration trace",
           ("beam", "sensors", "thesis"), _freeroll, code=("evohw.sim.beam.model",),
           about="thesis Table 9-3 beside the model's free roll"),
    Result("table-9-4", "python -m evohw.sim.beam.calibrate (both calibrations)",
           ("beam", "sensors", "thesis"), _table_9_4, code=("evohw.sim.beam.calibrate",),
           about="thesis Table 9-4 beside the model's trace with the motor held"),
    Result("ch9-generations", "python -m evohw.host.lab.studies.thesis_figures ch9 --runs 30 "
           "(under each calibration, at most 2,000,000 generations)", (*EVOLUTION, "thesis"),
           _ch9_generations, code=("evohw.host.lab.studies.thesis_figures",),
           about="the ch.9 evolution's generations to 300 s over 30 seeds, beside the thesis'"),
    Result("table-7-4", "python -m evohw.host.lab.studies.thesis_figures table-7-4 --runs 10",
           ("beam", "sensors", "ga", "thesis"), _table_7_4, quick=False,
           code=("evohw.host.lab.studies.thesis_figures",),
           about="thesis Table 7-4 beside evohw's lookup tables, 10 seeds a cell"),
    Result("ch8-generations", "python -m evohw.host.lab.studies.ch8_generations", EVOLUTION,
           _ch8_generations, code=("evohw.host.lab.studies.ch8_generations",),
           about="the ch.8 task: random circuits and tables that solve it, the GA's generations"),
    Result("study", "evohw sweep docs/study/open-questions.toml --seeds 1..30; python -m "
           "evohw.host.lab.studies.open_questions", EVOLUTION, _open_questions("evolution"),
           quick=False, calibration="evolution",
           code=("evohw.host.lab.studies.open_questions", "evohw.host.lab.sweeps.runners"),
           files=(STUDY_SWEEP,), about="the thesis' open questions, 30 seeds a variant"),
    Result("study-trace", "evohw sweep docs/study/open-questions.toml --seeds 1..30 --set "
           "calibration=trace; python -m evohw.host.lab.studies.open_questions", EVOLUTION,
           _open_questions("trace"), quick=False, calibration="trace",
           code=("evohw.host.lab.studies.open_questions", "evohw.host.lab.sweeps.runners"),
           files=(STUDY_SWEEP,), about="the same under the trace calibration"),
    Result("experiment-ch9", "evohw experiment ch9 --runs 10", EVOLUTION,
           _experiment("ch9", 10, plots={"fitness_vs_generation.png":
                                         "experiment_ch9_generations.png",
                                         "fitness_vs_time.png": "experiment_ch9_time.png"}),
           about="the ch.9 evolution over 10 seeds, fast engine",
           code=_EXPERIMENT),
    Result("experiment-fixed-vs-reducing", "evohw experiment fixed-vs-reducing --runs 5",
           EVOLUTION, _experiment("fixed-vs-reducing", 5), about="fixed vs reducing layer",
           code=_EXPERIMENT),
    Result("experiment-ch8-1ms", "evohw experiment ch8-1ms --runs 10", EVOLUTION,
           _experiment("ch8-1ms", 10), about="the ch.8 system, a pulse every 1 ms",
           code=_EXPERIMENT),
    Result("experiment-ch8-2ms", "evohw experiment ch8-2ms --runs 10", EVOLUTION,
           _experiment("ch8-2ms", 10), about="the ch.8 system, a pulse every 2 ms",
           code=_EXPERIMENT),
    Result("make-sim", "make sim", EVOLUTION, _make_sim,
           about="the ch.9 system's Verilog with the incremental evaluation unit, Verilated, "
                 "seed 1; seeds 1-30 on the fast engine",
           code=("evohw.host.cli", "evohw.host.commands.evolve", "evohw.sim.engine.compiled")),
    Result("bench-engine-quick", "evohw bench --quick engine", EVOLUTION,
           _bench("engine", True), about="fast engine, seeds 1-5"),
    Result("bench-vfpga", "evohw bench vfpga", ("vfpga", "sensors"), _bench("vfpga", False),
           about="vFPGA model speeds"),
    Result("bench-task", "evohw bench --quick task", EVOLUTION, _bench("task", True)),
    Result("bench-systems-quick", "evohw bench --quick systems", EVOLUTION,
           _bench("systems", True), about="hardware vs software simulation"),
    Result("bench-lut-quick", "evohw bench --quick lut", ("beam", "sensors"),
           _bench("lut", True)),
    Result("bench-faults", "evohw bench --quick faults", EVOLUTION, _bench("faults", True),
           code=("evohw.host.lab.benchmarks.faults", "evohw.host.cli", "evohw.host.commands.vfpga")),
    Result("bench-board-quick", "evohw bench --quick board", (*EVOLUTION, "board"),
           _bench("board", True), about="the simulated board, seed 1"),
    # The full set: minutes to hours each.
    Result("bench-engine", "evohw bench engine", EVOLUTION, _bench("engine", False),
           quick=False, about="fast engine, seeds 1-10"),
    Result("bench-systems", "evohw bench systems", EVOLUTION, _bench("systems", False),
           quick=False),
    Result("bench-beam", "evohw bench beam", ("beam", "sensors"), _bench("beam", False),
           quick=False),
    Result("bench-lut", "evohw bench lut", ("beam", "sensors"), _bench("lut", False),
           quick=False),
    Result("bench-board", "evohw bench board", (*EVOLUTION, "board"), _bench("board", False),
           quick=False, about="the simulated board, seeds 1-10, both calibrations"),
    Result("bench-evaluation", "evohw bench evaluation", EVOLUTION, _bench("evaluation", False),
           quick=False, about="the control program on the Verilated ch.9 system, seeds 1-10, "
                              "incremental against plain",
           files=("docs/results/bench-board.json",)),
    Result("lut-runs", "evohw lut --plant beam --speeds S --pulse-ms P --seed 1 --runs 5 "
           "[--spread 6 | --start hardware]", ("beam", "sensors"), _lut_runs, quick=False,
           about="the ch. 7 lookup-table GA on the beam, 11 cases",
           code=("evohw.host.cli", "evohw.host.commands.lut")),
    Result("tables-vs-vfpgas", "evohw lut ... --seed 1; evohw experiment ch9 / "
           "fixed-vs-reducing; compare_tables", EVOLUTION, _tables_vs_vfpgas, quick=False,
           about="lookup tables and vFPGAs on both tasks",
           code=("evohw.sim.beam.reference", "evohw.sim.lut.beam", "evohw.sim.lut.tables", *_EXPERIMENT)),
    Result("synth", "make synth", EVOLUTION, _synth, quick=False,
           code=("evohw.sim.toolchain.synth",)),
    Result("bitstreams", "evohw bitstream --board B --device D --seed S (every board and "
           "device, S = 1..5)", (*EVOLUTION, "board"),
           _timing_over_seeds("bitstreams", _every_board_and_device), quick=False,
           about="every board's default bitstream over five placer seeds: utilisation, the "
                 "clock nextpnr achieves and its margin",
           code=_BITSTREAM),
    Result("bitstream-margin", "evohw bitstream --evaluation plain --vfpga pipelined --seed S "
           "(S = 1..5)", (*EVOLUTION, "board"),
           _timing_over_seeds("bitstream-margin", lambda: (("ulx3s", "85F"),),
                              evaluation="plain", vfpga="pipelined"),
           quick=False,
           about="the ULX3S-85F board with the pipelined vFPGA over five placer seeds",
           code=_BITSTREAM),
    Result("bitstream-margin-combinational", "evohw bitstream --vfpga combinational --seed S "
           "(S = 1..5)", (*EVOLUTION, "board"),
           _timing_over_seeds("bitstream-margin-combinational", lambda: (("ulx3s", "85F"),),
                              vfpga="combinational"),
           quick=False, about="the ULX3S-85F board with the combinational vFPGA (a step every "
                              "clock) over five placer seeds",
           code=_BITSTREAM),
    Result("bench-board-time", "evohw bench board-time", (*EVOLUTION, "board", "thesis"),
           _bench("board-time", False), quick=False,
           about="the default board's time to 300 s at its clock: seed 1 and the median of "
                 "seeds 1-10"),
    Result("bench-board-variants", "evohw bench board-variants", (*EVOLUTION, "board"),
           _bench("board-variants", False), quick=False,
           about="the two-stage board's clocks against the combinational board's"),
    Result("make-targets", "make setup; make sim; make check; make test; make test-gates; "
           "make bench BENCH_ARGS=--quick (a fresh clone)", EVOLUTION, _make_targets, quick=False,
           about="the make targets' times on a fresh clone of the commit",
           code=("evohw.host.cli",), files=_EVERYTHING),
    Result("bench-view", "evohw bench view", ("systems",), _bench("view", False), quick=False,
           about="a 5-million-generation run's records and its page in Chromium",
           files=("evohw/host/view/static/*",)),
    Result("bench-coldstart", "evohw bench coldstart", EVOLUTION, _bench("coldstart", False),
           quick=False, about="a new user's first run on a fresh clone, after make setup",
           code=("evohw.host.lab.benchmarks.coldstart", "evohw.host.cli", "evohw.host.commands.evolve")),
    Result("bench-netlist", "evohw bench netlist", (*EVOLUTION, "board"),
           _bench("netlist", False), quick=False,
           about="the gate-level board's flow and clock rate against the RTL board's"),
    Result("vfpga-study", "evohw vfpga study --runs 10", EVOLUTION, _study(1), quick=False,
           code=("evohw.host.lab.studies.robustness",)),
    Result("peers-tuning", "evohw sweep docs/peers/gp-tuning.toml; evohw sweep "
           "docs/peers/tuning.toml (seeds 1-3, 30,000 evaluations)", EVOLUTION, _peers_tuning,
           quick=False, about="every peer's example settings against one change of each main "
                              "parameter",
           code=_PEERS, files=_PEER_FILES),
    Result("peers-comparison", "evohw sweep docs/peers/{defaults,slow,one-plus-one,tuned,"
           "hardware-ga}.toml --seeds 1..30; python -m evohw.host.lab.studies.peers_comparison",
           EVOLUTION, _peers_comparison("evolution", "comparison",
                                        "ch.9 task to 300 s, STEP 1,250, evolution"),
           quick=False, about="every peer and hardware-GA method, 30 seeds, evolution",
           code=_PEERS, files=_PEER_FILES),
    Result("peers-comparison-trace", "evohw sweep docs/peers/{defaults,slow,one-plus-one,"
           "tuned,hardware-ga}.toml --seeds 1..30 --set calibration=trace; python -m "
           "evohw.host.lab.studies.peers_comparison", EVOLUTION,
           _peers_comparison("trace", "comparison-trace",
                             "ch.9 task to 300 s, STEP 1,250, trace"),
           quick=False, about="every peer and hardware-GA method, 30 seeds, trace",
           calibration="trace",
           code=_PEERS, files=_PEER_FILES),
    Result("vfpga-study-k4", "evohw vfpga study --runs 10 --faults-per-evaluation 4",
           EVOLUTION, _study(4), quick=False,
           code=("evohw.host.lab.studies.robustness",)),
)

#: name -> Result, in the order ``evohw results`` runs them.
RESULTS = {r.name: r for r in _RESULTS}
#: The quick set (``make results``): minutes in all on one core.
QUICK = tuple(r.name for r in _RESULTS if r.quick)

def duration(seconds):
    """A duration as a caption says it: 7.3 s, 18 min 28 s, 2 h 15 min."""
    if seconds < 90:
        return f"{seconds:.1f} s"
    minutes, s = divmod(round(seconds), 60)
    return f"{minutes} min {s} s" if minutes < 60 else f"{minutes // 60} h {minutes % 60} min"
