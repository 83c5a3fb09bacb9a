"""The peers' comparison (docs/peers.md): sweeps of peers and of the study's hardware-GA
methods, drawn as ECDFs of evaluations to the target within the budget (two figures: the
hardware GA's representations, the table and circuits; the easier ones), and a table of
success within the budget, evaluations (median, q1-q3, a run that failed counted as beyond the
budget) and wall time per run.

    python -m evohw.host.lab.studies.peers_comparison runs/peers runs/peers-slow --study runs/peers-hw \\
        --docs docs/peers

The study's sweeps are read by :func:`evohw.host.lab.studies.open_questions.study_rows` (its labels
and evaluations) and drawn by the study's :func:`evohw.host.plots.ecdf.plot_ecdf`. A
hardware-GA run goes on until it succeeds; here a run that needed more than the budget counts
as not within it, as a peer's run that spent the budget does."""

import argparse
import statistics
from pathlib import Path

import numpy as np

from evohw.host.lab.peers.common import BUDGET, PLANT_OPTIONS
from evohw.host.plots.ecdf import plot_ecdf
from evohw.host.plots.figures import plt
from evohw.host.lab.studies.open_questions import study_rows
from evohw.host.lab.stats import mann_whitney
from evohw.host.lab.sweeps.sweep import parse_seeds, read_results

__all__ = ["peer_rows", "hardware_rows", "comparison_rows", "method_table", "questions_table",
           "table_markdown", "write_report", "main"]

#: a peer sweep's runner (and its options) -> the label of its curve: method, what it searches
_PEER_LABELS = {
    "deap-ga": "DEAP GA, table",
    "deap-1+1": "DEAP (1+1) EA, reducing layer",
    "cma-es": "CMA-ES, threshold unit (one-hot)",
    "sep-cma": "sep-CMA-ES, table logits",
    "neat": "NEAT, ordinal bins",
    "deap-gp": "tree GP, Boolean circuit",
    ("random-linear", "one-hot"): "random threshold units (one-hot)",
    ("random-linear", "bins"): "random threshold units (ordinal bins)",
    "random-search": "random tables",
}
#: (a, b): the comparisons the table answers, each within one representation or against its
#: own random baseline
QUESTIONS = (("sep-CMA-ES, table logits", "hardware GA, RAM table"),
             ("DEAP GA, table", "hardware GA, RAM table"),
             ("random tables", "hardware GA, RAM table"),
             ("DEAP (1+1) EA, reducing layer", "hardware GA, reducing layer"),
             ("tree GP, Boolean circuit", "hardware GA, reducing layer"),
             ("CMA-ES, threshold unit (one-hot)", "random threshold units (one-hot)"),
             ("NEAT, ordinal bins", "random threshold units (ordinal bins)"),
             # the tuned settings (docs/peers/tuned.toml): against their examples, and against
             # their examples' opponents
             ("sep-CMA-ES, table logits; popsize 100", "sep-CMA-ES, table logits"),
             ("DEAP GA, table; population 100", "DEAP GA, table"),
             ("CMA-ES, threshold unit (one-hot); popsize 50", "CMA-ES, threshold unit (one-hot)"),
             ("sep-CMA-ES, table logits; popsize 100", "hardware GA, RAM table"),
             ("DEAP GA, table; population 100", "hardware GA, RAM table"),
             ("CMA-ES, threshold unit (one-hot); popsize 50",
              "random threshold units (one-hot)"))
#: a runner's options that choose what it searches (part of its label), not how it searches
_REPRESENTATION_OPTIONS = ("inputs", "controller")
#: the labels of the representations easier than the hardware GA's (docs/peers.md)
_EASY = ("CMA-ES, threshold", "random threshold", "NEAT")
#: the study's labels (open_questions) -> the labels here
_STUDY_LABELS = {"reducing, hardware GA": "hardware GA, reducing layer",
                 "fixed, hardware GA": "hardware GA, fixed layer",
                 "ram-table, hardware GA": "hardware GA, RAM table",
                 "reducing, software GA": "ch.7 software GA, reducing layer"}


