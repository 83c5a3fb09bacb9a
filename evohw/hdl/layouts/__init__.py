"""The shapes that travel between the gateware's blocks, as ``amaranth.lib.data`` layouts and
``wiring`` signatures: the sensor word (built from :mod:`evohw.params.sensors`), the beam's
state and the group of lines that loads a state into the beam simulator."""

from amaranth.hdl import signed
from amaranth.lib import data, wiring
from amaranth.lib.wiring import Out

from evohw.params.sensors import FIELDS, SENSOR_BITS

__all__ = ["SensorWord", "BeamState", "beam_state_bits", "beam_state_of", "beam_load_signature"]

#: The 32-bit controller input word (docs/beam.md, Sensors): ball bins in bits 0-18, speed bins
#: in bits 19-21, beam bins in bits 22-31, each field one-hot.
SensorWord = data.StructLayout({name: width for name, (_, width) in FIELDS.items()})

assert SensorWord.size == SENSOR_BITS
assert all(SensorWord[name].offset == offset for name, (offset, _) in FIELDS.items())

#: The ball-beam state the beam simulator's registers hold (docs/beam.md): ball position ``x``,
#: ball speed ``v``, beam position ``b``, each a signed 32-bit integer; ``x`` in the low bits.
BeamState = data.StructLayout({"x": signed(32), "v": signed(32), "b": signed(32)})


#: (offset, width) of x, v, b in :data:`BeamState`: the host packs and unpacks a state by
#: these, once per replayed step (a ``data.Const`` per step took a third of a 300 s replay).
_FIELDS = tuple((BeamState[name].offset, BeamState[name].shape.width) for name in "xvb")


def beam_state_bits(x, v, b):
    """A :data:`BeamState` of integers as its bits (what a 96-bit port carries)."""
    return sum((value & ((1 << width) - 1)) << offset
               for value, (offset, width) in zip((x, v, b), _FIELDS))


def beam_state_of(bits):
    """``(x, v, b)``, signed, of a :data:`BeamState`'s bits."""
    out = []
    for offset, width in _FIELDS:
        value = (bits >> offset) & ((1 << width) - 1)
        out.append(value - (1 << width) if value >> (width - 1) else value)
    return tuple(out)


def beam_load_signature():
    """Load a state into the beam simulator, from the loader's side: on a clock with ``valid``,
    the simulator takes ``state`` after ``fitness`` steps (the incremental evaluation resumes
    a recorded run this way)."""
    return wiring.Signature({
        "valid":   Out(1),
        "state":   Out(BeamState),
        "fitness": Out(32),
    })
