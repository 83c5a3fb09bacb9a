"""The continuous float reference against the small-angle form and the integer model."""

import numpy as np
import pytest

from evohw.params.beam import BeamParams
from evohw.sim.beam.continuous import K_B, K_X, A, accel, free_roll
from evohw.sim.beam.model import BeamModel

#: The edit loop's tier (make check): no Verilator build.
pytestmark = pytest.mark.check

def test_small_angle_form_is_the_sensor_unit_equation():
    # a = 12 x + 2.8 b (docs/beam.md, Continuous model)
    assert np.isclose(accel(1.0, 0.0, linear=True), 12.0)
    assert np.isclose(accel(0.0, 1.0, linear=True), 2.8)
    # the start tilt of +900,000 (90 pulses) is the thesis' 20 degrees
    assert abs(np.degrees(90 / K_B) - 19.8) < 1e-9


def test_sine_and_small_angle_agree_for_small_angles_and_differ_for_large():
    x, b = 0.5, 2.0
    assert np.isclose(accel(x, b), accel(x, b, linear=True), rtol=1e-4)
    big = K_X * 0.5                           # half a radian
    assert accel(big, 0.0) < 0.97 * accel(big, 0.0, linear=True)


def test_equilibrium_is_where_the_ball_angle_cancels_the_beam():
    b = 900_000 / 1e4
    x_eq = -b * K_X / K_B
    assert abs(accel(x_eq, b)) < 1e-9 and A > 0


def test_integer_free_roll_tracks_the_continuous_one():
    p = BeamParams()
    model = BeamModel(p)
    xs = [model.state.x]
    while not model.done:
        model.step(1)
        xs.append(model.state.x)
    t, x, _ = free_roll(p.start_x, p.start_b, t_end=len(xs) / 1000, stops=None)
    n = min(len(xs), len(x))
    # within 1.5 sensor spacings over the whole roll; closer than 0.2 for the first 700 ms
    assert np.max(np.abs(np.array(xs[:n]) - x[:n])) < 15_000
    assert np.max(np.abs(np.array(xs[:700]) - x[:700])) < 2_000
