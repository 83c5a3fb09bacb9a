"""`evohw vfpga faults`: how an evolved controller fails, fault by fault.

:func:`fault_analysis` evaluates every single fault of a chromosome (stuck-at-0/1 on each LE
output bit, each configuration bit flipped; :func:`evohw.sim.vfpga.faults.analyse_faults`) with the
fast fitness of its system and writes the distribution: a JSON file (summary per fault class and
every fault with its fitness) and a PNG plot (the distribution of the fitness retained per fault
class, as empirical cumulative distributions, and a histogram).
"""

import json
from pathlib import Path

import numpy as np

from evohw.host.plots.figures import plt, save
from evohw.params.systems import SYSTEMS, get_system
from evohw.params.vfpga import get_architecture
from evohw.sim.vfpga.codec import read_chromosome
from evohw.sim.vfpga.faults import FAULT_CLASSES, analyse_faults

__all__ = ["DEFAULT_SYSTEM", "system_for", "fault_analysis", "plot_fault_report"]

#: The system whose beam evaluates a chromosome when none is named: the ch.9 task, on which both
#: architectures evolve (``ch9`` and ``fixed-ch9``).
DEFAULT_SYSTEM = {"reducing": "ch9", "fixed": "fixed-ch9"}
_LABELS = {"stuck0": "stuck-at-0 (LE outputs)", "stuck1": "stuck-at-1 (LE outputs)",
           "flip": "configuration bit flips"}


def system_for(arch, system=None):
    """The system spec for a chromosome of ``arch``: ``system`` by name, or the default;
    ValueError when the system's architecture differs."""
    arch = get_architecture(arch)
    spec = get_system(system or DEFAULT_SYSTEM[arch.name])
    if spec.controller != arch.name:
        fits = ", ".join(n for n, s in SYSTEMS.items() if s.controller == arch.name)
        raise ValueError(f"system {spec.name} has a {spec.controller}-layer vFPGA, the "
                         f"chromosome is {arch.name}-layer; use one of {fits}")
    return spec


def fault_analysis(chromosome, *, system=None, classes=FAULT_CLASSES, out_dir=None, plot=True):
    """Analyse the chromosome file ``chromosome``; writes ``<stem>.faults.json`` and (with
    ``plot``) ``<stem>.faults.png`` into ``out_dir`` (default: beside the file). Returns
    ``(report, paths)`` with the :class:`evohw.sim.vfpga.faults.FaultReport`."""
    chromosome = Path(chromosome)
    arch, bits = read_chromosome(chromosome)
    spec = system_for(arch, system)
    report = analyse_faults(arch, bits, spec.beam, classes)
    report.extra.update(chromosome=str(chromosome), system=spec.name)
    out = Path(out_dir) if out_dir else chromosome.parent
    out.mkdir(parents=True, exist_ok=True)
    paths = {"json": out / f"{chromosome.stem}.faults.json"}
    paths["json"].write_text(json.dumps(report.to_dict(), indent=1) + "\n")
    if plot:
        paths["png"] = plot_fault_report(
            report, out / f"{chromosome.stem}.faults.png",
            title=f"{chromosome.name}: {arch.name} layer, {spec.name}, fault-free "
                  f"{report.baseline / 1000:g} s")
    return report, paths


def plot_fault_report(report, path, *, title=None):
    """ECDF (left) and histogram (right) of the fitness retained per fault class."""
    fig, (ax, hax) = plt.subplots(1, 2, figsize=(11, 4.2))
    bins = np.linspace(0, 1, 21)
    for kind in report.classes():
        kept = np.sort(report.retained[report.of_class(kind)])
        y = np.arange(1, kept.size + 1) / kept.size
        full = np.mean(report.fitness[report.of_class(kind)] >= report.target)
        ax.step(kept, y, where="post", label=f"{_LABELS[kind]}: {kept.size} faults, "
                                             f"{100 * full:.0f}% keep {report.target // 1000} s")
        hax.hist(kept, bins=bins, histtype="step", lw=1.5, label=_LABELS[kind])
    ax.set_xlabel("fitness retained (faulty / fault-free)")
    ax.set_ylabel("share of faults with at most this fitness")
    ax.set_xlim(0, 1.02)
    ax.set_ylim(0, 1.02)
    ax.legend(loc="upper left", fontsize="small")
    hax.set_xlabel("fitness retained (faulty / fault-free)")
    hax.set_ylabel("faults")
    hax.set_yscale("log")
    hax.legend(loc="upper center", fontsize="small")
    fig.suptitle(title or f"{report.arch.name}-layer controller: single faults")
    return save(fig, path)
