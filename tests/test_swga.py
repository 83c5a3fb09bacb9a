"""The software GA on a ch.9 controller chromosome (`evohw swga`): its fitness is the hardware's,
its mutation flips bits, a run is reproducible and resumes exactly, and bad options are named."""

import json

import numpy as np
import pytest

from evohw.host.cli import main
from evohw.host.lab.swga.ga import GAConfig, mutate_children
from evohw.host.lab.swga.chromosome import run_software_ga, software_ga
from evohw.params.systems import system_spec
from evohw.sim.engine.chromosome_task import ChromosomeTask
from evohw.sim.engine.compiled import CompiledEvolution


@pytest.mark.parametrize("controller", ["reducing", "fixed", "ram-table"])
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_task_fitness_is_the_engines(controller, seed):
    """Generation 0 of the (lockstep-tested) fast engine: its random parent scores the same."""
    spec = system_spec("ch9", controller=controller)
    task = ChromosomeTask(spec)
    engine = CompiledEvolution(spec, seed)
    engine.run(0)
    fitness = task.evaluate(engine.parent.reshape(1, -1)[:, :task.shape[0]])
    assert fitness.shape == (1, 1) and fitness[0, 0] == engine.log[0]["fitness"]
    engine.run(300)                             # an evolved parent: the best so far
    assert task.evaluate(engine.parent.reshape(1, -1)[:, :task.shape[0]])[0, 0] == engine.best


def test_task_refuses_a_wrong_length_population():
    task = ChromosomeTask(system_spec("ch9"))
    with pytest.raises(ValueError, match=r"shape \(P, 383\)"):
        task.evaluate(np.zeros((4, 570), np.uint8))


def test_flip_mutation_flips_at_the_rate_and_only_bits():
    rng = np.random.default_rng(7)
    children = rng.integers(0, 2, (50, 400), dtype=np.uint8)
    before = children.copy()
    mutate_children(children, rng, GAConfig(gene_rate=0.01, mutation="flip"))
    flipped = (children != before).mean()
    assert set(np.unique(children)) <= {0, 1} and 0.007 < flipped < 0.013
    exact = before.copy()
    mutate_children(exact, np.random.default_rng(1),
                    GAConfig(mutants=5, mutant_genes=3, mutation="flip"))
    assert sorted((exact != before).sum(axis=1))[-5:] == [3] * 5
    assert (exact != before).sum() == 15


def test_config_checks_the_mutation():
    with pytest.raises(ValueError, match="mutation must be"):
        GAConfig(gene_rate=0.1, mutation="swap")
    assert software_ga(383).gene_rate == pytest.approx(1 / 383)


def test_run_is_reproducible_and_resumes_exactly(tmp_path):
    whole = run_software_ga(5, generations=12, out=tmp_path / "whole")
    calls = []

    def stop_after_5():
        calls.append(1)
        return len(calls) > 5

    part = run_software_ga(5, generations=12, out=tmp_path / "part", should_stop=stop_after_5)
    assert part["interrupted"] and part["generations"] == 5
    resumed = run_software_ga(5, generations=12, out=tmp_path / "part")
    for key in ("generations", "evaluations", "best_fitness_ms", "success"):
        assert resumed[key] == whole[key]
    assert whole["evaluations"] == 100 + 50 * whole["generations"]
    assert (tmp_path / "part" / "best.chrom").read_text().splitlines()[1:] == \
        (tmp_path / "whole" / "best.chrom").read_text().splitlines()[1:]


def test_command_json_and_errors(tmp_path, capsys):
    assert main(["swga", "--seed", "2", "--controller", "ram-table", "--generations", "3",
                 "--out", str(tmp_path / "r"), "--json"]) == 0
    result = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert result["controller"] == "ram-table" and result["evaluations"] == 250
    for argv, message in ((["--gene-rate", "0"], "--gene-rate"),
                          (["--population", "10"], "--population"),
                          (["--controller", "lut"], "--controller")):
        with pytest.raises(SystemExit):
            main(["swga", "--seed", "1", *argv])
        assert message in capsys.readouterr().err


def test_sweep_runner_gives_the_runs_result(tmp_path):
    from evohw.host.lab.sweeps.sweep import make_sweep, read_results, run_sweep
    sweep = make_sweep({"sw": dict(runner="software-ga", controller="ram-table",
                                   generations=4)}, [3, 4])
    run_sweep(sweep, tmp_path / "sweep", jobs=1)
    _, results = read_results(tmp_path / "sweep")
    for seed in (3, 4):
        direct = run_software_ga(seed, controller="ram-table", generations=4)
        got = results["sw"][seed]
        for key in ("generations", "evaluations", "best_fitness_ms", "success"):
            assert got[key] == direct[key]
    with pytest.raises(ValueError, match="unknown key 'rate'"):
        make_sweep({"sw": dict(runner="software-ga", rate=3)}, [1])


def test_known_tables_score_as_simulated():
    """The lookup of tables met before gives what simulating them gives (duplicates included)."""
    from evohw.sim.beam.fast import table_fitness
    spec = system_spec("ch9")
    task = ChromosomeTask(spec)
    rng = np.random.default_rng(11)
    population = rng.integers(0, 2, (40, 383), dtype=np.uint8)
    population[20:] = population[:20]
    first, again = task.evaluate(population), task.evaluate(population[::-1])
    simulated = [table_fitness(spec.beam, t) for t in task.tables(population)]
    assert first[:, 0].tolist() == simulated and again[::-1, 0].tolist() == simulated
