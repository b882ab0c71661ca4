"""``groundnav/Navigation-v0``: drive the robot yourself, (v, omega) every control step."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from groundnav.envs.base import GroundnavEnv
from groundnav.geometry import Twist


class NavigationEnv(GroundnavEnv):
    """The navigator's world with the agent as the local planner.

    Each step is one control step of the run (``local_planner.dt`` s): the action, a point of
    ``[-1, 1]^2``, maps linearly onto (v, omega) in [min_speed, max_speed] x [-max_yaw_rate,
    max_yaw_rate] and is then clipped to the dynamic window (one step of the acceleration limits
    from the current twist), the robot moves, the true world checks the motion. The global
    planner still plans and replans (as in a run) but only the agent commands; there is no
    recovery ladder. Observation, reward and termination: see :mod:`groundnav.envs.base`.

    Examples
    --------
    >>> import gymnasium as gym
    >>> import groundnav.envs
    >>> env = gym.make("groundnav/Navigation-v0")
    >>> obs, info = env.reset(seed=0)
    >>> sorted(obs), obs["scan"].shape, info["outcome"]
    (['goal', 'scan', 'velocity'], (90,), None)
    """

    def __init__(self, scenario: Any = "subgoal-12x12", **kwargs: Any) -> None:
        super().__init__(scenario, **kwargs)
        self.action_space = spaces.Box(-1.0, 1.0, (2,), np.float32)

    def command(self, action: np.ndarray) -> Twist:
        """The (v, omega) an action in ``[-1, 1]^2`` asks for (before the window clips it)."""
        a = np.clip(np.asarray(action, dtype=float).reshape(2), -1.0, 1.0)
        lim = self._limits
        v = lim.min_speed + 0.5 * (a[0] + 1.0) * (lim.max_speed - lim.min_speed)
        return Twist(float(v), float(a[1] * lim.max_yaw_rate))

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        self._start_episode(seed, options)
        return self._observe(), self._info()

    def step(self, action: np.ndarray):
        if self.trace is not None:  # the episode already ended
            return self._result(0.0)
        self.trace = self.stepper.advance(self.command(action))
        return self._result(self.stepper.dt)
