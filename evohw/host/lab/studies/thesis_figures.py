"""evohw's side of the thesis' published figures (docs/thesis-figures.md).

* :func:`table_7_4` - thesis Table 7-4, the lookup-table beam: for each (pulse, speeds) cell the
  software GA's runs of ``evohw lut --plant beam --speeds S --pulse-ms P --seed SEED --runs N``
  (the same seeds, so the same runs), read under the thesis' rule: the GA loops while the best
  summed fitness is below 300 s, so a run's "generations" is the first generation whose best
  table holds 300 s summed over the 7 starts. :func:`lut_cell_from_runs` reads the same figures
  from the run directories that ``evohw lut`` wrote.
* :func:`ch9_generations` - the ch.9 hardware evolution on the fast engine: generations to 300 s
  over seeds (``evohw evolve --system ch9 --engine fast --seed N``).

``python -m evohw.host.lab.studies.thesis_figures [table-7-4|ch9] [--runs N] ...`` prints them as
the doc's Markdown tables.
"""

import argparse
import statistics
import sys
import time

import numpy as np

from evohw.host.lab.swga.lut_runs import make_task, run_one
from evohw.host.records.record import RunRecord
from evohw.params.beam import CALIBRATIONS
from evohw.params.systems import system_spec
from evohw.params.thesis import CH9_GENERATIONS, TABLE_7_4
from evohw.sim.engine.compiled import CompiledEvolution

__all__ = ["THESIS_TARGET_S", "read_history", "lut_cell", "lut_cell_from_runs", "table_7_4",
           "table_7_4_markdown", "ch9_generations", "ch9_markdown", "main"]

#: The thesis' GA loop ran while the best summed fitness was below this (s).
THESIS_TARGET_S = 300.0


def read_history(history, target_s=THESIS_TARGET_S):
    """One run's figures from its per-generation log (entries ``generation, best_s, mean_s,
    wall_s``): under the thesis' rule (``reached``: whether the best summed fitness reached
    ``target_s``; ``generation``, ``best_s``, ``mean_s`` and ``wall_s`` at the first generation
    that did, else at the run's last) and at the run's own end (``final_*``)."""
    hit = next((e for e in history if e["best_s"] >= target_s), None)
    at = hit if hit is not None else history[-1]
    last = history[-1]
    return dict(reached=hit is not None, generation=at["generation"], best_s=at["best_s"],
                mean_s=at["mean_s"], wall_s=at["wall_s"], final_generation=last["generation"],
                final_best_s=last["best_s"], final_wall_s=last["wall_s"])


def _summarise(speeds, pulse_ms, runs, generations_cap):
    reached = [r for r in runs if r["reached"]]
    solved = [r for r in runs if r["evohw_success"]]

    def mean(key, rows):
        return statistics.fmean(r[key] for r in rows) if rows else None
    return dict(speeds=speeds, pulse_ms=pulse_ms, runs=len(runs), reached=len(reached),
                generations_cap=generations_cap,
                generations_mean=mean("generation", reached),
                best_s_mean=mean("best_s", runs), mean_s_mean=mean("mean_s", runs),
                wall_s_mean=mean("wall_s", reached),
                final_best_s_mean=mean("final_best_s", runs),
                final_wall_s_mean=mean("final_wall_s", runs),
                cpu_s_mean=mean("cpu_s", reached) if all("cpu_s" in r for r in runs) else None,
                final_cpu_s_mean=(mean("final_cpu_s", runs)
                                  if all("final_cpu_s" in r for r in runs) else None),
                evohw_solved=sum(r["evohw_success"] for r in runs),
                evohw_generations_mean=mean("final_generation", solved),
                evohw_wall_s_mean=mean("final_wall_s", solved),
                per_run=runs, thesis=TABLE_7_4.get((pulse_ms, speeds)))


