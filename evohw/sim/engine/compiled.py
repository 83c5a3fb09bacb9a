"""The fast bit-exact evolution engine: GA, LFSR, vFPGA and beam in compiled (numba) loops.

It runs the control program's evolution (docs/systems.md, Control program) of either system and
produces the same per-generation log as the clear model and the RTL for the same seed
(``tests/test_engine.py``). What makes it fast, each idea exact (docs/engine.md):

* **Bit-sliced controller table.** Once per offspring, the vFPGA's motor bit for all 570
  sensor states in ~1.5 us (:mod:`evohw.sim.engine.planes`), kept as a 570-bit plane.
* **Look-ups only when the state's cell changes.** Each sensor field keeps the value range of
  its bin; while x, v and b stay inside, the cell and so the motor bit cannot change.
* **Neutral offspring.** If the offspring answers every state the parent's run visited as the
  parent did, its run *is* the parent's run: same fitness, nothing simulated.
* **Resume at the divergence.** Otherwise the offspring's run equals the parent's up to the
  first step at which the parent's run entered a state the offspring answers differently. The
  parent's visit logs, for each state (cell) it visited, the step of the first visit and the
  beam state then, so the offspring starts simulating at that step, not at reset.
* Every intermediate is int64 (no product can wrap, :func:`evohw.params.beam.reachable_bounds`).

The engine's state between calls (LFSR, parents, best fitness, generation) is small and
explicit, so it can be checkpointed and resumed exactly (:meth:`CompiledEvolution.state_dict`).

**Evolving under faults** (``CompiledEvolution(..., faults=FaultInjection())``, docs/artefacts.md):
every evaluation also runs the chromosome with one single fault (or ``per_evaluation`` of them,
one per run) drawn at random (a stuck-at LE output bit or a flipped configuration bit,
:mod:`evohw.sim.vfpga.faults`) from the engine's own seeded generator, and scores the smallest of
the fault-free and the faulty fitnesses. The shortcuts stay exact: a run depends only on the motor
plane it uses, so a faulty run is compared with the same chromosome's fault-free run like an
offspring with its parent. Without faults nothing changes.
"""

import time
from dataclasses import dataclass

import numpy as np
from numba import njit

from evohw.params.controllers import get_controller, is_vfpga
from evohw.params.ga import MASK, MAX_POINTS, state_from_seed
from evohw.params.sensors import TABLE_SIZE
from evohw.params.systems import SystemSpec
from evohw.sim.beam.fast import bin_index, cell_index, next_state, params_tuple, track_bin
from evohw.sim.engine.planes import (
    ARCH_CODES,
    LANES,
    decoded_buffers,
    fault_masks,
    input_planes,
    motor_plane,
    motor_plane_faulty,
    plane_bit,
)
from evohw.sim.vfpga.faults import FAULT_CLASSES, fault_codes, parse_classes

__all__ = ["CompiledEvolution", "EngineStats", "LogChunk", "CH9_THRESHOLDS", "FaultInjection"]

_MASK = np.int64(MASK)
_NEG, _POS = np.int64(-(2**62)), np.int64(2**62)       # beyond any reachable value
_ONE = np.uint64(1)
#: ch.9 rate schedule (evohw.params.systems.ch9_rate): one point fewer at each threshold of the best
#: fitness (tests/test_engine.py checks the two stay equal).
CH9_THRESHOLDS = np.array([2_000, 20_000, 150_000], np.int64)


# --- LFSR (evohw.sim.ga.lfsr) ---------------------------------------------------------------------

@njit(cache=True, inline="always")
def _draw(lfsr, n):
    s = lfsr[0]
    value = np.int64(0)
    for j in range(n):
        bit = s & 1
        s >>= 1
        if bit:
            s ^= _MASK
        value |= bit << j
    lfsr[0] = s
    return value


