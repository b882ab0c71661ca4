"""Regulated Pure Pursuit: regulation against hand-computed values, rotate-to-heading, the arc
collision check, a no-collision property against the simulator's exact motion check, and the
built-in scenarios driven by ``local_planner.type: rpp``."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import groundnav as gn
from groundnav.control import make_controller
from groundnav.control.rpp import (
    RPPConfig,
    RPPPlanner,
    carrot_point,
    curvature_speed,
    lookahead_distance,
    proximity_speed,
)
from groundnav.errors import ConfigError
from groundnav.geometry import Pose, Twist
from groundnav.robot import RobotModel
from groundnav.scenarios.scenario import get_scenario, validate_dict
from groundnav.sim.world import World


def _robot(**kw: float | str) -> RobotModel:
    limits = gn.KinematicLimits(max_speed=1.0, min_speed=-0.5, max_yaw_rate=1.0, max_accel=1.0,
                                max_delta_yaw_rate=2.0)
    return RobotModel(limits=limits, **kw)


def _planner(**kw: object) -> RPPPlanner:
    robot = kw.pop("robot", _robot(radius=0.5))
    return RPPPlanner(RPPConfig(robot=robot, **kw))


def _rpp_scenario(name: str, **params: object):
    data = get_scenario(name).model_dump()
    data["local_planner"]["type"] = "rpp"
    data["local_planner"]["params"] = params
    return validate_dict(data, source=name)


# ---------------------------------------------------------------- regulation, by hand
def test_lookahead_scales_with_speed_between_its_bounds() -> None:
    assert lookahead_distance(0.4, 1.5, 0.3, 0.9) == pytest.approx(0.6)
    assert lookahead_distance(0.1, 1.5, 0.3, 0.9) == 0.3  # 0.15 m clipped up
    assert lookahead_distance(-2.0, 1.5, 0.3, 0.9) == 0.9  # |v| and clipped down


def test_curvature_regulation() -> None:
    # R = 1 / 2.5 = 0.4 m below 0.9 m: v * 0.4 / 0.9
    assert curvature_speed(2.0, -2.5, 0.9) == pytest.approx(2.0 * 0.4 / 0.9)
    assert curvature_speed(2.0, 1.0, 0.9) == 2.0  # R = 1 m above the min radius
    assert curvature_speed(2.0, 0.0, 0.9) == 2.0


def test_proximity_regulation() -> None:
    assert proximity_speed(2.0, 0.15, 0.6, 1.0) == pytest.approx(0.5)
    assert proximity_speed(2.0, 0.3, 0.6, 2.0) == pytest.approx(2.0)
    assert proximity_speed(2.0, 0.6, 0.6, 1.0) == 2.0
    assert proximity_speed(2.0, -0.1, 0.6, 1.0) == 0.0


def test_carrot_is_the_circle_crossing_past_the_nearest_point() -> None:
    path = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]])
    carrot, rest = carrot_point(path, np.array([1.0, 0.5]), 1.5)
    # x = 2 and (y - 0.5)^2 + 1 = 2.25
    assert carrot == pytest.approx([2.0, 0.5 + math.sqrt(1.25)])
    assert rest == pytest.approx(3.0)
    carrot, rest = carrot_point(path, np.array([2.0, 1.5]), 1.5)  # rest inside: the end
    assert carrot.tolist() == [2.0, 2.0] and rest == pytest.approx(0.5)


def test_planner_curvature_regulation_on_a_slanted_path() -> None:
    rpp = _planner(min_regulated_speed=0.0)
    path = np.array([[0.0, 0.0], [4.0, 2.0]])  # 26.6 deg left of the heading
    cmd, ev = rpp.command(Pose(0, 0, 0), Twist(0.4, 0.6), (4.0, 2.0), None, path)
    # L = 0.4 * 1.5 = 0.6; kappa = 2 sin(theta) / L, sin(theta) = 1/sqrt(5)
    kappa = 2.0 / math.sqrt(5.0) / 0.6
    assert ev.mode == "track" and ev.lookahead == pytest.approx(0.6)
    assert ev.curvature == pytest.approx(kappa)
    assert ev.speeds["curvature"] == pytest.approx(1.0 / kappa / 0.9)
    # v 0.4 + 1.0 * 0.1 at most in one step; omega = v kappa = 0.745 within 0.6 +- 0.2
    assert cmd.v == pytest.approx(0.5) and cmd.omega == pytest.approx(0.5 * kappa)


def test_planner_proximity_regulation_next_to_an_obstacle() -> None:
    rpp = _planner()
    path = np.array([[0.0, 0.0], [5.0, 0.0]])
    obstacle = [[0.0, 0.8]]  # footprint clearance 0.3 m: half of cost_scaling_dist
    cmd, ev = rpp.command(Pose(0, 0, 0), Twist(0.5, 0.0), (5.0, 0.0), obstacle, path)
    assert ev.speeds["proximity"] == pytest.approx(0.5)
    assert cmd.v == pytest.approx(0.5) and cmd.omega == 0.0 and not ev.stopped


def test_approach_slows_down_at_the_path_end() -> None:
    rpp = _planner()
    path = np.array([[0.0, 0.0], [0.3, 0.0]])
    cmd, ev = rpp.command(Pose(0, 0, 0), Twist(0.2, 0.0), (0.3, 0.0), None, path)
    assert ev.speeds["approach"] == pytest.approx(1.0 * 0.3 / 0.6)
    assert cmd.v == pytest.approx(0.3)  # 0.2 + max_accel * dt
    _, ev = rpp.command(Pose(0, 0, 0), Twist(0.2, 0.0), (0.3, 0.0), None, path,
                        stop_at_goal=False)
    assert "approach" not in ev.speeds


def test_yaw_rate_limit_keeps_the_curvature() -> None:
    rpp = _planner(min_regulated_speed=0.0, curvature_min_radius=0.0)
    path = np.array([[0.0, 0.0], [0.3, 0.25], [0.6, 0.6]])
    cmd, ev = rpp.command(Pose(0, 0, 0), Twist(0.5, 0.95), (0.6, 0.6), None, path)
    assert ev.speeds["regulated"] == pytest.approx(1.0 / ev.curvature)  # max_yaw_rate / kappa
    assert abs(cmd.omega) <= 1.0 + 1e-12
    assert cmd.omega == pytest.approx(cmd.v * ev.curvature)


# ---------------------------------------------------------------- rotate to heading
def test_rotates_in_place_towards_a_path_behind() -> None:
    rpp = _planner()
    path = np.array([[0.0, 0.0], [0.0, 5.0]])  # 90 deg to the left
    cmd, ev = rpp.command(Pose(0, 0, 0), Twist(0.0, 0.0), (0.0, 5.0), None, path)
    assert ev.mode == "rotate" and cmd.v == 0.0
    assert cmd.omega == pytest.approx(2.0 * 0.1)  # max_delta_yaw_rate * dt
    cmd, _ = rpp.command(Pose(0, 0, 0), Twist(0.0, 0.0), (0.0, -5.0), None, -path)
    assert cmd.omega == pytest.approx(-0.2)


def test_rotation_slows_to_stop_at_the_heading() -> None:
    rpp = _planner(rotate_min_angle=0.1)
    rpp_goal = np.array([[0.0, 0.0], [5.0 * math.cos(0.2), 5.0 * math.sin(0.2)]])
    cmd, ev = rpp.command(Pose(0, 0, 0), Twist(0.0, 0.9), tuple(rpp_goal[-1]), None, rpp_goal)
    assert ev.mode == "rotate"
    assert cmd.omega == pytest.approx(max(0.9 - 0.2, math.sqrt(2 * 2.0 * 0.2)))


def test_rotates_to_the_goal_yaw_at_the_goal() -> None:
    rpp = _planner()
    path = np.array([[0.0, 0.0], [0.1, 0.0]])
    cmd, ev = rpp.command(Pose(0, 0, 0), Twist(0.0, 0.0), (0.1, 0.0, -1.0), None, path)
    assert ev.mode == "goal_rotate" and cmd.v == 0.0 and cmd.omega == pytest.approx(-0.2)
    cmd, ev = rpp.command(Pose(0, 0, 0), Twist(0.0, 0.0), (0.1, 0.0), None, path)
    assert ev.mode == "goal_stop" and (cmd.v, cmd.omega) == (0.0, 0.0)


def test_a_run_starting_backwards_turns_before_it_drives() -> None:
    sc = _rpp_scenario("dwa-field")
    data = sc.model_dump()
    data["start"] = [0.0, 0.0, math.pi + math.pi / 4]  # facing away from the goal
    trace = gn.Navigator(validate_dict(data, source="t")).run()
    twists = np.asarray(trace.twists)
    poses = np.asarray(trace.poses)
    ahead = trace.initial_path[2] - trace.initial_path[0]  # the path leaves the start along +x
    err = np.abs(np.angle(np.exp(1j * (math.atan2(ahead[1], ahead[0]) - poses[:, 2]))))
    first = int(np.argmax(err <= math.radians(50)))  # the initial turn (to 45 deg) ends here
    assert first > 5
    assert np.all(np.abs(twists[1:first, 0]) < 1e-12)  # turning in place, not driving
    assert trace.outcome.value == "reached"


# ---------------------------------------------------------------- collision check
def _drive(rpp: RPPPlanner, start: Pose, path: np.ndarray, obstacles: np.ndarray,
           steps: int) -> tuple[list[float], Pose, Twist, list]:
    """Run the controller alone; the exact clearance of every executed motion."""
    world = World(obstacles)
    pose, twist, clear, evals = start, Twist(0.0, 0.0), [], []
    for _ in range(steps):
        cmd, ev = rpp.command(pose, twist, tuple(path[-1]), obstacles, path)
        clear.append(float(world.motion_clearance(pose, cmd, rpp.config.dt, rpp.robot)))
        pose, twist = rpp.robot.step(pose, cmd, rpp.config.dt), cmd
        evals.append(ev)
    return clear, pose, twist, evals


def test_the_arc_check_stops_the_robot_before_an_obstacle_on_its_path() -> None:
    rpp = _planner()
    path = np.array([[0.0, 0.0], [10.0, 0.0]])  # straight through the obstacle
    obstacles = np.array([[4.0, 0.0]])
    clear, pose, twist, evals = _drive(rpp, Pose(0, 0, 0), path, obstacles, 120)
    assert min(clear) > 0.0
    assert twist.v == 0.0 and pose.x < 4.0 - 0.5
    assert any(ev.stopped for ev in evals)
    assert pose.x > 4.0 - 0.5 - 0.3  # it drove up to the obstacle, not stopping far away


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), rect=st.booleans(), n=st.integers(1, 40),
       accel=st.floats(0.2, 2.0))
def test_no_executed_step_collides(seed: int, rect: bool, n: int, accel: float) -> None:
    rng = np.random.default_rng(seed)
    limits = gn.KinematicLimits(max_speed=1.5, min_speed=-0.5, max_yaw_rate=1.5,
                                max_accel=accel, max_delta_yaw_rate=3.0)
    robot = (RobotModel(shape="rectangle", length=0.8, width=0.5, limits=limits) if rect
             else RobotModel(radius=0.4, limits=limits))
    rpp = _planner(robot=robot)
    obstacles = rng.uniform([-1.0, -3.0], [9.0, 3.0], size=(n, 2))
    start = Pose(0.0, 0.0, float(rng.uniform(-math.pi, math.pi)))
    if World(obstacles).clearance(start.as_array()[None], robot)[0] <= 0.05:
        return
    # a zigzag that ignores the obstacles: only the arc check keeps the robot clear
    path = np.column_stack([np.linspace(0.0, 8.0, 6), rng.uniform(-2.0, 2.0, 6)])
    path[0] = 0.0
    clear, *_ = _drive(rpp, start, path, obstacles, 120)
    assert min(clear) > 0.0


def test_commands_respect_the_limits() -> None:
    rpp = _planner()
    path = np.array([[0.0, 0.0], [2.0, 2.0], [4.0, -1.0]])
    clear, _, _, evals = _drive(rpp, Pose(0, 0, 0.3), path, np.array([[3.0, 2.0]]), 60)
    cmds = [ev.command for ev in evals]
    prev = Twist(0.0, 0.0)
    for c in cmds:
        assert abs(c.v - prev.v) <= 1.0 * 0.1 + 1e-12
        assert abs(c.omega - prev.omega) <= 2.0 * 0.1 + 1e-12
        assert -0.5 <= c.v <= 1.0 and abs(c.omega) <= 1.0 + 1e-12
        prev = c


# ---------------------------------------------------------------- scenarios
@pytest.mark.parametrize("name", ["dwa-field", "subgoal-12x12"])
def test_builtin_scenarios_reach_the_goal_with_rpp(name: str) -> None:
    trace = gn.Navigator(_rpp_scenario(name)).run()
    assert trace.outcome.value == "reached", trace.reason
    assert trace.metrics.collisions == 0
    assert trace.metrics.min_clearance > 0.0


def test_a_scenario_without_global_planner_plans_a_path_for_rpp_and_says_so() -> None:
    sc = _rpp_scenario("dwa-field")
    nav = gn.Navigator(sc)
    assert nav.parts.path_for_controller and nav.parts.global_planner is not None
    trace = nav.run()
    plan_events = [e.message for e in trace.events if e.kind == "plan"]
    assert any("RPPPlanner needs a path" in m for m in plan_events)
    assert trace.initial_path is not None and len(trace.initial_path) > 2
    # DWA on the same scenario keeps driving without any global path
    assert gn.Navigator(get_scenario("dwa-field")).parts.global_planner is None


def test_a_sensed_obstacle_on_the_planned_path_triggers_a_replan() -> None:
    data = _rpp_scenario("dwa-field").model_dump()
    data["unknown_obstacles"] = [[7.0, 2.0]]  # on the first planned path
    trace = gn.Navigator(validate_dict(data, source="t")).run()
    assert any(e.kind == "replan" and e.message.startswith("blocked") for e in trace.events)
    assert trace.outcome.value == "reached" and trace.metrics.collisions == 0


def test_rpp_runs_are_deterministic() -> None:
    a = gn.Navigator(_rpp_scenario("subgoal-12x12")).run()
    b = gn.Navigator(_rpp_scenario("subgoal-12x12")).run()
    assert np.array_equal(np.asarray(a.poses), np.asarray(b.poses))
    assert np.array_equal(np.asarray(a.twists), np.asarray(b.twists))


# ---------------------------------------------------------------- configuration
def test_params_reach_the_config_and_bad_ones_name_the_field() -> None:
    rpp = make_controller("rpp", _rpp_scenario("dwa-field", max_lookahead=1.5,
                                               rotate_to_heading=False))
    assert rpp.config.max_lookahead == 1.5 and rpp.config.rotate_to_heading is False
    assert rpp.config.dt == 0.1 and rpp.config.desired_speed == 1.0
    with pytest.raises(ConfigError, match=r"unknown key\(s\) \['lookahead'\] for rpp"):
        make_controller("rpp", _rpp_scenario("dwa-field", lookahead=1.0))
    with pytest.raises(ConfigError, match=r"^local_planner\.params\.min_lookahead must be a "
                                          r"number > 0 and <= 1000 m, got -1\.0$"):
        make_controller("rpp", _rpp_scenario("dwa-field", min_lookahead=-1.0))
    with pytest.raises(ConfigError, match=r"min_lookahead must be <= max_lookahead"):
        make_controller("rpp", _rpp_scenario("dwa-field", min_lookahead=2.0))
    with pytest.raises(ConfigError, match=r"rotate_to_heading must be true or false"):
        make_controller("rpp", _rpp_scenario("dwa-field", rotate_to_heading=1))
    with pytest.raises(ConfigError, match=r"unknown key\(s\) \['dt'\]"):
        make_controller("rpp", _rpp_scenario("dwa-field", dt=0.2))


def test_bad_state_is_a_one_line_error() -> None:
    with pytest.raises(ConfigError, match=r"^pose\.x must be finite, got nan$"):
        _planner().command(Pose(math.nan, 0, 0), Twist(0, 0), (1.0, 0.0), None)


def test_follow_global_false_still_hands_the_global_path_to_rpp() -> None:
    data = _rpp_scenario("dwa-field").model_dump()
    data["global_planner"] = {"type": "astar"}  # the scenario's own planner, sub-goals off
    nav = gn.Navigator(validate_dict(data, source="t"))
    assert not nav.parts.path_for_controller and nav.parts.global_planner is not None
    trace = nav.run()
    assert any("follows the global path" in e.message for e in trace.events if e.kind == "plan")
    assert trace.outcome.value == "reached" and trace.metrics.collisions == 0
    assert all(np.allclose(s, (10.0, 10.0)) for s in trace.subgoals)  # sub-goal: the goal only
