"""``evohw/MobilePendulum-v0``: the ch.7 two-wheeled mobile inverted pendulum
(:mod:`evohw.sim.pendulum`) as a Gymnasium environment.

One step is one control period (10 ms, two RK4 steps of 5 ms, :func:`evohw.sim.pendulum.rk4_step`):
the action is a level 0 ... 10 (the command ``u = (level - 5) / 5`` held for the period), the
reward the RK4 steps taken in it (2, or 1 when the robot leaves the bounds after the first), so an
episode's return is the start's score in :class:`evohw.sim.lut.pendulum.PendulumTask` (RK4 steps
upright; times 5 ms for seconds). ``terminated`` when ``|theta| > 18 deg`` or ``|x| > 0.5 m``,
``truncated`` at 300 s. Each episode starts at rest from one of the task's start angles, drawn
from the environment's seeded generator (``reset(options={"start_deg": d})`` chooses it).
"""

import math

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from evohw.host.envs.draw import draw_pendulum
from evohw.host.view.geometry import pendulum_geometry
from evohw.sim.lut.pendulum import RUN_S, THETA_LIMIT_DEG, X_LIMIT_M, start_angles_deg
from evohw.sim.lut.tables import LEVELS, PENDULUM_BINS, STOP_LEVEL, pendulum_cell
from evohw.sim.pendulum import PendulumParams, rk4_step

__all__ = ["MobilePendulumEnv"]


class MobilePendulumEnv(gym.Env):
    """The ch.7 robot, one control period a step.

    Parameters
    ----------
    angles : 18 (default) or 12
        The start set: +-3 ... +-angles degrees (the task's).
    observation : "cells" (default) or "state"
        ``cells``: ``MultiDiscrete([13, 13])``, the (angle, omega) cell the lookup table reads;
        ``state``: ``Box`` of (theta rad, omega rad/s, x m, v m/s).
    render_mode : None or "rgb_array"
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 100}

    def __init__(self, angles=18, observation="cells", render_mode=None):
        self.starts_deg = start_angles_deg(angles)
        if observation not in ("cells", "state"):
            raise ValueError(f"observation: expected 'cells' or 'state', got {observation!r}")
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"render_mode: expected None or 'rgb_array', got {render_mode!r}")
        self.params = PendulumParams()
        self.angles, self.observation, self.render_mode = angles, observation, render_mode
        self._p = self.params.vector()
        self.cap = int(round(RUN_S / self.params.dt))
        self._theta_max = math.radians(THETA_LIMIT_DEG)
        self.action_space = spaces.Discrete(LEVELS)
        self.observation_space = (
            spaces.MultiDiscrete([PENDULUM_BINS, PENDULUM_BINS]) if observation == "cells"
            else spaces.Box(-np.inf, np.inf, (4,), np.float64))
        self._state = None
        self._geometry = None

    def _obs(self):
        th, om, x, v = self._state
        if self.observation == "cells":
            return np.array(pendulum_cell(th, om), np.int64)
        return np.array(self._state, np.float64)

    def _info(self):
        th, om, x, v = self._state
        return dict(theta=th, omega=om, x=x, v=v, steps=self.steps, start_deg=self.start_deg)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = sorted(set(options) - {"start_deg"})
        if unknown:
            raise ValueError(f"reset option {unknown[0]!r} is not taken (only 'start_deg')")
        if "start_deg" in options:
            self.start_deg = float(options["start_deg"])
        else:
            self.start_deg = float(self.starts_deg[self.np_random.integers(len(self.starts_deg))])
        self._state = (math.radians(self.start_deg), 0.0, 0.0, 0.0)
        self.steps = 0
        self._done = False
        return self._obs(), self._info()

    def step(self, action):
        if self._state is None:
            raise RuntimeError("call reset() before step()")
        if self._done:
            raise RuntimeError("the episode has ended: call reset()")
        if isinstance(action, (bool, np.bool_)) or action not in range(LEVELS):
            raise ValueError(f"action: a level 0 ... {LEVELS - 1}, got {action!r}")
        u = (int(action) - STOP_LEVEL) / STOP_LEVEL
        th, om, x, v = self._state
        taken, out = 0, False
        for _ in range(self.params.control_steps):
            th, om, x, v = rk4_step(th, om, x, v, u, self._p)
            taken += 1
            self.steps += 1
            out = abs(th) > self._theta_max or abs(x) > X_LIMIT_M
            if out or self.steps >= self.cap:
                break
        self._state = (th, om, x, v)
        terminated = bool(out)
        truncated = bool(not out and self.steps >= self.cap)
        self._done = terminated or truncated
        return self._obs(), float(taken), terminated, truncated, self._info()

    def render(self):
        if self.render_mode != "rgb_array" or self._state is None:
            return None
        if self._geometry is None:
            self._geometry = pendulum_geometry(self.params.to_dict(), x_limit=X_LIMIT_M,
                                               theta_limit_deg=THETA_LIMIT_DEG)
        return draw_pendulum(self._state[2], self._state[0], self._geometry)
