"""DEAP peers: a generational GA over the 570-bit RAM table (DEAP's One Max example: two-point
crossover, bit-flip mutation, tournament selection, the loop of ``algorithms.eaSimple``), and a
(1+1) mutation-only EA over a vFPGA chromosome (383 bits for the reducing layer, as the hardware
GA evolves it). DEAP draws from Python's ``random``, seeded with the run's seed."""

import array
import random

import numpy as np

from evohw.host.lab.peers.common import (
    Peer,
    library,
    positive_int,
    probability,
    register,
)
from evohw.params.controllers import get_controller, is_vfpga
from evohw.sim.vfpga.fast import equivalent_tables

__all__ = ["GA", "ONE_PLUS_ONE", "ea_simple"]


def _classes(creator, base):
    # DEAP's creator makes module-level classes once per process (the tree GP's shares the
    # fitness class, and may have made it first). The bits are an array.array, as in DEAP's
    # One Max example onemax_short.py: the same operators draw the same random numbers as on
    # a list, and cloning (a deepcopy per child) copies one buffer instead of a Python object
    # per bit, which was most of the (1+1) EA's time.
    if not hasattr(creator, "EvohwFitness"):
        creator.create("EvohwFitness", base.Fitness, weights=(1.0,))
    if not hasattr(creator, "EvohwBits"):
        creator.create("EvohwBits", array.array, typecode="b", fitness=creator.EvohwFitness)
    return creator.EvohwBits


def _toolbox(length, indpb, tournsize):
    deap = library("deap", "DEAP")
    from deap import base, creator, tools
    individual = _classes(creator, base)
    toolbox = base.Toolbox()
    toolbox.register("attr_bool", random.randint, 0, 1)
    toolbox.register("individual", tools.initRepeat, individual, toolbox.attr_bool, length)
    toolbox.register("population", tools.initRepeat, list, toolbox.individual)
    toolbox.register("mate", tools.cxTwoPoint)
    toolbox.register("mutate", tools.mutFlipBit, indpb=indpb)
    toolbox.register("select", tools.selTournament, tournsize=tournsize)
    return deap, toolbox


def _score(scorer, individuals):
    fitness = scorer(np.array(individuals, np.uint8))
    for ind, f in zip(individuals, fitness.tolist()):
        ind.fitness.values = (f,)


def ea_simple(toolbox, population, score, cxpb, mutpb, generations):
    """DEAP's eaSimple loop without an end (the scorer ends the run by raising): select,
    varAnd (crossover with ``cxpb``, mutation with ``mutpb``), ``score`` the changed
    individuals (only they cost an evaluation, as in DEAP). ``generations[0]`` counts the
    generations begun, for the run's record however it ends."""
    from deap import algorithms
    score(population)
    while True:
        generations[0] += 1
        offspring = algorithms.varAnd(toolbox.select(population, len(population)), toolbox,
                                      cxpb, mutpb)
        invalid = [ind for ind in offspring if not ind.fitness.valid]
        if invalid:
            score(invalid)
        population[:] = offspring


def run_ga(scorer, seed, s):
    """DEAP's eaSimple loop (:func:`ea_simple`) on the 570-bit table."""
    random.seed(seed)
    _, toolbox = _toolbox(570, s["indpb"], s["tournsize"])
    population = toolbox.population(n=s["population"])
    generations = [0]
    try:
        ea_simple(toolbox, population, lambda individuals: _score(scorer, individuals),
                  s["cxpb"], s["mutpb"], generations)
    finally:
        scorer.result_extra = dict(ga_generations=generations[0])


def run_one_plus_one(scorer, seed, s):
    """(1+1) EA: one parent, one child by bit-flip mutation (``indpb``, default 1/L), the child
    replaces the parent when it is at least as fit (the hardware GA's rule)."""
    random.seed(seed)
    arch = get_controller(s["controller"])
    length = arch.length
    indpb = s["indpb"] if s["indpb"] is not None else 1.0 / length
    _, toolbox = _toolbox(length, indpb, 2)

    def tables(individuals):
        bits = np.array(individuals, np.uint8)
        return equivalent_tables(arch.name, bits).reshape(len(bits), -1) if is_vfpga(arch) \
            else bits

    parent = toolbox.individual()
    parent_fitness = scorer(tables([parent]))[0]
    while True:
        child, = toolbox.mutate(toolbox.clone(parent))
        fitness = scorer(tables([child]))[0]
        if fitness >= parent_fitness:
            parent, parent_fitness = child, fitness


def _optional_probability(value):
    return value is None or probability(value)


GA = register(Peer(
    "deap-ga", "deap", "DEAP generational GA", "RAM table (570 bits, the table)", run_ga,
    settings={
        "population": (300, positive_int, "a positive integer"),
        "cxpb": (0.5, probability, "a probability"),
        "mutpb": (0.2, probability, "a probability"),
        "indpb": (0.05, probability, "a probability"),
        "tournsize": (3, positive_int, "a positive integer"),
    }))

ONE_PLUS_ONE = register(Peer(
    "deap-1+1", "deap", "DEAP (1+1) EA", "vFPGA chromosome (reducing: 383 bits)",
    run_one_plus_one,
    settings={
        "controller": ("reducing", lambda c: c in ("reducing", "fixed", "ram-table"),
                       "reducing, fixed or ram-table"),
        "indpb": (None, _optional_probability, "a probability (default 1/length)"),
    }))
