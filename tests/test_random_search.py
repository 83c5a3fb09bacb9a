"""Random search, the study's baseline: its draws are uniform and seeded, its count of
evaluations is exact, and it runs as a sweep runner."""

import numpy as np
import pytest

from evohw.host.lab.sweeps.random_search import BATCH, random_search
from evohw.host.lab.sweeps.sweep import make_sweep, read_results, run_sweep
from evohw.params.systems import system_spec
from evohw.sim.engine.chromosome_task import ChromosomeTask


def test_the_count_is_the_first_draw_that_reaches_the_target():
    # Under the trace calibration about 1 RAM table in 400 balances 300 s.
    result = random_search(1, controller="ram-table", calibration="trace", budget=5 * BATCH)
    assert result["success"] and result["best_fitness_ms"] == 300_000
    n = result["evaluations"]
    rng = np.random.default_rng(1)
    task = ChromosomeTask(system_spec(controller="ram-table", calibration="trace"))
    draws = np.concatenate([rng.integers(0, 2, (BATCH, 570), dtype=np.uint8)
                            for _ in range((n - 1) // BATCH + 1)])
    fitness = task.evaluate(draws)[:, 0]
    assert fitness[n - 1] >= 300_000 and (fitness[:n - 1] < 300_000).all()


def test_a_budget_ends_a_search_that_finds_nothing():
    result = random_search(2, controller="reducing", target_ms=200_000, budget=300)
    assert not result["success"] and result["evaluations"] == 300
    assert 0 < result["best_fitness_ms"] < 200_000
    with pytest.raises(ValueError, match="budget: expected a positive integer"):
        random_search(2, budget=0)


def test_random_search_is_a_sweep_runner(tmp_path):
    sweep = make_sweep({"rs": dict(runner="random-search", controller="ram-table",
                                   calibration="trace", budget=3000)}, "1..2")
    run_sweep(sweep, tmp_path, jobs=1)
    _, results = read_results(tmp_path)
    for seed, r in results["rs"].items():
        assert r["success"] and r["evaluations"] <= 3000 and r["seed"] == seed
    with pytest.raises(ValueError, match="unknown key 'population'"):
        make_sweep({"rs": dict(runner="random-search", population=4)}, "1")
