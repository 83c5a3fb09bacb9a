"""Pendulum lookup tables: the ch. 7 fitness against a clear loop, bounds, starts, traces."""

import math

import numpy as np
import pytest

from evohw.sim.lut.pendulum import PendulumTask, fitness_steps, start_angles_deg, trace
from evohw.sim.lut.tables import pendulum_axes_deg, pendulum_cell
from evohw.sim.pendulum import PendulumParams, rk4_step, run_state_feedback

P = PendulumParams()
SEED = 7


def _reference(table, start_deg, params=P, cap=60_000):
    """Clear loop: read the cell every control period, hold u, count RK4 steps until a bound
    is crossed (that step counts)."""
    p = params.vector()
    th, om, x, v = math.radians(start_deg), 0.0, 0.0, 0.0
    u = 0.0
    for n in range(cap):
        if n % params.control_steps == 0:
            u = (int(table[pendulum_cell(th, om)]) - 5) / 5
        th, om, x, v = rk4_step(th, om, x, v, u, p)
        if abs(th) > math.radians(18) or abs(x) > 0.5:
            return n + 1
    return cap


def _pd_table(k_angle=1.0, k_omega=0.1):
    """A proportional-derivative table: it balances the angle but has no idea of position."""
    a, w = pendulum_axes_deg()
    return np.clip(np.rint(5 + k_angle * a[:, None] + k_omega * w[None, :]), 0, 10).astype(np.uint8)


def test_start_angles():
    assert start_angles_deg(18).tolist() == [-18, -15, -12, -9, -6, -3, 3, 6, 9, 12, 15, 18]
    assert start_angles_deg(12).tolist() == [-12, -9, -6, -3, 3, 6, 9, 12]
    with pytest.raises(ValueError, match="angles"):
        start_angles_deg(15)


def test_fitness_equals_the_clear_loop():
    rng = np.random.default_rng(SEED)
    tables = np.concatenate([rng.integers(0, 11, (3, 13, 13)), _pd_table()[None]]).astype(np.uint8)
    starts = start_angles_deg(18)
    got = fitness_steps(tables, starts)
    expected = [[_reference(t, d) for d in starts] for t in tables]
    assert got.tolist() == expected, f"seed {SEED}"
    assert got[-1].min() > 300                      # the PD table keeps every start up > 1.5 s


def test_a_pd_table_balances_but_drifts_out_of_the_half_metre():
    for start in (-18, 3, 12):
        tr = trace(_pd_table(), start)
        assert abs(tr["x"][-1]) > 0.5 and (np.abs(tr["x"][:-1]) <= 0.5).all()
        assert (np.abs(tr["theta"]) <= math.radians(18)).all()
        assert len(tr["t"]) - 1 == fitness_steps(_pd_table(), [start])[0]


def test_a_stop_table_falls_exactly_like_the_uncontrolled_robot():
    stop = np.full((13, 13), 5, np.uint8)
    tr = trace(stop, 6.0)
    free = run_state_feedback(np.zeros(4), math.radians(6), 1.0)
    n = len(tr["t"]) - 1
    assert abs(tr["theta"][-1]) > math.radians(18) >= abs(tr["theta"][-2])
    np.testing.assert_array_equal(tr["theta"], free[:n + 1, 0])
    assert (tr["u"] == 0).all()


def test_trace_cells_are_read_every_control_period():
    tr = trace(_pd_table(), -9.0, t_end=1.0)
    steps = P.control_steps
    assert len(tr["t"]) == int(round(1.0 / P.dt)) + 1      # balanced for the whole second
    for k in range(0, len(tr["cells"]), 7):
        n = k * steps
        assert tuple(tr["cells"][k]) == pendulum_cell(tr["theta"][n], tr["omega"][n])
        level = int(_pd_table()[tuple(tr["cells"][k])])
        assert tr["u"][n + 1] == (level - 5) / 5


def test_the_task_averages_seconds_over_the_starts():
    task = PendulumTask(12)
    pop = np.stack([_pd_table(), np.full((13, 13), 5, np.uint8)])
    per_start = task.evaluate(pop)
    assert per_start.shape == (2, 8)
    assert task.goal.tolist() == [60_000] * 8
    assert task.seconds(per_start.sum(axis=1)) == pytest.approx(per_start.mean(axis=1) * 0.005)
    assert task.start_seconds(per_start[0]).tolist() == (per_start[0] * 0.005).tolist()


def test_bad_table_shapes_are_refused():
    with pytest.raises(ValueError, match="13, 13"):
        fitness_steps(np.zeros((12, 13), np.uint8), [3.0])
    with pytest.raises(ValueError, match="13, 13"):
        trace(np.zeros((2, 13, 13), np.uint8), 3.0)