def _peer_label(variant):
    """The method and what it searches; a setting changed from the library's example (a tuned
    one, docs/peers/tuned.toml) follows, so that it is a curve of its own."""
    runner, options = variant["runner"], variant["options"]
    if runner == "random-linear":
        label = _PEER_LABELS[runner, options.get("inputs", "one-hot")]
    elif runner == "random-search":
        label = f"random {options.get('controller', 'reducing')} chromosomes".replace(
            "ram-table chromosomes", "tables")
    else:
        label = _PEER_LABELS.get(runner, runner)
    settings = [f"{k} {v}" for k, v in options.items()
                if k not in PLANT_OPTIONS and k not in _REPRESENTATION_OPTIONS]
    return label + "".join(f"; {s}" for s in settings)


def _row(label, name, evaluations, runs, wall_s, budget, source):
    """``evaluations``: of the runs that succeeded (at any count); ``runs``: every run."""
    within = sorted(e for e in evaluations if e <= budget)
    return dict(label=label, name=name, runs=runs, evaluations=within,
                # every run, one that failed within the budget as beyond it
                evaluations_all=within + [float("inf")] * (runs - len(within)),
                wall_s=sorted(wall_s), source=source)


def peer_rows(out, seeds=None, budget=BUDGET):
    """One row per variant of a peers sweep (of ``seeds`` only, if given)."""
    manifest, results = read_results(out)
    rows = []
    for name, variant in manifest["config"]["variants"].items():
        runs = [r for s, r in results[name].items()
                if r is not None and (seeds is None or s in seeds)]
        rows.append(_row(_peer_label(variant), name,
                         [r["evaluations"] for r in runs if r["success"]], len(runs),
                         [r["wall_s"] for r in runs], budget, str(out)))
    return rows


def hardware_rows(out, seeds=None, budget=BUDGET):
    """The study's methods in sweep ``out`` (docs/peers/hardware-ga.toml), through the study's
    own reading of them; wall time is of the runs to success (they all run until then)."""
    return [_row(_STUDY_LABELS.get(r["label"], r["label"]), r["name"], r["evaluations"],
                 r["runs"], r["wall_s"], budget, str(out))
            for r in study_rows(out, seeds) if r["step"] == 1250]


def _merge(rows):
    """One row per label: a method's seeds may be spread over sweeps (more seeds run later)."""
    merged = {}
    for r in rows:
        if r["label"] in merged:
            m = merged[r["label"]]
            m.update(runs=m["runs"] + r["runs"],
                     evaluations=sorted(m["evaluations"] + r["evaluations"]),
                     evaluations_all=sorted(m["evaluations_all"] + r["evaluations_all"]),
                     wall_s=sorted(m["wall_s"] + r["wall_s"]),
                     source=f"{m['source']}, {r['source']}")
        else:
            merged[r["label"]] = dict(r)
    return list(merged.values())


def _styles(labels):
    """A colour per method (its label without a setting), in order; a tuned setting's curve
    (``"<method>; <setting>"``) dashed in its example's colour, so the two read as a pair."""
    cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    colours, styles = {}, {}
    for label in labels:
        method, _, setting = label.partition("; ")
        colour = colours.setdefault(method, cycle[len(colours) % len(cycle)])
        styles[label] = dict(color=colour, ls="--" if setting else "-")
    return styles


def evaluations_summary(values):
    """``median (q1–q3)`` of evaluations to the target, a failure infinite (shown —)."""
    # the median as the study's (statistics.median); the quartiles of the runs' own values
    # (a failure is infinite, so no interpolation between it and a success)
    q1, q3 = np.percentile(np.asarray(values, float), [25, 75], method="inverted_cdf")
    median = statistics.median(values)

    def fmt(v):
        return "—" if np.isinf(v) else f"{v:,.0f}"
    return f"{fmt(median)} ({fmt(q1)}–{fmt(q3)})"


def wall_summary(wall_s, none="—"):
    """``median (max)`` of runs' wall seconds."""
    return f"{statistics.median(wall_s):.2f} ({max(wall_s):.2f})" if wall_s else none


def _order(row):
    """Fastest first: by median evaluations (a failure beyond the budget), then successes."""
    return (statistics.median(row["evaluations_all"]), -len(row["evaluations"]), row["label"])


def method_table(rows, budget=BUDGET):
    """``{"columns", "rows"}``: each method's success within ``budget``, evaluations to the
    target and wall time per run, fastest first."""
    return dict(columns=["method, what it searches", f"success within {budget:,}",
                         "evaluations to 300 s: median (q1–q3)",
                         "wall s per run: median (max)"],
                rows=[[r["label"], f"{len(r['evaluations'])}/{r['runs']}",
                       evaluations_summary(r["evaluations_all"]), wall_summary(r["wall_s"])]
                      for r in sorted(rows, key=_order)])


