"""Beam lookup tables: both fitness definitions against the golden model, the bound, traces."""

import math

import numpy as np
import pytest

from evohw.params.beam import BeamParams
from evohw.params.sensors import flat_index
from evohw.sim.beam.continuous import K_X
from evohw.sim.beam.fast import table_fitness
from evohw.sim.beam.model import BeamModel, BeamState, next_state, sensor_fields
from evohw.sim.beam.reference import linear_table
from evohw.sim.lut.beam import (
    RUN_MS,
    BeamTask,
    compare_tables,
    evaluate_bit_tables,
    evaluate_tables,
    fitness_bound_ms,
    hardware_fitness_ms,
    lut_fitness_ms,
    max_recoverable_x,
    start_positions,
    trace,
)
from evohw.sim.lut.tables import bit_moves, level_moves

P = BeamParams()
SEED = 20240611


def _reference_run(moves, x0, b0, cap, params=P):
    """Clear reference: the golden model's ball equations, the beam moved by the table's move
    for the state's sensor bins, a step taken while within the end-stops and under the cap."""
    s = BeamState(int(x0), 0, int(b0))
    flat = np.asarray(moves).reshape(-1)
    t = 0
    while t < cap and params.stop_left <= s.x <= params.stop_right:
        ball, speed, beam = sensor_fields(s, params)
        move = int(flat[flat_index(ball, beam, speed)])
        nxt = next_state(s, 1, params)              # x, v use the current b; the move is ours
        s = BeamState(nxt.x, nxt.v, min(max(s.b + move, -params.limit), params.limit))
        t += 1
    return t


def _tables(rng, n):
    """Random 11-speed tables plus the hand-made linear one (which balances)."""
    levels = rng.integers(0, 11, (n, 19, 10, 3))
    return np.concatenate([level_moves(11, 2500)[levels],
                           bit_moves(linear_table(), 2500)[None]])


def test_start_positions_map_ball_degrees_through_k_x():
    x = start_positions()
    assert x.tolist() == [round(math.radians(d) * K_X * 1e4) for d in (-12, -8, -4, 0, 4, 8, 12)]
    assert x[-1] == 127_273 and (x == -x[::-1]).all()


def test_lut_fitness_equals_the_reference_run_per_start():
    rng = np.random.default_rng(SEED)
    tables = _tables(rng, 3)
    got = lut_fitness_ms(tables, run_ms=3000)
    expected = [[_reference_run(t, x0, 0, 3000) for x0 in start_positions()] for t in tables]
    assert got.tolist() == expected, f"seed {SEED}"
    assert got[-1].max() == 3000                    # the linear table balances some starts


def test_hardware_fitness_equals_the_golden_model_driven_by_the_table():
    rng = np.random.default_rng(SEED + 1)
    params = P.with_(max_fitness=4000)
    bits = np.concatenate([rng.integers(0, 2, (4, 19, 10, 3)), linear_table()[None]])
    got = hardware_fitness_ms(bit_moves(bits, params.step), params)
    expected = []
    for table in bits:
        model = BeamModel(params)
        while not model.done:
            ball, speed, beam = model.fields
            model.step(int(table[ball, beam, speed]))
        expected.append(model.fitness)
    assert got.tolist() == expected, f"seed {SEED + 1}"
    assert expected[-1] == 4000
    assert got.tolist() == [table_fitness(params, t) for t in bits]


def test_a_two_speed_level_table_is_its_one_bit_table():
    rng = np.random.default_rng(SEED + 2)
    levels = rng.integers(0, 11, (6, 19, 10, 3))
    as_bits = evaluate_bit_tables(levels >= 5, step=2500)
    assert np.rint(evaluate_tables(levels, 2, 2500) * 1000).astype(int).tolist() == \
        as_bits["lut_ms"].tolist()
    assert as_bits["lut_per_start_ms"].shape == (6, 7) and as_bits["hardware_ms"].shape == (6,)


def test_trace_replays_the_fitness_run_cell_by_cell():
    moves = bit_moves(linear_table(), 2500)
    per_start = lut_fitness_ms(moves)
    for k, x0 in enumerate(start_positions()[[0, 2]]):
        r = trace(moves, x0, cap=RUN_MS)
        n = len(r["cell"])
        assert n == per_start[[0, 2][k]]
        assert r["x"][0] == x0 and r["b"][0] == 0 and len(r["x"]) == n + 1
        for t in np.random.default_rng(SEED).integers(0, n, 50):
            ball, speed, beam = sensor_fields(BeamState(r["x"][t], r["v"][t], r["b"][t]), P)
            assert r["cell"][t] == flat_index(ball, beam, speed)
            assert r["move"][t] == moves[ball, beam, speed]


@pytest.mark.parametrize("step", [1250, 2500])
def test_the_bound_holds_for_every_table_and_the_linear_table_reaches_it(step):
    rng = np.random.default_rng(SEED + 3)
    bound = fitness_bound_ms(step)
    assert bound[3] == RUN_MS                       # the top, 0 degrees
    levels = rng.integers(0, 11, (40, 19, 10, 3))
    for speeds in (2, 11):
        assert (lut_fitness_ms(level_moves(speeds, step)[levels]) <= bound).all()
    # The hand-made table meets the bound exactly: it is tight, and no start it loses could
    # have been caught.
    assert lut_fitness_ms(bit_moves(linear_table(), step)).tolist() == bound.tolist()


