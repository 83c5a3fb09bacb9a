"""The circuit-evolving peer: tree GP with DEAP's ``gp`` module over Boolean gates, a circuit
from the 32-bit sensor word to the motor bit, as in DEAP's parity and multiplexer examples.

Primitives are the functions a vFPGA cell can realise (AND, OR, XOR, NAND, NOR, NOT, and the
3-input multiplexer / if-then-else), terminals the 32 sensor bits (named ``ball0`` ...
``ball18``, ``speed0`` ... ``speed2``, ``beam0`` ... ``beam9``, the word's LSB-first layout) and
the constants 0 and 1. The settings are DEAP's parity example (population 300, one-point
crossover ``cxpb`` 0.5, uniform subtree mutation ``mutpb`` 0.2 with ``genGrow`` 0-2, tournament
of 3, ``genFull`` 3-5 trees, the loop of ``algorithms.eaSimple``) with the bloat control of its
symbolic-regression example (``gp.staticLimit`` on height 17 around crossover and mutation).

A tree is compiled once and run on the 570 reachable sensor words at once (numpy's logical
functions on bool columns), which gives its 570-cell table. DEAP draws from Python's
``random``, seeded with the run's seed. :func:`verilog` writes a tree as a Verilog module."""

import operator
import random

import numpy as np

from evohw.host.peers.cma_peers import word_bits
from evohw.host.peers.common import Peer, library, positive_int, probability, register
from evohw.params.sensors import SENSOR_BITS, input_name

__all__ = ["GP", "primitive_set", "tree_table", "verilog", "INPUT_NAMES"]

#: the terminals' names, sensor-word bit i -> ``ball3``, ``speed1``, ``beam0`` ...
INPUT_NAMES = [input_name(i).replace("[", "").replace("]", "") for i in range(SENSOR_BITS)]


def _nand(a, b):
    return np.logical_not(np.logical_and(a, b))


def _nor(a, b):
    return np.logical_not(np.logical_or(a, b))


def _mux(condition, then, other):
    return np.where(condition, then, other)


#: primitive name -> (function, arity, Verilog of its arguments)
GATES = {
    "and_": (np.logical_and, 2, "({} & {})"),
    "or_": (np.logical_or, 2, "({} | {})"),
    "xor": (np.logical_xor, 2, "({} ^ {})"),
    "nand": (_nand, 2, "~({} & {})"),
    "nor": (_nor, 2, "~({} | {})"),
    "not_": (np.logical_not, 1, "~{}"),
    "mux": (_mux, 3, "({} ? {} : {})"),
}

_PSET = []


def primitive_set():
    """The primitive set (built once per process: DEAP's compiled trees name its entries)."""
    if not _PSET:
        gp = library("deap.gp", "deap-gp")
        pset = gp.PrimitiveSet("SENSOR", SENSOR_BITS, "IN")
        for name, (function, arity, _) in GATES.items():
            pset.addPrimitive(function, arity, name=name)
        # bools, not ints: a constant subtree must stay a truth value under NOT
        pset.addTerminal(False)
        pset.addTerminal(True)
        pset.renameArguments(**{f"IN{i}": n for i, n in enumerate(INPUT_NAMES)})
        _PSET.append(pset)
    return _PSET[0]


_COLUMNS = []


def tree_table(tree):
    """The 570-cell table (uint8, flat table order) of a tree on the reachable sensor words."""
    from deap import gp
    if not _COLUMNS:
        _COLUMNS.extend(word_bits().astype(bool).T)
    out = gp.compile(tree, primitive_set())(*_COLUMNS)
    # a tree without a sensor input is a constant: the same bit for every word
    return np.broadcast_to(np.asarray(out, np.uint8), (570,))


