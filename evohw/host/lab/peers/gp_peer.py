"""The circuit-evolving peer: tree GP with DEAP's ``gp`` module over Boolean gates, a circuit
from the 32-bit sensor word to the motor bit, as in DEAP's parity and multiplexer examples.

Primitives are the functions a vFPGA cell can realise (AND, OR, XOR, NAND, NOR, NOT, and the
3-input multiplexer / if-then-else), terminals the 32 sensor bits (named ``ball0`` ...
``ball18``, ``speed0`` ... ``speed2``, ``beam0`` ... ``beam9``, the word's LSB-first layout) and
the constants 0 and 1. The settings are DEAP's parity example (population 300, one-point
crossover ``cxpb`` 0.5, uniform subtree mutation ``mutpb`` 0.2 with ``genGrow`` 0-2, tournament
of 3, ``genFull`` 3-5 trees, the loop of ``algorithms.eaSimple``) with the bloat control of its
symbolic-regression example (``gp.staticLimit`` on height 17 around crossover and mutation).

A tree is run on the 570 reachable sensor words at once (its gates on 570-bit integers, bit c
= cell c), which gives its 570-cell table. DEAP draws from Python's
``random``, seeded with the run's seed. :func:`verilog` writes a tree as a Verilog module."""

import operator
import random

import numpy as np

from evohw.host.lab.peers.cma_peers import word_bits
from evohw.host.lab.peers.deap_peers import ea_simple
from evohw.host.lab.peers.common import Peer, library, positive_int, probability, register
from evohw.params.sensors import SENSOR_BITS, TABLE_SIZE, input_name

__all__ = ["GP", "primitive_set", "tree_value", "tree_table", "verilog", "INPUT_NAMES"]

#: the terminals' names, sensor-word bit i -> ``ball3``, ``speed1``, ``beam0`` ...
INPUT_NAMES = [input_name(i).replace("[", "").replace("]", "") for i in range(SENSOR_BITS)]


#: the 570 cells as the bits of one Python integer: a gate on 570-bit integers answers every
#: reachable sensor word at once
MASK = (1 << TABLE_SIZE) - 1


def _nand(a, b):
    return (a & b) ^ MASK


def _nor(a, b):
    return (a | b) ^ MASK


def _not(a):
    return a ^ MASK


def _mux(condition, then, other):
    return (condition & then) | (condition ^ MASK) & other


#: primitive name -> (function on 570-bit integers, arity, Verilog of its arguments)
GATES = {
    "and_": (operator.and_, 2, "({} & {})"),
    "or_": (operator.or_, 2, "({} | {})"),
    "xor": (operator.xor, 2, "({} ^ {})"),
    "nand": (_nand, 2, "~({} & {})"),
    "nor": (_nor, 2, "~({} | {})"),
    "not_": (_not, 1, "~{}"),
    "mux": (_mux, 3, "({} ? {} : {})"),
}
#: the constant terminals: name -> (570-bit value, Verilog)
CONSTANTS = {"zero": (0, "1'b0"), "one": (MASK, "1'b1")}

_PSET = []


def primitive_set():
    """The primitive set (built once per process: DEAP's trees name its entries)."""
    if not _PSET:
        gp = library("deap.gp", "deap-gp")
        pset = gp.PrimitiveSet("SENSOR", SENSOR_BITS, "IN")
        for name, (function, arity, _) in GATES.items():
            pset.addPrimitive(function, arity, name=name)
        for name, (value, _) in CONSTANTS.items():
            pset.addTerminal(value, name=name)
        pset.renameArguments(**{f"IN{i}": n for i, n in enumerate(INPUT_NAMES)})
        _PSET.append(pset)
    return _PSET[0]


_VALUES = {}


def _terminal_values():
    """terminal -> its 570-bit value: sensor bit i's column (bit c = bit i of cell c's word),
    and the constants. (A terminal's value is its name: a renamed argument's new name, a named
    constant's name.)"""
    if not _VALUES:
        bits = word_bits().astype(np.uint8)
        for i, name in enumerate(INPUT_NAMES):
            packed = np.packbits(bits[:, i], bitorder="little").tobytes()
            _VALUES[name] = int.from_bytes(packed, "little")
        _VALUES.update({name: value for name, (value, _) in CONSTANTS.items()})
    return _VALUES


def tree_value(tree):
    """A tree's answers to the 570 reachable sensor words, bit c = cell c, read node by node
    with its primitives' functions. (``gp.compile`` would build a Python function from the
    tree's string, which costs more than the fitness evaluation of the table it gives.)"""
    from deap import gp
    values, stack = _terminal_values(), []
    for node in reversed(tree):
        if isinstance(node, gp.Primitive):
            stack.append(GATES[node.name][0](*[stack.pop() for _ in range(node.arity)]))
        else:
            stack.append(values[node.value])
    return stack.pop()


def tree_table(tree):
    """The 570-cell table (uint8, flat table order) of a tree on the reachable sensor words."""
    packed = np.frombuffer(tree_value(tree).to_bytes(72, "little"), np.uint8)
    return np.unpackbits(packed, bitorder="little")[:TABLE_SIZE]


def verilog(tree, module="gp_controller"):
    """A tree as a Verilog module ``module(input [31:0] state, output motor)`` (the ports of
    :func:`evohw.sim.toolchain.formal.prove_table`)."""
    from deap import gp
    stack = []
    for node in reversed(tree):
        if isinstance(node, gp.Primitive):
            args = [stack.pop() for _ in range(node.arity)]
            stack.append(GATES[node.name][2].format(*args))
        elif node.value in CONSTANTS:
            stack.append(CONSTANTS[node.value][1])
        else:
            stack.append(f"state[{INPUT_NAMES.index(node.value)}]")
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
    """DEAP's eaSimple loop (:func:`evohw.host.lab.peers.deap_peers.ea_simple`) on trees."""
    library("deap", "deap-gp")
    from deap import base, creator, gp, tools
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
    best = [None, -1]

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

    counted, generations = [0], [0]
    try:
        ea_simple(toolbox, population, score, s["cxpb"], s["mutpb"], generations)
    finally:
        winner = best[0]
        scorer.result_extra = dict(
            gp_generations=generations[0],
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
