"""A local planner of your own, plugged into groundnav's navigator.

Run: python examples/custom_controller.py

``PursuitController`` is a small vector-field-histogram style controller: it measures the free
distance along a fan of headings, steers proportionally towards the heading that best trades
pointing at the sub-goal against room to drive, and slows down (within the acceleration limits)
so it can always brake before the nearest obstacle straight ahead. It satisfies the
``groundnav.control.LocalPlanner`` contract (``reset`` and ``command``), so it can be passed
to the navigator directly, or registered under a name that scenarios (and
``--set local_planner.type=pursuit``) can use.
"""

from __future__ import annotations

import math

import numpy as np

import groundnav as gn
from groundnav.control import register_controller

REACH = 3.0  # m: how far ahead the free distance is measured
STEP = 0.05  # m between the poses checked along a heading
MARGIN = 0.05  # m of clearance kept from obstacles


class PursuitController:
    """Fan-of-headings steering with a braking-distance speed limit (SI units)."""

    def __init__(self, robot: gn.RobotModel, dt: float, heading_gain: float = 2.0) -> None:
        self.robot, self.dt, self.heading_gain = robot, dt, heading_gain

    def reset(self) -> None:
        """Nothing is remembered between calls."""

    def free_distance(self, pose, headings: np.ndarray, obstacles) -> np.ndarray:
        """How far (m) the footprint can drive straight along each heading, up to REACH."""
        s = np.arange(STEP, REACH + STEP / 2, STEP)
        x = pose.x + s[None, :] * np.cos(headings)[:, None]
        y = pose.y + s[None, :] * np.sin(headings)[:, None]
        yaw = np.broadcast_to(headings[:, None], x.shape)
        poses = np.stack([x, y, yaw], axis=-1).reshape(-1, 3)
        blocked = (obstacles.clearance(poses, self.robot) <= MARGIN).reshape(x.shape)
        first = np.where(blocked.any(axis=1), blocked.argmax(axis=1), len(s))
        return first * STEP

    def command(self, pose, twist, goal, obstacles, path=None) -> gn.Twist:
        lim = self.robot.limits
        bearing = math.atan2(goal[1] - pose.y, goal[0] - pose.x)
        headings = pose.yaw + np.linspace(-math.pi / 2, math.pi / 2, 19)
        free = self.free_distance(pose, headings, obstacles)
        to_goal = math.hypot(goal[0] - pose.x, goal[1] - pose.y)
        room = np.minimum(free, min(to_goal, 1.5))
        best = headings[np.argmax(np.cos(headings - bearing) * room)]
        error = gn.wrap_angle(best - pose.yaw)
        omega = float(np.clip(self.heading_gain * error, -lim.max_yaw_rate, lim.max_yaw_rate))
        ahead = float(self.free_distance(pose, np.array([pose.yaw]), obstacles)[0])
        brake = math.sqrt(2.0 * lim.max_accel * max(ahead - 0.1, 0.0))
        target = min(lim.max_speed * max(math.cos(error), 0.0), brake)
        dv = lim.max_accel * self.dt
        v = float(np.clip(target, twist.v - dv, twist.v + dv))
        return gn.Twist(max(v, 0.0), omega)


def pursuit(scenario: gn.Scenario) -> PursuitController:
    """Registry factory: the controller a scenario describes."""
    gain = float(scenario.local_planner.params.get("heading_gain", 2.0))
    return PursuitController(scenario.robot.model(), scenario.local_planner.dt, gain)


if __name__ == "__main__":
    scenario = gn.get_scenario("subgoal-12x12")
    # 1. pass an object to the navigator
    direct = gn.Navigator(scenario, local_planner=pursuit(scenario)).run()
    # 2. register a name and let the scenario choose it
    register_controller("pursuit", pursuit, replace=True)
    named = gn.run(scenario.with_overrides({"local_planner.type": "pursuit"}))
    for label, trace in (("direct", direct), ("registered", named)):
        m = trace.metrics
        print(f"{label}: {m.outcome} in {m.time:.1f} s, min clearance {m.min_clearance:.2f} m")
