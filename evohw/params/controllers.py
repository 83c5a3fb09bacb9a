"""The controllers a system's GA can evolve, by name: the two virtual FPGAs
(:mod:`evohw.params.vfpga`) and the RAM table, a lookup table with one motor bit per reachable
sensor state (docs/systems.md, RAM-table controller).

Every controller is a configuration of ``length`` bits, evolved by the GA unit(s) and kept in
chromosome files as ``parts`` parts of ``part_bits`` bits (:mod:`evohw.sim.vfpga.codec`).

RAM table: 570 bits, bit ``i`` is the motor bit of table cell ``i``, the flat index
:func:`evohw.params.sensors.flat_index` of ``[ball, beam, speed]``. A sensor word is looked up by
decoding each field to a bin with a priority rule: the bin of the field's *lowest* set bit, bin
0 if the field has no bit set (:func:`field_bin`). For the 570 reachable (one-hot) words this is
exactly the table; every other word reads the cell its lowest set bits name.
"""

from dataclasses import dataclass

from evohw.params.sensors import FIELDS, TABLE_SIZE
from evohw.params.vfpga import ARCHITECTURES

__all__ = ["RamTableLayout", "RAM_TABLE", "CONTROLLERS", "get_controller", "is_vfpga",
           "field_bin"]


@dataclass(frozen=True)
class RamTableLayout:
    """The RAM-table controller's chromosome: one motor bit per table cell, in flat order, one
    part (its chromosome file has one 570-bit part)."""

    name: str = "ram-table"
    length: int = TABLE_SIZE
    part_bits: int = TABLE_SIZE

    @property
    def parts(self):
        return self.length // self.part_bits


#: The RAM-table controller: 570 configuration bits.
RAM_TABLE = RamTableLayout()

#: name -> controller layout (a :class:`evohw.params.vfpga.Architecture` or :data:`RAM_TABLE`).
CONTROLLERS = {**ARCHITECTURES, RAM_TABLE.name: RAM_TABLE}


def get_controller(controller):
    """A controller layout, given one or its name (``"reducing"``, ``"fixed"``,
    ``"ram-table"``)."""
    if isinstance(controller, RamTableLayout) or getattr(controller, "name", None) in \
            ARCHITECTURES and ARCHITECTURES[controller.name] is controller:
        return controller
    try:
        return CONTROLLERS[controller]
    except (KeyError, TypeError):
        raise ValueError(f"unknown architecture {controller!r}; expected one of "
                         f"{', '.join(CONTROLLERS)}") from None


def is_vfpga(controller):
    """Whether the controller is a virtual FPGA (has LEs, a circuit, fault sites)."""
    return get_controller(controller).name in ARCHITECTURES


def field_bin(word, field):
    """The RAM table's bin of one sensor field: the index of the field's lowest set bit, 0 if
    none is set (for a one-hot field, its bin)."""
    offset, width = FIELDS[field]
    bits = (int(word) >> offset) & ((1 << width) - 1)
    return (bits & -bits).bit_length() - 1 if bits else 0