# --- the fault generator (evolving under faults) ------------------------------------------------
#
# SplitMix64: a 64-bit state, one addition and two multiply-xorshift rounds per draw; the engine's
# own stream, independent of the LFSR (whose draws are the hardware's), deterministic per seed.

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_MIX1, _MIX2 = np.uint64(0xBF58476D1CE4E5B9), np.uint64(0x94D049BB133111EB)
#: Mixed into the user seed so the fault stream does not start at SplitMix64's 0, 1, 2, ...
_FAULT_SEED_SALT = 0x6576_6F68_7746_6C74              # "evohwFlt"


@njit(cache=True, inline="always")
def _splitmix(rng):
    s = rng[0] + _GOLDEN
    rng[0] = s
    z = (s ^ (s >> np.uint64(30))) * _MIX1
    z = (z ^ (z >> np.uint64(27))) * _MIX2
    return z ^ (z >> np.uint64(31))


def _fault_seed(seed):
    return (int(seed) ^ _FAULT_SEED_SALT) & ((1 << 64) - 1)


# --- one run of the beam --------------------------------------------------------------------------
#
# A visit log (one for the parent's run, one for the offspring's, selected by index r; a third,
# record 2, is the scratch record of the faulty runs when evolving under faults):
#   motor[r]    uint64[LANES]  the controller's motor plane (bit c: motor bit of cell c)
#   count[r]                   number of cells the run visited
#   cells[r], steps[r], states[r]  the visits in order: cell, step of the first visit, (x, v, b)
#   order[r]    int64[570]     position of each cell in that list, -1 if not visited

@njit(cache=True, inline="always")
def _window(index, edges):
    """The value range [lo, hi) of bin ``index``."""
    lo = edges[index - 1] if index > 0 else _NEG
    hi = edges[index] if index < edges.shape[0] else _POS
    return lo, hi


@njit(cache=True, inline="always")
def _cell(x, v, b, ball, speed, beam, ball_edges, speed_edges, beam_edges):
    """The cell of state (x, v, b), its bins tracked from (ball, speed, beam), and the value
    range [lo, hi) of each of its bins: while x, v and b stay inside, the cell cannot change."""
    ball = track_bin(x, ball, ball_edges)
    speed = track_bin(v, speed, speed_edges)
    beam = track_bin(b, beam, beam_edges)
    x_lo, x_hi = _window(ball, ball_edges)
    v_lo, v_hi = _window(speed, speed_edges)
    b_lo, b_hi = _window(beam, beam_edges)
    return (ball, speed, beam, cell_index(ball, beam, speed), x_lo, x_hi, v_lo, v_hi, b_lo,
            b_hi)


@njit(cache=True)
def _visit(cell, step, x, v, b, count, cells, steps, states, order):
    """Record the first visit of ``cell`` in one visit log (1-d views; ``count`` a 1-element
    view). Callers test ``order[cell] < 0`` first: passing the arrays costs more than the test,
    and the stepping loop ran six times slower when every cell change made the call."""
    n = count[0]
    cells[n] = cell
    steps[n] = step
    states[n, 0] = x
    states[n, 1] = v
    states[n, 2] = b
    order[cell] = n
    count[0] = n + 1


@njit(cache=True)
def _clear(r, count, cells, order):
    """Forget the visits of visit log ``r``."""
    for n in range(count[r]):
        order[r, cells[r, n]] = -1
    count[r] = 0


