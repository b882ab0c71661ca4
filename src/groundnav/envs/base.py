"""What both environments share: choosing the task, stepping a run, observing it, rewards.

A task is a built-in scenario name, a scenario YAML path, a :class:`Scenario` or a BARN world
number (:func:`groundnav.experiments.barn.barn_scenario`, data found as ``groundnav bench barn``
finds it). An episode is one run of the navigator (:meth:`Navigator.stepper`): the same world,
sensor, planners and collision check as ``groundnav run``.

Observation (a ``Dict`` space, float32): ``scan`` the laser scan of the true world from the
robot (``scan_beams`` beams over the full circle, no return reported as the sensor range, see
:mod:`groundnav.sim.scan`), ``goal`` the goal in the robot frame (x ahead, y left, m, REP 103),
``velocity`` the current (v, omega) in m/s and rad/s.

Reward: the progress towards the goal in m (previous minus current straight-line distance),
minus ``time_penalty`` per second, plus ``success_reward`` when the goal is reached and minus
``failure_penalty`` on a collision, when stuck or when no path exists. ``terminated`` for those
outcomes, ``truncated`` at ``max_time`` (timeout); ``info["outcome"]`` is the run's outcome
value once it ended (else None).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path as FsPath
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from groundnav.errors import ConfigError
from groundnav.navigation.navigator import Navigator, RunStepper
from groundnav.scenarios import get_scenario
from groundnav.scenarios.scenario import Scenario
from groundnav.sim.scan import ScanGeometry, cast_scan
from groundnav.sim.trace import Outcome, Trace

#: Bound (m) of the goal's coordinates in the robot frame (the observation is clipped to it).
GOAL_BOUND = 1e4
TERMINAL = {Outcome.REACHED, Outcome.COLLISION, Outcome.STUCK, Outcome.NO_PATH}


def resolve_task(scenario: str | Scenario | None, barn_world: int | None,
                 barn_data: str | FsPath | None) -> Scenario:
    """The scenario of a task (a BARN world when ``barn_world`` is given)."""
    if barn_world is not None:
        from groundnav.experiments.barn import barn_scenario, load_barn

        data = load_barn(barn_data)
        if barn_world not in data.cylinders:
            have = sorted(data.cylinders)
            raise ConfigError(f"barn_world {barn_world!r} is not in the BARN data ({len(have)} "
                              f"worlds from {have[0]} to {have[-1]}, e.g. {have[:4]})")
        return barn_scenario(int(barn_world), data.cylinders[barn_world])
    if isinstance(scenario, Scenario):
        return scenario
    if not isinstance(scenario, str | FsPath):
        raise ConfigError(f"scenario must be a scenario name, a YAML path or a Scenario, got "
                          f"{type(scenario).__name__}")
    return get_scenario(str(scenario))


class GroundnavEnv(gym.Env):
    """Base of the groundnav environments (see the module docstring)."""

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(self, scenario: str | Scenario | Sequence[str | Scenario] = "subgoal-12x12",
                 *, barn_worlds: int | Sequence[int] | None = None,
                 barn_data: str | FsPath | None = None, scan_beams: int = 90,
                 success_reward: float = 10.0, failure_penalty: float = 10.0,
                 time_penalty: float = 0.1) -> None:
        if barn_worlds is not None:
            worlds = [barn_worlds] if isinstance(barn_worlds, int) else list(barn_worlds)
            self._tasks = [resolve_task(None, w, barn_data) for w in worlds]
        else:
            many = isinstance(scenario, list | tuple)
            self._tasks = [resolve_task(s, None, None) for s in (scenario if many else
                                                                  [scenario])]
        if not self._tasks:
            raise ConfigError("scenario must name at least one task, got an empty list")
        self._barn_data = barn_data
        for name, v in (("success_reward", success_reward), ("failure_penalty", failure_penalty),
                        ("time_penalty", time_penalty)):
            if not (math.isfinite(v) and v >= 0):
                raise ConfigError(f"{name} must be a finite number >= 0, got {v!r}")
        self.success_reward, self.failure_penalty = success_reward, failure_penalty
        self.time_penalty = time_penalty
        self.scan_beams = scan_beams
        ranges = [t.sensor.range for t in self._tasks]
        self._geometry = ScanGeometry.full_circle(scan_beams, max(ranges))
        self._limits = Navigator(self._tasks[0]).parts.robot.limits
        for task in self._tasks[1:]:
            self._check_robot(task, Navigator(task))
        self.scenario: Scenario = self._tasks[0]
        self.stepper: RunStepper | None = None
        self.trace: Trace | None = None
        self.observation_space = self._observation_space()

    def _check_robot(self, scenario: Scenario, nav: Navigator) -> None:
        """One environment, one robot: the spaces are sized by its speed limits."""
        lim, ref = nav.parts.robot.limits, self._limits
        if (lim.max_speed, lim.max_yaw_rate, lim.min_speed) != (
                ref.max_speed, ref.max_yaw_rate, ref.min_speed):
            raise ConfigError(f"scenario {scenario.name!r}: robot speed limits ({lim.min_speed:g}"
                              f"..{lim.max_speed:g} m/s, {lim.max_yaw_rate:g} rad/s) differ from "
                              f"the first task's ({ref.min_speed:g}..{ref.max_speed:g} m/s, "
                              f"{ref.max_yaw_rate:g} rad/s); one environment takes one robot")

    # ------------------------------------------------------------------ spaces
    def _observation_space(self) -> spaces.Dict:
        lim = self._limits
        return spaces.Dict({
            "scan": spaces.Box(0.0, self._geometry.range_max, (self._geometry.beams,),
                               np.float32),
            "goal": spaces.Box(-GOAL_BOUND, GOAL_BOUND, (2,), np.float32),
            "velocity": spaces.Box(np.array([min(lim.min_speed, 0.0), -lim.max_yaw_rate],
                                            np.float32),
                                   np.array([lim.max_speed, lim.max_yaw_rate], np.float32),
                                   dtype=np.float32),
        })

    # ------------------------------------------------------------------ episodes
    def _pick_task(self, options: dict | None) -> Scenario:
        opts = dict(options or {})
        unknown = sorted(set(opts) - {"scenario", "barn_world"})
        if unknown:
            raise ConfigError(f"reset options {unknown} are not valid; valid: 'scenario', "
                              "'barn_world'")
        if "scenario" in opts or "barn_world" in opts:
            return resolve_task(opts.get("scenario"), opts.get("barn_world"), self._barn_data)
        return self._tasks[int(self.np_random.integers(len(self._tasks)))]

    def _start_episode(self, seed: int | None, options: dict | None) -> None:
        super().reset(seed=seed)
        self.scenario = self._pick_task(options)
        nav = Navigator(self.scenario)
        self._check_robot(self.scenario, nav)
        self.stepper = nav.stepper()
        self.trace = self.stepper.begin()
        self._distance = self._goal_distance()

    def _goal_distance(self) -> float:
        p = self.stepper.pose
        return float(math.hypot(self.stepper.goal[0] - p.x, self.stepper.goal[1] - p.y))

    def _observe(self) -> dict[str, np.ndarray]:
        s, w = self.stepper, self.stepper.parts.world
        p = s.pose
        ranges = cast_scan(self._geometry, p.as_array(), w.points, w.obstacle_radius, w.grid,
                           w.segments)
        rmax = min(self._geometry.range_max, self.scenario.sensor.range)
        scan = np.where(np.isfinite(ranges) & (ranges <= rmax), ranges, rmax)
        dx, dy = s.goal[0] - p.x, s.goal[1] - p.y
        c, sn = math.cos(p.yaw), math.sin(p.yaw)
        goal = np.clip([c * dx + sn * dy, -sn * dx + c * dy], -GOAL_BOUND, GOAL_BOUND)
        vel = self.observation_space["velocity"]
        velocity = np.clip([s.twist.v, s.twist.omega], vel.low, vel.high)
        return {"scan": scan.astype(np.float32), "goal": goal.astype(np.float32),
                "velocity": velocity.astype(np.float32)}

    def _info(self) -> dict[str, Any]:
        tr = self.trace
        return {"outcome": None if tr is None else tr.outcome.value,
                "reason": "" if tr is None else tr.reason,
                "time": self.stepper.time, "scenario": self.scenario.name}

    def _result(self, elapsed: float) -> tuple[dict, float, bool, bool, dict]:
        """Observation, reward, terminated, truncated and info after ``elapsed`` seconds."""
        d = self._goal_distance()
        reward = (self._distance - d) - self.time_penalty * elapsed
        self._distance = d
        terminated = truncated = False
        if self.trace is not None:
            outcome = self.trace.outcome
            if outcome == Outcome.REACHED:
                reward += self.success_reward
            elif outcome in TERMINAL:
                reward -= self.failure_penalty
            terminated = outcome in TERMINAL
            truncated = outcome == Outcome.TIMEOUT
        return self._observe(), float(reward), terminated, truncated, self._info()
