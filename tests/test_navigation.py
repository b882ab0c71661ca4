"""Navigator runs: subgoal-12x12 in every following mode, outcomes, determinism, hysteresis.

Collision checks here are independent of the planner's and the simulator's own: the executed
trace is re-integrated between steps at fine spacing and compared, by brute force, with every
true obstacle point.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from groundnav.geometry import point_to_polyline_distance
from groundnav.navigation.navigator import Navigator, run
from groundnav.scenarios import get_scenario
from groundnav.scenarios.scenario import validate_dict
from groundnav.sim.trace import Outcome


def fine_clearance(trace, spacing: float) -> float:
    """Min distance from the robot disc to any true obstacle along the trace (brute force)."""
    poses, tw, dt = trace.poses, trace.twists, trace.dt
    pts = [poses[:1, :2]]
    for k in range(len(poses) - 1):
        x, y, yaw = poses[k]
        v, w = tw[k + 1]
        n = max(int(math.ceil(abs(v) * dt / spacing)), 1) * 4
        for j in range(1, n + 1):
            s = dt * j / n
            if abs(w) < 1e-9:
                pts.append(np.array([[x + v * s * math.cos(yaw), y + v * s * math.sin(yaw)]]))
            else:
                pts.append(np.array([[x + v / w * (math.sin(yaw + w * s) - math.sin(yaw)),
                                      y - v / w * (math.cos(yaw + w * s) - math.cos(yaw))]]))
        pts.append(poses[k + 1 : k + 2, :2])
    xy = np.vstack(pts)
    obs = np.vstack([trace.known_obstacles, trace.unknown_obstacles])
    d = np.sqrt(((xy[:, None, :] - obs[None, :, :]) ** 2).sum(-1)).min()
    return float(d - trace.robot_radius - trace.obstacle_radius)


def test_subgoal_scenario_has_unknown_obstacles_on_the_initial_path() -> None:
    sc = get_scenario("subgoal-12x12")
    trace = Navigator(sc).run()
    initial = trace.initial_path
    d = point_to_polyline_distance(sc.unknown_points(), initial)
    assert len(sc.unknown_obstacles) >= 3
    assert (d <= sc.robot.radius).sum() >= 2


SUBGOAL_VARIANTS = {
    "follow-stride1": {"navigation.follow_global": True, "navigation.waypoint_stride": 1},
    "follow-stride3": {"navigation.follow_global": True, "navigation.waypoint_stride": 3},
    "lookahead": {"navigation.subgoal_mode": "lookahead", "navigation.lookahead": 1.5},
    "no-follow": {"navigation.follow_global": False},
}


@pytest.mark.parametrize("variant", sorted(SUBGOAL_VARIANTS))
def test_subgoal_12x12_reaches_without_collision(variant: str) -> None:
    sc = get_scenario("subgoal-12x12").with_overrides(SUBGOAL_VARIANTS[variant])
    trace = run(sc)
    m = trace.metrics
    assert trace.outcome == Outcome.REACHED, trace.reason
    assert m.collisions == 0
    assert fine_clearance(trace, sc.robot.radius / 4) > 0.0
    assert math.hypot(trace.poses[-1, 0] - 8.0, trace.poses[-1, 1] - 8.0) <= 0.5
    assert m.sensed_unknown >= 2
    # the metric is what it says: largest distance from the trace to the initial path
    dev = point_to_polyline_distance(trace.poses[:, :2], trace.initial_path).max()
    assert m.max_path_deviation == pytest.approx(dev, abs=1e-6)


def test_follow_global_replans_when_sensed_obstacles_block_the_path() -> None:
    trace = run(get_scenario("subgoal-12x12"))
    assert trace.metrics.replans >= 1
    assert len(trace.global_paths) == trace.metrics.replans + 1
    assert any(e.kind == "replan" and "blocked" in e.message for e in trace.events)


def test_runs_are_deterministic() -> None:
    sc = get_scenario("subgoal-12x12")
    a, b = run(sc), run(sc)
    np.testing.assert_array_equal(a.poses, b.poses)
    assert a.summary() | {"mean_step_ms": 0} == b.summary() | {"mean_step_ms": 0}


def test_start_inside_obstacle_is_an_immediate_collision() -> None:
    sc = get_scenario("dwa-field").with_overrides({"start": [4.5, 2.0, 0.0]})
    trace = run(sc)
    assert trace.outcome == Outcome.COLLISION
    assert trace.steps == 0
    assert "start pose" in trace.reason


def test_unreachable_goal_is_no_path() -> None:
    walls = [[6, 6, 10, 6], [10, 6, 10, 10], [10, 10, 6, 10], [6, 10, 6, 6]]
    sc = get_scenario("subgoal-12x12").with_overrides({"map.segments": walls})
    trace = run(sc)
    assert trace.outcome == Outcome.NO_PATH
    assert "no path" in trace.reason


def test_timeout() -> None:
    sc = get_scenario("subgoal-12x12").with_overrides({"navigation.max_time": 2.0})
    trace = run(sc)
    assert trace.outcome == Outcome.TIMEOUT
    assert trace.metrics.time == pytest.approx(2.0)


def test_periodic_replanning_keeps_its_route_on_a_symmetric_obstacle() -> None:
    # A block in the middle of a corridor: going above or below costs the same; periodic
    # replans must not flip between the two routes.
    sc = get_scenario("subgoal-12x12").with_overrides(
        {
            "start": [2.0, 6.0, 0.0],
            "goal": [10.0, 6.0],
            "map.obstacles": [[6.0, 5.0], [6.0, 6.0], [6.0, 7.0]],
            "unknown_obstacles": [],
            "navigation.replan_period": 1.0,
            "navigation.max_time": 60.0,
            # this tests the navigator's hysteresis, not DWA's tuning: keep the robot on its
            # route as the classic gain did (obstacle weight 1 = gain 2 x radius 0.5 m)
            "local_planner.obstacle_cost_gain": 2.0,
        }
    )
    trace = run(sc)
    assert trace.outcome == Outcome.REACHED, trace.reason
    assert trace.metrics.replans == 0
    assert len(trace.global_paths) == 1


def test_stuck_is_reported_with_reason() -> None:
    # DWA alone (no global planner) drives into a cup open away from it and cannot get out
    cup = [[5, 3, 5, 9], [5, 3, 3, 3], [5, 9, 3, 9]]
    sc = get_scenario("subgoal-12x12").with_overrides(
        {
            "start": [3.8, 6.0, 0.0],
            "goal": [9.0, 6.0],
            "map.obstacles": [],
            "map.segments": cup,
            "unknown_obstacles": [],
            "global_planner.type": "none",
            "navigation.stuck_time": 5.0,
            "navigation.max_time": 200.0,
        }
    )
    trace = run(sc)
    assert trace.outcome in (Outcome.STUCK, Outcome.REACHED)
    assert trace.metrics.collisions == 0
    if trace.outcome == Outcome.STUCK:
        assert trace.metrics.recoveries >= 1
        assert "no progress" in trace.reason


def _path_clearance(trace) -> float:
    """Smallest distance-field value over the initial path's interior cells."""
    grid = trace.grid
    pts = trace.initial_path[1:-1]
    r, c = grid.world_to_cell(pts[:, 0], pts[:, 1])
    return float(grid.distance_field()[r, c].min())


