"""Model tier: the clear scalar beam model, its numba twin, sensors, bounds and parameters."""

import numpy as np
import pytest
from amaranth.hdl import Shape

from evohw.hdl.layouts import SensorWord
from evohw.params.beam import EQ, STEPS, BeamParams, reachable_bounds
from evohw.params.sensors import field_span
from evohw.params.thesis import TABLE_9_3
from evohw.sim.beam.fast import BeamBatch
from evohw.sim.beam.model import (
    BeamModel,
    BeamState,
    bin_index,
    decode_sensor_word,
    freeroll_rows,
    next_state,
    sensor_fields,
    sensor_word,
    wrap_s32,
)
from evohw.sim.beam.vectors import balancing_motor, beam_vectors

#: The edit loop's tier (make check): no Verilator build.
pytestmark = pytest.mark.check

WIDE = dict(stop_left=-1_000_000, stop_right=1_000_000)   # no end-stop in the way


def test_sensor_word_bit_order_is_the_documented_one():
    # ball bits 0-18, speed bits 19-21, beam bits 22-31
    assert [field_span(f) for f in ("ball", "speed", "beam")] \
        == [(0, 19), (19, 3), (22, 10)]
    assert [(SensorWord[f].offset, Shape.cast(SensorWord[f].shape).width)
            for f in ("ball", "speed", "beam")] == [(0, 19), (19, 3), (22, 10)]
    p = BeamParams()
    s = BeamState(p.start_x, 0, p.start_b)                    # ball 0, speed 1, beam 9
    assert sensor_word(s, p) == (1 << 0) | (1 << 20) | (1 << 31)


@pytest.mark.parametrize("field,edges_name,bins", [
    ("x", "ball_edges", 19), ("v", "speed_edges", 3), ("b", "beam_edges", 10)])
def test_bins_switch_exactly_at_each_edge(field, edges_name, bins):
    p = BeamParams()
    edges = getattr(p, edges_name)
    for k, e in enumerate(edges):
        assert bin_index(e - 1, edges) == k
        assert bin_index(e, edges) == k + 1              # a value on an edge is in the upper bin
    assert bin_index(-2**31, edges) == 0 and bin_index(2**31 - 1, edges) == bins - 1


def test_sensor_words_are_one_hot_and_decode_back():
    p = BeamParams()
    rng = np.random.default_rng(1)
    for x, v, b in rng.integers(-2**31, 2**31, size=(2000, 3)):
        s = BeamState(int(x), int(v), int(b))
        word = sensor_word(s, p)
        assert decode_sensor_word(word) == sensor_fields(s, p)
    with pytest.raises(ValueError, match="ball field .* not one-hot"):
        decode_sensor_word((1 << 0) | (1 << 1) | (1 << 20) | (1 << 31))
    with pytest.raises(ValueError, match="speed field .* not one-hot"):
        decode_sensor_word((1 << 0) | (1 << 31))