def verilog(tree, module="gp_controller"):
    """A tree as a Verilog module ``module(input [31:0] state, output motor)`` (the ports of
    :func:`evohw.sim.toolchain.formal.prove_table`)."""
    from deap import gp
    stack = []
    for node in reversed(tree):
        if isinstance(node, gp.Primitive):
            args = [stack.pop() for _ in range(node.arity)]
            stack.append(GATES[node.name][2].format(*args))
        elif node.value in INPUT_NAMES:        # an argument (renamed: its value, not its name)
            stack.append(f"state[{INPUT_NAMES.index(node.value)}]")
        else:
            stack.append("1'b1" if node.value else "1'b0")
    return (f"// evolved by tree GP (DEAP gp): {len(tree)} nodes, height {tree.height}\n"
            f"module {module}(input wire [31:0] state, output wire motor);\n"
            f"  assign motor = {stack.pop()};\nendmodule\n")


def _classes(creator, base, gp):
    # DEAP's creator makes module-level classes once per process.
    if not hasattr(creator, "EvohwTree"):
        if not hasattr(creator, "EvohwFitness"):
            creator.create("EvohwFitness", base.Fitness, weights=(1.0,))
        creator.create("EvohwTree", gp.PrimitiveTree, fitness=creator.EvohwFitness)
    return creator.EvohwTree


def run_gp(scorer, seed, s):
    """DEAP's eaSimple loop on trees: select, varAnd (crossover with cxpb, mutation with mutpb),
    evaluate the changed trees (only they cost an evaluation, as in DEAP)."""
    library("deap", "deap-gp")
    from deap import algorithms, base, creator, gp, tools
    pset = primitive_set()
    tree = _classes(creator, base, gp)
    toolbox = base.Toolbox()
    toolbox.register("expr", gp.genFull, pset=pset, min_=s["init_min"], max_=s["init_max"])
    toolbox.register("individual", tools.initIterate, tree, toolbox.expr)
    toolbox.register("population", tools.initRepeat, list, toolbox.individual)
    toolbox.register("select", tools.selTournament, tournsize=s["tournsize"])
    toolbox.register("mate", gp.cxOnePoint)
    toolbox.register("expr_mut", gp.genGrow, min_=0, max_=2)
    toolbox.register("mutate", gp.mutUniform, expr=toolbox.expr_mut, pset=pset)
    # bloat control: a child taller than the limit is replaced by its parent
    limit = gp.staticLimit(key=operator.attrgetter("height"), max_value=s["max_height"])
    toolbox.decorate("mate", limit)
    toolbox.decorate("mutate", limit)

    random.seed(seed)
    population = toolbox.population(n=s["population"])
    generation, best = 0, [None, -1]

    def score(trees):
        tables = np.array([tree_table(t) for t in trees])
        try:
            fitness = scorer(tables)
        except BaseException:
            # the tree that ended the run is the last one scored up to the count
            last = trees[min(len(trees), scorer.evaluations - counted[0]) - 1]
            if scorer.success:
                best[:] = [last, scorer.best]
            raise
        counted[0] = scorer.evaluations
        for t, f in zip(trees, fitness.tolist()):
            t.fitness.values = (f,)
            if f > best[1]:
                best[:] = [t, f]

    counted = [0]
    try:
        score(population)
        while True:
            generation += 1
            offspring = algorithms.varAnd(toolbox.select(population, len(population)), toolbox,
                                          s["cxpb"], s["mutpb"])
            invalid = [t for t in offspring if not t.fitness.valid]
            if invalid:
                score(invalid)
            population[:] = offspring
    finally:
        winner = best[0]
        scorer.result_extra = dict(
            gp_generations=generation,
            best_tree=str(winner) if winner is not None else None,
            best_tree_nodes=len(winner) if winner is not None else None,
            best_tree_height=winner.height if winner is not None else None)


def _height(value):
    return positive_int(value) and value <= 90      # Python's parser nests at most ~100 deep


GP = register(Peer(
    "deap-gp", "deap.gp", "DEAP tree GP", "Boolean circuit on the sensor word (32 inputs)",
    run_gp,
    settings={
        "population": (300, positive_int, "a positive integer"),
        "cxpb": (0.5, probability, "a probability"),
        "mutpb": (0.2, probability, "a probability"),
        "tournsize": (3, positive_int, "a positive integer"),
        "init_min": (3, positive_int, "a positive integer"),
        "init_max": (5, positive_int, "a positive integer"),
        "max_height": (17, _height, "a positive integer <= 90"),
    }))
