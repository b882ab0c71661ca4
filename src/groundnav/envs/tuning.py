"""``groundnav/DWATuning-v0``: choose the DWA parameters for the next interval of a run.

The parameter-tuning task of the BARN challenge's learning baselines (APPLR: Z. Xu, G. Dhamankar,
A. Nair, X. Xiao, G. Warnell, B. Liu, Z. Wang, P. Stone, "APPLR: Adaptive Planner Parameter
Learning from Reinforcement", ICRA 2021): every ``interval`` seconds the agent sets the local
planner's parameters (maximum speeds, horizon and critic gains) and the navigator drives with
them, its recovery ladder included, until the next decision.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from gymnasium import spaces

from groundnav.control.config import FLAT_NAMES
from groundnav.control.dwa import DWAPlanner, dwa_config
from groundnav.envs.base import GroundnavEnv
from groundnav.errors import ConfigError

#: Default tuned parameters per objective: flat DWAConfig name -> (low, high, log scale). Speed
#: bounds are fractions of the robot's limits.
DEFAULT_PARAMS: dict[str, dict[str, tuple[float, float, bool]]] = {
    "pythonrobotics": {
        "max_speed": (0.2, 1.0, False), "max_yaw_rate": (0.25, 1.0, False),
        "predict_time": (1.0, 4.0, False), "to_goal_cost_gain": (0.01, 1.0, True),
        "speed_cost_gain": (0.1, 3.0, True), "obstacle_cost_gain": (0.1, 3.0, True),
    },
    "ros": {
        "max_speed": (0.2, 1.0, False), "max_yaw_rate": (0.25, 1.0, False),
        "predict_time": (0.5, 3.0, False), "path_distance_bias": (1.0, 64.0, True),
        "goal_distance_bias": (1.0, 64.0, True), "occdist_scale": (0.001, 0.1, True),
        "inflation_clearance": (0.1, 0.6, False),
    },
}
_FRACTIONS = ("max_speed", "max_yaw_rate")


class DWATuningEnv(GroundnavEnv):
    """Actions are DWA parameters in ``[-1, 1]^P`` (mapped onto each parameter's range, log
    scale for gains); one step runs the navigator for ``interval`` seconds with them.

    Parameters beyond :class:`~groundnav.envs.base.GroundnavEnv`'s: ``interval`` (s, default
    1.0) and ``params`` ``{flat DWAConfig name: (low, high, log)}`` (default: the objective's
    :data:`DEFAULT_PARAMS`). The observation adds ``params``: the parameters in use, normalised
    to ``[-1, 1]`` (the scenario's own values at the start, clipped to the ranges).

    Examples
    --------
    >>> import gymnasium as gym
    >>> import groundnav.envs
    >>> env = gym.make("groundnav/DWATuning-v0")
    >>> obs, _ = env.reset(seed=0)
    >>> env.unwrapped.param_names
    ('max_speed', 'max_yaw_rate', 'predict_time', 'to_goal_cost_gain', 'speed_cost_gain', \
'obstacle_cost_gain')
    """

    def __init__(self, scenario: Any = "subgoal-12x12", *, interval: float = 1.0,
                 params: dict[str, tuple[float, float, bool]] | None = None,
                 **kwargs: Any) -> None:
        super().__init__(scenario, **kwargs)
        # the agent chooses the DWA: no fallback objective takes over from it mid-run
        self._tasks = [t.with_overrides({"local_planner.fallback_objective": None})
                       for t in self._tasks]
        self.scenario = self._tasks[0]
        if not (math.isfinite(interval) and interval > 0):
            raise ConfigError(f"interval must be a finite number of seconds > 0, got "
                              f"{interval!r}")
        self.interval = float(interval)
        objective = self.scenario.local_planner.objective
        if params is None:
            if objective not in DEFAULT_PARAMS:
                raise ConfigError(f"objective {objective!r} has no default tuning parameters; "
                                  f"pass params (defaults exist for {sorted(DEFAULT_PARAMS)})")
            params = DEFAULT_PARAMS[objective]
        self._ranges = self._check_params(params)
        self.param_names = tuple(self._ranges)
        n = len(self.param_names)
        self.action_space = spaces.Box(-1.0, 1.0, (n,), np.float32)
        self.observation_space = spaces.Dict({**self.observation_space.spaces,
                                              "params": spaces.Box(-1.0, 1.0, (n,), np.float32)})

    def _check_params(self, params: dict) -> dict[str, tuple[float, float, bool]]:
        out = {}
        lim = self._limits
        for name, spec in params.items():
            if name not in FLAT_NAMES:
                raise ConfigError(f"params key {name!r} is not a DWAConfig field; valid: "
                                  f"{sorted(FLAT_NAMES)}")
            try:
                lo, hi, log = float(spec[0]), float(spec[1]), bool(spec[2])
            except (TypeError, ValueError, IndexError):
                raise ConfigError(f"params[{name!r}] must be (low, high, log), got "
                                  f"{spec!r}") from None
            if name in _FRACTIONS:
                scale = lim.max_speed if name == "max_speed" else lim.max_yaw_rate
                if not (0 < lo < hi <= 1):
                    raise ConfigError(f"params[{name!r}] is a fraction of the robot's limit: "
                                      f"0 < low < high <= 1, got ({lo!r}, {hi!r})")
                lo, hi = lo * scale, hi * scale
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi and (lo > 0 or not log)):
                raise ConfigError(f"params[{name!r}] needs finite low < high (low > 0 on a log "
                                  f"scale), got ({lo!r}, {hi!r})")
            out[name] = (lo, hi, log)
        if not out:
            raise ConfigError("params must name at least one DWAConfig field")
        return out

    def values(self, action: np.ndarray) -> dict[str, float]:
        """The parameter values an action in ``[-1, 1]^P`` sets."""
        a = np.clip(np.asarray(action, dtype=float).reshape(len(self.param_names)), -1.0, 1.0)
        out = {}
        for u, (name, (lo, hi, log)) in zip((a + 1.0) / 2.0, self._ranges.items(), strict=True):
            out[name] = float(math.exp(math.log(lo) + u * (math.log(hi) - math.log(lo))) if log
                              else lo + u * (hi - lo))
        return out

    def _normalised(self, values: dict[str, float]) -> np.ndarray:
        out = []
        for name, (lo, hi, log) in self._ranges.items():
            v = min(max(values[name], lo), hi)
            u = (math.log(v / lo) / math.log(hi / lo)) if log else (v - lo) / (hi - lo)
            out.append(2.0 * u - 1.0)
        return np.clip(np.array(out), -1.0, 1.0).astype(np.float32)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        self._start_episode(seed, options)
        if not isinstance(self.stepper.controller, DWAPlanner):
            raise ConfigError(f"scenario {self.scenario.name!r}: DWATuning needs the dwa local "
                              f"planner, got {type(self.stepper.controller).__name__}")
        self._base = dwa_config(self.scenario)
        self._current = {n: float(getattr(self._base, n)) for n in self.param_names}
        return self._observation(), self._info()

    def _observation(self) -> dict[str, np.ndarray]:
        return {**self._observe(), "params": self._normalised(self._current)}

    def step(self, action: np.ndarray):
        if self.trace is not None:
            obs, reward, term, trunc, info = self._result(0.0)
            return {**obs, "params": self._normalised(self._current)}, reward, term, trunc, info
        self._current = self.values(action)
        self.stepper.set_controller(DWAPlanner(self._base.replace(**self._current)))
        t0 = self.stepper.time
        n = max(1, round(self.interval / self.stepper.dt))
        for _ in range(n):
            self.trace = self.stepper.advance()
            if self.trace is not None:
                break
        obs, reward, term, trunc, info = self._result(self.stepper.time - t0)
        info["params"] = dict(self._current)
        return {**obs, "params": self._normalised(self._current)}, reward, term, trunc, info