def test_inflation_margin_is_preferred_and_dropped_when_it_closes_every_route() -> None:
    base = get_scenario("subgoal-12x12").with_overrides({"unknown_obstacles": [],
                                                         "navigation.max_time": 0.2})
    plain = run(base)
    wide = run(base.with_overrides({"global_planner.inflation_margin": 1.0}))
    assert _path_clearance(plain) > 0.5
    assert _path_clearance(wide) > 1.5  # footprint 0.5 m + margin 1.0 m
    # a 20 m margin closes the room: the planner falls back to the footprint alone
    huge = run(base.with_overrides({"global_planner.inflation_margin": 20.0}))
    assert huge.outcome != Outcome.NO_PATH
    assert _path_clearance(huge) > 0.5


def test_rectangle_is_planned_with_its_inscribed_radius() -> None:
    # a 1 m gap in a wall at x = 6 (0.25 m cells): its middle cell is 0.5 m from both sides,
    # too close for the 1.2 x 0.5 m rectangle's circumscribed circle (r = 0.65) but not for its
    # inscribed one (r = 0.25); the exact footprint is DWA's and the world's job
    sc = get_scenario("subgoal-12x12").with_overrides(
        {"unknown_obstacles": [], "map.obstacles": [], "map.resolution": 0.25,
         "map.segments": [[6, 0, 6, 5.5], [6, 6.5, 6, 12]],
         "robot.shape": "rectangle", "navigation.max_time": 0.2})
    trace = run(sc)
    assert trace.outcome != Outcome.NO_PATH, trace.reason
    crossing = trace.initial_path[np.argmin(np.abs(trace.initial_path[:, 0] - 6.125))]
    assert 5.5 < crossing[1] < 6.5
    circle = sc.with_overrides({"robot.shape": "circle", "robot.radius": 0.65})
    assert run(circle).outcome == Outcome.NO_PATH


def test_trace_save_load_round_trip(tmp_path) -> None:
    from groundnav.sim.trace import Trace

    trace = run(get_scenario("subgoal-12x12").with_overrides({"navigation.max_time": 5.0}))
    f = tmp_path / "t.npz"
    trace.save(f)
    back = Trace.load(f)
    np.testing.assert_array_equal(back.poses, trace.poses)
    np.testing.assert_array_equal(back.unknown_sensed_step, trace.unknown_sensed_step)
    assert back.summary() == trace.summary()
    assert [s for s, _ in back.global_paths] == [s for s, _ in trace.global_paths]
    assert back.outcome == trace.outcome and back.reason == trace.reason


