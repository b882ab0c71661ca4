"""D* Lite: after any sequence of cell changes and start moves, the same cost as a fresh A* (and
the same NoPathFound), valid paths; the navigator's dstar-lite replanner reaches the goal."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import groundnav as gn
from groundnav.errors import (
    ConfigError,
    GoalOccupied,
    NoPathFound,
    OutOfBounds,
    PlanningError,
    StartOccupied,
)
from groundnav.grid import OccupancyGrid
from groundnav.navigation.replanning import IncrementalReplanner, replan_expansions
from groundnav.planning import AStar, make_planner
from groundnav.planning.dstar_lite import DStarLite, DStarLitePlanner
from groundnav.scenarios.scenario import validate_dict


def _fresh(occ: np.ndarray, start: tuple[int, int], goal: tuple[int, int],
           **kw: object) -> float | type:
    """A fresh A* on the grid as is: the cost, or the error class it raises."""
    try:
        return AStar(**kw).plan_cells(OccupancyGrid(occ.copy()), start, goal).cost
    except PlanningError as exc:
        return type(exc)


def _check_path(path: gn.Path, occ: np.ndarray, start: tuple[int, int],
                goal: tuple[int, int], corner_cutting: bool, connectivity: int) -> None:
    cells = path.cells
    assert tuple(cells[0]) == start and tuple(cells[-1]) == goal
    assert not occ[cells[:, 0], cells[:, 1]].any()
    steps = np.diff(cells, axis=0)
    cheb = np.abs(steps).max(axis=1)
    assert np.all(cheb <= 1) and np.all(cheb >= 1 if len(cells) > 1 else True)
    diag = np.abs(steps).sum(axis=1) == 2
    if connectivity == 4:
        assert not diag.any()
    if not corner_cutting:  # both side cells of every diagonal step free
        a = cells[:-1][diag]
        d = steps[diag]
        assert not occ[a[:, 0] + d[:, 0], a[:, 1]].any()
        assert not occ[a[:, 0], a[:, 1] + d[:, 1]].any()
    length = np.where(diag, math.sqrt(2.0), 1.0).sum()
    assert path.cost == pytest.approx(length, abs=1e-9)


@st.composite
def _episodes(draw: st.DrawFn) -> tuple:
    rows, cols = draw(st.integers(1, 14)), draw(st.integers(2, 14))
    seed = draw(st.integers(0, 2**32 - 1))
    density = draw(st.floats(0.0, 0.45))
    rng = np.random.default_rng(seed)
    occ = rng.random((rows, cols)) < density
    goal = (int(rng.integers(rows)), int(rng.integers(cols)))
    events = []
    for _ in range(draw(st.integers(1, 8))):
        start = (int(rng.integers(rows)), int(rng.integers(cols)))
        k = int(rng.integers(1, 6))
        cells = np.unique(np.column_stack([rng.integers(0, rows, k), rng.integers(0, cols, k)]),
                          axis=0)
        events.append((start, cells, rng.random(len(cells)) < 0.6))
    model = draw(st.sampled_from([(8, False), (8, True), (4, False)]))
    return occ, goal, events, model


@settings(max_examples=150, deadline=None)
@given(_episodes())
def test_cost_equals_fresh_astar_after_updates_and_start_moves(episode: tuple) -> None:
    occ, goal, events, (connectivity, corner) = episode
    search = DStarLite(OccupancyGrid(occ.copy()), goal, connectivity=connectivity,
                       corner_cutting=corner)
    for start, cells, new in events:
        expected = _fresh(occ, start, goal, connectivity=connectivity, corner_cutting=corner)
        try:
            path = search.plan(start)
        except PlanningError as exc:
            assert type(exc) is expected, (start, goal, exc)
        else:
            assert path.cost == pytest.approx(expected, rel=1e-9, abs=1e-9)
            _check_path(path, occ, start, goal, corner, connectivity)
        occ[cells[:, 0], cells[:, 1]] = new
        search.update(cells, new)


def test_a_blocked_path_near_the_robot_is_repaired_cheaply() -> None:
    """The case D* Lite is for: a cluttered map, the robot a few steps along its path when
    cells just ahead become blocked; the repair expands far fewer vertices than a fresh A*."""
    rng = np.random.default_rng(0)
    repaired = fresh = 0
    for _ in range(5):
        occ = rng.random((100, 100)) < 0.25
        occ[0, 0] = occ[99, 99] = False
        search = DStarLite(OccupancyGrid(occ.copy()), (99, 99))
        try:
            first = search.plan((0, 0))
        except NoPathFound:
            continue
        robot = tuple(first.cells[5])
        blocked = first.cells[6:8]
        occ[blocked[:, 0], blocked[:, 1]] = True
        search.update(blocked, True)
        try:
            astar = AStar().plan_cells(OccupancyGrid(occ), robot, (99, 99))
        except NoPathFound:
            with pytest.raises(NoPathFound):
                search.plan(robot)
            continue
        again = search.plan(robot)
        assert again.cost == pytest.approx(astar.cost, rel=1e-9)
        repaired += search.expanded
        fresh += astar.expanded
    assert fresh > 0 and repaired < 0.5 * fresh


def test_ties_do_not_sweep_the_plateau_of_equal_paths() -> None:
    """On an empty 40 x 60 grid every octile path of 39 diagonal and 20 straight steps is
    optimal (a plateau of about 1000 cells with g* + h = the optimum). With ties broken
    towards the start, the search expands exactly the 60 cells of one path, as A* does; the
    paper's order (smaller k2 first) expanded 997."""
    grid = OccupancyGrid(np.zeros((40, 60), dtype=bool))
    search = DStarLite(grid, (39, 59))
    path = search.plan((0, 0))
    assert path.cost == pytest.approx(20 + 39 * math.sqrt(2.0))
    assert search.expanded == len(path.cells) == 60
    assert search.reached == 60 and search.raised == 0 and search.pops == 60


