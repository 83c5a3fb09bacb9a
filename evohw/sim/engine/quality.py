"""How well an evolved controller generalises beyond the start it was evolved on."""

from evohw.sim.lut.beam import evaluate_bit_tables
from evohw.sim.vfpga.fast import equivalent_table

__all__ = ["control_quality"]


def control_quality(spec, units):
    """How well a controller generalises beyond the start it was evolved on: its fitness (s,
    max 420) on the thesis' ch. 7 task (7 starts, beam level, ball at rest, 60 s each;
    :func:`evohw.sim.lut.beam.evaluate_bit_tables`) at the system's beam speed."""
    table = equivalent_table(spec.controller, spec.vfpga_config(units))
    return float(evaluate_bit_tables(table, spec.beam)["lut_ms"]) / 1000.0
