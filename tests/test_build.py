"""Scenario -> parts (navigation/build.py) and the trace recorder's one-outcome rule."""

from __future__ import annotations

import math
import textwrap

import numpy as np
import pytest

import groundnav as gn
from groundnav.control.dwa import DWAPlanner
from groundnav.navigation.build import build, known_map
from groundnav.planning import AStar, Dijkstra
from groundnav.planning.factories import PreferClearance
from groundnav.sim.trace import Outcome, Trace, TraceRecorder


def test_parts_of_the_classic_scenario() -> None:
    sc = gn.get_scenario("subgoal-12x12")
    parts = build(sc)
    assert isinstance(parts.global_planner, Dijkstra)
    assert parts.global_planner.robot_radius == sc.robot.radius
    assert isinstance(parts.local_planner, DWAPlanner)
    assert parts.local_planner.config.goal_radius == sc.navigation.subgoal_tolerance
    assert parts.robot.limits.max_yaw_rate == pytest.approx(math.radians(40))
    assert parts.dt == sc.local_planner.dt
    assert [b.name for b in parts.behaviours] == ["plan_on_sensed", "follow_path", "replan",
                                                  "rotate", "back_up", "skip_subgoal"]
    # the map: 12 m at 1 m cells plus the margin; walls and the known obstacle are occupied
    r, c = parts.grid.world_to_cell(5.0, 5.0)
    assert parts.grid.occupied[r, c]
    assert len(parts.unknown) == len(sc.unknown_obstacles)
    assert len(parts.world.points) == len(parts.known) + len(parts.unknown)


def test_no_global_planner_and_margin_wrapper() -> None:
    field = build(gn.get_scenario("dwa-field"))
    assert field.global_planner is None
    sc = gn.get_scenario("subgoal-12x12").with_overrides(
        {"global_planner.type": "astar", "global_planner.inflation_margin": 0.3,
         "global_planner.weight": 2.0})
    gp = build(sc).global_planner
    assert isinstance(gp, PreferClearance) and gp.margin == 0.3
    assert isinstance(gp.planner, AStar) and gp.planner.weight == 2.0


def test_prefer_clearance_falls_back_when_the_margin_closes_the_gap() -> None:
    grid = gn.OccupancyGrid.from_ascii(textwrap.dedent("""\
        #########
        #...#...#
        #.......#
        #...#...#
        #########
    """), resolution=1.0)
    base = AStar(robot_radius=0.0)
    wide = PreferClearance(base, margin=1.0)
    # the only gap is one cell wide: a 1 m margin closes it, so the plain path is used
    assert wide.plan(grid, (1.5, 2.5), (7.5, 2.5)).cost == pytest.approx(6.0)
    # with room to spare the margin path is taken: it keeps a cell between itself and the
    # pillar, where the plain path grazes it
    room = gn.OccupancyGrid.from_ascii(textwrap.dedent("""\
        ...........
        ...........
        ...........
        .....#.....
        ...........
    """), resolution=1.0)
    plain = base.plan(room, (0.5, 1.5), (10.5, 1.5))
    spared = wide.plan(room, (0.5, 1.5), (10.5, 1.5))
    assert spared.cost == pytest.approx(AStar(robot_radius=1.0).plan(
        room, (0.5, 1.5), (10.5, 1.5)).cost)
    assert spared.cost > plain.cost
    pillar = np.array([5.5, 1.5])
    assert np.hypot(*(spared.points - pillar).T).min() > 1.0
    assert np.hypot(*(plain.points - pillar).T).min() <= 1.0 + 1e-9


def test_prefer_clearance_halves_a_margin_too_wide_for_the_gap() -> None:
    # two rooms joined by a corridor five cells wide: a 4 m margin closes it, 2 m does not
    rows = ["." * 21 if 4 <= r <= 8 else "." * 6 + "#" * 9 + "." * 6 for r in range(13)]
    grid = gn.OccupancyGrid.from_ascii(rows, resolution=1.0)
    occupied = np.argwhere(grid.occupied)
    walls = np.column_stack(grid.cell_to_world(occupied[:, 0], occupied[:, 1]))

    def clearance(path) -> float:
        gaps = path.points[:, None, :] - walls[None, :, :]
        return float(np.hypot(gaps[..., 0], gaps[..., 1]).min())

    base = AStar(robot_radius=0.0)
    start, goal = (0.5, 4.5), (20.5, 4.5)  # level with the corridor's edge row
    # without halving the plain path runs along the corridor's edge, a cell from the wall
    assert clearance(PreferClearance(base, 4.0).plan(grid, start, goal)) == pytest.approx(1.0)
    # halved once, the 2 m margin fits: the path keeps more than 2 m from every wall cell
    for halvings in (1, 2):
        path = PreferClearance(base, 4.0, halvings=halvings).plan(grid, start, goal)
        assert clearance(path) > 2.0
        assert path.cost == pytest.approx(AStar(robot_radius=2.0).plan(grid, start, goal).cost)