@njit(cache=True)
def _simulate(r, x, v, b, fitness, beam_args, motor, count, cells, steps, states, order,
              stats):
    """Run the beam from state (x, v, b) after ``fitness`` steps to the end of the evaluation,
    with the controller of record ``r``, recording first visits; returns the fitness.
    ``stats[0]`` counts the steps simulated."""
    (_, _, _, step, limit, stop_left, stop_right, max_fitness,
     ball_edges, speed_edges, beam_edges) = beam_args
    plane, n_r, cells_r, steps_r, states_r, order_r = (motor[r], count[r:r + 1], cells[r],
                                                       steps[r], states[r], order[r])
    start = fitness
    ball, speed, beam, cell, x_lo, x_hi, v_lo, v_hi, b_lo, b_hi = _cell(
        x, v, b, bin_index(x, ball_edges), bin_index(v, speed_edges), bin_index(b, beam_edges),
        ball_edges, speed_edges, beam_edges)
    if order_r[cell] < 0:
        _visit(cell, fitness, x, v, b, n_r, cells_r, steps_r, states_r, order_r)
    m = plane_bit(plane, cell)
    while True:
        x, v, b = next_state(x, v, b, m, step, limit)
        fitness += 1
        if fitness >= max_fitness or x < stop_left or x > stop_right:
            break
        if x < x_lo or x >= x_hi or v < v_lo or v >= v_hi or b < b_lo or b >= b_hi:
            # A new cell: its motor bit, its visit, and its value range.
            ball, speed, beam, cell, x_lo, x_hi, v_lo, v_hi, b_lo, b_hi = _cell(
                x, v, b, ball, speed, beam, ball_edges, speed_edges, beam_edges)
            if order_r[cell] < 0:
                _visit(cell, fitness, x, v, b, n_r, cells_r, steps_r, states_r, order_r)
            m = plane_bit(plane, cell)
    stats[0] += fitness - start
    return fitness


# --- the evolution --------------------------------------------------------------------------------

@njit(cache=True)
def _config_of(units, config_bits, config):
    for u in range(units.shape[0]):
        config[u * config_bits:(u + 1) * config_bits] = units[u, :config_bits]


@njit(cache=True)
def _ga_reset(lfsr, parent, offspring, pos_width):
    length = parent.shape[1]
    for u in range(parent.shape[0]):
        for lo in range(0, length, pos_width):
            chunk = _draw(lfsr, pos_width)
            for j in range(min(pos_width, length - lo)):
                parent[u, lo + j] = (chunk >> j) & 1
    offspring[:, :] = parent


@njit(cache=True)
def _evaluate_parent(r, parent, config_bits, config, vfpga, beam_args, runs, stats):
    """The parent's run from reset into record ``r``; returns its fitness."""
    arch, planes, sel, func, work = vfpga
    motor, count, cells, steps, states, order = runs
    _config_of(parent, config_bits, config)
    motor_plane(arch, config, planes, sel, func, work, motor[r])
    _clear(r, count, cells, order)
    return _simulate(r, beam_args[0], beam_args[1], beam_args[2], 0, beam_args, motor,
                     count, cells, steps, states, order, stats)


@njit(cache=True)
def _fault_plane(vfpga, config, out, code, index, masks):
    """The motor plane of ``config`` with one fault into ``out``: code 0 / 1 holds LE output
    bit ``index`` at 0 / 1, code 2 flips configuration bit ``index`` (restored after)."""
    arch, planes, sel, func, work = vfpga
    stuck0, stuck1 = masks
    if code == 2:
        config[index] ^= 1
        motor_plane(arch, config, planes, sel, func, work, out)
        config[index] ^= 1
    else:
        mask = stuck0 if code == 0 else stuck1
        mask[index] = 1
        motor_plane_faulty(arch, config, planes, sel, func, work, out, stuck0, stuck1)
        mask[index] = 0


@njit(cache=True)
def _faulty_run(base, free, config, vfpga, beam_args, runs, faults, use_neutral, use_resume,
                stats):
    """The faulty run of an evaluation: a fault drawn at random, the chromosome in ``config``
    run with it (scratch record 2); returns its fitness. ``base`` is the record of the same
    chromosome's fault-free run and ``free`` its fitness: the faulty run is that run up to the
    first visited cell the fault changes (the shortcuts' argument, with the faulty plane in
    the offspring's place). ``faults`` = (draw table, generator state, masks, counters:
    [faulty runs simulated, faulty runs that were the fault-free run], faulty runs per
    evaluation)."""
    codes, rng, masks, fault_stats, _ = faults
    motor, count, cells, steps, states, order = runs
    d = np.int64(_splitmix(rng) % np.uint64(codes.shape[0]))
    _fault_plane(vfpga, config, motor[2], codes[d, 0], codes[d, 1], masks)
    first = _divergence(base, 2, motor, count, order)
    if first < 0 and use_neutral:
        fault_stats[1] += 1
        return free
    fault_stats[0] += 1
    _clear(2, count, cells, order)
    # Record 2 is scratch (only its fitness is used), so the base's earlier visits are not
    # copied into it before resuming.
    if first < 0 or not use_resume:
        t0 = 0
        x, v, b = beam_args[0], beam_args[1], beam_args[2]
    else:
        t0 = steps[base, first]
        x, v, b = states[base, first, 0], states[base, first, 1], states[base, first, 2]
        stats[1] += t0
    return _simulate(2, x, v, b, t0, beam_args, motor, count, cells, steps, states, order,
                     stats)


