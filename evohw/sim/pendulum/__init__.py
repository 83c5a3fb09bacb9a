"""Two-wheeled mobile inverted pendulum on one axis: parameters, equations, RK4, LQR reference.

The thesis (ch. 7) published no parameter values for its robot, so this is a plausible small robot
(docs/lookup-tables.md, Pendulum; docs/choices.md). Generalised coordinates: the body's tilt
``theta`` from upright (rad, positive = leaning towards +x) and the wheel-axle position ``x`` (m);
the wheels roll without slipping, so the wheel angle is ``x / r`` (same sense as ``theta``).

Lagrange's equations with the motor torque ``T`` acting between body and wheels (it turns the
wheels forwards and the body backwards, work ``T d(x/r - theta)``)::

    M x'' + m l cos(theta) theta''           = T / r + m l sin(theta) theta'^2
    m l cos(theta) x'' + (I + m l^2) theta'' = m g l sin(theta) - T

with ``M = m + 2 m_w + 2 I_w / r^2`` (body plus both wheels, their spin folded into an
equivalent mass). The 2 x 2 system is solved in closed form at every derivative evaluation.

Motor: two geared DC motors driven together with the fraction ``u`` of full voltage
(-1 ... +1). A DC motor's torque falls linearly with its speed (back-EMF), so at the wheels::

    T = stall_torque * (u - omega_rel / no_load_speed),   omega_rel = x' / r - theta'

``u = 0`` (command 125, "stop") therefore shorts the motors: they brake, they do not free-wheel.
A plant with ``stall_torque = 0`` has free wheels (no torque at all); the energy tests use it.

Integration: classical RK4 with a fixed step ``dt`` = 5 ms; the controller reads the state and
sets ``u`` every ``control_steps`` = 2 steps (10 ms, zero-order hold). RK4 at 5 ms is within
1e-6 rad of a 10 us reference over a 0.3 s fall (see the tests). The upright robot is unstable
with a time constant of 69 ms with free wheels (growth rate 14.5 1/s) and 139 ms with the motors
braking (u = 0); the motors' back-EMF damps the wheels with a time constant of ~9 ms.
"""

import math
from dataclasses import asdict, dataclass

import numpy as np
from numba import njit

__all__ = ["PendulumParams", "derivatives", "rk4_step", "energy", "linearise", "lqr_gains",
           "run_state_feedback"]

# Positions of the derived coefficients in the float64 vector the compiled kernels take (one
# division per derivative evaluation instead of five: the kernels are throughput-bound).
_TS, _TS_V, _TS_OM, _INV_R, _ML, _MGL, _M, _J, _DT = range(9)


@dataclass(frozen=True)
class PendulumParams:
    """Physical parameters of the robot (SI units) and the integration step.

    Parameters
    ----------
    body_mass : float
        Chassis, battery and electronics, kg.
    com_height : float
        Height of the body's centre of mass above the wheel axle, m.
    body_inertia : float
        Body's moment of inertia about its centre of mass, kg m^2 (0.8 kg box 0.2 m x 0.06 m).
    wheel_mass, wheel_radius, wheel_inertia : float
        Per wheel: kg, m, kg m^2 (a 30 g solid disc of radius 4 cm).
    stall_torque : float
        Both motors together, at the wheels, at full command, N m (0 = free wheels).
    no_load_speed : float
        Wheel speed relative to the body at full command and no load, rad/s (25 rad/s = 1 m/s).
    g : float
    dt : float
        RK4 step, s.
    control_steps : int
        RK4 steps per control period (the controller updates ``u`` every ``control_steps * dt``).
    """
    body_mass: float = 0.8
    com_height: float = 0.10
    body_inertia: float = 0.0029
    wheel_mass: float = 0.03
    wheel_radius: float = 0.04
    wheel_inertia: float = 2.4e-5
    stall_torque: float = 0.8
    no_load_speed: float = 25.0
    g: float = 9.81
    dt: float = 0.005
    control_steps: int = 2

    def __post_init__(self):
        for name in ("body_mass", "com_height", "body_inertia", "wheel_mass", "wheel_radius",
                     "wheel_inertia", "no_load_speed", "g", "dt"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be positive, got {getattr(self, name)!r}")
        if not self.stall_torque >= 0:
            raise ValueError(f"stall_torque must be >= 0, got {self.stall_torque!r}")
        if not (isinstance(self.control_steps, int) and self.control_steps >= 1):
            raise ValueError(f"control_steps must be a positive integer, "
                             f"got {self.control_steps!r}")

    @property
    def control_period(self):
        """Seconds between controller updates."""
        return self.dt * self.control_steps

    @property
    def equivalent_mass(self):
        """``M = m + 2 m_w + 2 I_w / r^2``: body and both wheels, their spin included, kg."""
        return self.body_mass + 2 * self.wheel_mass + 2 * self.wheel_inertia / self.wheel_radius**2

    def vector(self):
        """The float64 coefficient vector the compiled kernels take."""
        ts, wnl, r = self.stall_torque, self.no_load_speed, self.wheel_radius
        ml = self.body_mass * self.com_height
        return np.array([ts, ts / (wnl * r), ts / wnl, 1 / r, ml, ml * self.g,
                         self.equivalent_mass, self.body_inertia + ml * self.com_height,
                         self.dt], np.float64)

    def to_dict(self):
        return asdict(self)


@njit(cache=True, inline="always")
def derivatives(th, om, x, v, u, p):
    """Time derivatives (theta', omega', x', v') with motor command ``u`` held.

    ``p`` is :meth:`PendulumParams.vector`. ``x`` does not enter the dynamics (it is cyclic).
    """
    torque = p[_TS] * u - p[_TS_V] * v + p[_TS_OM] * om       # T = Ts (u - (v/r - om) / w_nl)
    s, c = math.sin(th), math.cos(th)
    a12 = p[_ML] * c                                          # m l cos(theta)
    r1 = torque * p[_INV_R] + p[_ML] * s * om * om            # T / r + m l sin(theta) theta'^2
    r2 = p[_MGL] * s - torque                                 # m g l sin(theta) - T
    inv_det = 1.0 / (p[_M] * p[_J] - a12 * a12)               # Cramer's rule on the 2 x 2
    return om, (p[_M] * r2 - a12 * r1) * inv_det, v, (p[_J] * r1 - a12 * r2) * inv_det


@njit(cache=True, inline="always")
def rk4_step(th, om, x, v, u, p):
    """One classical Runge-Kutta step of ``p[dt]`` seconds with ``u`` held."""
    h = p[_DT]
    k1 = derivatives(th, om, x, v, u, p)
    k2 = derivatives(th + h / 2 * k1[0], om + h / 2 * k1[1], x + h / 2 * k1[2],
                     v + h / 2 * k1[3], u, p)
    k3 = derivatives(th + h / 2 * k2[0], om + h / 2 * k2[1], x + h / 2 * k2[2],
                     v + h / 2 * k2[3], u, p)
    k4 = derivatives(th + h * k3[0], om + h * k3[1], x + h * k3[2], v + h * k3[3], u, p)
    return (th + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]),
            om + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1]),
            x + h / 6 * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2]),
            v + h / 6 * (k1[3] + 2 * k2[3] + 2 * k3[3] + k4[3]))


