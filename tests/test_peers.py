"""The peers on the same plant (DEAP, pycma, neat-python, random linear policies): each solves an
easy setting in a small budget, counts its evaluations as random search does, is reproducible from
its seed, runs as a sweep runner that resumes after a stop, and bad options or a missing library are
named. The tree GP's circuits answer as their trees do, and their Verilog as their tables."""

import sys

import numpy as np
import pytest

from evohw.host.lab.peers.cma_peers import threshold_tables, word_bits
from evohw.host.lab.peers.common import Scorer
from evohw.host.lab.peers.gp_export import export_tree
from evohw.host.lab.peers.gp_peer import INPUT_NAMES, primitive_set, tree_table, verilog
from evohw.host.lab.peers.neat_peer import CONFIG, bin_inputs, config_text, network_table
from evohw.host.lab.peers.random_linear import bin_threshold_tables
from evohw.host.lab.peers.registry import PEERS, check_options, run_peer
from evohw.params.paths import SOURCE_CHECKOUT
from evohw.host.lab.sweeps.sweep import SweepInterrupted, make_sweep, read_results, run_sweep
from evohw.host.tasks import Ch9Task
from evohw.params.sensors import flat_index, reachable_words

EASY = dict(calibration="trace", target_ms=20_000, budget=20_000)
SMALL = {"deap-ga": dict(population=50), "deap-1+1": dict(controller="ram-table"),
         "cma-es": {}, "sep-cma": {}, "neat": {}, "deap-gp": dict(population=100),
         "random-linear": {}}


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


def test_deaps_operators_give_the_bit_arrays_what_they_give_lists():
    """The DEAP peers' individuals are array.arrays (cheap to clone); DEAP's crossover and
    mutation draw the same numbers and make the same children as on the lists they were."""
    import random

    from deap import tools

    from evohw.host.lab.peers.deap_peers import _toolbox

    _, toolbox = _toolbox(570, 0.05, 3)
    random.seed(5)
    one, two = toolbox.individual(), toolbox.individual()
    lists = [list(one), list(two)]
    assert type(one).__name__ == "EvohwBits" and one.typecode == "b"
    for step in range(50):
        random.seed(step)
        tools.cxTwoPoint(one, two)
        tools.mutFlipBit(one, indpb=0.05)
        random.seed(step)
        tools.cxTwoPoint(*lists)
        tools.mutFlipBit(lists[0], indpb=0.05)
        assert [list(one), list(two)] == lists, f"step {step}"
    clone = toolbox.clone(one)
    clone[0] ^= 1
    assert clone[0] != one[0] and type(clone) is type(one)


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


def test_neats_tuned_settings_reach_its_configuration():
    settings = check_options("neat", {"node_add_prob": 0.05, "weight_mutate_power": 2.0})
    text = config_text(settings)
    assert "node_add_prob           = 0.05\n" in text and "pop_size              = 150\n" in text
    assert "weight_mutate_power     = 2.0\n" in text and "conn_add_prob           = 0.5\n" in text


def test_neat_reads_the_bins_in_table_order_and_its_networks_answer_as_neat_does(tmp_path):
    import neat
    inputs = bin_inputs()
    assert inputs.shape == (570, 3) and inputs.min() == -1 and inputs.max() == 1
    assert inputs[flat_index(18, 0, 2)].tolist() == [1, -1, 1]
    path = tmp_path / "config"
    path.write_text(CONFIG.format(pop_size=30, conn_add_prob=0.5, node_add_prob=0.5,
                                  weight_mutate_power=0.5))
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


def _interpret(tree, word):
    """A tree's motor bit for one sensor word, read node by node (not through DEAP's compile)."""
    from deap import gp
    gates = {"and_": lambda a, b: a & b, "or_": lambda a, b: a | b, "xor": lambda a, b: a ^ b,
             "nand": lambda a, b: 1 - (a & b), "nor": lambda a, b: 1 - (a | b),
             "not_": lambda a: 1 - a, "mux": lambda c, a, b: a if c else b}
    stack = []
    for node in reversed(tree):
        if isinstance(node, gp.Primitive):
            stack.append(gates[node.name](*[stack.pop() for _ in range(node.arity)]))
        elif node.value in INPUT_NAMES:
            stack.append((int(word) >> INPUT_NAMES.index(node.value)) & 1)
        else:
            stack.append({"zero": 0, "one": 1}[node.value])
    return stack.pop()


def _trees(n, seed):
    import random

    from deap import gp
    random.seed(seed)
    pset = primitive_set()
    return [gp.PrimitiveTree(gp.genGrow(pset, 1, 6)) for _ in range(n)]


def test_a_gp_tree_is_a_circuit_on_the_sensor_word():
    pset = primitive_set()
    assert INPUT_NAMES[:2] == ["ball0", "ball1"] and INPUT_NAMES[19] == "speed0" and \
        INPUT_NAMES[22] == "beam0" and len(INPUT_NAMES) == 32
    assert {p.name for p in pset.primitives[pset.ret]} == \
        {"and_", "or_", "xor", "nand", "nor", "not_", "mux"}
    words = reachable_words()
    for tree in _trees(40, 3):
        assert tree_table(tree).tolist() == [_interpret(tree, w) for w in words]
    from deap import gp
    # ball bin 18 (far right) or the speed bin "moving right", unless the beam is in bin 9
    tree = gp.PrimitiveTree.from_string("mux(beam9, zero, or_(ball18, speed2))", pset)
    table = tree_table(tree).reshape(19, 10, 3)
    assert table[18, 0, 0] == 1 and table[0, 0, 2] == 1 and table[0, 0, 1] == 0
    assert table[18, 9, 2] == 0 and table.sum() == 9 * (19 * 3 - 18 * 2)
    assert tree_table(gp.PrimitiveTree.from_string("not_(zero)", pset)).tolist() == [1] * 570


