"""The peers on the same plant (DEAP, pycma, neat-python): each solves an easy setting in a small
budget, counts its evaluations as random search does, is reproducible from its seed, runs as a sweep
runner that resumes after a stop, and bad options or a missing library are named."""

import sys

import numpy as np
import pytest

from evohw.host.peers.cma_peers import threshold_tables, word_bits
from evohw.host.peers.common import Scorer
from evohw.host.peers.neat_peer import CONFIG, bin_inputs, network_table
from evohw.host.peers.registry import PEERS, run_peer
from evohw.host.sweeps.sweep import SweepInterrupted, make_sweep, read_results, run_sweep
from evohw.host.tasks import Ch9Task
from evohw.params.sensors import flat_index

EASY = dict(calibration="trace", target_ms=20_000, budget=20_000)
SMALL = {"deap-ga": dict(population=50), "deap-1+1": dict(controller="ram-table"),
         "cma-es": {}, "sep-cma": {}, "neat": {}}


def _same(a, b):
    return {k: v for k, v in a.items() if k != "wall_s"} == \
        {k: v for k, v in b.items() if k != "wall_s"}


@pytest.mark.parametrize("name", sorted(SMALL))
def test_every_peer_solves_an_easy_setting_reproducibly(name):
    result = run_peer(name, 1, **EASY, **SMALL[name])
    assert result["success"] and result["best_fitness_ms"] == 20_000
    assert 0 < result["evaluations"] <= 20_000 and result["peer"] == name
    assert result["calibration"] == "trace" and result["settings"]
    assert _same(result, run_peer(name, 1, **EASY, **SMALL[name]))


def test_the_one_plus_one_ea_evolves_the_reducing_layer():
    result = run_peer("deap-1+1", 2, calibration="trace", target_ms=5_000, budget=3_000)
    assert result["success"] and result["representation"].startswith("vFPGA chromosome")


@pytest.mark.parametrize("name", sorted(SMALL))
def test_a_spent_budget_is_counted_exactly(name):
    # (NEAT on the ordinal bins reaches 300 s within a few hundred networks, seed 3's within
    # 5: a short budget and seed 1, which needs 262)
    budget, seed = (20, 1) if name == "neat" else (400, 3)
    result = run_peer(name, seed, target_ms=300_000, budget=budget, **SMALL[name])
    assert not result["success"] and result["evaluations"] == budget
    assert 0 < result["best_fitness_ms"] < 300_000


def test_the_scorer_counts_up_to_the_first_table_that_reaches_the_target():
    task = Ch9Task(calibration="trace", target_ms=20_000)
    tables = np.random.default_rng(1).integers(0, 2, (3000, 570), dtype=np.uint8)
    fitness = Ch9Task(calibration="trace", target_ms=20_000).evaluate(tables)
    first = int(np.flatnonzero(fitness >= 20_000)[0])
    scorer = Scorer(task, 10_000)
    with pytest.raises(Exception):
        for k in range(0, 3000, 100):
            scorer(tables[k:k + 100])
    assert scorer.success and scorer.evaluations == first + 1
    # a budget cut inside a batch scores only what the budget allows
    short = Scorer(Ch9Task(), 150)
    short(tables[:100])
    with pytest.raises(Exception):
        short(tables[100:300])
    assert short.evaluations == 150 and short.task.evaluations == 150


def test_the_threshold_unit_reads_the_one_hot_word():
    bits = word_bits()
    assert bits.shape == (570, 32) and (bits.sum(axis=1) == 3).all()
    w = np.zeros(33)
    w[32] = 1.0                          # bias only: always 1
    assert threshold_tables(w, 0).tolist() == [[1] * 570]
    w[:19] = -2.0                        # any ball bit outweighs the bias
    assert threshold_tables(w, 0).sum() == 0
    assert threshold_tables(np.zeros(33 * 2 + 3), 2).shape == (1, 570)


def test_neat_reads_the_bins_in_table_order_and_its_networks_answer_as_neat_does(tmp_path):
    import neat
    inputs = bin_inputs()
    assert inputs.shape == (570, 3) and inputs.min() == -1 and inputs.max() == 1
    assert inputs[flat_index(18, 0, 2)].tolist() == [1, -1, 1]
    path = tmp_path / "config"
    path.write_text(CONFIG.format(pop_size=30))
    config = neat.Config(neat.DefaultGenome, neat.DefaultReproduction, neat.DefaultSpeciesSet,
                         neat.DefaultStagnation, str(path))
    population = neat.Population(config, seed=4)
    for genome in population.population.values():       # grown networks, hidden nodes too
        for _ in range(6):
            genome.mutate(config.genome_config)
        net = neat.nn.FeedForwardNetwork.create(genome, config)
        assert network_table(net, inputs).tolist() == \
            [int(net.activate(x)[0] > 0.5) for x in inputs.tolist()]


def test_bad_options_and_a_missing_library_are_named(monkeypatch):
    with pytest.raises(ValueError, match=r"unknown key 'hidden' \(the deap-ga runner takes: "):
        run_peer("deap-ga", 1, hidden=3)
    with pytest.raises(ValueError, match="key 'cxpb': expected a probability, got 2"):
        run_peer("deap-ga", 1, cxpb=2)
    with pytest.raises(ValueError, match="key 'budget': expected a positive integer"):
        run_peer("sep-cma", 1, budget=0)
    with pytest.raises(ValueError, match="unknown calibration 'best'"):
        run_peer("cma-es", 1, calibration="best")
    with pytest.raises(ValueError, match="unknown key 'population'"):
        make_sweep({"c": dict(runner="cma-es", population=4)}, "1")
    monkeypatch.setitem(sys.modules, "deap", None)
    with pytest.raises(ImportError, match=r"needs deap, which is not installed: pip install -e "
                                          r"'\.\[peers\]'"):
        run_peer("deap-ga", 1)
    assert set(SMALL) <= set(PEERS)


def test_a_sweep_of_peers_resumes_after_a_stop(tmp_path):
    variants = {"ga": dict(runner="deap-ga", **EASY, population=50),
                "sep": dict(runner="sep-cma", **EASY)}
    reference = tmp_path / "reference"
    run_sweep(make_sweep(variants, "1..2"), reference, jobs=1)
    out = tmp_path / "stopped"

    def should_stop():
        return len(list((out / "results").glob("*/*.json"))) >= 1

    with pytest.raises(SweepInterrupted):
        run_sweep(make_sweep(variants, "1..2"), out, jobs=1, should_stop=should_stop)
    run_sweep(make_sweep(variants, "1..2"), out, jobs=1)
    (_, done), (_, expected) = read_results(out), read_results(reference)

    def kept(result):
        return {k: v for k, v in result.items() if k not in ("wall_s", "task_s", "worker")}

    for variant in variants:
        for seed in (1, 2):
            assert done[variant][seed]["success"]
            assert kept(done[variant][seed]) == kept(expected[variant][seed])
