"""The software GA of thesis ch. 7: lookup tables as chromosomes, the population at once.

A chromosome is a table of levels 0 ... 10 (uint8, any shape); the population is one array
``(P, *shape)``. A task (:class:`evohw.sim.lut.beam.BeamTask`,
:class:`evohw.sim.lut.pendulum.PendulumTask`) scores a whole population in one compiled call;
scores are integers per start (ms or RK4 steps), so comparisons and the stop when solved are
exact.

One generation (population P = 100, even):

1. **Tournament** of two over adjacent pairs ``(0, 1), (2, 3), ...``: the fitter one survives
   (a tie keeps the first), the loser is dropped. The P/2 survivors keep their scores (the
   evaluation is deterministic, so they are not evaluated again).
2. **Shuffle** the survivors; adjacent survivors ``(0, 1), (2, 3), ...`` are parent pairs.
3. **Two-point crossover** on the table axes: per pair, two cut points are drawn on each of the
   first ``cut_axes`` axes (two distinct boundaries ``lo < hi`` of ``0 ... n``, uniformly), i.e.
   the two opposite corners of a block; the two children are the parents with that block
   swapped. The remaining axes (the beam's speed axis) go whole. P/2 children in all.
4. **Creeping mutation** of the children only (a survivor is never changed, so the best table
   is never lost; ``mutation="flip"`` inverts bits instead, for the controller chromosomes of
   :class:`evohw.sim.engine.chromosome_task.ChromosomeTask`): a mutated gene moves one level up or
   down (equally likely), clipped to 0 ... 10 (so a gene at an end may stay put). Either
   ``mutants`` children get exactly ``mutant_genes`` distinct genes each (pendulum: 5
   children, 10 genes), or every gene of every child mutates with probability ``gene_rate``
   (beam: 2 %). The thesis' "5 of the 100 offspring" is read as 5 of each generation's new
   members.
5. The new population is survivors + children, shuffled (so the next tournament pairs random
   members); only the children are evaluated.

Random draws come from one ``numpy.random.Generator`` in this order: initial tables; per
generation the survivor shuffle, the cuts pair by pair, the mutation, the population shuffle.
"""

import time
from dataclasses import asdict, dataclass

import numpy as np

from evohw.sim.lut.tables import LEVELS

__all__ = ["GAConfig", "PENDULUM_GA", "BEAM_GA", "random_population", "tournament",
           "crossover_cuts", "crossover", "creep", "mutate_children", "next_generation",
           "evolve"]


@dataclass(frozen=True)
class GAConfig:
    """Parameters of the GA (see the module docstring).

    Raises
    ------
    ValueError
        Naming the parameter and the bad value.
    """
    population: int = 100
    generations: int = 500
    mutants: int | None = None
    mutant_genes: int | None = None
    gene_rate: float | None = None
    #: "creep" (a gene moves one level, the lookup tables) or "flip" (a bit is inverted, the
    #: controller chromosomes of :class:`evohw.sim.engine.chromosome_task.ChromosomeTask`)
    mutation: str = "creep"

    def __post_init__(self):
        if not (isinstance(self.population, int) and self.population >= 4
                and self.population % 4 == 0):
            raise ValueError(f"population must be a multiple of 4 and >= 4 (pairs of pairs), "
                             f"got {self.population!r}")
        if not (isinstance(self.generations, int) and self.generations >= 0):
            raise ValueError(f"generations must be a non-negative integer, "
                             f"got {self.generations!r}")
        if self.mutation not in ("creep", "flip"):
            raise ValueError(f"mutation must be 'creep' or 'flip', got {self.mutation!r}")
        if (self.mutant_genes is None) == (self.gene_rate is None):
            raise ValueError("give exactly one of mutant_genes (with mutants) and gene_rate")
        if self.gene_rate is not None and not 0 <= self.gene_rate <= 1:
            raise ValueError(f"gene_rate must be in 0 ... 1, got {self.gene_rate!r}")
        if self.mutant_genes is not None:
            if self.mutants is None or not 0 <= self.mutants <= self.population // 2:
                raise ValueError(f"mutants must be in 0 ... population/2 "
                                 f"({self.population // 2}), got {self.mutants!r}")
            if self.mutant_genes < 0:
                raise ValueError(f"mutant_genes must be >= 0, got {self.mutant_genes!r}")

    def with_(self, **changes):
        return GAConfig(**{**asdict(self), **changes})

    def to_dict(self):
        return asdict(self)


