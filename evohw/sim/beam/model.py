"""Clear, scalar bit-exact reference model of the hardware ball-beam simulator.

This is the golden model: written for clarity, in plain Python integers, one function per
hardware block. The numba model (:mod:`evohw.sim.beam.fast`), the Amaranth RTL (:mod:`hdl`) and the
fast engine are all tested equal to it.

Semantics of one simulation step (one simulated millisecond), shared with the RTL:

* All three state registers update together from the *current* state: ``x`` and ``v`` use the
  current ``b`` (not the beam position after this step's motor move).
* The motor bit used for a step is the controller's response to the state before the step
  (i.e. after step t-1).
* A step is taken only while the simulation is not done; the fitness counts the steps taken.
  So the step that carries the ball past an end-stop is counted, and then the state freezes.
* Registers are 32-bit signed: results are wrapped to 32 bits as the hardware does (the no-wrap
  proof in the tests shows that this never triggers in the reachable range).
"""

from dataclasses import dataclass

from evohw.params.beam import EQ, BeamParams
from evohw.params.sensors import FIELDS, one_hot_word

__all__ = ["BeamState", "wrap_s32", "next_state", "bin_index", "sensor_fields", "sensor_word",
           "decode_sensor_word", "BeamModel", "freeroll_rows"]

def wrap_s32(value):
    """Wrap an integer to a 32-bit two's-complement register value."""
    return ((value + 2**31) & 0xFFFF_FFFF) - 2**31


@dataclass(frozen=True)
class BeamState:
    x: int   # ball position, sensor spacings x 10^4
    v: int   # ball speed, sensor spacings per second x 10^4
    b: int   # beam position, motor pulses x 10^4 (positive: left side up)


def next_state(s, motor, p):
    """One 1-ms step of the mathematical simulation unit (docs/beam.md, Integer model)."""
    # x_next = x + 1049 v / 2^20 + (101 x + 24 b) / 2^24
    x = s.x + ((EQ.c_xv * s.v) >> EQ.s_xv) + ((EQ.c_xx * s.x + EQ.c_xb * s.b) >> EQ.s_xa)
    # v_next = v + (786 x + 184 b) / 2^16
    v = s.v + ((EQ.c_vx * s.x + EQ.c_vb * s.b) >> EQ.s_va)
    # Beam: one step towards +limit for motor = 1, towards -limit for motor = 0, saturating.
    b = min(s.b + p.step, p.limit) if motor else max(s.b - p.step, -p.limit)
    return BeamState(wrap_s32(x), wrap_s32(v), wrap_s32(b))


def bin_index(value, edges):
    """The bin of a value: how many edges it is greater than or equal to."""
    return sum(value >= e for e in edges)


def sensor_fields(s, p):
    """(ball bin, speed bin, beam bin) of a state."""
    return (bin_index(s.x, p.ball_edges), bin_index(s.v, p.speed_edges),
            bin_index(s.b, p.beam_edges))


def sensor_word(s, p):
    """The 32-bit one-hot controller input word of a state (docs/beam.md, Sensors)."""
    ball, speed, beam = sensor_fields(s, p)
    return one_hot_word(ball, beam, speed)


def decode_sensor_word(word):
    """(ball, speed, beam) bins of a one-hot sensor word; ValueError if a field is not one-hot."""
    if not 0 <= word < 2**32:
        raise ValueError(f"sensor word must be a 32-bit unsigned integer, got {word!r}")
    fields = []
    for name in ("ball", "speed", "beam"):
        offset, width = FIELDS[name]
        bits = (word >> offset) & ((1 << width) - 1)
        if bits == 0 or bits & (bits - 1):
            raise ValueError(f"{name} field of sensor word {word:#010x} is not one-hot: {bits:#x}")
        fields.append(bits.bit_length() - 1)
    return tuple(fields)


class BeamModel:
    """The whole hardware simulation unit: maths, sensors, fitness, completion.

    Parameters
    ----------
    params : BeamParams

    Members
    -------
    state : BeamState
    fitness : int
        Steps taken since reset (milliseconds balanced).
    """

    def __init__(self, params=None):
        self.params = BeamParams() if params is None else params
        self.reset()

    def reset(self):
        p = self.params
        self.state = BeamState(p.start_x, p.start_v, p.start_b)
        self.fitness = 0

    @property
    def finished(self):
        """The ball is beyond an end-stop."""
        return not self.params.stop_left <= self.state.x <= self.params.stop_right

    @property
    def capped(self):
        """The fitness reached its maximum."""
        return self.fitness >= self.params.max_fitness

    @property
    def done(self):
        return self.finished or self.capped

    @property
    def word(self):
        return sensor_word(self.state, self.params)

    @property
    def fields(self):
        return sensor_fields(self.state, self.params)

    def step(self, motor):
        """Take one step with the given motor bit; does nothing once done. Returns ``done``."""
        if not self.done:
            self.state = next_state(self.state, motor, self.params)
            self.fitness += 1
        return self.done


def freeroll_rows(params=None, motor=1):
    """The discretised free roll from reset (thesis Table 9-3): one row per change of sensor bins.

    The beam is held at its limit by driving the motor towards it (``motor=1`` holds +limit).
    Returns a list of dicts ``{"ms", "ball", "speed", "beam"}``, starting at ms 0 and ending when
    the simulation is done. Row time convention: the row with ``ms = t`` is the state after t
    steps, the first whose bins differ from the state after t-1 steps.
    """
    model = BeamModel(params)
    rows = []
    last = None
    while True:
        fields = model.fields
        if fields != last:
            rows.append(dict(ms=model.fitness, ball=fields[0], speed=fields[1], beam=fields[2]))
            last = fields
        if model.done:
            return rows
        model.step(motor)
