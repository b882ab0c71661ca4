"""Issue 9 (no stuck or timeout where a path exists): the default planning margin, and a
disc's turn in place beside an obstacle.

Truths: hand-checked geometry (a disc's edge does not move when it turns in place); the
soak's own independent geometry (``benchmarks/soak_check.py``) for the pinned episodes,
which timed out before.
"""

from __future__ import annotations

import math

import pytest

from groundnav.geometry import Twist
from groundnav.navigation.navigator import Navigator
from groundnav.scenarios.scenario import get_scenario, validate_dict


def test_the_classic_scenarios_plan_at_the_footprint_and_new_ones_keep_a_margin() -> None:
    for name in ("two-walls", "dwa-field", "subgoal-12x12"):
        assert get_scenario(name).global_planner.inflation_margin == 0.0
    data = {"name": "m", "map": {"bounds": [0, 5, 0, 5]}, "start": [1, 1, 0], "goal": [4, 4]}
    assert validate_dict(data, source="m").global_planner.inflation_margin == 0.15


def test_the_margin_path_keeps_off_a_cylinder_where_there_is_room() -> None:
    # a 0.3 m disc from (1, 2) to (5, 2) past a cylinder of 0.3 m at (3, 2.65) on a 0.1 m
    # grid: at the footprint alone the straight path passes 0.05 m from it; the default margin
    # bends it out to keep the inflation plus 0.15 m where the 4 m wide room allows
    data = {"name": "c", "map": {"bounds": [0, 6, 0, 4], "resolution": 0.1,
                                 "obstacles": [[3.0, 2.65]], "obstacle_radius": 0.3},
            "start": [1.0, 2.0, 0.0], "goal": [5.0, 2.0], "robot": {"radius": 0.3}}
    for margin, least in ((0.0, 0.0), (0.15, 0.15)):
        d = {**data, "global_planner": {"type": "astar", "inflation_margin": margin}}
        stepper = Navigator(validate_dict(d, source="c")).stepper()
        assert stepper.begin() is None
        pts = stepper._run.path.points
        clear = min(math.hypot(x - 3.0, y - 2.65) for x, y in pts) - 0.3 - 0.3
        assert clear >= least - 1e-9
        if margin == 0.0:
            assert clear < 0.15  # the plain path grazes the inflation
        else:
            assert clear < 0.15 + 2 * 0.1 * math.sqrt(2)  # a bend, not a detour


def test_a_disc_touching_an_obstacle_may_turn_in_place_but_not_drive_into_it() -> None:
    # a 0.3 m disc at the origin facing +x, an obstacle point 1 mm beyond its front
    data = {"name": "touch", "map": {"obstacles": [[0.301, 0.0]]},
            "start": [0.0, 0.0, 0.0], "goal": [-3.0, 0.0], "robot": {"radius": 0.3},
            "global_planner": {"type": "none"}, "navigation": {"follow_global": False}}
    stepper = Navigator(validate_dict(data, source="touch")).stepper()
    assert stepper.begin() is None
    run = stepper._run
    assert run._can_stop_safely(Twist(0.0, math.radians(40)))  # the disc's edge stays put
    assert not run._can_stop_safely(Twist(0.05, 0.0))
    assert run._can_stop_safely(Twist(-0.05, 0.0))


@pytest.mark.slow
@pytest.mark.parametrize("episode", [820, 7083])
def test_soak_episodes_that_timed_out_now_reach_the_goal(soak, episode: int) -> None:
    # 820: circle, dijkstra, ros, braked against a cylinder beside a path that grazed it (the
    # margin); 7083: circle, astar, ros, 1 mm from a cylinder, every turn in place refused
    # (the disc bound)
    record, _ = soak.run_episode(0, episode)
    assert record["path_exists"]
    assert record["outcome"] == "reached", record["reason"]
    assert record["silent_collisions"] == 0 and record["goal_left_m"] <= 0.5


