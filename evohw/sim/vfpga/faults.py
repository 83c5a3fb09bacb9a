"""Single faults of a virtual-FPGA circuit and the fitness each one leaves it
(docs/artefacts.md, Fault injection).

Three fault classes, each a list of single faults:

* ``stuck0`` / ``stuck1`` — one LE output bit (a *site*, :mod:`evohw.sim.vfpga.sites`) held at
  0 / 1: 64 sites on the fixed layer, 93 on the reducing layer;
* ``flip`` — one configuration bit inverted, an upset in configuration memory: 704 / 383.

:func:`single_faults` lists them in that order (stuck0 sites, stuck1 sites, flipped bits), which
is also the order of the fast engine's random draws (:func:`fault_codes`). :func:`analyse_faults`
evaluates every single fault of a chromosome with the fast fitness: the faulty circuit's
equivalent table (bit-sliced, :func:`evohw.sim.vfpga.fast.equivalent_table` with the fault masks or
the flipped bit) run from the system's reset (:func:`evohw.sim.beam.fast.table_fitness`). Faults
that leave the table unchanged keep the fault-free fitness without a run, and equal tables are run
once.
"""

import time
from dataclasses import dataclass, field

import numpy as np

from evohw.params.sensors import reachable_words
from evohw.params.vfpga import get_architecture
from evohw.sim.beam.fast import table_fitness
from evohw.sim.vfpga.codec import as_chromosome, random_chromosome
from evohw.sim.vfpga.fast import equivalent_table
from evohw.sim.vfpga.sites import fault_sites, mask_of, site_name

__all__ = ["FAULT_CLASSES", "CLASS_CODES", "Fault", "single_faults", "fault_codes",
           "apply_fault", "faulty_table", "config_bit_name", "FaultReport", "analyse_faults",
           "parse_classes", "random_fault_vectors"]

#: The fault classes, in list order.
FAULT_CLASSES = ("stuck0", "stuck1", "flip")
#: Class -> the integer code the fast engine's draw table uses.
CLASS_CODES = {name: code for code, name in enumerate(FAULT_CLASSES)}
_LABELS = {"stuck0": "stuck-at-0", "stuck1": "stuck-at-1", "flip": "config bit flip"}


@dataclass(frozen=True)
class Fault:
    """One single fault: ``kind`` (a :data:`FAULT_CLASSES` name) and ``index`` (the site of a
    stuck-at fault, the configuration bit of a flip)."""

    kind: str
    index: int

    def __post_init__(self):
        if self.kind not in CLASS_CODES:
            raise ValueError(f"fault kind must be one of {', '.join(FAULT_CLASSES)}, "
                             f"not {self.kind!r}")

    def describe(self, arch):
        """Readable: ``stuck-at-1 at L2.5[1]``, ``config bit 17 flipped (L1.1 mux 1 bit 2)``."""
        if self.kind == "flip":
            return f"config bit {self.index} flipped ({config_bit_name(arch, self.index)})"
        return f"{_LABELS[self.kind]} at {site_name(arch, self.index)}"


def parse_classes(classes):
    """A tuple of fault-class names from names or a comma-separated string (``"all"``: every
    class); ValueError naming an unknown one."""
    if isinstance(classes, str):
        classes = FAULT_CLASSES if classes == "all" else tuple(c for c in classes.split(",") if c)
    classes = tuple(classes)
    bad = [c for c in classes if c not in CLASS_CODES]
    if bad or not classes:
        raise ValueError(f"fault classes must be some of {', '.join(FAULT_CLASSES)} (or all), "
                         f"not {','.join(map(str, classes)) or 'none'}")
    return tuple(c for c in FAULT_CLASSES if c in classes)      # list order, no repeats


def single_faults(arch, classes=FAULT_CLASSES):
    """Every single fault of the given classes, in list order."""
    arch = get_architecture(arch)
    classes = parse_classes(classes)
    sizes = {"stuck0": fault_sites(arch), "stuck1": fault_sites(arch), "flip": arch.length}
    return [Fault(kind, i) for kind in classes for i in range(sizes[kind])]


def fault_codes(arch, classes=FAULT_CLASSES):
    """int64 ``(n, 2)``: (:data:`CLASS_CODES` code, index) of each of :func:`single_faults`, the
    table the fast engine draws a fault from."""
    return np.array([(CLASS_CODES[f.kind], f.index) for f in single_faults(arch, classes)],
                    np.int64).reshape(-1, 2)


def apply_fault(arch, bits, fault):
    """``(bits, stuck0, stuck1)`` of the faulty circuit: the chromosome (a flipped copy for a
    flip) and the fault masks (``None`` where empty)."""
    arch = get_architecture(arch)
    bits = as_chromosome(bits, arch)
    if fault.kind == "flip":
        if not 0 <= fault.index < arch.length:
            raise ValueError(f"{arch.name} config bit must be in 0..{arch.length - 1}, "
                             f"not {fault.index}")
        bits[fault.index] ^= 1
        return bits, None, None
    mask = mask_of(arch, [fault.index])
    return (bits, mask, None) if fault.kind == "stuck0" else (bits, None, mask)


def faulty_table(arch, bits, fault):
    """The equivalent table (19, 10, 3) of the circuit with ``fault``."""
    bits, stuck0, stuck1 = apply_fault(arch, bits, fault)
    return equivalent_table(arch, bits, stuck0=stuck0, stuck1=stuck1)


