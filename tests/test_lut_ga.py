"""The software GA: every operator on small cases, one generation, whole runs (seeded)."""

from collections import Counter

import numpy as np
import pytest

from evohw.host.lab.swga.ga import (
    BEAM_GA,
    PENDULUM_GA,
    GAConfig,
    creep,
    crossover,
    crossover_cuts,
    evolve,
    mutate_children,
    next_generation,
    random_population,
    tournament,
)
from evohw.sim.lut.beam import BeamTask
from evohw.sim.lut.pendulum import PendulumTask

#: The edit loop's tier (make check): no Verilator build.
pytestmark = pytest.mark.check

SEED = 11


def test_random_population_covers_the_11_levels_uniformly():
    pop = random_population(np.random.default_rng(SEED), 100, (19, 10, 3))
    assert pop.shape == (100, 19, 10, 3) and pop.dtype == np.uint8
    counts = np.bincount(pop.ravel(), minlength=11)
    assert counts.size == 11 and abs(counts - pop.size / 11).max() < 0.05 * pop.size / 11


def test_tournament_keeps_the_fitter_of_each_adjacent_pair_and_the_first_on_a_tie():
    assert tournament([5, 3, 2, 2, 0, 7, 1, 9]).tolist() == [0, 2, 5, 7]
    with pytest.raises(ValueError, match="even"):
        tournament([1, 2, 3])


def test_crossover_swaps_the_block_between_the_two_cut_points():
    a = np.zeros((4, 3), np.uint8)
    b = np.ones((4, 3), np.uint8)
    c1, c2 = crossover(a, b, ((1, 3), (0, 2)))
    assert c1.tolist() == [[0, 0, 0], [1, 1, 0], [1, 1, 0], [0, 0, 0]]
    assert (c2 == 1 - c1).all()
    assert a.sum() == 0 and b.sum() == 12               # parents untouched


def test_beam_crossover_cuts_ball_and_beam_and_takes_the_speed_axis_whole():
    a = np.zeros((19, 10, 3), np.uint8)
    b = np.full((19, 10, 3), 7, np.uint8)
    cuts = crossover_cuts(np.random.default_rng(SEED), a.shape, 2)
    assert len(cuts) == 2
    c1, _ = crossover(a, b, cuts)
    (b0, b1), (m0, m1) = cuts
    expected = np.zeros_like(a)
    expected[b0:b1, m0:m1, :] = 7
    np.testing.assert_array_equal(c1, expected)


def test_cut_points_are_two_distinct_boundaries_drawn_uniformly():
    rng = np.random.default_rng(SEED)
    draws = Counter(crossover_cuts(rng, (3,), 1)[0] for _ in range(6000))
    # Boundaries 0 ... 3: the 6 pairs lo < hi, each about 1000 times.
    assert set(draws) == {(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)}
    assert all(800 < n < 1200 for n in draws.values())
    again = np.random.default_rng(SEED)
    assert crossover_cuts(again, (13, 13), 2) == crossover_cuts(np.random.default_rng(SEED),
                                                                (13, 13), 2)


def test_creep_moves_a_gene_one_level_and_clips_at_the_ends():
    genes = np.array([[0, 5, 10], [3, 10, 0]], np.uint8)
    creep(genes, np.array([0, 1, 2, 3, 4, 5]), np.array([-1, 1, 1, -1, -1, 1]))
    assert genes.tolist() == [[0, 6, 10], [2, 9, 1]]


def test_pendulum_mutation_changes_5_children_in_exactly_10_genes_by_one_level():
    children = np.full((50, 13, 13), 5, np.uint8)
    touched = mutate_children(children, np.random.default_rng(SEED), PENDULUM_GA)
    diff = children.astype(int) - 5
    changed = (diff != 0).reshape(50, -1).sum(axis=1)
    assert sorted(changed.tolist()) == [0] * 45 + [10] * 5
    assert touched.tolist() == (changed > 0).tolist()
    assert set(np.unique(diff)) == {-1, 0, 1}


def test_beam_mutation_changes_2_percent_of_every_childs_genes():
    children = np.full((400, 19, 10, 3), 5, np.uint8)
    mutate_children(children, np.random.default_rng(SEED), BEAM_GA)
    diff = children.astype(int) - 5
    n = diff.size
    changed = np.count_nonzero(diff)
    assert abs(changed - 0.02 * n) < 4 * np.sqrt(0.02 * 0.98 * n)        # binomial, 4 sigma
    assert abs((diff == 1).sum() - (diff == -1).sum()) < 4 * np.sqrt(changed)
    per_child = np.count_nonzero(diff.reshape(400, -1), axis=1)
    assert per_child.min() > 0                          # every child mutated (11.4 genes each)


