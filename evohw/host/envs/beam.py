"""``evohw/BallBeam-v0``: the ch.9 integer ball-beam plant as a Gymnasium environment.

One step is one ms of the plant (:func:`evohw.sim.beam.fast.step_and_bins`, the engines' step):
the action is the motor bit (1 = beam up on the left, as the hardware's), read against the state
*before* the step as the controller does; the reward is 1 for every ms taken, the step that
carries the ball past an end-stop included, so an episode's return is the ch.9 fitness of the
policy. ``terminated`` at an end-stop, ``truncated`` at the target. An episode of a table policy
(action = table[cell of the observation]) has exactly :class:`evohw.host.tasks.Ch9Task`'s
fitness (``tests/test_envs.py``).
"""

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from evohw.host.envs.draw import draw_beam
from evohw.host.view.geometry import beam_geometry
from evohw.params.sensors import BALL_BINS, BEAM_BINS, SPEED_BINS, flat_index, one_hot_word
from evohw.params.systems import SpecOptionError, system_spec
from evohw.sim.beam.fast import bins_of, edge_arrays, step_and_bins

__all__ = ["BallBeamEnv", "OBSERVATIONS"]

#: The observation choices: the three sensor bins, or the 32-bit one-hot sensor word.
OBSERVATIONS = ("bins", "word")


class BallBeamEnv(gym.Env):
    """The ch.9 plant, one ms a step.

    Parameters
    ----------
    calibration : "evolution" (default) or "trace"
        The named beam constants (docs/beam.md, Calibration).
    target_ms : int, optional
        Truncate here (default and maximum: 300,000 ms, the system's target).
    step : int, optional
        Beam movement per ms at full motor speed (default the system's, 1250).
    observation : "bins" (default) or "word"
        ``bins``: ``MultiDiscrete([19, 10, 3])``, the (ball, beam, speed) bins, the order of the
        controller table's axes; ``word``: ``Discrete(2**32)``, the sensor word the vFPGA reads.
    random_start : bool
        Draw the ball's start x uniformly between the end-stops from the environment's seeded
        generator instead of the ch.9 reset state (``reset(options={"start_x": x})`` sets it).
    render_mode : None or "rgb_array"

    ``info`` holds the state ``x, v, b`` (the integer registers) and ``ms``.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 50}

    def __init__(self, calibration=None, target_ms=None, step=None, observation="bins",
                 random_start=False, render_mode=None):
        try:
            spec = system_spec("ch9", controller="ram-table", calibration=calibration,
                               target_ms=target_ms, step=step)
        except SpecOptionError as exc:
            raise ValueError(exc.worded(exc.option)) from None
        if observation not in OBSERVATIONS:
            raise ValueError(f"observation: expected one of {', '.join(OBSERVATIONS)}, got "
                             f"{observation!r}")
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"render_mode: expected None or 'rgb_array', got {render_mode!r}")
        self.params = p = spec.beam
        self.observation, self.random_start, self.render_mode = (observation, bool(random_start),
                                                                 render_mode)
        self._edges = edge_arrays(p)
        self._args = (p.step, p.limit, *self._edges)
        self.action_space = spaces.Discrete(2)
        self.observation_space = (spaces.MultiDiscrete([BALL_BINS, BEAM_BINS, SPEED_BINS])
                                  if observation == "bins" else spaces.Discrete(2 ** 32))
        self._geometry = None
        self._state = None

    def _obs(self):
        ball, speed, beam = self._bins
        if self.observation == "bins":
            return np.array([ball, beam, speed], np.int64)
        return np.int64(one_hot_word(ball, beam, speed))

    def _info(self):
        x, v, b = self._state
        return dict(x=int(x), v=int(v), b=int(b), ms=self.ms)

    @property
    def cell(self):
        """The flat table cell (:func:`evohw.params.sensors.flat_index`) of the current state."""
        ball, speed, beam = self._bins
        return flat_index(ball, beam, speed)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        p = self.params
        options = dict(options or {})
        unknown = sorted(set(options) - {"start_x"})
        if unknown:
            raise ValueError(f"reset option {unknown[0]!r} is not taken (only 'start_x')")
        x = p.start_x
        if "start_x" in options:
            x = options["start_x"]
            if isinstance(x, bool) or not isinstance(x, (int, np.integer)) \
                    or not p.stop_left <= x <= p.stop_right:
                raise ValueError(f"start_x: expected an integer within the end-stops "
                                 f"({p.stop_left} ... {p.stop_right}), got {x!r}")
        elif self.random_start:
            x = int(self.np_random.integers(p.stop_left, p.stop_right + 1))
        self._state = (int(x), p.start_v, p.start_b)
        self._bins = bins_of(*self._state, *self._edges)
        self.ms = 0
        self._done = False
        return self._obs(), self._info()

    def step(self, action):
        if self._state is None:
            raise RuntimeError("call reset() before step()")
        if self._done:
            raise RuntimeError("the episode has ended: call reset()")
        if isinstance(action, (bool, np.bool_)) or action not in (0, 1):
            raise ValueError(f"action: the motor bit is 0 or 1, got {action!r}")
        p = self.params
        x, v, b, ball, speed, beam = step_and_bins(*self._state, int(action), *self._args)
        self._state, self._bins = (x, v, b), (ball, speed, beam)
        self.ms += 1
        terminated = bool(x < p.stop_left or x > p.stop_right)
        truncated = bool(not terminated and self.ms >= p.max_fitness)
        self._done = terminated or truncated
        return self._obs(), 1.0, terminated, truncated, self._info()

    def render(self):
        if self.render_mode != "rgb_array" or self._state is None:
            return None
        if self._geometry is None:
            self._geometry = beam_geometry(self.params)
        return draw_beam(self._state[0], self._state[2], self._geometry)