@njit(cache=True)
def _start(lfsr, parent, offspring, pos_width, config_bits, config, vfpga, beam_args, runs,
           stats, faults, use_neutral, use_resume, state):
    """GA reset, then generation 0: the random parent evaluated into visit log 0 (and, under
    faults, with a random fault). Sets ``state``'s best, parent record (0) and parent
    fault-free fitness."""
    _ga_reset(lfsr, parent, offspring, pos_width)
    free = _evaluate_parent(0, parent, config_bits, config, vfpga, beam_args, runs, stats)
    fitness = free
    if faults[0].shape[0] > 0:                # config holds the parent's configuration
        for _ in range(faults[4]):
            fitness = min(fitness, _faulty_run(0, free, config, vfpga, beam_args, runs, faults,
                                               use_neutral, use_resume, stats))
    state[1] = fitness
    state[2] = 0
    state[3] = free
    return fitness


@njit(cache=True)
def _mutate(lfsr, parent, offspring, pos_width, rate_from_chromosome, best, rates):
    """Offspring = parent with each unit's points inverted, units in order on the shared LFSR;
    fills ``rates``; returns whether any bit changed."""
    units, length = parent.shape
    changed = False
    for u in range(units):
        if rate_from_chromosome:
            rate = 1 + parent[u, length - 2] + 2 * parent[u, length - 1]
        else:
            rate = MAX_POINTS
            for t in CH9_THRESHOLDS:
                if best >= t:
                    rate -= 1
        rates[u] = rate
        offspring[u, :] = parent[u, :]
        for _ in range(rate):
            pos = _draw(lfsr, pos_width)
            if pos < length:
                offspring[u, pos] ^= 1
        for k in range(length):
            if offspring[u, k] != parent[u, k]:
                changed = True
                break
    return changed


@njit(cache=True)
def _divergence(p, o, motor, count, order):
    """Position in the parent's visit list of the first visited cell the offspring answers
    differently, or -1 if there is none (the offspring is neutral)."""
    first = count[p]
    for ln in range(LANES):
        diff = motor[p, ln] ^ motor[o, ln]
        bit = 0
        while diff:
            if diff & _ONE:
                cell = ln * 64 + bit
                if cell < TABLE_SIZE and 0 <= order[p, cell] < first:
                    first = order[p, cell]
            diff >>= _ONE
            bit += 1
    return -1 if first == count[p] else first


