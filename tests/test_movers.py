"""Moving discs: closed-form trajectories and the exact space-time collision check of the
world, against dense sampling of time."""

from __future__ import annotations

import math

import numpy as np
import pytest

from groundnav.errors import ConfigError
from groundnav.geometry import Pose, Twist
from groundnav.robot import KinematicLimits, RobotModel
from groundnav.scenarios.scenario import validate_dict
from groundnav.sim.movers import Movers
from groundnav.sim.world import World, box_sdist

LIMITS = KinematicLimits(max_speed=3.0, min_speed=-3.0, max_yaw_rate=6.0)
ROBOTS = [RobotModel(LIMITS, "circle", radius=0.3),
          RobotModel(LIMITS, "rectangle", length=0.8, width=0.4)]


def _sampled(world: World, pose: Pose, twist: Twist, dt: float, robot: RobotModel,
             t: float, n: int = 2001) -> float:
    """Dense-sampling oracle: the turn (at time t) in many yaw steps, then the drive in many
    time steps, each pose against the movers where they are at that instant."""
    end = robot.step(pose, twist, dt)
    q0 = world.movers.positions(t)[0]
    best = math.inf
    for yaw in np.linspace(pose.yaw, end.yaw, 401 if robot.shape == "rectangle" else 1):
        best = min(best, _pose_clear(q0, pose.x, pose.y, yaw, world.movers.radii, robot))
    for tau in np.linspace(0.0, 1.0, n):
        q = world.movers.positions(t + tau * dt)[0]
        x = pose.x + tau * (end.x - pose.x)
        y = pose.y + tau * (end.y - pose.y)
        best = min(best, _pose_clear(q, x, y, end.yaw, world.movers.radii, robot))
    return best


def _pose_clear(q, x, y, yaw, radii, robot) -> float:
    if robot.shape == "circle":
        return float((np.hypot(q[:, 0] - x, q[:, 1] - y) - robot.radius - radii).min())
    c, s = math.cos(yaw), math.sin(yaw)
    dx, dy = q[:, 0] - x, q[:, 1] - y
    d = box_sdist(c * dx + s * dy, c * dy - s * dx, 0.5 * robot.length, 0.5 * robot.width)
    return float((d - radii).min())


def test_loop_positions_velocities_and_breaks_by_hand():
    m = Movers([0.1, 0.2], [np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]]), None],
               [1.0, None], [None, (1.0, 1.0)], [None, (0.5, -0.25)], [0.5, 2.0])
    pos = m.positions([0.0, 1.5, 3.0])
    # the loop (length 2 + 2 + 2 sqrt 2) starts 0.5 m along; the line is 2 s into its motion
    np.testing.assert_allclose(pos[:, 0], [[0.5, 0.0], [2.0, 0.0], [2.0, 1.5]])
    np.testing.assert_allclose(pos[:, 1], [[2.0, 0.5], [2.75, 0.125], [3.5, -0.25]])
    np.testing.assert_allclose(m.velocities(2.0), [[0.0, 1.0], [0.5, -0.25]])
    np.testing.assert_allclose(m.breaks(0.0, 4.0), [1.5, 3.5])
    back = 4.0 + 2.0 * math.sqrt(2.0)  # once round: the first corner again
    np.testing.assert_allclose(m.breaks(3.6, back + 1.6), [back - 0.5, back + 1.5])