def config_bit_name(arch, bit):
    """Which field a configuration bit belongs to: ``L2.3 mux 1 bit 0`` or ``L3.0 function
    bit 2`` (the bit order of :mod:`evohw.sim.vfpga.codec`)."""
    arch = get_architecture(arch)
    for n, layer in enumerate(arch.layers, start=1):
        if layer.offset <= bit < layer.offset + layer.bits:
            j, k = divmod(bit - layer.offset, layer.le_bits)
            mux, sel_bit = divmod(k, layer.sel_bits)
            if mux < layer.muxes:
                return f"L{n}.{j} mux {mux} bit {sel_bit}"
            return f"L{n}.{j} function bit {k - layer.muxes * layer.sel_bits}"
    raise ValueError(f"{arch.name} config bit must be in 0..{arch.length - 1}, not {bit}")


@dataclass
class FaultReport:
    """The fitness left by every single fault of one circuit.

    Members
    -------
    arch : evohw.params.vfpga.Architecture
    faults : list of Fault
    fitness : int64 array, one per fault (ms)
    baseline : int
        The fault-free fitness (ms).
    target : int
        The system's target (its cap, ms).
    changed : bool array, one per fault
        Whether the fault changes the equivalent table at all.
    runs : int
        Beam runs actually simulated (distinct changed tables).
    """

    arch: object
    faults: list
    fitness: np.ndarray
    baseline: int
    target: int
    changed: np.ndarray
    runs: int
    seconds: float = 0.0
    extra: dict = field(default_factory=dict)

    @property
    def retained(self):
        """Fitness each fault leaves, as a fraction of the fault-free fitness."""
        return self.fitness / max(self.baseline, 1)

    def of_class(self, kind):
        """Boolean selector of the faults of one class."""
        return np.array([f.kind == kind for f in self.faults], bool)

    def classes(self):
        return [c for c in FAULT_CLASSES if self.of_class(c).any()]

    def summary(self):
        """Per class (and ``"all"``): the fault count, the share that keeps the target, the
        share that changes nothing in the table, and the quartiles and mean of the fitness
        retained."""
        out = {}
        for name in [*self.classes(), "all"]:
            sel = np.ones(len(self.faults), bool) if name == "all" else self.of_class(name)
            kept = self.retained[sel]
            q1, median, q3 = np.quantile(kept, [0.25, 0.5, 0.75])
            out[name] = dict(faults=int(sel.sum()),
                             keep_target=float(np.mean(self.fitness[sel] >= self.target)),
                             table_unchanged=float(np.mean(~self.changed[sel])),
                             retained_q1=float(q1), retained_median=float(median),
                             retained_q3=float(q3), retained_mean=float(kept.mean()))
        return out

    def to_dict(self):
        """JSON-ready: the summary and every fault with its fitness."""
        return dict(arch=self.arch.name, baseline_ms=int(self.baseline),
                    target_ms=int(self.target), runs_simulated=int(self.runs),
                    seconds=round(self.seconds, 3), summary=self.summary(), **self.extra,
                    faults=[dict(kind=f.kind, index=f.index, where=f.describe(self.arch),
                                 fitness_ms=int(v), table_changed=bool(c))
                            for f, v, c in zip(self.faults, self.fitness.tolist(),
                                               self.changed.tolist())])


def analyse_faults(arch, bits, beam, classes=FAULT_CLASSES):
    """Every single fault of ``classes`` in the circuit ``bits``, evaluated from the reset of
    ``beam`` (a :class:`evohw.params.beam.BeamParams`): a :class:`FaultReport`."""
    t0 = time.perf_counter()
    arch = get_architecture(arch)
    bits = as_chromosome(bits, arch)
    clean = equivalent_table(arch, bits)
    baseline = table_fitness(beam, clean)
    faults = single_faults(arch, classes)
    fitness = np.empty(len(faults), np.int64)
    changed = np.zeros(len(faults), bool)
    seen = {clean.tobytes(): baseline}
    for n, fault in enumerate(faults):
        table = faulty_table(arch, bits, fault)
        key = table.tobytes()
        changed[n] = key != clean.tobytes()
        if key not in seen:
            seen[key] = table_fitness(beam, table)
        fitness[n] = seen[key]
    return FaultReport(arch, faults, fitness, int(baseline), int(beam.max_fitness), changed,
                       runs=len(seen) - 1, seconds=time.perf_counter() - t0)


def random_fault_vectors(arch, seed, n_random=200, max_faults=4):
    """The seeded stimulus of the fault-injection tiers: ``(bits, stuck0, stuck1, words)`` with
    a uniformly random chromosome, masks of 0 ... ``max_faults`` random sites each (a site may
    be in both: stuck-at-1 wins), and as uint32 the 570 reachable words then ``n_random``
    random 32-bit words."""
    arch = get_architecture(arch)
    rng = np.random.default_rng(seed)
    bits = random_chromosome(arch, rng)
    masks = []
    for _ in range(2):
        mask = np.zeros(fault_sites(arch), np.uint8)
        mask[rng.integers(0, fault_sites(arch), rng.integers(0, max_faults + 1))] = 1
        masks.append(mask)
    extra = rng.integers(0, 1 << 32, n_random, dtype=np.uint64).astype(np.uint32)
    return bits, masks[0], masks[1], np.concatenate([reachable_words(), extra])
