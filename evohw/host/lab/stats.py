"""Small statistics for comparing groups of evolved controllers: quartiles and the Mann-Whitney U
test with an exact (or, for large groups, a seeded Monte Carlo) permutation p-value, in numpy."""

import itertools
import math

import numpy as np

__all__ = ["quartiles", "mann_whitney"]

#: Up to this many label assignments the permutation distribution is enumerated exactly
#: (10 against 10 controllers: C(20, 10) = 184,756).
EXACT_LIMIT = 200_000


def quartiles(values):
    """(q1, median, q3) of a non-empty sequence (linear interpolation), or Nones."""
    values = np.asarray(list(values), float)
    if not values.size:
        return None, None, None
    q1, median, q3 = np.quantile(values, [0.25, 0.5, 0.75])
    return float(q1), float(median), float(q3)


def _ranks(x):
    """Average ranks (1-based), ties sharing the mean of their ranks."""
    order = np.argsort(x, kind="stable")
    ranks = np.empty(x.size, float)
    sorted_x = x[order]
    i = 0
    while i < x.size:
        j = i
        while j + 1 < x.size and sorted_x[j + 1] == sorted_x[i]:
            j += 1
        ranks[order[i:j + 1]] = (i + j) / 2 + 1
        i = j + 1
    return ranks


def mann_whitney(a, b, *, permutations=100_000, seed=0):
    """Two-sided Mann-Whitney U test of ``a`` against ``b``.

    Returns a dict: ``u`` (U of ``a``), ``effect`` (U / (n_a n_b): the probability that a value
    of ``a`` exceeds one of ``b``, ties counting half; 0.5 = no difference), ``p`` (two-sided
    permutation p-value of |U - n_a n_b / 2|: exact over every assignment of the pooled values
    to the groups when there are at most :data:`EXACT_LIMIT`, else ``permutations`` seeded
    random ones, with the +1 correction) and ``method``."""
    a, b = np.asarray(list(a), float), np.asarray(list(b), float)
    na, nb = a.size, b.size
    if not na or not nb:
        return dict(u=None, effect=None, p=None, method="empty group", n=[int(na), int(nb)])
    ranks = _ranks(np.concatenate([a, b]))
    offset = na * (na + 1) / 2
    centre = na * nb / 2
    observed = abs(ranks[:na].sum() - offset - centre)
    total = math.comb(na + nb, na)
    if total <= EXACT_LIMIT:
        sums = np.array([ranks[list(c)].sum()
                         for c in itertools.combinations(range(na + nb), na)])
        p = float(np.mean(np.abs(sums - offset - centre) >= observed - 1e-9))
        method = f"exact permutation ({total:,} assignments)"
    else:
        rng = np.random.default_rng(seed)
        perms = rng.permuted(np.tile(np.arange(na + nb), (permutations, 1)), axis=1)
        sums = ranks[perms[:, :na]].sum(axis=1)
        hits = int(np.sum(np.abs(sums - offset - centre) >= observed - 1e-9))
        p = (hits + 1) / (permutations + 1)
        method = f"Monte Carlo permutation ({permutations:,}, seed {seed})"
    u = float(ranks[:na].sum() - offset)
    return dict(u=u, effect=u / (na * nb), p=p, method=method, n=[int(na), int(nb)])
