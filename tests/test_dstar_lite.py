"""D* Lite: after any sequence of cell changes and start moves, the same cost as a fresh A* (and
the same NoPathFound), valid paths; the navigator's dstar-lite replanner reaches the goal."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse.csgraph import dijkstra as cs_dijkstra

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


@pytest.mark.slow
def test_dstar_lite_replanner_on_barn_at_its_graded_defaults(shared_data) -> None:
    """BARN's defaults plan graded costs (cost_weight 0.5); the dstar-lite replanner now keeps
    them: world 0 is reached without a collision and every search carries the penalties."""
    from groundnav.experiments.barn import barn_scenario, load_barn
    from groundnav.navigation import navigator

    barn = shared_data / "barn"
    if not list(barn.glob("barn_cylinders*.npz")):
        pytest.skip("BARN data not found")
    cylinders, _ = load_barn(barn)
    sc = barn_scenario(0, cylinders[0]).with_overrides({"navigation.replanner": "dstar-lite"})
    assert sc.global_planner.cost_weight > 0
    made: list[IncrementalReplanner] = []

    class Kept(IncrementalReplanner):
        def __init__(self, *args: object) -> None:
            super().__init__(*args)
            made.append(self)

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(navigator, "IncrementalReplanner", Kept)
        trace = gn.run(sc)
    assert trace.outcome.value == "reached" and trace.metrics.collisions == 0
    assert made and all(s.graded for rep in made for s in rep.searches)
    assert len(made[0].costs) == len(made[0].searches) == 2  # the margin level and the plain one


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


def test_dstar_lite_replanner_takes_graded_costs_of_the_grid_planners_only() -> None:
    """D* Lite repeats astar's / dijkstra's / its own graded costs; a planner without them
    (jps plans lengths) would have its plans replanned on costs it does not use."""
    data = gn.get_scenario("subgoal-12x12").model_dump()
    data["navigation"]["replanner"] = "dstar-lite"
    for planner in ("astar", "dijkstra", "dstar-lite"):
        data["global_planner"].update(type=planner, cost_weight=0.5, inflation_radius=1.0)
        assert validate_dict(data, source="test").global_planner.cost_weight == 0.5
    data["global_planner"]["type"] = "jps"
    with pytest.raises(ConfigError, match=r"'dstar-lite' with cost_weight 0.5 needs global_planner"
                                          r".type astar, dijkstra or dstar-lite, got 'jps'"):
        validate_dict(data, source="test")
    data["global_planner"]["cost_weight"] = 0.0
    assert validate_dict(data, source="test").navigation.replanner == "dstar-lite"


# ---------------------------------------------------------------- graded costs
@st.composite
def _graded_episodes(draw: st.DrawFn) -> tuple:
    rows, cols = draw(st.integers(1, 12)), draw(st.integers(2, 12))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    occ = rng.random((rows, cols)) < draw(st.floats(0.0, 0.35))
    penalty = np.where(rng.random((rows, cols)) < 0.5, 0.0, rng.uniform(0, 6, (rows, cols)))
    goal = (int(rng.integers(rows)), int(rng.integers(cols)))
    events = []
    for _ in range(draw(st.integers(1, 8))):
        start = (int(rng.integers(rows)), int(rng.integers(cols)))
        k = int(rng.integers(1, 6))
        cells = np.unique(np.column_stack([rng.integers(0, rows, k), rng.integers(0, cols, k)]),
                          axis=0)
        # some cells change occupancy, others their penalty (up or down, or to 0)
        events.append((start, cells, rng.random(len(cells)) < 0.5,
                       rng.random(len(cells)) < 0.5,
                       np.where(rng.random(len(cells)) < 0.3, 0.0,
                                rng.uniform(0, 6, len(cells)))))
    model = draw(st.sampled_from([(8, False), (8, True), (4, False)]))
    return occ, penalty, goal, events, model


@settings(max_examples=120, deadline=None)
@given(_graded_episodes())
def test_graded_cost_equals_the_csgraph_oracle_after_updates(episode: tuple) -> None:
    """Penalties p per cell (a step of length L costs L (1 + (p_u + p_v) / 2)) changing up
    and down with the occupancy: every answer's minimised cost is csgraph's on the same edge
    weights (test_cost_planning's oracle), and its reported costs describe the path."""
    from test_cost_planning import oracle_graph, path_weighted_cost

    occ, penalty, goal, events, (connectivity, corner) = episode
    rows, cols = occ.shape
    search = DStarLite(OccupancyGrid(occ.copy()), goal, connectivity=connectivity,
                       corner_cutting=corner, penalty=penalty)
    for start, cells, which, new_occ, new_p in events:
        graph = oracle_graph(occ, penalty, 1.0, 1.0, 1.0, connectivity, corner)
        best = cs_dijkstra(graph, directed=True, indices=goal[0] * cols + goal[1])
        best = best.reshape(rows, cols)[start]  # undirected: from the goal = to the goal
        try:
            path = search.plan(start)
        except PlanningError as exc:
            assert occ[start] or occ[goal] or not math.isfinite(best), (start, goal, exc)
        else:
            assert not occ[start] and not occ[goal]
            assert path.weighted_cost == pytest.approx(best, rel=1e-9, abs=1e-9)
            assert path.weighted_cost == pytest.approx(
                path_weighted_cost(path.cells, penalty, 1.0, 1.0, 1.0), rel=1e-9, abs=1e-9)
            _check_path(path, occ, start, goal, corner, connectivity)
        flip, tune = cells[which], cells[~which]
        occ[flip[:, 0], flip[:, 1]] = new_occ[which]
        search.update(flip, new_occ[which])
        penalty[tune[:, 0], tune[:, 1]] = new_p[~which]
        search.update_penalty(tune, new_p[~which])


@st.composite
def _sensed_maps(draw: st.DrawFn) -> tuple:
    rows, cols = draw(st.integers(4, 16)), draw(st.integers(4, 16))
    res = draw(st.sampled_from([1.0, 0.5, 0.1]))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    occ = rng.random((rows, cols)) < draw(st.floats(0.0, 0.2))
    radius = res * draw(st.sampled_from([0.0, 0.6, 1.2]))
    inflation = radius + res * draw(st.sampled_from([0.0, 1.3, 2.7, 4.1]))
    batches = [rng.uniform(0, (cols * res, rows * res), (int(rng.integers(1, 4)), 2))
               for _ in range(draw(st.integers(1, 5)))]
    weight = draw(st.sampled_from([0.5, 3.0]))
    margin = draw(st.sampled_from([0.0, 0.7 * res]))
    return occ, res, radius, inflation, batches, weight, margin, rng


@settings(max_examples=60, deadline=None)
@given(_sensed_maps())
def test_replanner_costs_follow_the_sensed_obstacles(case: tuple) -> None:
    """The navigator's replanner with graded costs: after obstacles are stamped in, its cost
    layers equal a fresh costmap's penalty exactly (the cells changed only near the new
    ones), and its answer costs what a fresh A* with the same costs does (the csgraph oracle
    of test_cost_planning, built from scratch, when the ends are outside the inflation)."""
    from groundnav.planning.factories import PreferClearance
    from groundnav.planning.planners import cell_penalty
    from test_cost_planning import oracle_cell_costs, oracle_graph

    occ, res, radius, inflation, batches, weight, margin, rng = case
    rows, cols = occ.shape
    base = AStar(robot_radius=radius, cost_weight=weight, inflation_radius=inflation,
                 cost_scaling_factor=2.0)
    planner = PreferClearance(base, margin) if margin else base
    grid = OccupancyGrid(occ, resolution=res)
    free = np.argwhere(~occ)
    if len(free) < 2:
        return
    goal_cell = tuple(free[rng.integers(len(free))])
    goal = grid.cell_to_world(*goal_cell)
    rep = IncrementalReplanner(planner, grid, goal)
    assert len(rep.costs) == len(rep.radii) == (2 if margin else 1)
    for points in batches:
        rep.add(points)
        raw = rep.grid.occupied
        for layer, r in zip(rep.costs, rep.radii, strict=True):
            fresh = cell_penalty(rep.grid, r, weight, 50.0, inflation + (r - radius), 2.0)
            np.testing.assert_array_equal(layer.penalty, fresh)
        start_cell = tuple(free[rng.integers(len(free))])
        xy = grid.cell_to_world(*start_cell)
        try:
            want = planner.plan(rep.grid, xy, goal).weighted_cost
        except PlanningError as exc:
            with pytest.raises(type(exc)):
                rep.plan(rep.grid, xy)
            continue
        got = rep.plan(rep.grid, xy)
        assert got.weighted_cost == pytest.approx(want, rel=1e-9, abs=1e-12)
        blocked, cost = oracle_cell_costs(raw, res, radius, inflation, 2.0)
        if not margin and not blocked[start_cell] and not blocked[goal_cell]:
            graph = oracle_graph(blocked, cost, res, weight, 50.0)
            best = cs_dijkstra(graph, directed=True, indices=start_cell[0] * cols + start_cell[1])
            assert got.weighted_cost == pytest.approx(best[goal_cell[0] * cols + goal_cell[1]],
                                                      rel=1e-9, abs=1e-12)


def test_graded_repair_touches_only_the_inflation_radius() -> None:
    """One new obstacle cell changes the penalty of cells within the inflation radius of it
    only, and the repaired search still matches a fresh graded A*."""
    from groundnav.navigation.replanning import CostLayer

    grid = OccupancyGrid(np.zeros((40, 40), dtype=bool), resolution=0.1)
    layer = CostLayer(grid, 0.2, 0.6, 3.0, 1.0, 50.0)
    cells, values = layer.add(np.array([[20, 20]]))
    d = np.hypot(cells[:, 0] - 20, cells[:, 1] - 20) * 0.1
    assert len(cells) > 50 and d.max() <= 0.6 + 1e-9 and (values > 0).all()
    planner = AStar(robot_radius=0.2, cost_weight=1.0, inflation_radius=0.6)
    rep = IncrementalReplanner(planner, grid, (3.95, 2.05))
    first = rep.plan(grid, (0.05, 2.05))
    assert first.weighted_cost == pytest.approx(first.cost)  # nothing near: plain lengths
    rep.add(np.array([[2.05, 2.05]]))
    again = rep.plan(rep.grid, (0.05, 2.05))
    fresh = planner.plan(rep.grid, (0.05, 2.05), (3.95, 2.05))
    assert again.weighted_cost == pytest.approx(fresh.weighted_cost, rel=1e-12)
    assert again.cost > first.cost  # it bends round the new obstacle's costs


def test_one_shot_planner_matches_graded_astar() -> None:
    rng = np.random.default_rng(5)
    occ = rng.random((40, 40)) < 0.05
    occ[:3, :3] = occ[-3:, -3:] = False
    grid = OccupancyGrid(occ, resolution=0.1)
    kw = {"robot_radius": 0.1, "cost_weight": 3.0, "inflation_radius": 0.6}
    a = AStar(**kw).plan(grid, (0.05, 0.05), (3.95, 3.95))
    d = DStarLitePlanner(**kw).plan(grid, (0.05, 0.05), (3.95, 3.95))
    assert d.weighted_cost == pytest.approx(a.weighted_cost, rel=1e-9)
    assert d.weighted_cost > d.cost > 0
    sc = gn.get_scenario("subgoal-12x12").with_overrides(
        {"global_planner.cost_weight": 2.0, "global_planner.inflation_radius": 1.0})
    assert make_planner("dstar-lite", sc).cost_weight == 2.0


def test_penalty_errors_name_the_field() -> None:
    grid = OccupancyGrid(np.zeros((3, 3), dtype=bool))
    with pytest.raises(ConfigError, match=r"penalty must have shape \(3, 3\), got \(2,\)"):
        DStarLite(grid, (2, 2), penalty=[1.0, 2.0])
    with pytest.raises(ConfigError, match="penalty must be finite and >= 0 in every cell, got -1"):
        DStarLite(grid, (2, 2), penalty=np.full((3, 3), -1.0))
    with pytest.raises(ConfigError, match="update_penalty needs a search built with a penalty"):
        DStarLite(grid, (2, 2)).update_penalty([(0, 0)], 1.0)
    search = DStarLite(grid, (2, 2), penalty=np.zeros((3, 3)))
    with pytest.raises(ConfigError, match=r"new_penalty must be finite and >= 0 .*got inf"):
        search.update_penalty([(0, 0)], math.inf)
    with pytest.raises(OutOfBounds, match=r"changed cell \(3, 0\) is outside"):
        search.update_penalty([(3, 0)], 1.0)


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
