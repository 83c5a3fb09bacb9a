"""Random linear policies, the baseline of the threshold unit's and NEAT's representations:
threshold units with weights drawn at random, scored in batches until one reaches the target.

``inputs = "one-hot"``: the 32 bits of the sensor word and a bias, the space ``cma-es``
searches (:func:`evohw.host.lab.peers.cma_peers.threshold_tables`); ``inputs = "bins"``: the three
ordinal bins scaled to -1 ... +1 and a bias, the inputs of ``neat``'s networks
(:func:`evohw.host.lab.peers.neat_peer.bin_inputs`), whose first networks are a sigmoid of such a
sum. The weights are standard normal: the motor bit is the sign of the sum, which does not
change with the weights' scale, so any isotropic normal draws the same policies. numpy's
generator is seeded with the run's seed."""

import numpy as np

from evohw.host.lab.peers.cma_peers import threshold_tables
from evohw.host.lab.peers.common import Peer, positive_int, register
from evohw.host.lab.peers.neat_peer import bin_inputs

__all__ = ["RANDOM_LINEAR", "bin_threshold_tables"]


def bin_threshold_tables(weights):
    """The 570-cell tables of ``w . (ball, beam, speed) + bias > 0`` on the scaled bins
    (weights (n, 4))."""
    weights = np.atleast_2d(np.asarray(weights, np.float64))
    return ((bin_inputs() @ weights[:, :3].T + weights[:, 3]).T > 0).astype(np.uint8)


def run_random_linear(scorer, seed, s):
    rng = np.random.default_rng(seed)
    one_hot = s["inputs"] == "one-hot"
    while True:
        weights = rng.standard_normal((s["batch"], 33 if one_hot else 4))
        scorer(threshold_tables(weights, 0) if one_hot else bin_threshold_tables(weights))


RANDOM_LINEAR = register(Peer(
    "random-linear", "numpy", "random linear policies",
    "threshold unit (one-hot word: 33 weights; bins: 4)", run_random_linear,
    settings={
        "inputs": ("one-hot", lambda v: v in ("one-hot", "bins"), "one-hot or bins"),
        "batch": (100, positive_int, "a positive integer"),
    }))