@njit(cache=True)
def _generations(state, parent, offspring, pos_width, rate_from_chromosome, config_bits,
                 config, vfpga, beam_args, runs, target, n_max, use_neutral, use_resume,
                 out_fitness, out_accepted, out_best, out_rate, stats, faults):
    """Run up to ``n_max`` generations (stopping at the target); returns how many ran.

    ``state`` = [LFSR state, best fitness, index of the parent's visit log, the parent's
    fault-free fitness (= best without faults)]. ``stats``: [steps simulated, steps skipped by
    resuming, neutral offspring]. ``use_neutral`` and ``use_resume`` switch the two shortcuts
    (both exact) off for measurements and tests. ``faults``: see :func:`_faulty_run`; an empty
    draw table means no faults."""
    arch, planes, sel, func, work = vfpga
    motor, count, cells, steps, states, order = runs
    lfsr = state[0:1]
    faulty = faults[0].shape[0] > 0
    for g in range(n_max):
        best = state[1]
        if best >= target:
            return g
        p = state[2]
        o = 1 - p
        changed = _mutate(lfsr, parent, offspring, pos_width, rate_from_chromosome, best,
                          out_rate[g])
        fitness = state[3]                    # the parent's (fault-free) fitness, if nothing
        first = -1                            # differs
        if changed or not use_neutral:
            _config_of(offspring, config_bits, config)
            motor_plane(arch, config, planes, sel, func, work, motor[o])
            first = _divergence(p, o, motor, count, order)
        base = p                              # the record of the offspring's fault-free run
        if first < 0 and use_neutral:
            stats[2] += 1
        else:
            base = o
            _clear(o, count, cells, order)
            if first < 0 or not use_resume:   # from reset
                t0 = 0
                x, v, b = beam_args[0], beam_args[1], beam_args[2]
            else:
                # The offspring's run is the parent's until its first visit of that cell: copy
                # the parent's visits before it and resume from the state there.
                for n in range(first):             # (distinct cells: all first visits)
                    _visit(cells[p, n], steps[p, n], states[p, n, 0], states[p, n, 1],
                           states[p, n, 2], count[o:o + 1], cells[o], steps[o], states[o],
                           order[o])
                t0 = steps[p, first]
                x, v, b = states[p, first, 0], states[p, first, 1], states[p, first, 2]
                stats[1] += t0
            fitness = _simulate(o, x, v, b, t0, beam_args, motor, count, cells, steps, states,
                                order, stats)
            first = 0                         # the offspring has a visit log of its own
        free = fitness
        if faulty:
            # The config buffer may hold an earlier (rejected) offspring: the neutral path
            # above does not write it.
            _config_of(offspring, config_bits, config)
            for _ in range(faults[4]):
                fitness = min(fitness, _faulty_run(base, free, config, vfpga, beam_args, runs,
                                                   faults, use_neutral, use_resume, stats))
        accepted = fitness >= best
        if accepted:
            parent[:, :] = offspring
            state[1] = fitness
            state[3] = free
            if first >= 0:
                state[2] = o                  # the offspring's run is the parent's now
        out_fitness[g] = fitness
        out_accepted[g] = accepted
        out_best[g] = state[1]
    return n_max


# --- the driver ----------------------------------------------------------------------------------

@dataclass(frozen=True)
class FaultInjection:
    """The fast engine's fault option: every evaluation is also run with one single fault of
    ``classes`` (:data:`evohw.sim.vfpga.faults.FAULT_CLASSES`: ``stuck0``, ``stuck1``, ``flip``),
    drawn uniformly from all of them by the engine's own generator (seeded from the engine's
    seed), and scores the smaller of the fault-free and the faulty fitness. With
    ``per_evaluation`` = k > 1 it runs k faulty runs, each with its own single fault, and scores
    the smallest of the k + 1 fitnesses.

    Raises
    ------
    ValueError
        An unknown fault class, or ``per_evaluation`` not a positive integer.
    """

    classes: tuple = FAULT_CLASSES
    per_evaluation: int = 1

    def __post_init__(self):
        object.__setattr__(self, "classes", parse_classes(self.classes))
        k = self.per_evaluation
        if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1:
            raise ValueError(f"per_evaluation must be a positive integer, not {k!r}")

    def to_dict(self):
        return dict(classes=list(self.classes), per_evaluation=int(self.per_evaluation))

    @classmethod
    def from_dict(cls, d):
        return cls(tuple(d["classes"]), d.get("per_evaluation", 1))


class EngineStats:
    """Counters of one engine run: steps really simulated, steps skipped by resuming an
    offspring where its run leaves the parent's, and neutral offspring (nothing simulated);
    under faults also the faulty runs simulated and those that were the fault-free run (the
    fault changed no cell the run visited)."""

    def __init__(self, raw, fault_raw=(0, 0)):
        self.steps_simulated = int(raw[0])
        self.steps_resumed = int(raw[1])
        self.neutral = int(raw[2])
        self.faulty_runs = int(fault_raw[0])
        self.faulty_unchanged = int(fault_raw[1])


