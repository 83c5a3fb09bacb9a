"""The RAM-table controller: one motor bit per reachable sensor state, looked up, combinational."""

from amaranth.hdl import Module, Mux, Signal

from evohw.hdl.vfpga.controller import Controller
from evohw.params.controllers import RAM_TABLE
from evohw.params.sensors import BALL_BINS, BEAM_BINS, SPEED_BINS, TABLE_SIZE

__all__ = ["RamTable", "lowest_bin", "cell_address"]

assert BALL_BINS * BEAM_BINS * SPEED_BINS == TABLE_SIZE


def lowest_bin(m, field, name):
    """Add a priority encoder to ``m``: the index of ``field``'s lowest set bit, 0 if none is set
    (:func:`evohw.params.controllers.field_bin`). Returns the index signal."""
    index = Signal(range(len(field)), name=name)
    value = 0
    for k in reversed(range(len(field))):          # bit 0 decided last: it wins
        value = Mux(field[k], k, value)
    m.d.comb += index.eq(value)
    return index


class RamTable(Controller):
    """The RAM-table controller (docs/systems.md, RAM-table controller): its 570-bit
    configuration is the table itself, bit ``i`` the motor bit of flat cell ``i``
    (:func:`evohw.params.sensors.flat_index`, ``(ball * 10 + beam) * 3 + speed``).
    Combinational: each sensor field goes through a priority encoder (its lowest set bit; 0 if
    none), the three bins make the cell address, and the address selects one configuration
    bit. For the 570 reachable (one-hot) words the answer is exactly the table. Bit-exact with
    :func:`evohw.sim.vfpga.ram_table.motors`.

    The table lives where the GA unit keeps its offspring (registers); the block is the read
    port of a 570 x 1 memory whose contents arrive in parallel.

    Members
    -------
    state : In(SensorWord)
        The 32-bit sensor word.
    config : In(570)
        The table (the GA unit's offspring).
    motor : Out(1)
        Motor direction.
    """

    def __init__(self):
        super().__init__(RAM_TABLE)             # combinational: latency 0

    def elaborate(self, platform):
        m = Module()
        cell = cell_address(m, self.state)
        m.d.comb += self.motor.eq(self.config.bit_select(cell, 1))
        return m


def cell_address(m, word, prefix=""):
    """Add to ``m`` the flat cell index of a sensor word (``(ball * 10 + beam) * 3 + speed``,
    :func:`evohw.params.sensors.flat_index`), each field's bin its lowest set bit
    (:func:`lowest_bin`). Returns the index signal."""
    prefix = f"{prefix}_" if prefix else ""
    ball = lowest_bin(m, word.ball, f"{prefix}ball_bin")
    beam = lowest_bin(m, word.beam, f"{prefix}beam_bin")
    speed = lowest_bin(m, word.speed, f"{prefix}speed_bin")
    # The address (ball * 10 + beam) * 3 + speed = 30 ball + 3 beam + speed, in shifts and
    # adds (written as products, Yosys maps them to DSP blocks; the beam maths needs those).
    assert BEAM_BINS * SPEED_BINS == 30 and SPEED_BINS == 3
    cell = Signal(range(TABLE_SIZE), name=f"{prefix}cell")
    m.d.comb += cell.eq((ball << 5) - (ball << 1) + (beam << 1) + beam + speed)
    return cell