def test_a_gp_circuit_in_verilog_answers_as_its_table(tmp_path):
    from evohw.sim.toolchain.formal import prove_table
    tree = max(_trees(20, 5), key=len)
    path = tmp_path / "gp_controller.v"
    path.write_text(verilog(tree))
    table = tree_table(tree)
    zeros = np.zeros(383, np.uint8)     # prove_table's architecture only names its work files
    assert prove_table("reducing", zeros, path, "gp_controller", table=table,
                       work_dir=tmp_path / "ok").proven
    flipped = table.copy()
    flipped[123] ^= 1
    wrong = prove_table("reducing", zeros, path, "gp_controller", table=flipped,
                        work_dir=tmp_path / "wrong")
    assert not wrong.proven and wrong.counterexample == int(reachable_words()[123])
    # sized by the vFPGA exports' flow; the gate netlist proven against the tree's table
    report = export_tree(tree, "gp_sized", tmp_path / "gp_sized.v", work_dir=tmp_path / "x")
    assert report["table_proven"] and report["gate_count"] > 0 and report["ecp5_lut4"] > 0
    assert (tmp_path / "gp_sized_gates.v").read_text().count("module gp_sized(") == 1


def test_the_gp_peer_reports_the_tree_that_reached_the_target():
    from deap import gp
    result = run_peer("deap-gp", 1, **EASY, **SMALL["deap-gp"])
    assert result["success"] and result["gp_generations"] >= 1
    tree = gp.PrimitiveTree.from_string(result["best_tree"], primitive_set())
    assert len(tree) == result["best_tree_nodes"] and tree.height <= 17
    fitness = Ch9Task(calibration="trace", target_ms=20_000).evaluate(tree_table(tree)[None])
    assert fitness[0] >= 20_000


def test_random_linear_policies_read_the_bins_in_table_order():
    w = np.array([1.0, 0.0, 0.0, -0.5])          # the ball right of a quarter of the beam
    table = bin_threshold_tables(w).reshape(19, 10, 3)
    assert table[18].all() and not table[13].any() and table[14].all()
    one = run_peer("random-linear", 2, **EASY)
    bins = run_peer("random-linear", 2, **EASY, inputs="bins")
    assert one["success"] and bins["success"] and one["evaluations"] != bins["evaluations"]


def test_the_comparison_counts_a_run_beyond_the_budget_as_not_within_it(tmp_path):
    from evohw.host.lab.studies.peers_comparison import peer_rows, table_markdown, write_report
    variants = {"ga": dict(runner="deap-ga", **EASY, population=50),
                "lin": dict(runner="random-linear", **EASY)}
    run_sweep(make_sweep(variants, "1..3"), tmp_path / "s", jobs=1)
    _, results = read_results(tmp_path / "s")
    rows = {r["name"]: r for r in peer_rows(tmp_path / "s")}
    assert rows["lin"]["label"] == "random threshold units (one-hot)" and rows["ga"]["runs"] == 3
    assert rows["ga"]["evaluations"] == sorted(r["evaluations"] for r in results["ga"].values())
    # a budget below the slowest run: that run is beyond it
    cut = sorted(r["evaluations"] for r in results["ga"].values())[1]
    short = {r["name"]: r for r in peer_rows(tmp_path / "s", budget=cut)}["ga"]
    assert len(short["evaluations"]) == 2 and short["evaluations_all"][-1] == float("inf")
    # a setting changed from the library's example is part of the label: a curve of its own
    assert rows["ga"]["label"] == "DEAP GA, table; population 50"
    assert "| DEAP GA, table; population 50 | 2/3 |" in table_markdown([short], budget=cut)
    plot, easy, table = write_report([tmp_path / "s"], None, tmp_path / "docs")
    assert plot.stat().st_size > 0 and easy.stat().st_size > 0 and "3/3" in table.read_text()
    # a method's seeds in two sweeps are one row
    write_report([tmp_path / "s", tmp_path / "s"], None, tmp_path / "twice")
    assert "| DEAP GA, table; population 50 | 6/6 |" in (
        tmp_path / "twice" / "comparison.md").read_text()


def test_every_tuned_setting_has_its_questions_in_the_comparison():
    """docs/peers/tuned.toml's variants are curves of their own, each tested against the
    opponent of its library's example (a label that does not match would drop its row)."""
    from evohw.host.lab.studies.peers_comparison import QUESTIONS, _peer_label
    from evohw.host.lab.sweeps.sweep import load_sweep_file, make_sweep
    data = load_sweep_file(SOURCE_CHECKOUT / "docs" / "peers" / "tuned.toml")
    sweep = make_sweep(data["variants"], "1", data.get("defaults", {}))
    labels = {_peer_label(v.to_dict()) for v in sweep.variants.values()}
    asked = {a for a, _ in QUESTIONS}
    assert len(labels) == 3 and labels <= asked, labels - asked
    # and drawn dashed in its example's colour, each method in a colour of its own
    from evohw.host.lab.studies.peers_comparison import _styles
    styles = _styles(["DEAP GA, table; population 100", "DEAP GA, table", "random tables"])
    tuned, example, other = styles.values()
    assert tuned == dict(example, ls="--") and example["ls"] == "-"
    assert other["color"] != example["color"]
    # each is tested against its library's example, the label without its setting
    assert {(a, b) for a, b in QUESTIONS if a in labels and b == a.split("; ")[0]} == {
        (label, label.split("; ")[0]) for label in labels}