class LogChunk:
    """The log entries of one compiled chunk, kept as arrays: turning a million generations
    into dicts and JSON one by one would cost more than running them."""

    def __init__(self, first_generation, fitness, accepted, best, rate, wall_s, rate_per_unit):
        self.first = first_generation
        self.fitness, self.accepted, self.best, self.rate = fitness, accepted, best, rate
        self.wall_s = wall_s
        self.rate_per_unit = rate_per_unit

    def __len__(self):
        return len(self.fitness)

    def _rates(self):
        if self.rate_per_unit:
            return [[int(k) for k in row] for row in self.rate.tolist()]
        return [int(r) for r in self.rate[:, 0].tolist()]

    def entries(self):
        """The entries as dicts (the control program's log format)."""
        return [dict(generation=self.first + g, fitness=f, accepted=bool(a), best=b, rate=r,
                     wall_s=self.wall_s)
                for g, (f, a, b, r) in enumerate(zip(self.fitness.tolist(),
                                                     self.accepted.tolist(),
                                                     self.best.tolist(), self._rates()))]

    def jsonl(self):
        """The entries as JSON lines, formatted directly (what json.dumps with compact
        separators writes)."""
        wall = repr(float(self.wall_s))
        rates = ["[" + ",".join(map(str, r)) + "]" if self.rate_per_unit else str(r)
                 for r in self._rates()]
        return "".join(
            f'{{"generation":{self.first + g},"fitness":{f},"accepted":'
            f'{"true" if a else "false"},"best":{b},"rate":{r},"wall_s":{wall}}}\n'
            for g, (f, a, b, r) in enumerate(zip(self.fitness.tolist(), self.accepted.tolist(),
                                                 self.best.tolist(), rates)))