def _dwa_alone():
    data = {"name": "alone", "map": {"bounds": [0, 12, 0, 12], "resolution": 0.25,
                                     "walls": True},
            "start": [2.0, 6.0, 0.0], "goal": [10.0, 6.0],
            "global_planner": {"type": "none"}}
    stepper = Navigator(validate_dict(data, source="alone")).stepper()
    assert stepper.begin() is None
    return stepper._run


def test_dwa_alone_that_stops_closing_on_the_goal_is_caught_after_stuck_time() -> None:
    from groundnav.geometry import Pose

    run = _dwa_alone()
    nav = run.nav
    # circling 8 m from the goal at a 1 m radius: moving all the time, never 0.5 m closer
    ts = [0.1 * k for k in range(int(nav.stuck_time / 0.1) + 3)]
    seen = []
    for t in ts:
        a = 0.5 * t
        run.pose = Pose(2.0 + math.cos(a) - 1.0, 6.0 + math.sin(a), a + math.pi / 2)
        seen.append(run._closing(t))
    first = ts[seen.index(False)]
    # closest approach (within 0.5 m) happens in the first 1.1 s of the loop; then 10 s
    assert nav.stuck_time <= first <= nav.stuck_time + 1.2
    # closing on the goal restarts the count
    run.closest = None
    run.pose = Pose(2.0, 6.0, 0.0)
    assert run._closing(20.0)
    run.pose = Pose(2.6, 6.0, 0.0)
    assert run._closing(29.0)  # 0.6 m closer: a new closest at 29 s
    assert run._closing(38.9) and not run._closing(39.0)


def test_with_a_global_path_the_goal_distance_is_not_watched() -> None:
    data = {"name": "gp", "map": {"bounds": [0, 12, 0, 12], "resolution": 0.25},
            "start": [2.0, 6.0, 0.0], "goal": [10.0, 6.0]}
    stepper = Navigator(validate_dict(data, source="gp")).stepper()
    assert stepper.begin() is None
    assert all(stepper._run._closing(t) for t in (0.0, 50.0, 100.0))


@pytest.mark.slow
@pytest.mark.parametrize("episode", [3313, 9376])
def test_soak_episodes_of_dwa_alone_that_wandered_now_plan_and_reach_the_goal(
        soak, episode: int) -> None:
    # 3313: circle, pythonrobotics; 9376: circle, fox1997; no global planner: both kept moving
    # (31 and 33 m) round the goal without closing on it until the timeout
    record, _ = soak.run_episode(0, episode)
    assert record["path_exists"]
    assert record["outcome"] == "reached", record["reason"]
    assert record["silent_collisions"] == 0


def test_a_start_in_an_occupied_cell_is_planned_for_from_the_free_cell_beside_it() -> None:
    from groundnav.errors import StartOccupied
    from groundnav.grid import OccupancyGrid
    from groundnav.navigation.replanning import plan_from_robot
    from groundnav.planning.planners import AStar

    # 1 m cells; an obstacle point marks cell (1, 1) while the robot stands at (1.9, 1.5),
    # inside that cell but 0.4 m clear of the cell's centre where a point may lie
    grid = OccupancyGrid.from_ascii(["......", ".#....", "......"])
    planner = AStar()
    path, _ = plan_from_robot(planner, grid, (1.9, 1.5), (5.5, 1.5))
    assert path.points[0].tolist() == [1.9, 1.5]
    assert path.cells[1].tolist() == [1, 2]  # the nearest free neighbour: (2.5, 1.5)
    rest = planner.plan(grid, (2.5, 1.5), (5.5, 1.5))
    assert path.cost == pytest.approx(0.6 + rest.cost)
    assert any("occupied cell" in n for n in path.notes)
    walled = OccupancyGrid.from_ascii(["###...", "###...", "###..."])
    with pytest.raises(StartOccupied):
        plan_from_robot(planner, walled, (1.5, 1.5), (5.5, 1.5))
