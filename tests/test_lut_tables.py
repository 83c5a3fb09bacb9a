"""Table levels, motor-speed quantisation and the pendulum's state -> cell mapping."""

import math

import numpy as np
import pytest

from evohw.sim.lut.tables import (
    bit_moves,
    command,
    level_fraction,
    level_moves,
    pendulum_axes_deg,
    pendulum_cell,
)

#: The edit loop's tier (make check): no Verilator build.
pytestmark = pytest.mark.check

# Beam move per ms of levels 0 ... 10, in tenths of full speed (the module docstring's table).
EXPECTED_TENTHS = {
    2: [-10, -10, -10, -10, -10, 10, 10, 10, 10, 10, 10],
    3: [-10, -10, -10, 0, 0, 0, 0, 0, 10, 10, 10],
    5: [-10, -10, -5, -5, 0, 0, 0, 5, 5, 10, 10],
    11: [-10, -8, -6, -4, -2, 0, 2, 4, 6, 8, 10],
}


@pytest.mark.parametrize("speeds", sorted(EXPECTED_TENTHS))
@pytest.mark.parametrize("step", [1250, 2500])
def test_level_moves_quantise_to_the_documented_speeds(speeds, step):
    moves = level_moves(speeds, step)
    assert moves.dtype == np.int64
    assert moves.tolist() == [t * step // 10 for t in EXPECTED_TENTHS[speeds]]
    assert len(set(moves.tolist())) == speeds


def test_two_speeds_is_the_one_bit_table_level_at_least_5():
    levels = np.arange(11)
    np.testing.assert_array_equal(level_moves(2, 2500), bit_moves(levels >= 5, 2500))


def test_commands_and_fractions_of_levels():
    assert command(np.array([0, 5, 10])).tolist() == [0, 125, 250]
    assert level_fraction(np.array([0, 4, 5, 10])).tolist() == [-1.0, -0.2, 0.0, 1.0]


@pytest.mark.parametrize("speeds,step,match", [(4, 2500, "speeds"), (5, 1251, "divisible"),
                                               (11, 0, "step")])
def test_bad_quantisations_are_refused(speeds, step, match):
    with pytest.raises(ValueError, match=match):
        level_moves(speeds, step)


def test_bit_moves_refuse_non_binary_tables():
    assert bit_moves(np.array([0, 1, 1]), 1250).tolist() == [-1250, 1250, 1250]
    with pytest.raises(ValueError, match="only 0 and 1"):
        bit_moves(np.array([0, 2]), 1250)


@pytest.mark.parametrize("theta_deg,row", [(0, 6), (1.4999, 6), (1.5001, 7), (-1.4999, 6),
                                           (-1.5001, 5), (3, 7), (-18, 0), (16.5001, 12),
                                           (16.4999, 11), (90, 12), (-90, 0)])
def test_angle_row_is_the_nearest_grid_value_saturated(theta_deg, row):
    assert pendulum_cell(math.radians(theta_deg), 0.0) == (row, 6)


@pytest.mark.parametrize("omega_dps,col", [(0, 6), (2.4999, 6), (2.5001, 7), (-2.4999, 6),
                                           (-30, 0), (27.6, 12), (400, 12), (-27.6, 0)])
def test_omega_column_is_the_nearest_grid_value_saturated(omega_dps, col):
    assert pendulum_cell(0.0, math.radians(omega_dps)) == (6, col)


def test_axes_run_over_plus_minus_18_deg_and_30_deg_per_s():
    angles, omegas = pendulum_axes_deg()
    assert angles.tolist() == list(range(-18, 19, 3))
    assert omegas.tolist() == list(range(-30, 31, 5))
    for k, a in enumerate(angles):
        for j, w in enumerate(omegas):
            assert pendulum_cell(math.radians(a), math.radians(w)) == (k, j)