class CompiledEvolution:
    """The compiled evolution of one system from one seed.

    Parameters
    ----------
    spec : evohw.params.systems.SystemSpec
    seed : int
        User seed (the LFSR starts at ``state_from_seed(seed)``, as on the hardware).
    target_ms : int, optional
        Stop at this best fitness (default and maximum: the system's cap).
    neutral, resume : bool
        The two shortcuts (skip neutral offspring; resume an offspring's run where it leaves
        the parent's). Both are exact: switching them off changes the speed, not the log.
    faults : FaultInjection, optional
        Evolve under faults (see :class:`FaultInjection` and the module docstring); the fault
        stream is deterministic per seed. ``None`` (default): no faults, and the engine is
        exactly the engine without this option.
    """

    def __init__(self, spec, seed, *, target_ms=None, neutral=True, resume=True, faults=None):
        if not isinstance(spec, SystemSpec):
            raise TypeError(f"spec must be a SystemSpec, not {spec!r}")
        self.spec = spec
        self.seed = seed
        self.target_ms = spec.target_ms if target_ms is None else target_ms
        if not 0 < self.target_ms <= spec.target_ms:
            raise ValueError(f"target_ms must be in 1..{spec.target_ms}, not {self.target_ms}")
        self.neutral, self.resume = bool(neutral), bool(resume)
        if faults is not None and not isinstance(faults, FaultInjection):
            raise TypeError(f"faults must be a FaultInjection or None, not {faults!r}")
        self.faults = faults
        arch = get_controller(spec.controller)
        if faults is not None and not is_vfpga(arch):
            raise ValueError(f"faults: {spec.name}'s {arch.name} controller has no fault sites "
                             f"(evolving under faults is for the vFPGAs)")
        self._vfpga = (np.int64(ARCH_CODES[arch.name]), input_planes(), *decoded_buffers())
        self._beam_args = params_tuple(spec.beam)
        self._config = np.zeros(arch.length, np.uint8)
        shape = (spec.units, spec.unit_length)
        self.parent = np.zeros(shape, np.uint8)
        self._offspring = np.zeros(shape, np.uint8)
        self._runs = (np.zeros((3, LANES), np.uint64), np.zeros(3, np.int64),
                      np.zeros((3, TABLE_SIZE), np.int64), np.zeros((3, TABLE_SIZE), np.int64),
                      np.zeros((3, TABLE_SIZE, 3), np.int64),
                      np.full((3, TABLE_SIZE), -1, np.int64))
        # [LFSR state, best fitness, parent's visit log, parent's fault-free fitness]
        self._state = np.array([state_from_seed(seed), 0, 0, 0], np.int64)
        self._stats = np.zeros(3, np.int64)
        codes = (fault_codes(arch, faults.classes) if faults is not None
                 else np.zeros((0, 2), np.int64))
        self._faults = (codes, np.array([_fault_seed(seed)], np.uint64), fault_masks(),
                        np.zeros(2, np.int64),
                        np.int64(faults.per_evaluation if faults is not None else 0))
        self.generation = None        # last generation run (None before start)
        self._entries = []            # dict entries (generation 0, a resumed run's prefix)
        self._chunks = []             # then LogChunks
        self.n_entries = 0
        self._log_cache = None
        self._t0 = None
        self._wall_offset = 0.0

    @property
    def log(self):
        """The log as a list of dicts (built on demand)."""
        if self._log_cache is None or len(self._log_cache) != self.n_entries:
            log = list(self._entries)
            for chunk in self._chunks:
                log.extend(chunk.entries())
            self._log_cache = log
        return self._log_cache

    @property
    def simulated_ms(self):
        """Sum of all logged fitnesses."""
        return (sum(e["fitness"] for e in self._entries)
                + sum(int(c.fitness.sum()) for c in self._chunks))

    @property
    def wall_s(self):
        """Wall time of the last logged generation (earlier sessions of a resumed run
        included)."""
        return self._chunks[-1].wall_s if self._chunks else self._entries[-1]["wall_s"]

    @property
    def best(self):
        return int(self._state[1])

    @property
    def lfsr_state(self):
        return int(self._state[0])

    @property
    def stats(self):
        return EngineStats(self._stats, self._faults[3])

    @property
    def success(self):
        return self.generation is not None and self.best >= self.target_ms

    def _wall(self):
        if self._t0 is None:                  # not run in this session (a resumed, finished run)
            return round(self._wall_offset, 6)
        return round(self._wall_offset + time.perf_counter() - self._t0, 6)

    # -- running ----------------------------------------------------------------------------

    def start(self):
        """GA reset and generation 0 (the random parent evaluated). Returns its log entry."""
        self._t0 = time.perf_counter()
        lfsr = self._state[0:1]
        fitness = _start(lfsr, self.parent, self._offspring, self.spec.pos_width,
                         self.spec.config_bits, self._config, self._vfpga, self._beam_args,
                         self._runs, self._stats, self._faults, self.neutral, self.resume,
                         self._state)
        self.generation = 0
        entry = dict(generation=0, fitness=int(fitness), accepted=True, best=int(fitness),
                     rate=None, wall_s=self._wall())
        self._entries.append(entry)
        self.n_entries += 1
        return entry

    def run(self, max_generations=None, *, on_chunk=None, should_stop=None):
        """Run until the target, until generation ``max_generations`` (generation 0 and that
        many mutate-and-evaluate generations, as in the control program), or until
        ``should_stop()`` says so (checked between compiled chunks). ``on_chunk(chunk)``
        receives each chunk's entries: a :class:`LogChunk`, or a list holding generation 0's
        dict.

        Generations run in compiled chunks sized to take about 0.1 s; each entry's ``wall_s``
        is the time at the end of its chunk.
        """
        if self.generation is None:
            entry = self.start()
            if on_chunk:
                on_chunk([entry])
        elif self._t0 is None:
            self._t0 = time.perf_counter()
        chunk = 64
        units = self.spec.units
        while not self.success and (max_generations is None
                                    or self.generation < max_generations):
            if should_stop is not None and should_stop():
                break
            n = chunk if max_generations is None else min(chunk,
                                                          max_generations - self.generation)
            fitness = np.zeros(n, np.int64)
            accepted = np.zeros(n, np.uint8)
            best = np.zeros(n, np.int64)
            rate = np.zeros((n, units), np.int64)
            t = time.perf_counter()
            done = _generations(self._state, self.parent, self._offspring, self.spec.pos_width,
                                self.spec.rate_from_chromosome, self.spec.config_bits,
                                self._config, self._vfpga, self._beam_args, self._runs,
                                self.target_ms, n, self.neutral, self.resume, fitness,
                                accepted, best, rate, self._stats, self._faults)
            elapsed = time.perf_counter() - t
            chunk = int(min(max(chunk * min(0.1 / max(elapsed, 1e-4), 4.0), 16), 1 << 16))
            if done:
                part = LogChunk(self.generation + 1, fitness[:done], accepted[:done],
                                best[:done], rate[:done], self._wall(),
                                self.spec.rate_from_chromosome)
                self._chunks.append(part)
                self.generation += done
                self.n_entries += done
                if on_chunk:
                    on_chunk(part)
            if done < n:
                break

    # -- checkpoints --------------------------------------------------------------------------

    def state_dict(self):
        """Everything needed to continue exactly: JSON-ready."""
        if self.generation is None:
            raise RuntimeError("nothing to checkpoint before the first generation")
        d = dict(system=self.spec.to_dict(), seed=self.seed, target_ms=self.target_ms,
                 generation=self.generation, best=self.best, lfsr=self.lfsr_state,
                 parent=["".join(map(str, u)) for u in self.parent.tolist()],
                 log_entries=self.n_entries, wall_s=self._wall(),
                 stats=[int(k) for k in self._stats])
        if self.faults is not None:           # (absent without faults: the format unchanged)
            d.update(faults=self.faults.to_dict(), fault_rng=int(self._faults[1][0]),
                     parent_fault_free=int(self._state[3]),
                     fault_stats=[int(k) for k in self._faults[3]])
        return d

    @classmethod
    def from_state_dict(cls, d, log):
        """Rebuild an engine from :meth:`state_dict` and the log up to that point; the parent's
        run is re-simulated from reset (deterministic) and must give the recorded best."""
        faults = FaultInjection.from_dict(d["faults"]) if "faults" in d else None
        engine = cls(SystemSpec.from_dict(d["system"]), d["seed"], target_ms=d["target_ms"],
                     faults=faults)
        parent = np.array([[int(c) for c in u] for u in d["parent"]], np.uint8)
        if parent.shape != engine.parent.shape:
            raise ValueError(f"checkpoint parent has shape {parent.shape}, the system needs "
                             f"{engine.parent.shape}")
        if len(log) != d["log_entries"]:
            raise ValueError(f"checkpoint expects {d['log_entries']} log entries, "
                             f"the log has {len(log)}")
        engine.parent[:] = parent
        engine._offspring[:] = parent
        stats = np.zeros(3, np.int64)
        fitness = _evaluate_parent(0, engine.parent, engine.spec.config_bits, engine._config,
                                   engine._vfpga, engine._beam_args, engine._runs, stats)
        # Under faults the best is the smaller of two runs; the parent's own (fault-free) run
        # is the one that can be re-simulated.
        free = d["parent_fault_free"] if faults is not None else d["best"]
        if fitness != free:
            raise ValueError(f"checkpoint parent evaluates to {fitness} ms, the checkpoint "
                             f"says {free}: it does not belong to this system or is "
                             f"corrupt")
        engine._state[:] = (d["lfsr"], d["best"], 0, free)
        engine._stats[:] = d["stats"]
        if faults is not None:
            engine._faults[1][0] = d["fault_rng"]
            engine._faults[3][:] = d["fault_stats"]
        engine.generation = d["generation"]
        engine._entries = list(log)
        engine.n_entries = len(log)
        engine._wall_offset = d["wall_s"]
        return engine
