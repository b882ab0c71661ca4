"""A navigator in free space keeps moving: no creeping, no stalling where a wide path exists.

Issue 9: small robots crept at 0.01-0.03 m/s until the recovery ladder ran out. Three causes,
each with a unit test elsewhere: the PythonRobotics obstacle term 1 / (clearance + r) grows as
1 / r (now r / (clearance + r), test_presets), the ROS goal terms measured to a sub-goal closer
than the horizon reaches (now to the local goal along the path, test_critics), and the speed
term rewarding max_speed beside a sub-goal (now the pass speed, test_dwa).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from groundnav.geometry import point_to_polyline_distance
from groundnav.navigation.navigator import run
from groundnav.scenarios.scenario import validate_dict
from groundnav.sim.trace import Outcome

pytestmark = pytest.mark.slow

OBJECTIVES = ("pythonrobotics", "fox1997", "ros")

#: Open rooms for a 0.1 m robot, every gap at least 1 m wide. Before the fix: ``gap`` timed out
#: with pythonrobotics (33 m of creeping and turning, 4 recoveries) and took 68 s with ros;
#: ``field`` ended stuck with pythonrobotics and timed out with ros (13 m in 120 s).
OPEN_SPACE = {
    "gap": {"map": {"bounds": [0, 8, 0, 8], "resolution": 0.1, "walls": True,
                    "segments": [[4, 0, 4, 3.4], [4, 4.6, 4, 8]]},
            "start": [1.0, 1.0, 0.0], "goal": [7.0, 7.0]},
    "field": {"map": {"bounds": [0, 12, 0, 12], "resolution": 0.1, "walls": True,
                      "obstacles": [[3, 3], [4, 6], [6, 4], [6, 8], [8, 6], [9, 9], [5, 10],
                                    [10, 5]], "obstacle_radius": 0.4},
              "start": [1.0, 1.0, 0.0], "goal": [11.0, 11.0]},
}


def _scenario(name: str, data: dict, objective: str, **sections: dict):
    d = {**data, "name": name, "robot": {"radius": 0.1},
         "local_planner": {"objective": objective}, **sections}
    return validate_dict(d, source=name)


@pytest.mark.parametrize("objective", OBJECTIVES)
@pytest.mark.parametrize("world", sorted(OPEN_SPACE))
def test_a_small_robot_in_open_space_does_not_creep(world, objective):
    trace = run(_scenario(world, OPEN_SPACE[world], objective))
    assert trace.outcome == Outcome.REACHED, trace.reason
    # With the default planning margin (0.15 m) the path in ``field`` bends round the cylinder
    # at (3, 3) and fox1997 creeps towards it once; the creeping trigger's follow_path gets it
    # past, and the run goes on with the fallback objective (two recoveries). pythonrobotics
    # flies off round the cylinders there (29 m driven on a 14 m path without the fallback):
    # after a 9 m detour it goes on with the fallback objective (one). Every other pair needs
    # none.
    allowed = {("field", "fox1997"): 2, ("field", "pythonrobotics"): 1}.get((world, objective), 0)
    assert trace.metrics.collisions == 0 and trace.metrics.recoveries <= allowed
    # the straight line start -> goal is a lower bound on the distance; creeping at 0.03 m/s
    # (or stalling and turning) averages far below 0.3 m/s
    start, goal = trace.poses[0, :2], trace.goal
    straight = float(point_to_polyline_distance(start[None], [goal])[0])
    assert trace.metrics.path_length >= straight - trace.goal_tolerance
    assert trace.metrics.path_length / trace.metrics.time > 0.3


def _turtlebot3(shared_data: Path, objective: str, **sections: dict):
    map_yaml = shared_data / "rosmaps" / "turtlebot3_world" / "map.yaml"
    if not map_yaml.is_file():
        pytest.skip(f"{map_yaml} not found")
    data = {"map": {"file": str(map_yaml)}, "start": [-2.0, -0.5, 0.0], "goal": [1.5, 0.5]}
    return _scenario("turtlebot3", data, objective, **sections)


@pytest.mark.parametrize(
    "objective",
    ["pythonrobotics", "fox1997", "ros"],
)
def test_turtlebot3_small_robot_reaches_the_goal(shared_data, objective):
    # issue 9: radius 0.1 m, start (-2, -0.5), goal (1.5, 0.5); the defaults ended stuck
    trace = run(_turtlebot3(shared_data, objective))
    assert trace.outcome == Outcome.REACHED, trace.reason
    assert trace.metrics.collisions == 0
    # no creeping: pythonrobotics crept past the pillars at 0.06 m/s on average (82 s) while
    # follow_path's replan, finding no room for its whole margin between them, hugged them
    assert trace.metrics.path_length / trace.metrics.time > 0.15


@pytest.mark.parametrize("objective", OBJECTIVES)
def test_turtlebot3_with_a_cell_of_planning_margin_reaches_the_goal(shared_data, objective):
    # with the global path one cell diagonal (0.075 m at 5 cm cells) clear of the walls, every
    # objective follows it
    trace = run(_turtlebot3(shared_data, objective,
                            global_planner={"inflation_margin": 0.075}))
    assert trace.outcome == Outcome.REACHED, trace.reason
    assert trace.metrics.collisions == 0 and trace.metrics.time < 90.0


#: A 8 m wall across the straight line from the start to the goal in a 12 m room, 2 m gaps at
#: its ends. Pure DWA (no global planner) with the ros objective stalls facing its middle, a
#: local minimum: before plan_on_sensed it timed out after 90 s of the ladder's replan, rotate,
#: back_up, twice over.
WALL = (6.0, 2.0, 6.0, 10.0)
ROOM = (0.0, 12.0, 0.0, 12.0)


def _wall_across(**navigation):
    return validate_dict({
        "name": "wall-across", "map": {"bounds": list(ROOM), "resolution": 0.1, "walls": True,
                                       "segments": [list(WALL)]},
        "robot": {"radius": 0.3}, "start": [2.0, 6.0, 0.0], "goal": [10.0, 6.0],
        "global_planner": {"type": "none"}, "local_planner": {"objective": "ros"},
        "navigation": {"max_time": 90.0, **navigation}}, source="wall-across")


def _segment_distance(xy: np.ndarray, seg: tuple[float, float, float, float]) -> np.ndarray:
    """Distance (m) from each point of ``xy`` (N, 2) to the segment (x0, y0, x1, y1)."""
    a, b = np.array(seg[:2]), np.array(seg[2:])
    t = np.clip((xy - a) @ (b - a) / float((b - a) @ (b - a)), 0.0, 1.0)
    return np.hypot(*(xy - (a + t[:, None] * (b - a))).T)


def test_pure_dwa_stuck_before_a_wall_plans_on_the_sensed_map_and_gets_round() -> None:
    old_ladder = ["replan", "rotate", "back_up", "skip_subgoal"]
    before = run(_wall_across(recovery_behaviours=old_ladder))
    assert before.outcome in (Outcome.TIMEOUT, Outcome.STUCK)
    trace = run(_wall_across())
    assert trace.outcome == Outcome.REACHED, trace.reason
    assert any(e.kind == "plan" and "sensed map" in e.message for e in trace.events)
    # clearance from the walls as drawn (hand geometry, not the navigator's obstacle points),
    # over the recorded poses and ten points along each step
    p = trace.poses[:, :2]
    f = np.linspace(0.0, 1.0, 11)[None, :, None]
    xy = (p[:-1, None] + f * (p[1:, None] - p[:-1, None])).reshape(-1, 2)
    x0, x1, y0, y1 = ROOM
    walls = [WALL, (x0, y0, x1, y0), (x1, y0, x1, y1), (x1, y1, x0, y1), (x0, y1, x0, y0)]
    gap = min(float(_segment_distance(xy, w).min()) for w in walls) - 0.3
    # the world holds the walls as points 0.1 m apart: a 0.3 m disc clear of them may reach
    # 0.3 - sqrt(0.3^2 - 0.05^2) = 4.2 mm past the line between two of them, no further
    assert gap > -(0.3 - math.sqrt(0.3**2 - 0.05**2))
    assert trace.metrics.collisions == 0