#: Thesis ch. 7 settings: pendulum - 5 mutants of 10 genes; beam - 2 % of every child's genes.
PENDULUM_GA = GAConfig(mutants=5, mutant_genes=10)
BEAM_GA = GAConfig(gene_rate=0.02)


def random_population(rng, size, shape, levels=LEVELS):
    """``size`` random tables of levels 0 ... ``levels`` - 1 (uniform), uint8
    ``(size, *shape)``."""
    return rng.integers(0, levels, (size, *shape), dtype=np.uint8)


def tournament(scores):
    """Indices of the winners of the adjacent pairs (ties keep the first)."""
    scores = np.asarray(scores)
    if scores.size % 2:
        raise ValueError(f"the tournament needs an even population, got {scores.size}")
    first = np.arange(0, scores.size, 2)
    return np.where(scores[first] >= scores[first + 1], first, first + 1)


def crossover_cuts(rng, shape, cut_axes):
    """One crossover's block: ``((lo, hi), ...)`` for the first ``cut_axes`` axes of ``shape``."""
    cuts = []
    for n in shape[:cut_axes]:
        lo, hi = np.sort(rng.choice(n + 1, 2, replace=False))
        cuts.append((int(lo), int(hi)))
    return tuple(cuts)


def crossover(a, b, cuts):
    """The two children of tables ``a`` and ``b``: each parent with the block ``cuts`` taken
    from the other."""
    block = tuple(slice(lo, hi) for lo, hi in cuts)
    c1, c2 = a.copy(), b.copy()
    c1[block], c2[block] = b[block], a[block]
    return c1, c2


def creep(genes, positions, signs):
    """Move the genes at flat ``positions`` by ``signs`` (+-1) levels, clipped to 0 ... 10
    (in place on a contiguous array; returns it)."""
    flat = genes.reshape(-1)
    flat[positions] = np.clip(flat[positions].astype(np.int16) + signs, 0, LEVELS - 1)
    return genes


def mutate_children(children, rng, config):
    """Creeping mutation of the children (in place) as ``config`` says. Returns a bool array:
    which children were touched (a clipped gene may leave one unchanged)."""
    n = len(children)
    touched = np.zeros(n, bool)
    if config.mutation == "flip":
        return _flip_children(children, rng, config)
    if config.gene_rate is not None:
        mask = rng.random(children.shape) < config.gene_rate
        signs = rng.integers(0, 2, children.shape, dtype=np.int16) * 2 - 1
        np.copyto(children, np.clip(children + mask * signs, 0, LEVELS - 1).astype(np.uint8))
        touched[:] = mask.reshape(n, -1).any(axis=1)
        return touched
    genes = children[0].size
    for k in rng.choice(n, config.mutants, replace=False):
        positions = rng.choice(genes, config.mutant_genes, replace=False)
        signs = rng.integers(0, 2, config.mutant_genes, dtype=np.int16) * 2 - 1
        creep(children[k], positions, signs)
        touched[k] = config.mutant_genes > 0
    return touched


def _flip_children(children, rng, config):
    """Bit-flip mutation of 0/1 children (in place): every gene with probability
    ``gene_rate``, or ``mutant_genes`` distinct genes of ``mutants`` children."""
    n = len(children)
    touched = np.zeros(n, bool)
    if config.gene_rate is not None:
        mask = rng.random(children.shape) < config.gene_rate
        children ^= mask.astype(np.uint8)
        touched[:] = mask.reshape(n, -1).any(axis=1)
        return touched
    genes = children[0].size
    for k in rng.choice(n, config.mutants, replace=False):
        children[k].reshape(-1)[rng.choice(genes, config.mutant_genes, replace=False)] ^= 1
        touched[k] = config.mutant_genes > 0
    return touched