def test_file_maps_prefer_a_cell_diagonal_of_clearance(tmp_path) -> None:
    from groundnav.maps import ros

    grid = gn.OccupancyGrid.from_ascii(textwrap.dedent("""\
        ..........
        ..........
        ....#.....
        ..........
        ..........
    """), resolution=0.5)
    ros.save(grid, tmp_path / "room.yaml")
    sc = gn.get_scenario("subgoal-12x12").model_dump(mode="json")
    sc["map"] = {"file": str(tmp_path / "room.yaml")}
    sc.update(start=[0.25, 1.25, 0.0], goal=[4.75, 1.25], unknown_obstacles=[])
    sc["robot"]["radius"] = 0.2
    from groundnav.scenarios.scenario import validate_dict

    gp = build(validate_dict(sc, source="test")).global_planner
    assert isinstance(gp, PreferClearance) and gp.cell_diagonals == 1.0 and gp.margin == 0.0
    path = gp.plan(grid, (0.25, 1.25), (4.75, 1.25))
    pillar = np.array([2.25, 1.25])  # the '#' cell's centre
    # every path point keeps r + one cell diagonal from the pillar's centre
    assert np.hypot(*(path.points - pillar).T).min() > 0.2 + math.sqrt(2) * 0.5 - 1e-9


def test_injected_parts_replace_the_scenarios() -> None:
    sc = gn.get_scenario("subgoal-12x12")
    mine = AStar(connectivity=4, robot_radius=0.5)
    dwa = DWAPlanner(gn.DWAConfig(robot_radius=0.5))
    parts = build(sc, global_planner=mine, local_planner=dwa)
    assert parts.global_planner is mine and parts.local_planner is dwa


def test_known_map_bounds_cover_everything() -> None:
    sc = gn.get_scenario("dwa-field")
    grid, known, file_grid = known_map(sc)
    assert file_grid is None and len(known) == len(sc.map.obstacles)
    xmin, ymin = grid.origin
    xmax = xmin + grid.shape[1] * grid.resolution
    ymax = ymin + grid.shape[0] * grid.resolution
    pts = np.vstack([known, [sc.start[:2], sc.goal]])
    assert np.all(pts[:, 0] > xmin) and np.all(pts[:, 0] < xmax)
    assert np.all(pts[:, 1] > ymin) and np.all(pts[:, 1] < ymax)


def _header() -> Trace:
    return Trace(name="t", outcome=Outcome.TIMEOUT, reason="", dt=0.5, start=(0, 0, 0),
                 goal=(3, 4), goal_tolerance=0.1, robot_radius=0.2)


def test_recorder_metrics_and_single_finish() -> None:
    rec = TraceRecorder(_header())
    rec.state(np.array([0.0, 0.0, 0.0]), (0.0, 0.0), 1.0)
    rec.step(np.array([3.0, 4.0, 0.0]), (1.0, 0.0), 0.5, 2.0, np.array([3.0, 4.0]),
             np.zeros((0, 2)), np.zeros((1, 3)))
    rec.replans, rec.recoveries = 2, 1
    tr = rec.finish(Outcome.REACHED, "goal reached", sensed_step=np.array([-1, 0, 3]),
                    reference_path=np.array([[0.0, 0.0], [3.0, 0.0]]), subgoals_reached=1,
                    plan_cost=5.0, plan_expanded=12)
    m = tr.metrics
    assert (m.outcome, m.steps, m.time, m.path_length) == ("reached", 1, 0.5, 5.0)
    assert (m.min_clearance, m.replans, m.recoveries, m.sensed_unknown) == (0.5, 2, 1, 2)
    assert m.max_path_deviation == 4.0  # (3, 4) is 4 m from the x axis segment
    assert tr.subgoals.shape == (1, 2) and tr.times.tolist() == [0.0, 0.5]
    with pytest.raises(RuntimeError, match="already finished as reached"):
        rec.finish(Outcome.COLLISION, "again", sensed_step=np.zeros(0, int),
                   reference_path=None)


def test_every_run_ends_with_exactly_one_outcome() -> None:
    inside = gn.get_scenario("subgoal-12x12").with_overrides({"start": [5.0, 5.0, 0.0]})
    tr = gn.run(inside)
    assert tr.outcome is Outcome.COLLISION and "inside an obstacle" in tr.reason
    assert len(tr.poses) == 1 and tr.metrics.steps == 0
