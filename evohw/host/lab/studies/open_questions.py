"""The report of the open-questions study (docs/study.md): a sweep of the ch.9 task's
controllers and GAs (``docs/study/open-questions.toml``), drawn as ECDFs of evaluations and
wall time to success, one plot per STEP, and a table.

    evohw sweep docs/study/open-questions.toml --out runs/study
    python -m evohw.host.lab.studies.open_questions runs/study --docs docs/study

Evaluations, not generations, are what the two GAs are compared by: a hardware-GA generation is
one evaluation, a software-GA generation 50 (its children).
"""

import argparse
import statistics
from pathlib import Path

from evohw.host.lab.stats import mann_whitney
from evohw.host.plots.ecdf import plot_ecdf
from evohw.host.lab.sweeps.sweep import parse_seeds, read_results

__all__ = ["study_rows", "study_markdown", "comparisons", "write_report", "main"]

#: (label of a, label of b): the questions the study answers, at each STEP
QUESTIONS = (("fixed, hardware GA", "reducing, hardware GA"),
             ("ram-table, hardware GA", "reducing, hardware GA"),
             ("reducing, software GA", "reducing, hardware GA"),
             # does the hardware GA beat drawing controllers at random?
             ("ram-table, random search", "ram-table, hardware GA"),
             ("fixed, random search", "fixed, hardware GA"),
             ("reducing, random search", "reducing, hardware GA"))

_DEFAULT_STEP = 1250


#: runner -> the method's name in the labels
_METHODS = {"software-ga": "software GA", "random-search": "random search"}


def _label(variant):
    options = variant["options"]
    method = _METHODS.get(variant["runner"], "hardware GA")
    return f"{options.get('controller', 'reducing')}, {method}"


def study_rows(out, seeds=None):
    """One row per variant: its label, STEP, runs, successes, and the evaluations and wall
    seconds of the successful runs (of ``seeds`` only, if given)."""
    manifest, results = read_results(out)
    rows = []
    for name, variant in manifest["config"]["variants"].items():
        mine = {s: r for s, r in results[name].items() if seeds is None or s in seeds}
        results[name] = mine
        runs = [r for r in mine.values() if r is not None]
        done = [r for r in runs if r["success"]]
        rows.append(dict(name=name, label=_label(variant),
                         step=variant["options"].get("step", _DEFAULT_STEP),
                         runs=len(runs), planned=len(results[name]), successes=len(done),
                         evaluations=sorted(r["evaluations"] for r in done),
                         # every run, a failure as never (for the rank test)
                         evaluations_all=[r["evaluations"] if r["success"] else float("inf")
                                          for r in runs],
                         generations=sorted(r["generations"] for r in done),
                         wall_s=sorted(r["wall_s"] for r in done),
                         best_ms=[r["best_fitness_ms"] for r in runs],
                         # random search: the share of random controllers that reach the
                         # target (successes over every draw, the geometric count's estimate)
                         share=(len(done) / max(1, sum(r["evaluations"] for r in runs))
                                if variant["runner"] == "random-search" else None)))
    return rows


def _stats(values, spec):
    if not values:
        return "-", "-", "-"
    return (format(statistics.median(values), spec), format(statistics.fmean(values), spec),
            f"{format(values[0], spec)} - {format(values[-1], spec)}")


def study_markdown(rows):
    lines = ["| STEP | controller, method | success | evaluations to success: median / mean / "
             "range | wall s to success: median / mean |", "|---|---|---|---|---|"]
    for r in sorted(rows, key=lambda r: (r["step"], r["name"])):
        med, mean, rng = _stats(r["evaluations"], ",.0f")
        wmed, wmean, _ = _stats(r["wall_s"], ".2f")
        runs = f"{r['runs']}" + (f" of {r['planned']}" if r["runs"] < r["planned"] else "")
        share = "" if r.get("share") is None else \
            f" (share of random controllers reaching the target: {r['share']:.2e})"
        lines.append(f"| {r['step']:,} | {r['label']}{share} | {r['successes']}/{runs} | "
                     f"{med} / {mean} / {rng} | {wmed} / {wmean} |")
    return "\n".join(lines) + "\n"


def comparisons(rows):
    """Mann-Whitney tests of evaluations to success (a failure ranks last) for
    :data:`QUESTIONS` at each STEP: ``[(step, a, b, test dict, median a / median b)]``."""
    found = []
    for step in sorted({r["step"] for r in rows}):
        by_label = {r["label"]: r for r in rows if r["step"] == step}
        for a, b in QUESTIONS:
            if a in by_label and b in by_label:
                ra, rb = by_label[a], by_label[b]
                test = mann_whitney(ra["evaluations_all"], rb["evaluations_all"])
                ratio = (statistics.median(ra["evaluations_all"])
                         / statistics.median(rb["evaluations_all"]))
                found.append((step, a, b, test, ratio))
    return found


def comparisons_markdown(found):
    lines = ["| STEP | a | b | median evaluations a / b | P(a needs more than b) | p |",
             "|---|---|---|---|---|---|"]
    for step, a, b, test, ratio in found:
        # the Monte Carlo test's floor: no permutation as extreme as the observed one
        p = "< 2e-5" if test["p"] < 2e-5 else f"{test['p']:.2g}"
        lines.append(f"| {step:,} | {a} | {b} | {ratio:.2f} | {test['effect']:.2f} | {p} |")
    return "\n".join(lines) + "\n"


def write_report(out, docs, seeds=None, suffix=""):
    """ECDF plots (evaluations, wall time; one per STEP) and ``study.md`` into ``docs`` (of
    ``seeds`` only, if given; ``suffix`` after each file's stem, "-trace" for the other
    calibration's); returns the paths written."""
    docs = Path(docs)
    docs.mkdir(parents=True, exist_ok=True)
    rows = study_rows(out, seeds)
    paths = []
    for step in sorted({r["step"] for r in rows}):
        mine = [r for r in rows if r["step"] == step]
        for key, xlabel, stem in (("evaluations", "evaluations (fitness evaluations)",
                                   "evaluations"),
                                  ("wall_s", "wall seconds (this machine, one core)", "wall")):
            series = {r["label"]: (r[key], r["runs"]) for r in mine}
            paths.append(plot_ecdf(docs / f"ecdf-{stem}-step{step}{suffix}.png", series,
                                   xlabel=xlabel,
                                   title=f"ch.9 task to 300 s, STEP {step:,}"))
    table = docs / f"study{suffix}.md"
    table.write_text(study_markdown(rows) + "\n" + comparisons_markdown(comparisons(rows)))
    paths.append(table)
    return paths


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m evohw.host.lab.studies.open_questions",
                                     description=__doc__.split("\n")[0])
    parser.add_argument("sweep", type=Path, help="the study's sweep directory")
    parser.add_argument("--docs", type=Path, default=Path("docs/study"),
                        help="where the plots and the table go (default docs/study)")
    parser.add_argument("--seeds", type=parse_seeds,
                        help="only these seeds' runs (1..30, 1,2,5): a sweep run further for "
                             "some variants is compared on the seeds every variant has")
    args = parser.parse_args(argv)
    for path in write_report(args.sweep, args.docs, args.seeds):
        print(path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