def test_beam_saturates_at_plus_and_minus_limit():
    for step in STEPS:
        p = BeamParams(step=step, **WIDE)
        s = BeamState(0, 0, p.limit)
        assert next_state(s, 1, p).b == p.limit                    # held at +limit
        s = BeamState(0, 0, p.limit - 1)
        assert next_state(s, 1, p).b == p.limit                    # clipped, not overshooting
        s = BeamState(0, 0, -p.limit + step // 2)
        assert next_state(s, 0, p).b == -p.limit
        s = BeamState(0, 0, 0)
        assert next_state(s, 1, p).b == step and next_state(s, 0, p).b == -step


def test_equations_floor_each_term_separately():
    p = BeamParams(**WIDE)
    s = BeamState(x=-3, v=-1, b=5)
    # 1049*-1 >> 20 = -1 ; (101*-3 + 24*5) >> 24 = -1 ; (786*-3 + 184*5) >> 16 = -1
    assert next_state(s, 1, p) == BeamState(x=-3 - 1 - 1, v=-1 - 1, b=5 + p.step)


def test_end_stops_finish_and_freeze():
    p = BeamParams()
    model = BeamModel(p)
    while not model.done:
        model.step(0)                       # driven left from reset
    assert model.finished and not model.capped
    assert model.state.x < p.stop_left
    assert 250 <= model.fitness <= 300      # the thesis: "after roughly 250-300 ms"
    frozen = (model.state, model.fitness)
    model.step(1)
    assert (model.state, model.fitness) == frozen
    model.reset()
    assert (model.state, model.fitness, model.done) == (
        BeamState(p.start_x, p.start_v, p.start_b), 0, False)


def test_free_roll_ends_at_the_right_end_stop():
    p = BeamParams()
    model = BeamModel(p)
    while not model.done:
        model.step(1)
    assert model.state.x > p.stop_right and model.finished


@pytest.mark.parametrize("max_fitness", [300_000, 500])
def test_cap_completes_at_exactly_max_fitness(max_fitness):
    p = BeamParams(max_fitness=max_fitness)
    model = BeamModel(p)
    while not model.done:
        s = model.state
        model.step(balancing_motor(s.x, s.v, s.b))
    assert model.capped and not model.finished
    assert model.fitness == max_fitness


def test_free_roll_reproduces_table_9_3_within_15_ms():
    rows = freeroll_rows()
    ours = {(r["ball"], r["speed"], r["beam"]): r["ms"] for r in rows}
    assert len(rows) == len(TABLE_9_3)
    for ball, speed, beam, ms in TABLE_9_3:
        assert abs(ours[(ball, speed, beam)] - ms) <= 15, (ball, speed, beam)


# --- no overflow ------------------------------------------------------------------------------

@pytest.mark.parametrize("step", STEPS)
def test_reachable_range_fits_the_32_bit_registers(step):
    bounds = reachable_bounds(BeamParams(step=step))
    for name in ("x", "v", "b"):
        assert bounds[name] < 2**31
    # The products really exceed 32 bits, so the HDL must (and does) form them wider.
    assert bounds["dx_v"] >= 2**31


def test_parameters_that_could_overflow_are_refused():
    with pytest.raises(ValueError, match=r"\|v\| reach .* beyond the 32-bit state registers"):
        BeamParams(stop_left=-2**27, stop_right=2**27, limit=2**30)


def _extreme_runs(params, n_steps=1500):
    """Motor sequences meant to reach the largest speeds: every single switch time from 0 to 1
    and from 1 to 0, plus seeded random ones."""
    rng = np.random.default_rng(7)
    switches = np.arange(0, n_steps, 5)
    up_down = (np.arange(n_steps)[None, :] < switches[:, None]).astype(np.uint8)
    motors = np.concatenate([up_down, 1 - up_down, rng.integers(0, 2, (200, n_steps))])
    batch = BeamBatch(len(motors), params)
    return batch.run(motors)


@pytest.mark.parametrize("step", STEPS)
def test_observed_extremes_stay_within_the_bounds(step):
    p = BeamParams(step=step)
    bounds = reachable_bounds(p)
    traces = _extreme_runs(p)
    assert np.abs(traces["x"]).max() <= bounds["x"]
    assert np.abs(traces["v"]).max() <= bounds["v"]
    assert np.abs(traces["b"]).max() <= bounds["b"]
    # Exact Python integers and 32-bit wrapping agree on these trajectories.
    assert all(wrap_s32(int(x)) == int(x) for x in traces["v"].ravel()[::97])


def test_product_widths_in_hardware_hold_the_bounds():
    from amaranth.hdl import Signal, signed
    r = Signal(signed(32))
    bounds = reachable_bounds(BeamParams())
    assert (r * EQ.c_xv).shape().width - 1 >= bounds["dx_v"].bit_length()
    assert (r * EQ.c_xx + r * EQ.c_xb).shape().width - 1 >= bounds["dx_a"].bit_length()
    assert (r * EQ.c_vx + r * EQ.c_vb).shape().width - 1 >= bounds["dv"].bit_length()


# --- numba == scalar --------------------------------------------------------------------------

@pytest.mark.parametrize("step", STEPS)
def test_numba_batch_equals_scalar_model(step):
    p = BeamParams(step=step)
    rng = np.random.default_rng(step)
    n, t = 16, 1500
    motors = rng.integers(0, 2, (n, t)).astype(np.uint8)
    # Also long balanced runs (the random ones fall off quickly).
    balanced = beam_vectors(p, seed=step, cycles=t)
    motors[0] = balanced.motor
    traces = BeamBatch(n, p).run(motors)
    for i in range(n):
        model = BeamModel(p)
        for k in range(t):
            model.step(int(motors[i, k]))
            got = (traces["x"][i, k], traces["v"][i, k], traces["b"][i, k], traces["word"][i, k])
            assert got == (model.state.x, model.state.v, model.state.b, model.word), (i, k)


def test_beam_batch_rejects_a_wrong_motor_shape():
    with pytest.raises(ValueError, match=r"motors must have shape \(4, T\)"):
        BeamBatch(4).run(np.zeros((3, 10), np.uint8))


# --- parameters -------------------------------------------------------------------------------

@pytest.mark.parametrize("kwargs,message", [
    (dict(step=0), "step must be in 1..limit"),
    (dict(step=1.5), "step must be an integer"),
    (dict(max_fitness=0), "max_fitness must be in"),
    (dict(start_x=-300_000), "start_x .* must lie between the end-stops"),
    (dict(ball_edges=(1, 2)), "ball_edges must have 18 edges"),
    (dict(speed_edges=(5, 5)), "speed_edges must be strictly increasing"),
    (dict(start_b=2_000_000), "start_b must be within"),
])
def test_bad_parameters_are_named(kwargs, message):
    with pytest.raises((ValueError, TypeError), match=message):
        BeamParams(**kwargs)


def test_params_round_trip_through_a_dict():
    p = BeamParams(step=5000, max_fitness=500_000)
    assert BeamParams.from_dict(p.to_dict()) == p
    with pytest.raises(ValueError, match="unknown beam parameter"):
        BeamParams.from_dict({"steps": 1})


def test_sensor_table_order_matches_the_sensor_word():
    from evohw.params.sensors import TABLE_SHAPE, flat_index, reachable_words
    words = reachable_words()
    assert len(set(words.tolist())) == len(words) == 570
    for ball, beam, speed in [(0, 0, 0), (18, 9, 2), (4, 7, 1)]:
        assert decode_sensor_word(int(words[flat_index(ball, beam, speed)])) == (ball, speed, beam)
    assert np.arange(570).reshape(TABLE_SHAPE)[4, 7, 1] == flat_index(4, 7, 1)


@pytest.mark.parametrize("seed", range(6))
def test_table_fitness_equals_stepping_the_clear_model(seed):
    from evohw.params.sensors import TABLE_SHAPE
    from evohw.sim.beam.fast import table_fitness
    rng = np.random.default_rng(seed)
    # Random tables fall off fast; a table biased towards balancing (motor = 1 on the left,
    # 0 on the right, with random noise) runs longer.
    ball = np.arange(19)[:, None, None]
    table = ((ball < 9) ^ (rng.random(TABLE_SHAPE) < 0.15 * seed)).astype(np.uint8)
    p = BeamParams(max_fitness=20_000)
    model = BeamModel(p)
    while not model.done:
        b, s, m = model.fields
        model.step(int(table[b, m, s]))
    assert table_fitness(p, table) == model.fitness
    with pytest.raises(ValueError, match="570 cells"):
        table_fitness(p, np.zeros(10, np.uint8))


def test_the_hand_made_linear_table_reaches_the_cap():
    from evohw.sim.beam.fast import table_fitness
    from evohw.sim.beam.reference import linear_table
    assert table_fitness(BeamParams(), linear_table()) == 300_000
    assert table_fitness(BeamParams(), 1 - linear_table()) < 1_000      # the inverse falls off