def lut_cell(speeds, pulse_ms, runs, seed=1, generations=500, calibration=None):
    """Table 7-4's figures of one cell from ``runs`` GA runs (seeds ``seed`` ... ``seed + runs
    - 1``, at most ``generations`` bred generations each; evohw's own stop rule, every
    catchable start held, ends a run as ``evohw lut`` does). Returns a dict: ``reached`` (runs
    whose best reached 300 s), ``generations_mean``, ``wall_s_mean`` and ``cpu_s_mean`` (over
    those runs, at the first generation at 300 s; CPU time is what the tables compare, since
    wall time depends on what else the machine runs), ``best_s_mean`` and ``mean_s_mean``
    (best and population-mean fitness at that generation, or at the run's end when it never
    got there, over all runs), ``final_best_s_mean``, ``evohw_solved`` (runs solved under
    evohw's rule) with ``evohw_generations_mean`` and ``evohw_wall_s_mean`` over those runs,
    ``per_run``."""
    task, ga = make_task("beam", speeds=speeds, pulse_ms=pulse_ms, calibration=calibration)
    ga = ga.with_(generations=generations)
    task.evaluate(np.zeros((1, *task.shape), np.uint8))      # load the compiled kernels first
    rows = []
    for k in range(runs):
        t0 = time.process_time()
        summary = run_one(task, ga, seed + k, None, plots=False)
        cpu = time.process_time() - t0
        row = dict(read_history(summary["history"]), seed=seed + k,
                   evohw_success=summary["success"], final_cpu_s=cpu)
        # CPU time to the thesis' stop: the run's CPU time in the share of its wall time.
        share = row["wall_s"] / row["final_wall_s"] if row["final_wall_s"] > 0 else 1.0
        row["cpu_s"] = cpu * min(share, 1.0)
        rows.append(row)
    return _summarise(speeds, pulse_ms, rows, generations)


def lut_cell_from_runs(set_dir):
    """:func:`lut_cell`'s figures from a run set directory written by ``evohw lut --plant beam
    ... --out DIR``."""
    record = RunRecord.open(set_dir)
    config = record.config["config"]
    rows = []
    for seed in config["seeds"]:
        run = RunRecord.open(record.dir / f"s{seed}")
        rows.append(dict(read_history(run.read_log()), seed=seed,
                         evohw_success=bool(run.summary()["success"])))
    return _summarise(config["speeds"], config["pulse_ms"], rows,
                      config["ga"]["generations"])


def table_7_4(runs=10, seed=1, generations=500, cells=None, runs_for=None, on_cell=None,
              calibration=None):
    """Every cell of Table 7-4 (or ``cells``, a list of (pulse ms, speeds)); ``runs_for`` maps a
    cell to its own number of runs. Returns the :func:`lut_cell` dicts, with ``cpu_s``."""
    out = []
    for pulse_ms, speeds in cells or TABLE_7_4:
        n = (runs_for or {}).get((pulse_ms, speeds), runs)
        t0 = time.process_time()
        cell = lut_cell(speeds, pulse_ms, n, seed=seed, generations=generations,
                        calibration=calibration)
        cell["cpu_s"] = time.process_time() - t0
        out.append(cell)
        if on_cell is not None:
            on_cell(cell)
    return out


def _num(value, digits=0):
    return "–" if value is None else f"{value:,.{digits}f}"