def questions_table(rows):
    """``{"columns", "rows"}``: two-sided Mann-Whitney tests of evaluations to the target (a
    failure ranks last, the study's :func:`evohw.host.lab.stats.mann_whitney`) for each of
    :data:`QUESTIONS` whose two methods are in ``rows``."""
    by_label = {r["label"]: r for r in rows}
    table = []
    for a, b in QUESTIONS:
        if a in by_label and b in by_label:
            ea, eb = by_label[a]["evaluations_all"], by_label[b]["evaluations_all"]
            test = mann_whitney(ea, eb)
            ratio = statistics.median(ea) / statistics.median(eb)
            p = "< 2e-5" if test["p"] < 2e-5 else f"{test['p']:.2g}"
            table.append([a, b, f"{len(ea)}, {len(eb)}", f"{ratio:.2f}",
                          f"{test['effect']:.2f}", p])
    return dict(columns=["a", "b", "runs a, b", "median evaluations a / b",
                         "P(a needs more than b)", "p"], rows=table)


def _markdown(table):
    lines = ["| " + " | ".join(table["columns"]) + " |", "|" + "---|" * len(table["columns"])]
    lines += ["| " + " | ".join(row) + " |" for row in table["rows"]]
    return "\n".join(lines) + "\n"


def table_markdown(rows, budget=BUDGET):
    return _markdown(method_table(rows, budget))


def comparisons_markdown(rows):
    return _markdown(questions_table(rows))


def comparison_rows(peer_sweeps, study=None, *, seeds=None, budget=BUDGET):
    """One row per method over the peers' sweeps and the study's (a method's seeds may be in
    several sweeps); a variant not run yet has none."""
    rows = [r for out in peer_sweeps for r in peer_rows(out, seeds, budget)]
    if study is not None:
        rows += hardware_rows(study, seeds, budget)
    return _merge([r for r in rows if r["runs"]])


def write_report(peer_sweeps, study, docs, *, seeds=None, budget=BUDGET, stem="comparison",
                 title="ch.9 task to 300 s, STEP 1,250, evolution"):
    """The ECDFs (``docs/ecdf-<stem>.png``, ``docs/ecdf-<stem>-easy.png``) and the table
    (``docs/<stem>.md``); returns their paths."""
    docs = Path(docs)
    docs.mkdir(parents=True, exist_ok=True)
    rows = comparison_rows(peer_sweeps, study, seeds=seeds, budget=budget)
    paths = []
    # two figures, the representations apart: the hardware GA's chromosomes, the table and
    # circuits on the sensor word; and the easier ones, with the RAM table's curve for scale
    for part, keep in (("", lambda label: not label.startswith(_EASY)),
                       ("-easy", lambda label: label.startswith(_EASY)
                        or label == "hardware GA, RAM table")):
        series = {r["label"]: (r["evaluations"], r["runs"])
                  for r in sorted(rows, key=_order) if keep(r["label"])}
        # a smaller legend, beside the axes: a dozen curves leave no corner free
        with plt.rc_context({"legend.fontsize": "small"}):
            paths.append(plot_ecdf(docs / f"ecdf-{stem}{part}.png", series,
                                   xlabel=f"evaluations (fitness evaluations; budget "
                                          f"{budget:,})", title=title,
                                   styles=_styles(series), legend_outside=True))
    table = docs / f"{stem}.md"
    table.write_text(table_markdown(rows, budget) + "\n" + comparisons_markdown(rows))
    return [*paths, table]


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m evohw.host.lab.studies.peers_comparison",
                                     description=__doc__.split("\n")[0])
    parser.add_argument("sweeps", type=Path, nargs="+", help="peers' sweep directories")
    parser.add_argument("--study", type=Path, help="the sweep of docs/peers/hardware-ga.toml")
    parser.add_argument("--docs", type=Path, default=Path("docs/peers"))
    parser.add_argument("--seeds", type=parse_seeds, help="only these seeds' runs")
    parser.add_argument("--stem", default="comparison", help="file names' stem")
    parser.add_argument("--title", default="ch.9 task to 300 s, STEP 1,250, evolution")
    args = parser.parse_args(argv)
    for path in write_report(args.sweeps, args.study, args.docs, seeds=args.seeds,
                             stem=args.stem, title=args.title):
        print(path)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
