"""navigation.sensor_speed_limit: a robot drives no faster than lets it stop for what its sensor
first reveals."""

from __future__ import annotations

import pytest

from groundnav.errors import ConfigError
from groundnav.geometry import Pose, Twist
from groundnav.navigation.build import build, sensor_speed_limit
from groundnav.navigation.navigator import Navigator
from groundnav.scenarios.scenario import get_scenario

CLASSIC = ("two-walls", "dwa-field", "subgoal-12x12")


def _limited(**changes):
    # subgoal-12x12: sensor 3 m, robot radius 0.5 m, max_accel 0.2 m/s^2, dt 0.1 s
    return get_scenario("subgoal-12x12").with_overrides(
        {"navigation.sensor_speed_limit": True, **changes})


def _braking_distance(robot, v: float, dt: float) -> float:
    """Distance (m) the robot's own step covers: one step at ``v`` (the obstacle came into range
    during it), then the speed falls by max_accel * dt a step down to 0."""
    pose, a = Pose(0.0, 0.0, 0.0), robot.limits.max_accel
    pose = robot.step(pose, Twist(v, 0.0), dt)
    while v > 0.0:
        v = max(v - a * dt, 0.0)
        pose = robot.step(pose, Twist(v, 0.0), dt)
    return pose.x


def test_the_limit_solves_the_stopping_equation() -> None:
    sc = _limited(**{"map.obstacle_radius": 0.2})
    v, a, dt = sensor_speed_limit(sc), 0.2, 0.1
    room = 3.0 - 0.2 - 0.5 - a * dt * dt / 8
    assert v == pytest.approx(0.94917, abs=1e-5)  # by hand: v^2 / 0.4 + 0.05 v = 2.29975
    assert v * v / (2 * a) + v * dt / 2 == pytest.approx(room, abs=1e-12)


def test_at_the_limit_the_robot_stops_within_the_room_and_a_little_faster_it_does_not() -> None:
    sc = _limited()
    robot, v = sc.robot.model(), sensor_speed_limit(sc)
    room = sc.sensor.range - sc.robot.footprint_radius - sc.map.obstacle_radius
    assert _braking_distance(robot, v, 0.1) <= room + 1e-9
    assert _braking_distance(robot, 1.05 * v, 0.1) > room
    # the worst case of the step count: v / (a dt) a whole number and a half
    worst = 0.2 * 0.1 * 49.5
    assert _braking_distance(robot, worst, 0.1) == pytest.approx(
        worst**2 / 0.4 + worst * 0.1 / 2 + 0.2 * 0.01 / 8, abs=1e-12)


def test_the_run_drives_within_the_limit_and_says_so() -> None:
    sc = _limited()
    v = sensor_speed_limit(sc)
    parts = build(sc)
    assert parts.speed_limit == v
    assert parts.robot.limits.max_speed == v and parts.robot.limits.min_speed == -0.5
    assert parts.local_planner.config.robot_model.limits.max_speed == v
    trace = Navigator(sc).run()
    assert trace.outcome.value == "reached"
    assert max(trace.twists[:, 0]) <= v + 1e-12
    notes = [e.message for e in trace.events if e.kind == "speed_limit"]
    assert notes == [f"max_speed 1 -> {v:.3g} m/s: braking at 0.2 m/s^2 stops the robot before "
                     "what its 3 m sensor reveals (navigation.sensor_speed_limit)"]


def test_reverse_is_limited_too_and_a_positive_min_speed_stays_below_the_top() -> None:
    back = _limited(**{"robot.min_speed": -2.0, "robot.max_speed": 2.0})
    v = sensor_speed_limit(back)
    assert build(back).robot.limits.min_speed == -v
    forward_only = _limited(**{"robot.min_speed": 0.995})
    lim = build(forward_only).robot.limits
    assert lim.max_speed == sensor_speed_limit(forward_only) < 0.995
    assert lim.min_speed == lim.max_speed


def test_no_limit_when_the_robot_is_slower_or_the_option_is_off() -> None:
    assert sensor_speed_limit(_limited(**{"robot.max_speed": 0.5})) is None
    assert build(_limited(**{"robot.max_speed": 0.5})).speed_limit is None
    off = _limited(**{"navigation.sensor_speed_limit": False})
    assert sensor_speed_limit(off) is None
    assert build(off).robot.limits.max_speed == 1.0


@pytest.mark.parametrize("name", CLASSIC)
def test_classic_scenarios_keep_their_robots_limits(name: str) -> None:
    sc = get_scenario(name)
    assert not sc.navigation.sensor_speed_limit
    assert build(sc).robot.limits.max_speed == sc.robot.max_speed


def test_a_sensor_that_sees_no_farther_than_the_footprint_is_refused_as_it_loads() -> None:
    # subgoal-12x12's robot: radius 0.5 m; with 0.1 m discs the sensor must see past 0.6 m
    too_short = {"sensor.range": 0.6, "map.obstacle_radius": 0.1}
    one_line = (r"^overrides: invalid scenario: scenario: sensor.range must exceed footprint "
                r"radius \+ map.obstacle_radius \(0.6 m\), got 0.6; or set "
                r"navigation.sensor_speed_limit false$")
    with pytest.raises(ConfigError, match=one_line):
        _limited(**too_short)
    off = _limited(**too_short, **{"navigation.sensor_speed_limit": False})
    assert build(off).speed_limit is None
    assert sensor_speed_limit(_limited(**{**too_short, "sensor.range": 0.61})) > 0


@pytest.mark.slow
@pytest.mark.parametrize("episode", [5773, 7370, 9431])
def test_soak_episodes_that_out_drove_their_sensor_reach_the_goal(soak_run, episode: int) -> None:
    # each drove into an unknown disc its sensor (2.5-2.7 m) revealed nearer than its braking
    # distance at full speed: a reported collision without the limit
    def off(data: dict) -> None:
        data["navigation"]["sensor_speed_limit"] = False

    assert soak_run(episode, off).outcome.value == "collision"
    trace = soak_run(episode)
    assert trace.outcome.value == "reached", trace.reason
    assert [e.kind for e in trace.events][0] == "speed_limit"
    assert max(trace.twists[:, 0]) < 1.0  # the soak's robots may drive at 1 m/s
