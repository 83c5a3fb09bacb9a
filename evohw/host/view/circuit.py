"""A virtual FPGA run's circuit for the page: its LEs, the active cone of the motor bit and its
equivalent lookup table, all from the run's ``best.chrom`` (docs/vfpga.md). A RAM-table run
(docs/systems.md) has no circuit: its ``best.chrom`` is its table, shown as the table alone."""

import numpy as np

from evohw.host.records.record import RunFileError
from evohw.params.controllers import is_vfpga
from evohw.params.sensors import input_name
from evohw.params.vfpga import FIXED, MOTOR_BIT
from evohw.sim.vfpga.analysis import active_cone, describe, used_sources
from evohw.sim.vfpga.codec import decode, read_chromosome
from evohw.sim.vfpga.fast import equivalent_table
from evohw.sim.vfpga.ram_table import table_of

__all__ = ["read_circuit", "circuit_data"]


def read_circuit(record, spec):
    """``(arch, bits)`` of the run's ``best.chrom``, or None while the run has not written it;
    :class:`RunFileError` when the file is damaged or is not of the run's architecture."""
    path = record.path("best.chrom")
    if not path.exists():
        return None
    try:
        arch, bits = read_chromosome(path)
    except ValueError as exc:
        raise RunFileError(str(exc)) from None
    if arch.name != spec.controller:
        def kind(name):
            return f"{name}-layer" if is_vfpga(name) else name
        raise RunFileError(f"{path}: a {kind(arch.name)} chromosome, but the run's system "
                           f"{spec.name} has the {kind(spec.controller)} controller")
    return arch, bits


def circuit_data(arch, bits):
    """``(circuit, table)``: the JSON-ready circuit and the equivalent table (uint8 motor bits
    (19, 10, 3), ``[ball, beam, speed]``).

    ``circuit``: ``arch``, ``inputs`` (the 32 input names), ``active_inputs``, ``layers`` (per
    layer a list of LEs: ``index``, ``sources`` (indices into the layer before, or inputs for
    layer 1), ``used`` (the multiplexers its function reads), ``function`` (name, None for the
    reducing layer's routing layer 1), ``active``), ``active_les``, ``total_les``,
    ``output`` (how the motor bit is formed) and ``text`` (:func:`describe`). For the RAM
    table (not a vFPGA), ``circuit`` is None and the table is its bits.
    """
    if not is_vfpga(arch):
        return None, table_of(bits)
    cone = active_cone(arch, bits)
    layers = []
    for spec, les in zip(arch.layers, decode(arch, bits)):
        n = les[0].layer
        layers.append([dict(index=le.index, sources=list(le.selects),
                            used=list(used_sources(arch, le)),
                            function=None if le.function is None else spec.functions[le.function],
                            active=le.index in cone.les[n - 1]) for le in les])
    output = ("motor = XOR of the layer-4 outputs" if arch is FIXED
              else f"motor = bit {MOTOR_BIT} of L5.0's 3-bit output")
    circuit = dict(arch=arch.name, inputs=[input_name(i) for i in range(32)],
                   active_inputs=list(cone.inputs), layers=layers, active_les=cone.active,
                   total_les=sum(len(layer) for layer in layers), output=output,
                   text=describe(arch, bits))
    return circuit, np.asarray(equivalent_table(arch, bits), np.uint8)