def test_a_repair_reports_raised_and_reached_vertices() -> None:
    """A wall across the straight route: the vertices behind it (seen from the goal) lose
    their g (raised), the route around it is new ground (reached); the counts add up."""
    occ = np.zeros((30, 30), dtype=bool)
    search = DStarLite(OccupancyGrid(occ.copy()), (29, 15))
    search.plan((0, 15))
    occ[15, 5:25] = True
    search.update(np.argwhere(occ), True)
    path = search.plan((0, 15))
    assert path.cost == pytest.approx(_fresh(occ, (0, 15), (29, 15)))
    assert search.raised > 0 and search.reached > 0
    assert search.raised + search.reached <= search.expanded <= search.pops


def test_freed_cells_reopen_the_route() -> None:
    occ = np.zeros((5, 9), dtype=bool)
    occ[:, 4] = True
    search = DStarLite(OccupancyGrid(occ), (2, 8))
    with pytest.raises(NoPathFound, match="not connected"):
        search.plan((2, 0))
    search.update([(4, 4)], False)
    path = search.plan((2, 0))
    occ[4, 4] = False
    assert path.cost == pytest.approx(_fresh(occ, (2, 0), (2, 8)))


def test_errors_name_the_cell() -> None:
    occ = np.zeros((3, 3), dtype=bool)
    occ[1, 1] = True
    with pytest.raises(OutOfBounds, match=r"goal cell \(3, 0\) is outside the map of 3 x 3"):
        DStarLite(OccupancyGrid(occ), (3, 0))
    search = DStarLite(OccupancyGrid(occ), (2, 2))
    with pytest.raises(StartOccupied, match=r"start cell \(1, 1\) is blocked"):
        search.plan((1, 1))
    with pytest.raises(ConfigError, match="changed_cells must be"):
        search.update([0.5, 1.0], True)
    with pytest.raises(ConfigError, match="new_occupied must be"):
        search.update([(0, 0)], 1)
    search.update([(2, 2)], True)
    with pytest.raises(GoalOccupied, match=r"goal cell \(2, 2\) is blocked"):
        search.plan((0, 0))


def test_one_shot_planner_matches_astar_with_inflation() -> None:
    rng = np.random.default_rng(3)
    occ = rng.random((40, 40)) < 0.08
    occ[0, 0] = occ[39, 39] = False
    grid = OccupancyGrid(occ, resolution=0.1)
    for radius in (0.0, 0.1, 0.15):
        a = d = None
        try:
            a = AStar(robot_radius=radius).plan(grid, (0.05, 0.05), (3.95, 3.95))
        except PlanningError as exc:
            with pytest.raises(type(exc)):
                DStarLitePlanner(robot_radius=radius).plan(grid, (0.05, 0.05), (3.95, 3.95))
            continue
        d = DStarLitePlanner(robot_radius=radius).plan(grid, (0.05, 0.05), (3.95, 3.95))
        assert d.cost == pytest.approx(a.cost, rel=1e-9)
        assert d.planner == "dstar-lite" and d.points[0].tolist() == [0.05, 0.05]