def energy(th, om, x, v, params):
    """Kinetic plus potential energy (J); constant along a free-wheel motion (stall_torque 0),
    changed by the motor at the rate ``T * omega_rel``."""
    p = params
    ml = p.body_mass * p.com_height
    return (0.5 * p.equivalent_mass * v * v + ml * np.cos(th) * v * om
            + 0.5 * (p.body_inertia + p.body_mass * p.com_height**2) * om * om
            + ml * p.g * np.cos(th))


def _control_period_map(state, u, params):
    """State after one control period from ``state`` = (theta, omega, x, v) with ``u`` held."""
    p = params.vector()
    s = tuple(float(a) for a in state)
    for _ in range(params.control_steps):
        s = rk4_step(*s, u, p)
    return np.array(s)


def linearise(params=None, eps=1e-6):
    """Discrete-time linear model ``s' = A s + B u`` of one control period about upright rest,
    by central differences of the RK4 map. Returns ``(A, B)`` (4 x 4, 4 x 1)."""
    params = PendulumParams() if params is None else params
    zero = np.zeros(4)
    a = np.empty((4, 4))
    for j in range(4):
        d = np.zeros(4)
        d[j] = eps
        a[:, j] = (_control_period_map(d, 0.0, params)
                   - _control_period_map(-d, 0.0, params)) / (2 * eps)
    b = ((_control_period_map(zero, eps, params) - _control_period_map(zero, -eps, params))
         / (2 * eps)).reshape(4, 1)
    return a, b


def lqr_gains(params=None, q=(100.0, 1.0, 10.0, 1.0), r=1.0, iterations=20_000):
    """Discrete LQR state feedback ``u = -K s`` for the control-period model (the reference
    "standard linear controller"). ``q`` weights (theta, omega, x, v), ``r`` weights ``u``.
    The Riccati equation is solved by fixed-point iteration (no scipy needed)."""
    a, b = linearise(params)
    qm, rm = np.diag(q), np.array([[r]])
    s = qm.copy()
    for _ in range(iterations):
        k = np.linalg.solve(rm + b.T @ s @ b, b.T @ s @ a)
        s_next = qm + a.T @ s @ (a - b @ k)
        if np.allclose(s_next, s, rtol=1e-12, atol=1e-12):
            break
        s = s_next
    return np.linalg.solve(rm + b.T @ s @ b, b.T @ s @ a).ravel()


@njit(cache=True)
def _run_feedback(k, th, om, x, v, p, control_steps, n_steps, out):
    u = 0.0
    for n in range(n_steps):
        if n % control_steps == 0:
            u = min(1.0, max(-1.0, -(k[0] * th + k[1] * om + k[2] * x + k[3] * v)))
        out[n, 0], out[n, 1], out[n, 2], out[n, 3], out[n, 4] = th, om, x, v, u
        th, om, x, v = rk4_step(th, om, x, v, u, p)
    out[n_steps, 0], out[n_steps, 1], out[n_steps, 2], out[n_steps, 3] = th, om, x, v
    out[n_steps, 4] = u


def run_state_feedback(gains, theta0, t_end, params=None, *, omega0=0.0):
    """Simulate ``u = clip(-K s, -1, 1)`` from ``theta0`` (rad) at rest, for ``t_end`` seconds.

    Returns an array of shape (steps + 1, 5): theta, omega, x, v, u at every RK4 step.
    """
    params = PendulumParams() if params is None else params
    n = int(round(t_end / params.dt))
    out = np.empty((n + 1, 5))
    _run_feedback(np.asarray(gains, np.float64), float(theta0), float(omega0), 0.0, 0.0,
                  params.vector(), params.control_steps, n, out)
    return out
