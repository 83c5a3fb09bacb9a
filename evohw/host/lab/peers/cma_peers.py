"""pycma peers: CMA-ES over the weights of a small controller on the one-hot sensor word (a
linear threshold unit, or a network with ``hidden`` tanh units), and sep-CMA-ES (diagonal
covariance) over 570 table logits (motor bit = logit > 0). pycma minimises, so it is told the
negated fitness; when its own stopping rules end a run before the budget, it restarts with the
same settings and the next seed (``restarts`` in the result)."""

import numpy as np

from evohw.host.lab.peers.common import Peer, library, positive_int, positive_number, register
from evohw.params.sensors import reachable_words

__all__ = ["CMA_ES", "SEP_CMA", "word_bits", "threshold_tables"]


def word_bits():
    """The 570 one-hot sensor words as bits, float (570, 32)."""
    return ((reachable_words()[:, None] >> np.arange(32)) & 1).astype(np.float64)


def threshold_tables(weights, hidden):
    """The 570-cell tables of controllers on the one-hot word: ``hidden = 0``: the motor bit is
    ``w . word + bias > 0`` (33 weights); otherwise ``tanh`` hidden units then a linear output
    (``33 * hidden + hidden + 1`` weights)."""
    bits = word_bits()
    weights = np.atleast_2d(np.asarray(weights, np.float64))
    if hidden == 0:
        return ((bits @ weights[:, :32].T + weights[:, 32]).T > 0).astype(np.uint8)
    out = []
    for w in weights:
        w1 = w[:33 * hidden].reshape(hidden, 33)
        w2 = w[33 * hidden:]
        h = np.tanh(bits @ w1[:, :32].T + w1[:, 32])
        out.append((h @ w2[:hidden] + w2[hidden]) > 0)
    return np.array(out, np.uint8)


def _dimension(hidden):
    return 33 if hidden == 0 else 33 * hidden + hidden + 1


def _run(scorer, seed, s, dimension, to_tables, diagonal):
    cma = library("cma", "pycma")
    restarts = 0
    try:
        while True:
            options = {"seed": seed * 1000 + restarts + 1, "verbose": -9,
                       "CMA_diagonal": diagonal, "maxiter": np.inf, "tolfun": 0,
                       "tolflatfitness": 1e9}
            if s["popsize"] is not None:
                options["popsize"] = s["popsize"]
            es = cma.CMAEvolutionStrategy(np.zeros(dimension), s["sigma0"], options)
            while not es.stop():
                solutions = es.ask()
                fitness = scorer(to_tables(np.array(solutions)))
                es.tell(solutions, [-float(f) for f in fitness])
            restarts += 1
    finally:
        scorer.result_extra = dict(restarts=restarts, dimension=dimension)


def run_cma_es(scorer, seed, s):
    _run(scorer, seed, s, _dimension(s["hidden"]), lambda x: threshold_tables(x, s["hidden"]),
         False)


def run_sep_cma(scorer, seed, s):
    _run(scorer, seed, s, 570, lambda x: (x > 0).astype(np.uint8), True)


def _optional_int(value):
    return value is None or positive_int(value)


CMA_ES = register(Peer(
    "cma-es", "cma", "pycma CMA-ES", "one-hot sensor word (threshold unit weights)", run_cma_es,
    settings={
        "hidden": (0, lambda h: not isinstance(h, bool) and isinstance(h, int) and 0 <= h <= 16,
                   "0 (a threshold unit) ... 16 hidden units"),
        "sigma0": (0.5, positive_number, "a positive number"),
        "popsize": (None, _optional_int, "a positive integer (default pycma's 4 + 3 ln n)"),
    }))

SEP_CMA = register(Peer(
    "sep-cma", "cma", "pycma sep-CMA-ES", "RAM table (570 logits)", run_sep_cma,
    settings={
        "sigma0": (1.0, positive_number, "a positive number"),
        "popsize": (None, _optional_int, "a positive integer (default pycma's 4 + 3 ln n)"),
    }))