def test_which_starts_can_be_caught_at_each_pulse_period():
    x = start_positions()
    caught_8ms, caught_4ms = (fitness_bound_ms(s) == RUN_MS for s in (1250, 2500))
    # 125 pulses/s catches the ball within +-4 degrees, 250 pulses/s within +-8: the +-12 degree
    # starts are lost to every controller at both speeds (420 s is out of reach).
    assert caught_8ms.tolist() == [False, False, True, True, True, False, False]
    assert caught_4ms.tolist() == [False, True, True, True, True, True, False]
    assert x[4] < max_recoverable_x(1250) < x[5] and x[5] < max_recoverable_x(2500) < x[6]
    # Beyond the limit the fastest correction reaches the end-stop; inside it turns the ball.
    limit = max_recoverable_x(2500)
    assert fitness_bound_ms(2500, [limit])[0] == RUN_MS
    assert fitness_bound_ms(2500, [limit + 1])[0] < RUN_MS


def test_a_narrower_spread_makes_every_start_catchable():
    task = BeamTask(11, 8, starts_deg=[2 * k for k in range(-3, 4)])
    assert task.goal.tolist() == [RUN_MS] * 7 and task.best_possible_s == task.max_s == 420.0
    # ... and 420 s is reached: the linear table holds all 7 at both pulse periods.
    for step in (1250, 2500):
        moves = bit_moves(linear_table(), step)
        assert lut_fitness_ms(moves, starts=task.starts).tolist() == [RUN_MS] * 7
    wide = BeamTask(2, 4)
    assert wide.goal.tolist() == [0] + [RUN_MS] * 5 + [0]
    assert wide.best_possible_s == pytest.approx(wide.bound.sum() / 1000)


def test_the_task_scores_a_population_per_start():
    rng = np.random.default_rng(SEED + 4)
    task = BeamTask(5, 8)
    levels = rng.integers(0, 11, (5, 19, 10, 3)).astype(np.uint8)
    got = task.evaluate(levels)
    assert got.shape == (5, 7)
    assert got.tolist() == lut_fitness_ms(level_moves(5, 1250)[levels]).tolist()
    assert task.seconds(got.sum(axis=1)).tolist() == (got.sum(axis=1) / 1000).tolist()


def test_the_hardware_start_task_is_the_ch9_fitness():
    rng = np.random.default_rng(SEED + 5)
    task = BeamTask(2, 8, start="hardware")
    levels = rng.integers(0, 11, (6, 19, 10, 3)).astype(np.uint8)
    levels[0] = linear_table() * 10
    got = task.evaluate(levels)
    assert got.shape == (6, 1)
    assert got[:, 0].tolist() == [table_fitness(P, t >= 5) for t in levels]
    assert got[0, 0] == P.max_fitness == task.goal[0] and task.max_s == 300.0
    assert len(task.traces(levels[1])[0]["cell"]) == got[1, 0]
    with pytest.raises(ValueError, match="start"):
        BeamTask(2, 8, start="ch9")


@pytest.mark.parametrize("arch", ["fixed", "reducing"])
def test_virtual_fpga_equivalent_tables_plug_straight_in(arch):
    from evohw.params.vfpga import get_architecture
    from evohw.sim.vfpga.fast import equivalent_tables
    rng = np.random.default_rng(SEED + 6)
    chromosomes = rng.integers(0, 2, (4, get_architecture(arch).length))
    tables = equivalent_tables(arch, chromosomes)
    got = evaluate_bit_tables(tables)
    assert got["hardware_ms"].tolist() == [table_fitness(P, t) for t in tables]
    assert got["lut_ms"].tolist() == lut_fitness_ms(bit_moves(tables, P.step)).sum(1).tolist()


def test_compare_tables_rows():
    bits = linear_table()
    rows = compare_tables({"linear 4 ms": bit_moves(bits, 2500),
                           "always up": bit_moves(np.ones_like(bits), 2500)})
    assert [r["name"] for r in rows] == ["linear 4 ms", "always up"]
    assert rows[0]["lut_s"] == fitness_bound_ms(2500).sum() / 1000
    assert rows[0]["hardware_s"] == 300.0
    # Beam held up: from the ch. 9 reset the ball rolls right freely (thesis Table 9-3 ends at
    # the right end-stop at about 1.09 s).
    assert 1.0 < rows[1]["hardware_s"] < 1.2
    assert len(rows[1]["lut_per_start_s"]) == 7


def test_bad_shapes_are_refused():
    with pytest.raises(ValueError, match=r"\(\.\.\., 19, 10, 3\)"):
        lut_fitness_ms(np.zeros((19, 10), np.int64))
    with pytest.raises(ValueError, match="one table"):
        trace(np.zeros((2, 19, 10, 3), np.int64), 0)
    with pytest.raises(ValueError, match="pulse_ms"):
        BeamTask(2, 5)