def table_7_4_markdown(cells):
    """The comparison as a Markdown table: the thesis' figures beside evohw's. evohw's
    generations and time to 300 s are means over the runs that got there; where none did, the
    time is the mean time to the runs' own stop (marked *). evohw's time is CPU time where it
    was measured (:func:`lut_cell`), else wall time (:func:`lut_cell_from_runs`). The
    per-generation speed-up compares the time per generation on the same basis."""
    lines = ["| pulse | speeds | thesis: generations to 300 s / mean fitness (ms) / time (s) | "
             "evohw: runs reaching 300 s | generations to 300 s (mean) | solved, evohw's rule "
             "(generations, mean) | best at stop (ms, mean) | population mean at stop (ms) | "
             "time (CPU s, mean) | speed-up in time | speed-up per generation |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for c in cells:
        gens, fit, secs = c["thesis"]
        cpu = c.get("cpu_s_mean") is not None or c.get("final_cpu_s_mean") is not None
        if c["reached"]:
            wall, per = c["cpu_s_mean" if cpu else "wall_s_mean"], c["generations_mean"]
            time_cell, speedup = f"{wall:,.2f}", f"{secs / wall:,.0f}×"
        else:
            rows = c["per_run"]
            wall = c["final_cpu_s_mean" if cpu else "final_wall_s_mean"]
            per = statistics.fmean(r["final_generation"] for r in rows)
            time_cell, speedup = f"{wall:,.2f}*", "–"
        per_gen = "–" if not per else f"{(secs / gens) / (wall / per):,.0f}×"
        lines.append(
            f"| {c['pulse_ms']} ms | {c['speeds']} | {gens:,} / {fit:,} / {secs:,} | "
            f"{c['reached']}/{c['runs']} | {_num(c['generations_mean'], 1)} | "
            f"{c['evohw_solved']}/{c['runs']} ({_num(c['evohw_generations_mean'], 1)}) | "
            f"{_num(c['best_s_mean'] * 1000)} | {_num(c['mean_s_mean'] * 1000)} | "
            f"{time_cell} | {speedup} | {per_gen} |")
    return "\n".join(lines)


def ch9_generations(seeds, max_generations=5_000_000, calibration=None):
    """Generations to 300 s of the ch.9 system on the fast engine for each seed (the same as
    ``evohw evolve --system ch9 --engine fast --seed N``); a dict with ``generations`` (per
    seed, None for a run that did not get there), ``median``, ``mean``, ``min``, ``max``,
    ``wall_s``."""
    gens, t0 = {}, time.perf_counter()
    for seed in seeds:
        engine = CompiledEvolution(system_spec(calibration=calibration), seed)
        engine.run(max_generations)
        gens[seed] = engine.generation if engine.success else None
    ok = [g for g in gens.values() if g is not None]
    return dict(generations=gens, runs=len(gens), successes=len(ok),
                median=statistics.median(ok) if ok else None,
                mean=statistics.fmean(ok) if ok else None, min=min(ok, default=None),
                max=max(ok, default=None), wall_s=time.perf_counter() - t0,
                thesis_mean=CH9_GENERATIONS)


def ch9_markdown(stats):
    q = statistics.quantiles([g for g in stats["generations"].values() if g is not None], n=4)
    return "\n".join([
        "| figure | thesis | evohw (fast engine) |", "|---|---|---|",
        f"| runs reaching 300 s | | {stats['successes']}/{stats['runs']} |",
        f"| generations to 300 s, mean | about {stats['thesis_mean']:,} | {stats['mean']:,.0f} |",
        f"| median | | {stats['median']:,.0f} |",
        f"| q1 / q3 | | {q[0]:,.0f} / {q[2]:,.0f} |",
        f"| range | | {stats['min']:,} … {stats['max']:,} |"])


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m evohw.host.lab.studies.thesis_figures",
                                     description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("figure", choices=("table-7-4", "ch9"))
    parser.add_argument("--runs", type=int, default=10, help="runs (seeds) per cell / for ch9")
    parser.add_argument("--seed", type=int, default=1, help="first seed")
    parser.add_argument("--generations", type=int, default=500,
                        help="table-7-4: bred generations at most per run")
    parser.add_argument("--calibration", choices=tuple(CALIBRATIONS),
                        help="the named beam constants (default: the default calibration)")
    parser.add_argument("--cell", action="append", default=[], metavar="PULSE:SPEEDS",
                        help="table-7-4: only these cells, e.g. 4:2 (repeatable)")
    args = parser.parse_args(argv)
    if args.figure == "ch9":
        stats = ch9_generations(range(args.seed, args.seed + args.runs),
                                calibration=args.calibration)
        print(ch9_markdown(stats))
        return 0
    cells = [tuple(int(v) for v in c.split(":")) for c in args.cell] or None
    done = table_7_4(args.runs, args.seed, args.generations, cells,
                     calibration=args.calibration,
                     on_cell=lambda c: print(f"{c['pulse_ms']} ms, {c['speeds']} speeds: "
                                             f"{c['cpu_s']:.0f} s CPU", file=sys.stderr))
    print(table_7_4_markdown(done))
    return 0


if __name__ == "__main__":
    sys.exit(main())