def test_one_generation_keeps_the_winners_and_breeds_children_of_them():
    rng = np.random.default_rng(SEED)
    pop = np.stack([np.full((4, 3), k, np.uint8) for k in range(8)])   # member k: all k
    per_start = np.array([[k] for k in (3, 1, 0, 4, 9, 2, 5, 5)], np.int64)
    no_mutation = GAConfig(population=8, gene_rate=0.0)
    new, known = next_generation(pop, per_start, rng, no_mutation, cut_axes=2)
    assert new.shape == pop.shape
    winners = {0, 3, 4, 6}                              # 3>1, 0<4, 9>2, 5=5 keeps the first
    survivors = [int(m[0, 0]) for m, s in zip(new, known[:, 0]) if s >= 0]
    assert sorted(survivors) == sorted(winners)
    assert all(known[k, 0] == per_start[int(new[k, 0, 0]), 0] for k in range(8) if known[k, 0] >= 0)
    children = [m for m, s in zip(new, known[:, 0]) if s < 0]
    assert len(children) == 4
    for child in children:                              # every gene comes from a survivor
        assert set(np.unique(child)) <= winners
    assert sum(int(m[0, 0]) == 4 for m in new) >= 1     # the best is never lost


class _SumOfLevels:
    """Toy task with one 'start': score = the sum of the table's levels, solved at all 10."""
    shape = (4, 4)
    cut_axes = 2
    goal = np.array([160])

    def __init__(self):
        self.calls = 0

    def evaluate(self, pop):
        self.calls += len(pop)
        return pop.reshape(len(pop), -1).sum(axis=1, keepdims=True, dtype=np.int64)

    @staticmethod
    def seconds(score):
        return np.asarray(score, float)


def test_evolve_solves_a_toy_task_reproducibly_and_evaluates_only_children():
    task = _SumOfLevels()
    config = GAConfig(population=20, generations=300, mutants=3, mutant_genes=2)
    r = evolve(task, config, SEED)
    assert r["success"] and (r["best"] == 10).all()
    assert r["best_per_start"].tolist() == [160]
    best = [e["best_s"] for e in r["history"]]
    assert best == sorted(best)                         # elitist: the best never drops
    assert [e["generation"] for e in r["history"]] == list(range(r["generations"] + 1))
    assert r["evaluations"] == task.calls == 20 + 10 * r["generations"]
    again = evolve(_SumOfLevels(), config, SEED)
    assert again["generations"] == r["generations"]
    assert [e["best_s"] for e in again["history"]] == best
    other = evolve(_SumOfLevels(), config, SEED + 1)
    assert [e["mean_s"] for e in other["history"]] != [e["mean_s"] for e in r["history"]]


def test_evolve_stops_at_the_generation_limit_when_unsolved():
    r = evolve(_SumOfLevels(), GAConfig(population=8, generations=3, gene_rate=0.0), SEED)
    assert not r["success"] and r["generations"] == 3 and len(r["history"]) == 4


@pytest.mark.long
def test_the_beam_ga_catches_every_catchable_start_2_speeds_4_ms():
    task = BeamTask(2, 4)
    r = evolve(task, BEAM_GA.with_(generations=150), 2)      # seed 2 solves it at generation 123
    assert r["success"], r["best_per_start"]
    assert (r["best_per_start"][1:6] == 60_000).all()
    assert r["best_s"] <= task.best_possible_s


def test_the_pendulum_ga_improves_on_the_random_tables():
    task = PendulumTask(12)
    r = evolve(task, PENDULUM_GA.with_(generations=8), 3)
    first, last = r["history"][0]["best_s"], r["history"][-1]["best_s"]
    assert last > 2 * first and last > 5.0


@pytest.mark.parametrize("kwargs,match", [
    (dict(population=10, gene_rate=0.1), "multiple of 4"),
    (dict(gene_rate=0.1, mutant_genes=3, mutants=2), "exactly one"),
    (dict(mutant_genes=3, mutants=60), "mutants"),
    (dict(gene_rate=1.5), "gene_rate"),
    (dict(generations=-1, gene_rate=0.1), "generations"),
])
def test_bad_ga_settings_are_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        GAConfig(**kwargs)
