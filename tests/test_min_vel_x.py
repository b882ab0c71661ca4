"""The ``ros`` objective's ``min_vel_x`` (issue 9 item 4): a disc does not back along its path.

dwa_local_planner takes ``min_vel_x`` from base_local_planner's shared limits, default 0.0, so it
never samples a backward speed; our robots may reverse (``min_speed`` -0.5 m/s by default), and
the ROS critics score backing towards a goal behind the robot as well as turning round. BARN
circle world 118 backed most of its way; in the seed-0 soak 9870 (a circle) backed into a wall
corner and timed out. By default the bound holds for a circle only: it turns in place to any
heading, while a rectangle may have to back out of a place it cannot turn in (with the bound,
the soak's rectangles 1230, 4074 and 4133 timed out).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from groundnav.control.config import DWAConfig
from groundnav.control.critics import CriticContext, MinVelocityCritic
from groundnav.control.dwa import DWAPlanner
from groundnav.control.obstacles import PointObstacles
from groundnav.errors import ConfigError
from groundnav.geometry import Pose, Twist

BEHIND = np.array([[0.0, 0.0], [-1.0, 0.0], [-5.0, 0.0]])  # the path runs back from the robot


def _drive(config: DWAConfig, obstacles: np.ndarray, steps: int) -> list[Twist]:
    """``steps`` ros-DWA commands from rest at the origin facing +x, goal 5 m behind."""
    dwa = DWAPlanner(config=config)
    dwa.reset()
    pose, twist, out = Pose(0.0, 0.0, 0.0), Twist(0.0, 0.0), []
    obs = PointObstacles(obstacles, radius=0.0)
    for _ in range(steps):
        cmd = dwa.command(pose, twist, BEHIND[-1], obs, path=BEHIND)
        cmd = cmd[0] if isinstance(cmd, tuple) else cmd
        out.append(cmd)
        pose, twist = config.robot_model.step(pose, cmd, config.window.dt), cmd
    return out


def _config(**ros) -> DWAConfig:
    return DWAConfig.from_dict({"objective": "ros", "max_speed": 1.0, "min_speed": -0.5,
                                **ros})


def test_with_the_goal_behind_the_default_turns_round_instead_of_backing() -> None:
    far = np.array([[10.0, 10.0]])
    turned = _drive(_config(), far, 40)
    assert min(c.v for c in turned) >= 0.0
    assert turned[-1].v > 0.0  # and then drives off forwards
    # the robot's own min_speed alone (min_vel_x at it): it backs the whole way
    backed = _drive(_config(min_vel_x=-0.5), far, 40)
    assert backed[-1].v == pytest.approx(-0.5)


def test_when_no_forward_sample_keeps_clear_backing_is_allowed() -> None:
    # safety margin 0.05 m: the turn in place (v = 0) and the forward sample come within it
    # (facing a wall, say), so every sample is allowed and the robot may back out
    samples = np.array([[-0.1, 0.0], [0.0, 0.3], [0.1, 0.0]])
    critic = MinVelocityCritic(0.0, safety_margin=0.05)
    critic.prepare(CriticContext(np.zeros(3), np.zeros(2), samples, np.array([0.2, 0.04, 0.01])))
    assert critic.score(np.zeros((3, 1, 3))).tolist() == [0.0, 0.0, 0.0]
    # once the turn keeps clear, backing is rejected (the colliding forward sample is left to
    # the obstacle critic)
    critic.prepare(CriticContext(np.zeros(3), np.zeros(2), samples, np.array([0.2, 0.06, 0.01])))
    assert critic.score(np.zeros((3, 1, 3))).tolist() == [math.inf, 0.0, 0.0]


def test_a_robot_still_reversing_stops_reversing_as_fast_as_it_may() -> None:
    # the window of a robot at -0.2 m/s (after a back_up) holds no forward speed: of the clear
    # samples only the fastest (the least negative) are allowed, a clear slower one is not
    samples = np.array([[-0.22, 0.0], [-0.2, 0.1], [-0.18, 0.0], [-0.18, 0.1]])
    critic = MinVelocityCritic()
    critic.prepare(CriticContext(np.zeros(3), np.zeros(2), samples, np.array([1, 1, 1, -1.0])))
    assert critic.score(np.zeros((4, 1, 3))).tolist() == [math.inf, math.inf, 0.0, 0.0]


def test_by_default_only_a_circle_is_bound() -> None:
    def names(**robot):
        return [c.name for c in DWAPlanner(config=_config(**robot)).critics]

    assert "min_vel_x" in names()
    assert "min_vel_x" not in names(robot_type="rectangle", robot_length=0.6, robot_width=0.4)
    assert "min_vel_x" in names(robot_type="rectangle", robot_length=0.6, robot_width=0.4,
                                   min_vel_x=0.0)


@pytest.mark.parametrize("value", [math.nan, math.inf, 1e308, -1e308])
def test_min_vel_x_is_range_checked(value: float) -> None:
    with pytest.raises(ConfigError, match=r"^min_vel_x must be"):
        DWAConfig.from_dict({"objective": "ros", "min_vel_x": value})


@pytest.mark.slow
def test_soak_circle_that_backed_into_a_corner_reaches_the_goal(soak_run) -> None:
    # seed-0 episode 9870: a ros circle without a global planner backed at min_speed into a
    # wall corner and timed out; the soak's independent check finds a path with 0.2 m spare
    from groundnav.sim.trace import Outcome

    def unbounded(data):  # no bound: the robot's min_speed alone
        data["local_planner"].setdefault("params", {})["min_vel_x"] = -100.0

    assert soak_run(9870, unbounded).outcome == Outcome.TIMEOUT
    forward = soak_run(9870)
    assert forward.outcome == Outcome.REACHED, forward.reason