def next_generation(population, per_start, rng, config, cut_axes):
    """One generation's selection and breeding (steps 1-5 of the module docstring).

    ``per_start`` (P, S) holds each member's score per start; the tournament compares their
    sums. Returns ``(population, per_start)``: the new population and the rows known without
    evaluation (survivors), with -1 rows for the children.
    """
    winners = tournament(per_start.sum(axis=1))
    winners = winners[rng.permutation(winners.size)]
    parents = population[winners]
    children = np.empty_like(parents)
    for k in range(0, len(parents), 2):
        cuts = crossover_cuts(rng, parents.shape[1:], cut_axes)
        children[k], children[k + 1] = crossover(parents[k], parents[k + 1], cuts)
    mutate_children(children, rng, config)
    new = np.concatenate([parents, children])
    known = np.concatenate([per_start[winners], np.full_like(per_start[winners], -1)])
    order = rng.permutation(len(new))
    return new[order], known[order]


def evolve(task, config, seed, *, on_generation=None, should_stop=None, resume_from=None):
    """Run the GA on ``task`` until a table solves it or ``config.generations`` generations
    have bred.

    The task protocol (:class:`evohw.sim.lut.beam.BeamTask`,
    :class:`evohw.sim.lut.pendulum.PendulumTask`): ``shape`` (one table), ``cut_axes``,
    ``evaluate(population) -> int64 (P, S)`` (score per start), ``goal`` (S,) (solved when every
    start's score reaches its goal) and ``seconds(summed score) -> fitness in s``. The fitness
    compared is the sum over starts.

    ``on_generation(entry)`` is called after generation 0 (the random population) and after
    every bred generation with the log entry ``{generation, best_s, mean_s, solved,
    evaluated, wall_s}``. Returns a dict: ``history`` (the entries), ``best`` (table: the
    fittest solver if any, else the fittest), ``best_per_start``, ``best_s``, ``generations``
    (bred generations done), ``success`` (solved), ``wall_s``, ``evaluations`` (tables scored).

    ``should_stop()`` is asked after every generation; when it says yes the run ends there
    with ``interrupted`` true and ``state`` (JSON-ready: population, scores, generation and the
    random generator's state), from which ``resume_from=state`` goes on exactly.
    """
    rng = np.random.default_rng(seed)
    t0 = time.perf_counter()
    if resume_from is None:
        population = random_population(rng, config.population, task.shape,
                                       getattr(task, "levels", LEVELS))
        per_start = np.asarray(task.evaluate(population), np.int64)
        evaluations = len(population)
        history, wall_before = [], 0.0
    else:
        population = np.array(resume_from["population"], np.uint8).reshape(
            config.population, *task.shape)
        per_start = np.array(resume_from["per_start"], np.int64)
        rng.bit_generator.state = resume_from["rng"]
        evaluations = resume_from["evaluations"]
        history, wall_before = list(resume_from["history"]), resume_from["wall_s"]
        t0 -= wall_before

    def solved():
        return (per_start >= task.goal).all(axis=1)

    def record(generation, evaluated):
        total = per_start.sum(axis=1)
        entry = dict(generation=generation, best_s=float(task.seconds(total.max())),
                     mean_s=float(task.seconds(total.mean())), solved=int(solved().sum()),
                     evaluated=evaluated, wall_s=round(time.perf_counter() - t0, 4))
        history.append(entry)
        if on_generation is not None:
            on_generation(entry)

    if resume_from is None:
        record(0, evaluations)
    generation = history[-1]["generation"]
    interrupted = False
    while not solved().any() and generation < config.generations:
        if should_stop is not None and should_stop():
            interrupted = True
            break
        generation += 1
        population, per_start = next_generation(population, per_start, rng, config,
                                                task.cut_axes)
        fresh = per_start[:, 0] < 0
        per_start[fresh] = task.evaluate(population[fresh])
        evaluations += int(fresh.sum())
        record(generation, int(fresh.sum()))
    total = per_start.sum(axis=1)
    best = int(np.argmax(np.where(solved(), total, -1) if solved().any() else total))
    return dict(history=history, best=population[best].copy(),
                best_per_start=per_start[best].copy(), best_s=float(task.seconds(total[best])),
                generations=generation, success=bool(solved()[best]),
                wall_s=time.perf_counter() - t0, evaluations=evaluations,
                interrupted=interrupted,
                state=dict(population=population.reshape(-1).tolist(),
                           per_start=per_start.tolist(), rng=rng.bit_generator.state,
                           evaluations=evaluations, history=history,
                           wall_s=time.perf_counter() - t0))
