"""Experiments: many recorded runs, statistics that match their runs, plots; and the CLI of the
fast engine."""

import json
import subprocess
import sys

import pytest

from evohw.host.cli import main
from evohw.host.lab.studies.experiment import quartiles, run_experiment
from evohw.host.records.record import LOG, REPLAY, RunRecord


def test_quartiles_of_small_samples():
    assert quartiles([]) == (None, None, None)
    assert quartiles([5]) == (5, 5, 5)
    assert quartiles([1, 2, 3, 4, 5]) == (2, 3, 4)


def test_an_experiment_records_every_run_and_summarises_them(tmp_path):
    out, summary = run_experiment("ch8-1ms", runs=3, jobs=2, out=tmp_path / "exp")
    variant = summary["variants"]["fixed"]
    runs = summary["runs"]["fixed"]
    assert [r["seed"] for r in runs] == [1, 2, 3] == variant["seeds"]
    for r in runs:
        log = RunRecord.open(r["run_dir"]).read_log()
        assert log[-1]["generation"] == r["generations"] and log[-1]["best"] == 500_000
        assert 0 <= r["lut_7_starts_s"] <= 420
    gens = sorted(r["generations"] for r in runs)
    assert variant["success_rate"] == 1.0
    assert variant["generations_q1_median_q3"][1] == gens[1]
    for name in ("summary.json", "summary.md", "fitness_vs_generation.png",
                 "fitness_vs_time.png"):
        assert (out / name).stat().st_size > 0
    assert json.loads((out / "summary.json").read_text())["experiment"] == "ch8-1ms"
    with pytest.raises(ValueError, match="holds an experiment with other settings "
                                         r"\(runs 3, not 1\)"):
        run_experiment("ch8-1ms", runs=1, out=out)
    again, _ = run_experiment("ch8-1ms", runs=3, out=out)          # the same: nothing redone
    assert json.loads((out / "summary.json").read_text())["runs_per_variant"] == 3


def test_failed_runs_count_as_failures(tmp_path):
    _, summary = run_experiment("fixed-vs-reducing", runs=1, out=tmp_path / "exp",
                                max_generations=300)
    for variant in summary["variants"].values():
        assert variant["runs"] == 1 and variant["successes"] == 0
        assert variant["generations_q1_median_q3"][1] is None


def test_evolve_fast_json_summary(tmp_path, capsys):
    assert main(["evolve", "--engine", "fast", "--system", "ch8", "--seed", "3",
                 "--target-ms", "20000", "--out", str(tmp_path / "run"), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert {"generations", "best_fitness_ms", "success", "wall_s", "seed",
            "run_dir"} <= set(summary)
    assert summary["success"] and summary["best_fitness_ms"] == 20_000
    for name in (LOG, "best.chrom", REPLAY, "evolution.png", "replay.png",
                 "checkpoint.json"):
        assert (tmp_path / "run" / name).exists()


@pytest.mark.parametrize("system", ["ch9", "ch8"])
def test_generations_mean_mutate_and_evaluate_generations_after_generation_0(
        tmp_path, capsys, system):
    summaries = {}
    for engine in ("fast", "model"):
        out = tmp_path / engine
        # seed 5 reaches neither system's target within 150 generations
        assert main(["evolve", "--engine", engine, "--system", system, "--seed", "5",
                     "--generations", "150", "--out", str(out), "--no-replay", "--json"]) == 0
        summaries[engine] = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
        log = RunRecord.open(out).read_log()
        assert [e["generation"] for e in log] == list(range(151))
        assert RunRecord.open(out).config["config"]["generations"] == 150
    assert summaries["fast"]["generations"] == summaries["model"]["generations"] == 150
    assert summaries["fast"]["evaluations"] == summaries["model"]["evaluations"] == 151
    assert summaries["fast"]["best_fitness_ms"] == summaries["model"]["best_fitness_ms"]


@pytest.mark.parametrize("argv,needle", [
    (["evolve", "--engine", "fast"], "--seed is required"),
    (["evolve", "--seed", "1", "--generations", "0"],
     "argument --generations: expected a positive integer, got 0"),
    (["evolve", "--seed", "1", "--target-ms", "400000"], "--target-ms: at most 300000 ms for ch9"),
    (["experiment", "nope"], "invalid choice: 'nope'"),
    (["experiment", "ch9", "--runs", "0"],
     "argument --runs: expected 1 to 100,000 runs (MAX_RUNS), got 0"),
    (["experiment", "ch9", "--jobs", "0"], "argument --jobs: expected a positive integer, got 0"),
    (["experiment", "ch9", "--generations", "x"], "argument --generations: expected an integer"),
])
def test_bad_options_are_named(argv, needle):
    proc = subprocess.run([sys.executable, "-m", "evohw.host.cli", *argv], capture_output=True,
                          text=True)
    assert proc.returncode != 0
    assert needle in proc.stderr
