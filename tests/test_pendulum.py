"""The two-wheeled inverted pendulum: falls, energy, units, integration step, LQR reference."""

import dataclasses
import math

import numpy as np
import pytest

from evohw.sim.pendulum import (
    PendulumParams,
    derivatives,
    energy,
    lqr_gains,
    rk4_step,
    run_state_feedback,
)

#: The edit loop's tier (make check): no Verilator build.
pytestmark = pytest.mark.check

P = PendulumParams()
FREE = dataclasses.replace(P, stall_torque=0.0)          # free wheels: no torque at all


def _run(params, theta0, t_end, u=0.0):
    p = params.vector()
    s = (theta0, 0.0, 0.0, 0.0)
    out = [s]
    for _ in range(int(round(t_end / params.dt))):
        s = rk4_step(*s, u, p)
        out.append(s)
    return np.array(out)


def _fall_rate(params):
    """Small-angle growth rate of theta with free wheels: theta'' = lambda^2 theta."""
    m, l, g = params.body_mass, params.com_height, params.g
    mass = params.equivalent_mass
    inertia = params.body_inertia + m * l * l
    return math.sqrt(mass * m * g * l / (mass * inertia - (m * l) ** 2))


def test_with_free_wheels_it_falls_from_3_degrees_as_cosh_of_the_linear_rate():
    tr = _run(FREE, math.radians(3), 0.1)
    t = np.arange(len(tr)) * FREE.dt
    expected = math.radians(3) * np.cosh(_fall_rate(FREE) * t)
    np.testing.assert_allclose(tr[:, 0], expected, rtol=1e-2)   # 3 -> 6.7 deg: sin ~ theta
    assert (np.diff(tr[:, 0]) > 0).all()
    # A fixed pivot (no wheel recoil) would fall much slower: the wheels' motion matters.
    fixed = math.sqrt(P.body_mass * P.g * P.com_height
                      / (P.body_inertia + P.body_mass * P.com_height**2))
    assert _fall_rate(FREE) > 1.5 * fixed


@pytest.mark.parametrize("params", [FREE, P], ids=["free wheels", "motors braking (u = 0)"])
def test_it_passes_18_degrees_within_half_a_second_with_no_command(params):
    tr = _run(params, math.radians(3), 0.5)
    beyond = np.nonzero(np.abs(tr[:, 0]) > math.radians(18))[0]
    assert beyond.size and 0.1 < beyond[0] * params.dt < 0.5
    if params.stall_torque == 0:
        # Leaning forwards, the body pushes free wheels backwards (momentum is conserved).
        assert tr[beyond[0], 2] < 0


def test_energy_and_momentum_are_conserved_with_free_wheels():
    tr = _run(FREE, math.radians(3), 0.35)
    th, om, x, v = tr.T
    e = energy(th, om, x, v, FREE)
    assert np.degrees(th[-1]) > 30                         # a real swing, far from linear
    exchanged = e[0] - FREE.body_mass * FREE.g * FREE.com_height * np.cos(th[-1])
    assert exchanged > 0.05                                # J turned from potential to kinetic
    assert np.abs(e - e[0]).max() < 1e-5 * exchanged
    # x is cyclic, so its momentum M v + m l cos(theta) omega stays 0 from rest.
    px = FREE.equivalent_mass * v + FREE.body_mass * FREE.com_height * np.cos(th) * om
    assert np.abs(px).max() < 1e-6 * FREE.equivalent_mass * np.abs(v).max()


@pytest.mark.parametrize("state,u", [((0.1, -0.5, 0.0, 0.3), 0.7), ((-0.2, 1.0, 0.1, -0.4), -1.0),
                                      ((0.05, 0.2, 0.0, 0.0), 0.0)])
def test_the_motor_changes_the_energy_at_the_rate_torque_times_relative_speed(state, u):
    # dE/dt along the motion (finite difference of the energy in the direction of the
    # derivatives) must equal the motor's power T * (v / r - omega).
    p = P.vector()
    f = np.array(derivatives(*state, u, p))
    s = np.array(state)
    h = 1e-6
    de = (energy(*(s + h * f), P) - energy(*(s - h * f), P)) / (2 * h)
    w_rel = state[3] / P.wheel_radius - state[1]
    torque = P.stall_torque * (u - w_rel / P.no_load_speed)
    assert de == pytest.approx(torque * w_rel, rel=1e-6, abs=1e-9)


def test_units_full_command_upright_cruises_at_the_no_load_speed():
    # At r * no_load_speed (1 m/s) the motors give no torque: upright cruising is a rest point.
    d = derivatives(0.0, 0.0, 0.0, P.wheel_radius * P.no_load_speed, 1.0, P.vector())
    assert d[0] == 0 and d[1] == 0 and d[3] == 0
    assert d[2] == pytest.approx(1.0)
    # From standstill, full command accelerates the wheels forwards and tips the body back.
    _, alpha, _, accel = derivatives(0.0, 0.0, 0.0, 0.0, 1.0, P.vector())
    assert accel > 0 > alpha


def test_rk4_at_5_ms_matches_a_10_us_reference():
    fine = dataclasses.replace(P, dt=1e-5)
    coarse = _run(P, math.radians(3), 0.3, u=0.3)[-1]
    reference = _run(fine, math.radians(3), 0.3, u=0.3)[-1]
    np.testing.assert_allclose(coarse, reference, atol=2e-6)


@pytest.mark.parametrize("degrees", [18, -12, 3])
def test_lqr_keeps_it_up_and_home_for_300_s(degrees):
    tr = run_state_feedback(lqr_gains(), math.radians(degrees), 300.0)
    assert np.degrees(np.abs(tr[:, 0])).max() <= abs(degrees) + 1e-9
    assert np.abs(tr[:, 2]).max() < 0.5
    assert np.abs(tr[-1, :4]).max() < 1e-6
    assert np.abs(tr[:, 4]).max() <= 1.0


def test_without_control_the_same_start_falls():
    tr = run_state_feedback(np.zeros(4), math.radians(3), 1.0)
    assert np.degrees(np.abs(tr[:, 0])).max() > 18


@pytest.mark.parametrize("field,value", [("dt", 0.0), ("com_height", -0.1),
                                         ("stall_torque", -1.0), ("control_steps", 0)])
def test_bad_parameters_are_refused_by_name(field, value):
    with pytest.raises(ValueError, match=field):
        PendulumParams(**{field: value})