@pytest.mark.parametrize("robot", ROBOTS, ids=["circle", "rectangle"])
def test_space_time_clearance_matches_dense_sampling(robot: RobotModel):
    rng = np.random.default_rng(7)
    worst_gap = 0.0
    for _ in range(40):
        n = int(rng.integers(1, 4))
        paths, speeds, starts, vels = [], [], [], []
        for _ in range(n):
            if rng.random() < 0.5:
                paths.append(rng.uniform(-1.5, 1.5, (int(rng.integers(2, 4)), 2)))
                speeds.append(float(rng.uniform(0.5, 4.0)))
                starts.append(None)
                vels.append(None)
            else:
                paths.append(None)
                speeds.append(None)
                starts.append(rng.uniform(-1.5, 1.5, 2))
                vels.append(rng.uniform(-2.0, 2.0, 2))
        movers = Movers(rng.uniform(0.05, 0.3, n), paths, speeds, starts, vels,
                        rng.uniform(0.0, 3.0, n))
        world = World(np.zeros((0, 2)), movers=movers)
        pose = Pose(*rng.uniform(-1.0, 1.0, 2), float(rng.uniform(-math.pi, math.pi)))
        twist = Twist(float(rng.uniform(-2.5, 2.5)), float(rng.uniform(-5.0, 5.0)))
        dt, t = 0.4, float(rng.uniform(0.0, 5.0))
        exact = world.moving_clearance(pose, twist, dt, robot, t)
        sampled = _sampled(world, pose, twist, dt, robot, t)
        # sampling can only miss the minimum, by at most the motion between two samples
        assert exact <= sampled + 1e-9
        assert sampled - exact <= 5e-3
        worst_gap = max(worst_gap, sampled - exact)
    assert worst_gap < 5e-3


def test_a_disc_crossing_mid_step_is_caught_though_both_ends_are_clear():
    """The robot drives 1 m in +x while a disc crosses its path in +y: at the step's two ends
    they are far apart, in the middle they overlap."""
    robot = ROBOTS[0]
    movers = Movers([0.1], [None], [None], [(0.5, -1.0)], [(0.0, 2.0)], [0.0])
    world = World(np.zeros((0, 2)), movers=movers)
    pose, twist = Pose(0.0, 0.0, 0.0), Twist(1.0, 0.0)
    assert world.moving_pose_clearance(pose, robot, 0.0) > 0.5
    assert world.moving_pose_clearance(robot.step(pose, twist, 1.0), robot, 1.0) > 0.5
    assert world.moving_clearance(pose, twist, 1.0, robot, 0.0) == pytest.approx(-0.4)


def test_no_movers_means_infinite_clearance_and_the_static_check_is_unchanged():
    world = World([[1.0, 0.0]], 0.1, movers=Movers([], [], [], [], [], []))
    assert world.movers is None
    assert world.moving_clearance(Pose(0, 0, 0), Twist(1, 0), 0.1, ROBOTS[0], 0.0) == math.inf
    assert world.motion_clearance(Pose(0, 0, 0), Twist(1, 0), 0.1, ROBOTS[0]) == pytest.approx(
        1.0 - 0.1 - 0.1 - 0.3)


def test_scenario_moving_obstacles_are_validated():
    base = {"start": [0, 0], "goal": [5, 0]}
    sc = validate_dict({**base, "moving_obstacles": [
        {"radius": 0.2, "start": [1, 1], "velocity": [0, -1]},
        {"radius": 0.1, "waypoints": [[2, -1], [2, 1]], "speed": 0.5, "phase": 1.0}]})
    m = Movers.from_scenario(sc)
    np.testing.assert_allclose(m.positions(1.0)[0], [[1.0, 0.0], [2.0, 0.0]])
    bad = [
        ({"radius": 0.2, "start": [1, 1]}, "velocity"),
        ({"radius": 0.2, "waypoints": [[1, 1], [2, 2]]}, "speed"),
        ({"radius": 0.2, "start": [1, 1], "velocity": [1, 0], "speed": 1.0}, "both"),
        ({"radius": 0.2}, "neither"),
        ({"radius": 0.2, "waypoints": [[1, 1], [1, 1]], "speed": 1.0}, "same point"),
        ({"radius": -1.0, "start": [1, 1], "velocity": [1, 0]}, "radius"),
        ({"radius": 0.2, "start": [1, 1], "velocity": [1e3, 0]}, "velocity"),
        ({"radius": 0.2, "waypoints": [[1, 1], [2, 2]], "speed": 200.0}, "speed"),
    ]
    for spec, word in bad:
        with pytest.raises(ConfigError, match=word) as info:
            validate_dict({**base, "moving_obstacles": [spec]})
        assert "\n" not in str(info.value)
        assert "moving_obstacles" in str(info.value)
