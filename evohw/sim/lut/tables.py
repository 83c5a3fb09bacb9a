"""Lookup-table controllers (thesis ch. 7): cell levels, motor-speed quantisation, state -> cell.

A table *is* the chromosome. Every cell holds a **level** 0 ... 10 (uint8), the motor command
``25 * level`` of the thesis' 0 ... 250 scale: level 0 = 0 = full reverse, level 5 = 125 = stop,
level 10 = 250 = full forward.

Pendulum table, shape ``PENDULUM_SHAPE = (13, 13)`` indexed ``[angle, omega]``: the angle axis
is -18 ... +18 degrees in 3-degree steps, the omega axis -30 ... +30 deg/s in 5 deg/s steps. A
state maps to the **nearest** grid value on each axis (``floor(deg / 3 + 0.5)``: an exact tie
goes up), saturating at the ends, so row 6 is -1.5 <= theta < +1.5 degrees and row 12 every
theta >= 16.5 degrees. The command is
the voltage fraction ``u = (level - 5) / 5``.

Beam table, shape :data:`sim.sensor_table.TABLE_SHAPE` = (19, 10, 3) indexed
``[ball, beam, speed]``: the cell of a state is its three sensor bins (the virtual FPGA's
inputs; bin = how many edges the value is >= , :class:`sim.beam_params.BeamParams`). The level is
quantised to the experiment's number of motor speeds and scaled so that full speed moves the
beam ``step`` units per ms (1250 = 125 pulses/s, 8 ms pulse period; 2500 = 250 pulses/s, 4 ms):

=======  ==========================================================================
speeds   beam move per ms for levels 0 1 2 3 4 5 6 7 8 9 10 (in units of ``step``)
=======  ==========================================================================
2        -1 -1 -1 -1 -1 +1 +1 +1 +1 +1 +1   (a 1-bit motor has no stop: 125 counts as
                                             "not below 125", i.e. motor bit 1)
3        -1 -1 -1  0  0  0  0  0 +1 +1 +1
5        -1 -1 -.5 -.5 0  0  0 +.5 +.5 +1 +1
11       -1 -.8 -.6 -.4 -.2 0 +.2 +.4 +.6 +.8 +1
=======  ==========================================================================

(n speeds, n odd: ``round((level - 5) / 5 * h) / h`` with ``h = (n - 1) / 2``; no value is ever
a tie.) A positive move raises ``b`` (the left side goes up), exactly what motor bit 1 does in
the hardware, so a 2-speed table is the 1-bit table ``level >= 5``.
"""

import math

import numpy as np
from numba import njit

__all__ = ["LEVELS", "STOP_LEVEL", "COMMAND_PER_LEVEL", "SPEED_CHOICES", "PULSE_MS",
           "PENDULUM_SHAPE", "PENDULUM_ANGLE_STEP_DEG", "PENDULUM_OMEGA_STEP_DEG",
           "command", "level_fraction", "level_moves", "bit_moves", "pendulum_cell",
           "pendulum_axes_deg"]

LEVELS = 11
STOP_LEVEL = 5
COMMAND_PER_LEVEL = 25
SPEED_CHOICES = (2, 3, 5, 11)
#: Motor pulse periods (ms) of the table experiments: 125 and 250 pulses/s at full speed (their
#: STEP is :data:`evohw.params.beam.PULSE_STEP`).
PULSE_MS = (8, 4)

PENDULUM_BINS = 13
PENDULUM_SHAPE = (PENDULUM_BINS, PENDULUM_BINS)
PENDULUM_ANGLE_STEP_DEG = 3.0
PENDULUM_OMEGA_STEP_DEG = 5.0
_CENTRE = PENDULUM_BINS // 2


def command(level):
    """The thesis' motor command 0 ... 250 of a level (works on arrays)."""
    return COMMAND_PER_LEVEL * np.asarray(level, np.int64)


def level_fraction(level):
    """Pendulum voltage fraction -1 ... +1 of a level (works on arrays)."""
    return (np.asarray(level, np.float64) - STOP_LEVEL) / STOP_LEVEL


def level_moves(speeds, step):
    """int64 array (11,): the beam move per ms of each level for ``speeds`` motor speeds and full
    speed ``step`` (see the module table). Raises ValueError for an unknown speed count or a step
    that the speed fractions would not divide exactly."""
    if speeds not in SPEED_CHOICES:
        raise ValueError(f"speeds must be one of {SPEED_CHOICES}, got {speeds!r}")
    if not isinstance(step, (int, np.integer)) or step <= 0:
        raise ValueError(f"step must be a positive integer, got {step!r}")
    levels = np.arange(LEVELS)
    if speeds == 2:
        return np.where(levels >= STOP_LEVEL, step, -step).astype(np.int64)
    half = (speeds - 1) // 2
    if step % half:
        raise ValueError(f"step {step} is not divisible into {half} speed steps")
    # round((level - 5) * half / 5) without floats: the fraction is never exactly .5 here.
    q = np.floor((levels - STOP_LEVEL) * half / STOP_LEVEL + 0.5).astype(np.int64)
    return q * (step // half)


def bit_moves(bits, step):
    """Beam moves (int64, same shape) of a 1-bit motor table: +step for 1, -step for 0."""
    bits = np.asarray(bits)
    if bits.size and not np.isin(bits, (0, 1)).all():
        raise ValueError("a 1-bit table must hold only 0 and 1")
    return np.where(bits.astype(bool), step, -step).astype(np.int64)


@njit(cache=True, inline="always")
def _nearest(value_deg, step_deg):
    k = math.floor(value_deg / step_deg + 0.5) + _CENTRE
    return min(max(k, 0), PENDULUM_BINS - 1)


@njit(cache=True, inline="always")
def pendulum_cell(theta, omega):
    """(angle row, omega column) of a pendulum state (radians, rad/s): nearest grid value,
    ties up, saturated to 0 ... 12."""
    return (_nearest(theta * (180.0 / math.pi), PENDULUM_ANGLE_STEP_DEG),
            _nearest(omega * (180.0 / math.pi), PENDULUM_OMEGA_STEP_DEG))


def pendulum_axes_deg():
    """Grid values of the pendulum table: (angles in degrees, omegas in deg/s), 13 each."""
    k = np.arange(PENDULUM_BINS) - _CENTRE
    return k * PENDULUM_ANGLE_STEP_DEG, k * PENDULUM_OMEGA_STEP_DEG
