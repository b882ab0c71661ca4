"""Jump Point Search against independent truth: the csgraph oracle, A*, MovingAI optimal lengths.

JPS's pruning rules differ with and without corner cutting; both models are checked for equal
cost with scipy.sparse.csgraph.dijkstra on the explicit grid graph (test_planning.oracle_costs),
for a valid cell path (test_planning.check_path), and, without corner cutting, for the published
MovingAI optimal lengths (Sturtevant 2012).
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from groundnav.errors import ConfigError, GoalOccupied, NoPathFound, OutOfBounds, StartOccupied
from groundnav.grid import OccupancyGrid
from groundnav.maps.movingai import load_map, load_scenarios
from groundnav.navigation.navigator import run
from groundnav.planning import JPS, AStar, grid_planner, make_planner, plan, plan_cells
from groundnav.planning._jps import jps_search, pad
from groundnav.scenarios.scenario import get_scenario
from strategies import grids_with_endpoints
from test_planning import check_path, oracle_costs

SQRT2 = math.sqrt(2.0)


# ----------------------------------------------------------------- optimality
@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(case=grids_with_endpoints(max_side=14, max_density=0.5), corner_cutting=st.booleans())
def test_jps_cost_matches_csgraph_on_random_grids(case, corner_cutting) -> None:
    occ, start, goal = case
    grid = OccupancyGrid(occ)
    best = oracle_costs(occ, start, 8, corner_cutting)[goal]
    if not np.isfinite(best):
        with pytest.raises(NoPathFound):
            plan_cells(grid, start, goal, planner="jps", corner_cutting=corner_cutting)
        return
    path = plan_cells(grid, start, goal, planner="jps", corner_cutting=corner_cutting)
    assert path.cost == pytest.approx(best, abs=1e-9)
    check_path(grid, path, start, goal, corner_cutting=corner_cutting)
    assert path.planner == "jps" and path.notes == ()


@pytest.mark.parametrize("corner_cutting", [False, True])
@pytest.mark.parametrize("density", [0.05, 0.2, 0.35])
def test_jps_matches_csgraph_and_astar_on_larger_grids(corner_cutting, density) -> None:
    rng = np.random.default_rng(int(100 * density) + corner_cutting)
    occ = rng.random((48, 61)) < density
    occ[10:38, 30] = True  # a long wall: straight jumps along it and forced neighbours at its ends
    free = np.argwhere(~occ)
    start = tuple(int(v) for v in free[len(free) // 3])
    grid = OccupancyGrid(occ, resolution=0.25, origin=(-3.0, 2.0))
    costs = oracle_costs(occ, start, 8, corner_cutting, 0.25)
    jps = JPS(corner_cutting=corner_cutting)
    astar = AStar(corner_cutting=corner_cutting)
    for goal in map(tuple, free[rng.choice(len(free), size=40, replace=False)]):
        if not np.isfinite(costs[goal]):
            with pytest.raises(NoPathFound, match="no path from start cell"):
                jps.plan_cells(grid, start, goal)
            continue
        path = jps.plan_cells(grid, start, goal)
        assert path.cost == pytest.approx(costs[goal], abs=1e-9)
        assert path.cost == pytest.approx(astar.plan_cells(grid, start, goal).cost, abs=1e-9)
        check_path(grid, path, start, goal, corner_cutting=corner_cutting)


def test_jps_expands_only_jump_points_on_an_open_grid() -> None:
    # no obstacles: the start's diagonal jump finds the goal's row or column at once
    grid = OccupancyGrid(np.zeros((30, 40), dtype=bool))
    path = JPS(record_explored=True).plan_cells(grid, (2, 3), (20, 35))
    assert path.cost == pytest.approx(18 * SQRT2 + 14)
    assert path.expanded == 3  # start, the turning cell, goal
    assert [tuple(c) for c in path.explored] == [(2, 3), (20, 21), (20, 35)]
    assert len(path.cells) == 33  # the full cell path, one step per cell


def test_jps_needs_fewer_heap_operations_than_astar(shared_data: Path) -> None:
    # A* pops every expanded node once and pushed each at least once: >= 2 * expanded operations
    map_path = shared_data / "movingai" / "dao" / "den312d.map"
    if not map_path.is_file():
        pytest.skip(f"{map_path} not found")
    grid = load_map(map_path)
    padded = pad(grid.occupied)
    rows, cols = grid.shape
    jps_ops = astar_ops = 0
    for p in load_scenarios(str(map_path) + ".scen")[::10]:
        s, t = (r * cols + c for r, c in (p.start_cell, p.goal_cell))
        res = jps_search(padded, rows, cols, s, t)
        assert res.heap_ops == res.pushes + res.decreases + res.expanded
        jps_ops += res.heap_ops
        astar_ops += 2 * plan_cells(grid, p.start_cell, p.goal_cell).expanded
    assert 3 * jps_ops <= astar_ops


#: Problems per map for the MovingAI check (evenly spaced, plus the 10 longest); 0 = every
#: problem (what ``groundnav bench movingai --planner jps`` runs in full).
MOVINGAI_CAP = int(os.environ.get("GROUNDNAV_JPS_MOVINGAI_CAP", "400"))


@pytest.mark.slow
def test_jps_movingai_optimal_lengths(shared_data: Path) -> None:
    root = shared_data / "movingai"
    maps = sorted(p for p in root.rglob("*.map") if p.with_name(p.name + ".scen").is_file())
    if not maps:
        pytest.skip(f"no .map with .map.scen under {root}")
    failures: list[str] = []
    checked = 0
    for map_path in maps:
        grid = load_map(map_path)
        problems = load_scenarios(map_path.with_name(map_path.name + ".scen"))
        if MOVINGAI_CAP and len(problems) > MOVINGAI_CAP:
            step = len(problems) / MOVINGAI_CAP
            picked = [problems[int(i * step)] for i in range(MOVINGAI_CAP)] + problems[-10:]
            problems = list({id(p): p for p in picked}.values())
        for p in problems:
            path = plan_cells(grid, p.start_cell, p.goal_cell, planner="jps")
            checked += 1
            if abs(path.cost - p.optimal_length) > 1e-2:
                failures.append(f"{map_path.name} {p}: got {path.cost:.5f}")
    assert not failures, "\n".join(failures[:20])
    assert checked >= len(maps) * 100


# ----------------------------------------------------------------- interface
def test_jps_errors_name_the_point() -> None:
    grid = OccupancyGrid.from_ascii(".....\n..#..\n.....")
    jps = JPS()
    with pytest.raises(StartOccupied, match=r"start cell \(1, 2\) is inside an obstacle"):
        jps.plan_cells(grid, (1, 2), (0, 0))
    with pytest.raises(GoalOccupied, match=r"goal \(2.5, 1.5\) \(cell \(1, 2\)\)"):
        jps.plan(grid, (0.5, 0.5), (2.5, 1.5))
    with pytest.raises(OutOfBounds, match=r"goal cell \(0, 5\) is outside the map"):
        jps.plan_cells(grid, (0, 0), (0, 5))
    walled = OccupancyGrid.from_ascii("..#..\n..#..")
    with pytest.raises(NoPathFound, match=r"no path from start \(0.5, 0.5\)"):
        jps.plan(walled, (0.5, 0.5), (4.5, 0.5))
    with pytest.raises(ConfigError, match=r"connectivity must be 8 for jps .*, got 4"):
        plan(grid, (0.5, 0.5), (4.5, 2.5), planner="jps", connectivity=4)
    with pytest.raises(ConfigError, match=r"corner_cutting must be True or False, got 'no'"):
        JPS(corner_cutting="no")


def test_jps_world_points_and_options() -> None:
    grid = OccupancyGrid.from_ascii("....\n....\n....\n....", resolution=0.5, origin=(1.0, -1.0))
    path = plan(grid, (1.1, -0.9), (2.9, 0.9), planner="jps", weight=7.0)  # weight ignored
    assert path.cost == pytest.approx(3 * 0.5 * SQRT2) and path.weight == 1.0
    np.testing.assert_allclose(path.points[0], (1.1, -0.9))
    np.testing.assert_allclose(path.points[1], (1.75, -0.25))  # centre of cell (1, 1)
    np.testing.assert_allclose(path.points[-1], (2.9, 0.9))
    same = plan(grid, (1.2, -0.8), (1.3, -0.7), planner="jps")
    assert same.cost == 0.0 and len(same.cells) == 2
    assert grid_planner("jps", robot_radius=0.2) == JPS(robot_radius=0.2)


def test_jps_on_the_inflated_grid_matches_csgraph() -> None:
    occ = np.random.default_rng(11).random((40, 40)) < 0.08
    grid = OccupancyGrid(occ, resolution=0.5)
    inflated = grid.inflated(0.6).occupied
    free = np.argwhere(~inflated)
    start = tuple(int(v) for v in free[0])
    costs = oracle_costs(inflated, start, resolution=0.5)
    reach = np.argwhere(np.isfinite(costs) & ~inflated)
    for goal in map(tuple, reach[:: max(1, len(reach) // 25)]):
        path = JPS(robot_radius=0.6).plan_cells(grid, start, goal)
        assert path.cost == pytest.approx(costs[goal], abs=1e-9) and path.notes == ()
        check_path(grid, path, start, goal, robot_radius=0.6)


def test_jps_hands_inflation_zone_queries_to_astar_and_says_so() -> None:
    occ = np.zeros((6, 15), dtype=bool)
    occ[0] = True  # a wall along the bottom row: rows 1 and 2 are in the zone at radius 2
    grid = OccupancyGrid(occ)
    jps = JPS(robot_radius=2.0).plan_cells(grid, (1, 2), (1, 12))
    astar = AStar(robot_radius=2.0).plan_cells(grid, (1, 2), (1, 12))
    assert jps.cost == pytest.approx(astar.cost) == pytest.approx(6 + 4 * SQRT2)
    np.testing.assert_array_equal(jps.cells, astar.cells)
    assert jps.notes[:2] == astar.notes and len(jps.notes) == 3
    assert jps.notes[2] == (
        "jps does not prune the inflation zone's phase graph (its steps depend on clearance, not "
        "on free cells alone): this query was searched with A* (weight 1) on it"
    )
    outside = JPS(robot_radius=2.0).plan_cells(grid, (3, 2), (5, 12))
    assert outside.notes == () and outside.cost == pytest.approx(2 * SQRT2 + 8)


def test_repeated_jps_queries_across_grid_sizes_are_independent() -> None:
    occ = np.random.default_rng(3).random((30, 30)) < 0.25
    occ[0, 0] = False
    grid = OccupancyGrid(occ)
    costs = oracle_costs(occ, (0, 0))
    goals = [tuple(g) for g in np.argwhere(np.isfinite(costs))[::37]]
    other = OccupancyGrid(np.zeros((7, 9), bool))
    for _ in range(2):
        for goal in goals:
            assert plan_cells(grid, (0, 0), goal, planner="jps").cost == pytest.approx(costs[goal])
        assert plan_cells(other, (0, 0), (6, 8), planner="jps").cost == pytest.approx(6 * SQRT2 + 2)


def test_scenario_with_jps_builds_and_reaches_the_goal() -> None:
    sc = get_scenario("subgoal-12x12").with_overrides({"global_planner.type": "jps"})
    assert make_planner("jps", sc) == JPS(robot_radius=0.5)
    trace = run(sc)
    assert trace.outcome.name == "REACHED", trace.reason
    assert trace.metrics.collisions == 0
    astar = make_planner("astar", sc)
    grid = OccupancyGrid.from_ascii(["....", ".##.", "...."])
    assert make_planner("jps", sc).plan(grid, (0.5, 0.5), (3.5, 2.5)).cost == pytest.approx(
        astar.plan(grid, (0.5, 0.5), (3.5, 2.5)).cost)
    with pytest.raises(ConfigError, match="global_planner.connectivity must be 8 for jps"):
        make_planner("jps", sc.with_overrides({"global_planner.connectivity": 4}))


# ----------------------------------------------------------------- command line
def test_cli_compare_and_plan_with_jps() -> None:
    from typer.testing import CliRunner

    from groundnav.cli import app

    runner = CliRunner()
    r = runner.invoke(app, ["plan", "two-walls", "--compare", "dijkstra", "astar:1", "jps",
                            "--json"])
    assert r.exit_code == 0, r.output
    rows = json.loads(r.stdout)["planners"]
    assert [p["planner"] for p in rows] == ["dijkstra", "astar w=1", "jps"]
    assert rows[2]["cost"] == pytest.approx(rows[1]["cost"]) == pytest.approx(rows[0]["cost"])
    assert rows[2]["expanded"] < rows[1]["expanded"]
    one = json.loads(runner.invoke(app, ["plan", "two-walls", "--planner", "jps",
                                         "--json"]).stdout)
    assert one["planner"] == "jps" and one["cost"] == pytest.approx(rows[2]["cost"])
    for args, needle in (
        (["--compare", "jps:2"], "jps takes no weight (it is weight 1), got 'jps:2'"),
        (["--planner", "jps", "--weight", "3"], "jps has no heuristic weight"),
        (["--planner", "jps", "--connectivity", "4"], "connectivity must be 8 for jps"),
    ):
        bad = runner.invoke(app, ["plan", "two-walls", *args])
        assert bad.exit_code == 2 and needle in bad.stderr and "Traceback" not in bad.output


def test_cli_bench_movingai_reports_each_planner(shared_data: Path, tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from groundnav.cli import app

    folder = shared_data / "movingai" / "room"
    if not folder.is_dir():
        pytest.skip(f"{folder} not found")
    r = CliRunner().invoke(app, ["bench", "movingai", str(folder), "--planner", "jps",
                                 "--planner", "astar", "--sample", "15", "--out",
                                 str(tmp_path), "--json"])
    assert r.exit_code == 0, r.output
    total = {row["planner"]: row for row in json.loads(r.stdout)["total"]}
    assert set(total) == {"jps", "astar:1"}
    for row in total.values():
        assert row["failed"] == 0 and row["queries"] == 30
        assert row["mean_ratio"] == pytest.approx(1.0, abs=1e-4)
        assert row["max_ratio"] == pytest.approx(1.0, abs=1e-4)
    assert total["jps"]["mean_expanded"] < total["astar:1"]["mean_expanded"] / 3
    assert "jps" in (tmp_path / "movingai.md").read_text()
