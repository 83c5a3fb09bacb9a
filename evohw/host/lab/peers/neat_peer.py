"""The neat-python peer: NEAT networks over the three sensor bins (ball, beam, speed as ordinal
inputs scaled to -1 ... +1), motor bit = the sigmoid output > 0.5. The configuration is
neat-python's XOR example (``config-feedforward``) with 3 inputs, ``pop_size``,
``conn_add_prob``, ``node_add_prob`` and ``weight_mutate_power`` from the settings (their
defaults the example's) and no fitness threshold (the scorer ends the run at the target). neat-python draws
from Python's ``random``, seeded with the run's seed."""

import random
import tempfile
from pathlib import Path

import numpy as np

from evohw.host.lab.peers.common import (Peer, library, positive_int, positive_number, probability,
                                     register)
from evohw.params.sensors import BALL_BINS, BEAM_BINS, SPEED_BINS, TABLE_SHAPE

__all__ = ["NEAT", "CONFIG", "config_text", "bin_inputs"]

#: neat-python's XOR example configuration, with this task's inputs and the settings.
CONFIG = """\
[NEAT]
fitness_criterion     = max
fitness_threshold     = 1e12
pop_size              = {pop_size}
reset_on_extinction   = True
no_fitness_termination = True

[DefaultGenome]
activation_default      = sigmoid
activation_mutate_rate  = 0.0
activation_options      = sigmoid
aggregation_default     = sum
aggregation_mutate_rate = 0.0
aggregation_options     = sum
bias_init_mean          = 0.0
bias_init_stdev         = 1.0
bias_max_value          = 30.0
bias_min_value          = -30.0
bias_mutate_power       = 0.5
bias_mutate_rate        = 0.7
bias_replace_rate       = 0.1
compatibility_disjoint_coefficient = 1.0
compatibility_weight_coefficient   = 0.5
conn_add_prob           = {conn_add_prob}
conn_delete_prob        = 0.5
enabled_default         = True
enabled_mutate_rate     = 0.01
feed_forward            = True
initial_connection      = full
node_add_prob           = {node_add_prob}
node_delete_prob        = 0.2
num_hidden              = 0
num_inputs              = 3
num_outputs             = 1
response_init_mean      = 1.0
response_init_stdev     = 0.0
response_max_value      = 30.0
response_min_value      = -30.0
response_mutate_power   = 0.0
response_mutate_rate    = 0.0
response_replace_rate   = 0.0
weight_init_mean        = 0.0
weight_init_stdev       = 1.0
weight_max_value        = 30
weight_min_value        = -30
weight_mutate_power     = {weight_mutate_power}
weight_mutate_rate      = 0.8
weight_replace_rate     = 0.1

[DefaultSpeciesSet]
compatibility_threshold = 3.0

[DefaultStagnation]
species_fitness_func = max
max_stagnation       = 20
species_elitism      = 2

[DefaultReproduction]
elitism            = 2
survival_threshold = 0.2
"""


def config_text(settings):
    """The configuration file's text for a run's ``settings`` (the peer's, checked)."""
    return CONFIG.format(**{k: settings[k] for k in _CONFIGURED})


def bin_inputs():
    """The network's inputs for the 570 table cells, flat order: (ball, beam, speed) bins
    scaled to -1 ... +1, float (570, 3)."""
    ball, beam, speed = np.meshgrid(np.arange(BALL_BINS), np.arange(BEAM_BINS),
                                    np.arange(SPEED_BINS), indexing="ij")
    cells = np.stack([ball / (BALL_BINS - 1), beam / (BEAM_BINS - 1),
                      speed / (SPEED_BINS - 1)], axis=-1) * 2 - 1
    return cells.reshape(-1, 3)


def _sigmoid(z):
    """neat-python's sigmoid (``5 z`` clipped to +-60), on arrays."""
    return 1.0 / (1.0 + np.exp(-np.clip(5.0 * z, -60.0, 60.0)))


def network_table(net, inputs):
    """The motor bits of a neat-python ``FeedForwardNetwork`` for all 570 cells at once: its
    ``activate`` on each row of ``inputs``, its own node order and sums, vectorised (sigmoid
    and sum are the configuration's only activation and aggregation)."""
    values = {k: inputs[:, j] for j, k in enumerate(net.input_nodes)}
    zero = np.zeros(len(inputs))
    for node, _, _, bias, response, links in net.node_evals:
        total = zero
        for i, w in links:
            total = total + values.get(i, zero) * w
        values[node] = _sigmoid(bias + response * total)
    return (values.get(net.output_nodes[0], zero) > 0.5).astype(np.uint8)


def run_neat(scorer, seed, s):
    neat = library("neat", "neat-python")
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "config-feedforward"
        path.write_text(config_text(s))
        config = neat.Config(neat.DefaultGenome, neat.DefaultReproduction,
                             neat.DefaultSpeciesSet, neat.DefaultStagnation, str(path))
    random.seed(seed)
    inputs = bin_inputs()
    generations = [0]

    def evaluate(genomes, config):
        tables = []
        for _, genome in genomes:
            net = neat.nn.FeedForwardNetwork.create(genome, config)
            tables.append(network_table(net, inputs))
        fitness = scorer(np.array(tables, np.uint8))
        for (_, genome), f in zip(genomes, fitness.tolist()):
            genome.fitness = float(f)
        generations[0] += 1

    population = neat.Population(config, seed=seed)
    try:
        population.run(evaluate, 10 ** 9)          # the scorer ends the run
    finally:
        scorer.result_extra = dict(neat_generations=generations[0])


#: The settings written into the configuration (the XOR example's values by default).
_CONFIGURED = ("pop_size", "conn_add_prob", "node_add_prob", "weight_mutate_power")

NEAT = register(Peer(
    "neat", "neat", "neat-python NEAT", "ordinal sensor bins (3 inputs)", run_neat,
    settings={"pop_size": (150, positive_int, "a positive integer"),
              "conn_add_prob": (0.5, probability, "a probability"),
              "node_add_prob": (0.2, probability, "a probability"),
              "weight_mutate_power": (0.5, positive_number, "a positive number")}))

assert TABLE_SHAPE == (BALL_BINS, BEAM_BINS, SPEED_BINS)