def test_registered_as_a_global_planner() -> None:
    sc = gn.get_scenario("subgoal-12x12")
    planner = make_planner("dstar-lite", sc)
    assert isinstance(planner, DStarLitePlanner)
    grid = OccupancyGrid.from_ascii(["....", ".##.", "...."])
    assert gn.plan(grid, (0.5, 0.5), (3.5, 2.5), planner="dstar-lite").cost == 5.0


def _subgoal(replanner: str, planner: str = "astar") -> gn.Scenario:
    data = gn.get_scenario("subgoal-12x12").model_dump()
    data["navigation"]["replanner"] = replanner
    data["global_planner"]["type"] = planner
    return validate_dict(data, source="test")


@pytest.mark.slow
def test_dstar_lite_replanner_reaches_the_goal_on_subgoal_12x12() -> None:
    trace = gn.run(_subgoal("dstar-lite"))
    assert trace.outcome.value == "reached"
    assert trace.metrics.collisions == 0 and trace.metrics.min_clearance > 0
    assert trace.metrics.replans >= 1  # the unknown obstacles block the first path
    work = replan_expansions(trace)
    assert len(work) >= trace.metrics.replans and all(n >= 0 for n in work)


def test_incremental_replanner_agrees_with_a_fresh_search() -> None:
    from groundnav.navigation.build import build

    sc = _subgoal("dstar-lite")
    parts = build(sc)
    rep = IncrementalReplanner(parts.global_planner, parts.grid, sc.goal)
    rep.plan(parts.grid, (1.0, 1.0))
    rep.add(parts.unknown)
    for xy in ((1.0, 1.0), (2.0, 1.0), (1.0, 5.0)):
        path = rep.plan(rep.grid, xy)
        assert path.cost == pytest.approx(parts.global_planner.plan(rep.grid, xy, sc.goal).cost)
    rep.reset(parts.grid, parts.unknown[:1])  # two obstacles forgotten
    fresh = parts.global_planner.plan(rep.grid, (1.0, 1.0), sc.goal)
    assert rep.plan(rep.grid, (1.0, 1.0)).cost == pytest.approx(fresh.cost)


def test_dstar_lite_replanner_needs_a_grid_planner() -> None:
    data = gn.get_scenario("subgoal-12x12").model_dump()
    data["navigation"]["replanner"] = "dstar-lite"
    data["global_planner"]["type"] = "none"
    with pytest.raises(ConfigError, match="navigation.replanner 'dstar-lite' needs a grid"):
        gn.Navigator(validate_dict(data, source="test"))
    data["navigation"]["replanner"] = "incremental"
    with pytest.raises(ConfigError, match="replanner"):
        validate_dict(data, source="test")


def test_dstar_lite_replanner_refuses_graded_costs() -> None:
    """D* Lite replans lengths, so a weighted global plan would silently be replanned unweighted."""
    data = gn.get_scenario("subgoal-12x12").model_dump()
    data["navigation"]["replanner"] = "dstar-lite"
    data["global_planner"].update(type="astar", cost_weight=0.5, inflation_radius=1.0)
    with pytest.raises(ConfigError, match=r"needs global_planner.cost_weight 0, got 0.5"):
        validate_dict(data, source="test")
    data["global_planner"]["cost_weight"] = 0.0
    assert validate_dict(data, source="test").navigation.replanner == "dstar-lite"


def test_failed_margin_searches_are_counted() -> None:
    from groundnav.navigation.replanning import plan_counted
    from groundnav.planning.factories import PreferClearance

    grid = OccupancyGrid.from_ascii(["#######", "#.....#", "#######"])
    wide = PreferClearance(AStar(), margin=1.0)  # closes the corridor: the plain path is used
    path, failed = wide.plan_counted(grid, (1.5, 1.5), (5.5, 1.5))
    assert path.cost == 4.0 and failed >= 1
    assert plan_counted(wide, grid, (1.5, 1.5), (5.5, 1.5))[1] == failed + path.expanded
    with pytest.raises(NoPathFound) as info:
        plan_counted(AStar(), OccupancyGrid.from_ascii([".#."]), (0.5, 0.5), (2.5, 0.5))
    assert info.value.expanded == 1