def test_no_replan_when_sensed_obstacles_leave_the_path_free() -> None:
    sc = get_scenario("subgoal-12x12")
    far = [[10.0, 6.0], [6.0, 9.5]]  # sensed on the way, but off the planned route
    trace = run(sc.with_overrides({"unknown_obstacles": far}))
    assert trace.outcome == Outcome.REACHED, trace.reason
    assert trace.metrics.sensed_unknown >= 1
    assert trace.metrics.replans == 0


def test_lookahead_sight_only_hands_out_sub_goals_in_view() -> None:
    # a known wall from x = 0 to 7 at y = 5: the path from (2, 2) to (2, 8) bends round its end,
    # and a 3 m look-ahead along the path lies behind the wall near the bend
    wall = np.column_stack([np.arange(0.0, 7.01, 0.2), np.full(36, 5.0)])
    data = {
        "name": "sight", "start": [2.0, 2.0, 0.0], "goal": [2.0, 8.0],
        "map": {"bounds": [0, 10, 0, 10], "resolution": 0.1, "walls": True,
                "obstacles": wall.tolist(), "obstacle_radius": 0.1},
        "robot": {"shape": "circle", "radius": 0.3, "max_speed": 1.0, "min_speed": -0.3,
                  "max_yaw_rate_deg": 90, "max_accel": 1.0, "max_delta_yaw_rate_deg": 180},
        "global_planner": {"type": "astar", "inflation_margin": 0.1},
        "local_planner": {"type": "dwa", "objective": "ros", "predict_time": 1.0,
                          "v_resolution": 0.1, "yaw_rate_resolution_deg": 5.0,
                          "params": {"safety_margin": 0.02, "brake_check": True}},
        "navigation": {"subgoal_mode": "lookahead", "lookahead": 3.0, "goal_tolerance": 0.5,
                       "max_time": 60},
    }

    def hidden(trace) -> int:
        """Steps whose sub-goal the wall hides from the robot (brute force along the line)."""
        n = 0
        for p, sub in zip(trace.poses[:-1], trace.subgoals, strict=True):
            line = p[:2] + np.linspace(0.0, 1.0, 400)[:, None] * (sub - p[:2])
            n += int(np.hypot(*(line[:, None, :] - wall[None]).transpose(2, 0, 1)).min() <= 0.1)
        return n

    plain = run(validate_dict(data, source="sight"))
    data["navigation"]["lookahead_sight"] = True
    sighted = run(validate_dict(data, source="sight"))
    assert plain.outcome == Outcome.REACHED and sighted.outcome == Outcome.REACHED
    assert hidden(plain) > 10  # the plain look-ahead aims through the wall near the bend
    assert hidden(sighted) == 0
    assert sighted.metrics.min_clearance > 0
@pytest.mark.parametrize(("after", "skipped"), [((8.0, 2.0), True), ((8.0, 8.0), False)])
def test_an_unturnable_sub_goal_is_passed_only_when_the_shortcut_is_free(after, skipped) -> None:
    # at 1 m/s heading +x, the sub-goal (2, 3) lies 45 deg to the left at 1.41 m: inside the
    # turning circle (0.7 rad/s: 0.7 m/s at most to pass through it). Aiming at the next one
    # instead is fine when the straight line there is free (8, 2); the line to (8, 8) passes
    # 0.33 m from the known obstacle (5, 5), which the path was bent to keep clear of
    from groundnav.geometry import Pose, Twist
    from groundnav.navigation.subgoals import SubgoalManager
    from groundnav.scenarios.scenario import validate_dict

    sc = validate_dict({
        "name": "unturnable", "map": {"bounds": [0, 10, 0, 10], "resolution": 0.25,
                                      "obstacles": [[5.0, 5.0]]},
        "start": [1.0, 2.0, 0.0], "goal": [9.0, 9.0], "robot": {"radius": 0.3},
        "global_planner": {"type": "dijkstra"}}, source="test")
    stepper = Navigator(sc).stepper()
    stepper.begin()
    r = stepper._run
    path = np.array([[1.0, 2.0], [2.0, 3.0], after, [9.0, 9.0]])
    r.mgr = SubgoalManager(goal=(9.0, 9.0), tolerance=0.5, path=path)
    r.pose, r.twist = Pose(1.0, 2.0, 0.0), Twist(1.0, 0.0)
    sub = r.update_subgoals()
    np.testing.assert_allclose(sub, after if skipped else (2.0, 3.0))
    assert r.mgr.passed == int(skipped)
