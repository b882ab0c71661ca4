"""Global planners and the MovingAI loader, checked against independent truth.

Oracles: scipy.sparse.csgraph.dijkstra on an explicitly built grid graph with the same cost
model, hand-computed costs on tiny ASCII maps, and the optimal lengths published with the
MovingAI benchmarks (Sturtevant 2012) in ../shared/data/movingai.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra as cs_dijkstra

from groundnav.errors import (
    ConfigError,
    GoalOccupied,
    MapError,
    NoPathFound,
    OutOfBounds,
    StartOccupied,
)
from groundnav.grid import OccupancyGrid
from groundnav.maps.movingai import MovingAIProblem, load_map, load_scenarios
from groundnav.planning import GRID_PLANNERS, grid_planner, plan, plan_cells
from groundnav.planning._search import as_blocked, search
from strategies import grids_with_endpoints

SQRT2 = math.sqrt(2.0)
MODELS = [(8, False), (8, True), (4, False)]


def refuses(planner: str, connectivity: int) -> bool:
    """JPS is 8-connected only: asked for 4 it raises a ConfigError naming ``connectivity``."""
    return planner == "jps" and connectivity == 4


# ----------------------------------------------------------------- oracle and checks
def oracle_costs(
    occ: np.ndarray,
    start: tuple[int, int],
    connectivity: int = 8,
    corner_cutting: bool = False,
    resolution: float = 1.0,
) -> np.ndarray:
    """Optimal cost from ``start`` to every cell (inf if unreachable) via scipy csgraph."""
    rows, cols = occ.shape
    free = ~occ
    moves = [(1, 0), (-1, 0), (0, 1), (0, -1)]
    if connectivity == 8:
        moves += [(1, 1), (1, -1), (-1, 1), (-1, -1)]
    src, dst, wts = [], [], []
    for r in range(rows):
        for c in range(cols):
            if not free[r, c]:
                continue
            for dr, dc in moves:
                nr, nc = r + dr, c + dc
                if not (0 <= nr < rows and 0 <= nc < cols) or not free[nr, nc]:
                    continue
                diagonal = dr != 0 and dc != 0
                if diagonal and not corner_cutting and not (free[nr, c] and free[r, nc]):
                    continue
                src.append(r * cols + c)
                dst.append(nr * cols + nc)
                wts.append(resolution * (SQRT2 if diagonal else 1.0))
    n = rows * cols
    graph = coo_matrix((wts, (src, dst)), shape=(n, n)).tocsr()
    dist = cs_dijkstra(graph, directed=True, indices=start[0] * cols + start[1])
    return dist.reshape(rows, cols)


def step_length(a: np.ndarray, b: np.ndarray, resolution: float) -> float:
    dr, dc = abs(int(b[0] - a[0])), abs(int(b[1] - a[1]))
    return resolution * (SQRT2 if dr and dc else 1.0)


def check_path(
    grid: OccupancyGrid,
    path,
    start: tuple[int, int],
    goal: tuple[int, int],
    *,
    robot_radius: float = 0.0,
    connectivity: int = 8,
    corner_cutting: bool = False,
) -> None:
    """The path contract: endpoints, adjacency, free cells, no corner cut, cost = step sum."""
    cells = np.asarray(path.cells)
    assert tuple(cells[0]) == tuple(start)
    assert tuple(cells[-1]) == tuple(goal)
    assert len(path.points) == len(cells)
    blocked = grid.inflated(robot_radius).occupied
    assert not blocked[cells[:, 0], cells[:, 1]].any()
    total = 0.0
    for a, b in zip(cells[:-1], cells[1:], strict=True):
        dr, dc = abs(int(b[0] - a[0])), abs(int(b[1] - a[1]))
        if connectivity == 8:
            assert max(dr, dc) == 1, (a, b)
        else:
            assert dr + dc == 1, (a, b)
        if dr and dc and not corner_cutting:
            assert not blocked[b[0], a[1]] and not blocked[a[0], b[1]], ("corner cut", a, b)
        total += step_length(a, b, grid.resolution)
    assert path.cost == pytest.approx(total, rel=1e-12, abs=1e-12)
    assert path.expanded >= 1
    assert path.explored.shape == (0, 2)  # not recorded unless asked (record_explored)


# ----------------------------------------------------------------- (1) optimality vs csgraph
@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    case=grids_with_endpoints(),
    model=st.sampled_from(MODELS),
    planner=st.sampled_from(sorted(GRID_PLANNERS)),
)
def test_cost_matches_csgraph_on_random_grids(case, model, planner) -> None:
    occ, start, goal = case
    connectivity, corner_cutting = model
    grid = OccupancyGrid(occ)
    best = oracle_costs(occ, start, connectivity, corner_cutting)[goal]
    kwargs = {"connectivity": connectivity, "corner_cutting": corner_cutting}
    if refuses(planner, connectivity):
        with pytest.raises(ConfigError, match="connectivity must be 8 for jps"):
            plan_cells(grid, start, goal, planner=planner, **kwargs)
        return
    if not np.isfinite(best):
        with pytest.raises(NoPathFound):
            plan_cells(grid, start, goal, planner=planner, **kwargs)
        return
    path = plan_cells(grid, start, goal, planner=planner, **kwargs)
    assert path.cost == pytest.approx(best, abs=1e-9)
    check_path(grid, path, start, goal, **kwargs)


@settings(max_examples=80, deadline=None)
@given(case=grids_with_endpoints(), weight=st.sampled_from([1.5, 3.0]))
def test_weighted_astar_within_bound(case, weight) -> None:
    occ, start, goal = case
    grid = OccupancyGrid(occ)
    best = oracle_costs(occ, start)[goal]
    if not np.isfinite(best):
        with pytest.raises(NoPathFound):
            plan_cells(grid, start, goal, weight=weight)
        return
    path = plan_cells(grid, start, goal, weight=weight)
    assert best - 1e-9 <= path.cost <= weight * best + 1e-9
    check_path(grid, path, start, goal)


@pytest.mark.parametrize(("connectivity", "corner_cutting"), MODELS)
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_seeded_larger_grids_match_csgraph(connectivity, corner_cutting, seed) -> None:
    rng = np.random.default_rng(seed)
    occ = rng.random((45, 60)) < 0.3
    resolution = 0.25
    free = np.argwhere(~occ)
    start = tuple(int(v) for v in free[0])
    costs = oracle_costs(occ, start, connectivity, corner_cutting, resolution)
    grid = OccupancyGrid(occ, resolution=resolution, origin=(-3.0, 2.0))
    reachable = np.argwhere(np.isfinite(costs))
    picks = reachable[rng.choice(len(reachable), size=min(15, len(reachable)), replace=False)]
    kw = {"connectivity": connectivity, "corner_cutting": corner_cutting}
    for goal in map(tuple, picks):
        for planner, weight in (("dijkstra", 1.0), ("astar", 1.0), ("astar", 0.0), ("astar", 1.5)):
            path = plan_cells(grid, start, goal, planner=planner, weight=weight, **kw)
            best = costs[goal]
            if weight <= 1.0:
                assert path.cost == pytest.approx(best, abs=1e-9)
            else:
                assert best - 1e-9 <= path.cost <= weight * best + 1e-9
            check_path(grid, path, start, goal, **kw)


@pytest.mark.parametrize(("connectivity", "corner_cutting"), MODELS)
def test_kernel_all_cells_costs_match_csgraph(connectivity, corner_cutting) -> None:
    occ = np.random.default_rng(5).random((23, 31)) < 0.3
    occ[4, 6] = False
    costs = oracle_costs(occ, (4, 6), connectivity, corner_cutting, 0.5)
    res = search(
        as_blocked(occ), 23, 31, 4 * 31 + 6, -1, 0.0, connectivity, corner_cutting, 0.5, full=True
    )
    np.testing.assert_allclose(res.costs.reshape(23, 31), costs, atol=1e-9)
    reached = np.isfinite(costs).ravel()
    assert res.expanded == int(reached.sum())
    parent = res.parent
    assert parent[4 * 31 + 6] == -1 and np.all(parent[~reached] == -1)
    child = np.flatnonzero(reached & (parent >= 0))
    assert len(child) == reached.sum() - 1
    dr = np.abs(child // 31 - parent[child] // 31)
    dc = np.abs(child % 31 - parent[child] % 31)
    step = np.where((dr > 0) & (dc > 0), 0.5 * SQRT2, 0.5)
    np.testing.assert_allclose(res.costs[child], res.costs[parent[child]] + step, atol=1e-9)


def test_astar_expands_no_more_than_dijkstra() -> None:
    occ = np.random.default_rng(7).random((80, 80)) < 0.2
    occ[0, 0] = occ[79, 79] = False
    grid = OccupancyGrid(occ)
    best = oracle_costs(occ, (0, 0))[79, 79]
    assert np.isfinite(best)
    a = plan_cells(grid, (0, 0), (79, 79))
    d = plan_cells(grid, (0, 0), (79, 79), planner="dijkstra")
    assert a.cost == pytest.approx(best) and d.cost == pytest.approx(best)
    assert a.expanded <= d.expanded


# ----------------------------------------------------------------- (3) tiny maps, exact costs
BLOCK = """
S..
.#.
..G
"""
GAP = """
.....
####.
.....
"""


@pytest.mark.parametrize(
    ("text", "start", "goal", "kwargs", "expected"),
    [
        (BLOCK, (2, 0), (0, 2), {}, 4.0),
        (BLOCK, (2, 0), (0, 2), {"corner_cutting": True}, 2.0 + SQRT2),
        (BLOCK, (2, 0), (0, 2), {"connectivity": 4}, 4.0),
        (GAP, (2, 0), (0, 0), {}, 10.0),
        (GAP, (2, 0), (0, 0), {"corner_cutting": True}, 6.0 + 2 * SQRT2),
        (GAP, (2, 0), (0, 0), {"connectivity": 4}, 10.0),
        ("....\n....\n....\n....", (0, 0), (3, 3), {}, 3 * SQRT2),
        ("....\n....\n....\n....", (0, 0), (3, 1), {}, 2.0 + SQRT2),
        ("....\n....\n....\n....", (0, 0), (3, 1), {"connectivity": 4}, 4.0),
        ("..", (0, 1), (0, 1), {}, 0.0),
    ],
)
@pytest.mark.parametrize("planner", sorted(GRID_PLANNERS))
def test_tiny_maps_exact_cost(text, start, goal, kwargs, expected, planner) -> None:
    grid = OccupancyGrid.from_ascii(text)
    if refuses(planner, kwargs.get("connectivity", 8)):
        with pytest.raises(ConfigError, match="connectivity"):
            plan_cells(grid, start, goal, planner=planner, **kwargs)
        return
    path = plan_cells(grid, start, goal, planner=planner, **kwargs)
    assert path.cost == pytest.approx(expected, abs=1e-12)
    check_path(grid, path, start, goal, **kwargs)


def test_resolution_scales_cost_and_world_points() -> None:
    grid = OccupancyGrid.from_ascii("....\n....\n....\n....", resolution=0.5, origin=(1.0, -1.0))
    path = plan(grid, (1.1, -0.9), (2.9, 0.9))
    assert path.cost == pytest.approx(3 * 0.5 * SQRT2)
    np.testing.assert_allclose(path.points[0], (1.1, -0.9))
    np.testing.assert_allclose(path.points[-1], (2.9, 0.9))
    np.testing.assert_allclose(path.points[1], (1.75, -0.25))  # centre of cell (1, 1)
    assert path.planner == "astar"


@pytest.mark.parametrize("text", [".#\n#.", "#.\n.#"])
def test_diagonal_squeeze_needs_corner_cutting(text) -> None:
    grid = OccupancyGrid.from_ascii(text)
    free = [tuple(c) for c in np.argwhere(~grid.occupied)]
    with pytest.raises(NoPathFound):
        plan_cells(grid, free[0], free[1])
    with pytest.raises(NoPathFound):
        plan_cells(grid, free[0], free[1], connectivity=4)
    assert plan_cells(grid, free[0], free[1], corner_cutting=True).cost == pytest.approx(SQRT2)


def test_start_equals_goal_gives_one_cell() -> None:
    grid = OccupancyGrid.from_ascii("...\n...")
    path = plan_cells(grid, (1, 1), (1, 1))
    assert path.cost == 0.0 and len(path.cells) == 1
    world = plan(grid, (1.2, 1.2), (1.8, 1.7))
    assert world.cost == 0.0
    np.testing.assert_allclose(world.points, [(1.2, 1.2), (1.8, 1.7)])


def test_repeated_queries_on_one_grid_are_independent() -> None:
    occ = np.random.default_rng(3).random((30, 30)) < 0.25
    occ[0, 0] = False
    grid = OccupancyGrid(occ)
    costs = oracle_costs(occ, (0, 0))
    goals = [tuple(g) for g in np.argwhere(np.isfinite(costs))[::37]]
    for _ in range(2):
        for goal in goals:
            assert plan_cells(grid, (0, 0), goal).cost == pytest.approx(costs[goal])
    other = OccupancyGrid(np.zeros((7, 9), bool))
    assert plan_cells(other, (0, 0), (6, 8)).cost == pytest.approx(6 * SQRT2 + 2)


# ----------------------------------------------------------------- (5) errors
@pytest.fixture()
def open_grid() -> OccupancyGrid:
    return OccupancyGrid.from_ascii(".....\n..#..\n.....")


def test_out_of_bounds(open_grid) -> None:
    with pytest.raises(OutOfBounds, match=r"start cell \(-1, 0\)"):
        plan_cells(open_grid, (-1, 0), (0, 0))
    with pytest.raises(OutOfBounds, match=r"goal cell \(0, 5\)"):
        plan_cells(open_grid, (0, 0), (0, 5))
    with pytest.raises(OutOfBounds, match=r"goal \(5.5, 1\)"):
        plan(open_grid, (0.5, 0.5), (5.5, 1.0))
    with pytest.raises(OutOfBounds, match=r"start \(0.5, -0.1\)"):
        plan(open_grid, (0.5, -0.1), (1.5, 1.5))


def test_start_or_goal_in_obstacle(open_grid) -> None:
    with pytest.raises(StartOccupied, match=r"start cell \(1, 2\)"):
        plan_cells(open_grid, (1, 2), (0, 0))
    with pytest.raises(GoalOccupied, match=r"goal \(2.5, 1.5\)"):
        plan(open_grid, (0.5, 0.5), (2.5, 1.5))
    with pytest.raises(StartOccupied):
        plan_cells(open_grid, (1, 2), (0, 0), robot_radius=1.0)


def test_unreachable_goal_raises_on_big_grid() -> None:
    occ = np.zeros((400, 400), dtype=bool)
    occ[:, 200] = True
    grid = OccupancyGrid(occ)
    for planner in sorted(GRID_PLANNERS):
        with pytest.raises(NoPathFound, match=r"no path from start cell \(0, 0\)"):
            plan_cells(grid, (0, 0), (399, 399), planner=planner)


@pytest.mark.parametrize(
    ("kwargs", "field", "value"),
    [
        ({"weight": -1.0}, "weight", "-1.0"),
        ({"weight": math.nan}, "weight", "nan"),
        ({"weight": math.inf}, "weight", "inf"),
        ({"weight": "x"}, "weight", "'x'"),
        ({"robot_radius": -0.5}, "robot_radius", "-0.5"),
        ({"robot_radius": math.nan}, "robot_radius", "nan"),
        ({"connectivity": 6}, "connectivity", "6"),
        ({"connectivity": True}, "connectivity", "True"),
        ({"corner_cutting": "yes"}, "corner_cutting", "'yes'"),
        ({"planner": "rrt"}, "planner", "'rrt'"),
    ],
)
def test_config_errors_name_field_and_value(open_grid, kwargs, field, value) -> None:
    with pytest.raises(ConfigError) as info:
        plan(open_grid, (0.5, 0.5), (4.5, 2.5), **kwargs)
    msg = str(info.value)
    assert field in msg and value in msg
    with pytest.raises(ConfigError):
        plan_cells(open_grid, (0, 0), (2, 4), **kwargs)


@pytest.mark.parametrize(
    ("start", "goal", "field"),
    [((0.5,), (1.5, 1.5), "start"), ((0.5, 0.5), (math.nan, 1.0), "goal")],
)
def test_bad_points_are_config_errors(open_grid, start, goal, field) -> None:
    with pytest.raises(ConfigError, match=field):
        plan(open_grid, start, goal)


def test_bad_cells_are_config_errors(open_grid) -> None:
    with pytest.raises(ConfigError, match="start_cell"):
        plan_cells(open_grid, (0.5, 1.0), (0, 0))
    with pytest.raises(ConfigError, match="goal_cell"):
        plan_cells(open_grid, (0, 0), (1, 2, 3))


def test_grid_planner_from_options() -> None:
    assert grid_planner("dijkstra").weight == 0.0
    assert grid_planner("astar", weight=2.0).weight == 2.0
    for name, cls in GRID_PLANNERS.items():
        assert cls().name == name


# ----------------------------------------------------------------- (6) inflation zone
def test_robot_radius_matches_csgraph_on_inflated_grid() -> None:
    occ = np.random.default_rng(11).random((40, 40)) < 0.08
    grid = OccupancyGrid(occ, resolution=0.5)
    inflated = grid.inflated(0.6).occupied
    free = np.argwhere(~inflated)
    start = tuple(int(v) for v in free[0])
    costs = oracle_costs(inflated, start, resolution=0.5)
    goal = tuple(
        int(v)
        for v in free[np.argmax(np.where(np.isfinite(costs), costs, -1)[free[:, 0], free[:, 1]])]
    )
    path = plan_cells(grid, start, goal, robot_radius=0.6)
    assert path.cost == pytest.approx(costs[goal])
    assert path.notes == ()
    check_path(grid, path, start, goal, robot_radius=0.6)


ESCAPE, FREE, APPROACH = range(3)


def zone_oracle(
    grid: OccupancyGrid,
    radius: float,
    start: tuple[int, int],
    goal: tuple[int, int],
    connectivity: int = 8,
    corner_cutting: bool = False,
) -> float:
    """Optimal cost under the inflation-zone rule, on an explicit (cell, phase) csgraph.

    Phases: escape (zone cells, each step up the clearance or out to a free cell), free (cells
    free in the inflated grid), approach (zone cells, each step down the clearance), with
    escape -> approach allowed down the clearance. Diagonal side cells are checked against the
    inflated grid for free -> free steps, against the raw grid otherwise.
    """
    occ = grid.occupied
    inflated = grid.inflated(radius).occupied
    zone = inflated & ~occ
    clear = grid.distance_field()
    rows, cols = occ.shape
    n = rows * cols
    moves = [(1, 0), (-1, 0), (0, 1), (0, -1)]
    if connectivity == 8:
        moves += [(1, 1), (1, -1), (-1, 1), (-1, -1)]

    def allowed(pu: int, pv: int, u: tuple[int, int], v: tuple[int, int]) -> bool:
        up, down = clear[v] > clear[u], clear[v] < clear[u]
        return {
            (ESCAPE, ESCAPE): zone[u] and zone[v] and up,
            (ESCAPE, FREE): zone[u] and not inflated[v],
            (ESCAPE, APPROACH): zone[u] and zone[v] and down,
            (FREE, FREE): not inflated[u] and not inflated[v],
            (FREE, APPROACH): not inflated[u] and zone[v],
            (APPROACH, APPROACH): zone[u] and zone[v] and down,
        }.get((pu, pv), False)

    src, dst, wts = [], [], []
    for r in range(rows):
        for c in range(cols):
            for dr, dc in moves:
                v = (r + dr, c + dc)
                if not (0 <= v[0] < rows and 0 <= v[1] < cols):
                    continue
                diagonal = dr != 0 and dc != 0
                for pu in range(3):
                    for pv in range(3):
                        if not allowed(pu, pv, (r, c), v):
                            continue
                        sides = inflated if pu == pv == FREE else occ
                        if diagonal and not corner_cutting and (sides[v[0], c] or sides[r, v[1]]):
                            continue
                        src.append(pu * n + r * cols + c)
                        dst.append(pv * n + v[0] * cols + v[1])
                        wts.append(grid.resolution * (SQRT2 if diagonal else 1.0))
    graph = coo_matrix((wts, (src, dst)), shape=(3 * n, 3 * n)).tocsr()
    source = (ESCAPE if zone[start] else FREE) * n + start[0] * cols + start[1]
    dist = cs_dijkstra(graph, directed=True, indices=source)
    return float(dist[np.arange(3) * n + goal[0] * cols + goal[1]].min())


def check_zone_path(
    grid: OccupancyGrid,
    path,
    start: tuple[int, int],
    goal: tuple[int, int],
    radius: float,
    connectivity: int = 8,
    corner_cutting: bool = False,
) -> None:
    """The zone contract: strictly rising escape prefix, strictly falling approach suffix, every
    cell in between free in the inflated grid; adjacency, corners, cost = step sum."""
    cells = [tuple(int(v) for v in c) for c in path.cells]
    assert cells[0] == start and cells[-1] == goal
    inflated = grid.inflated(radius).occupied
    zone = inflated & ~grid.occupied
    clear = grid.distance_field()
    in_zone = [bool(zone[c]) for c in cells]
    k = in_zone.index(False) if not all(in_zone) else len(cells)
    m = in_zone[::-1].index(False) if not all(in_zone) else 0
    head, tail = cells[:k], cells[len(cells) - m :]
    if all(in_zone):  # both in the zone and the path never leaves it: up, then down
        top = int(np.argmax([clear[c] for c in cells]))
        head, tail = cells[: top + 1], cells[top:]
    assert all(clear[b] > clear[a] for a, b in zip(head, head[1:], strict=False))
    assert all(clear[b] < clear[a] for a, b in zip(tail, tail[1:], strict=False))
    assert not any(inflated[c] for c in cells[k : len(cells) - m])
    total = 0.0
    for a, b in zip(cells, cells[1:], strict=False):
        dr, dc = abs(b[0] - a[0]), abs(b[1] - a[1])
        assert (max(dr, dc) == 1) if connectivity == 8 else (dr + dc == 1), (a, b)
        sides = grid.occupied if zone[a] or zone[b] else inflated
        if dr and dc and not corner_cutting:
            assert not sides[b[0], a[1]] and not sides[a[0], b[1]], ("corner cut", a, b)
        total += grid.resolution * (SQRT2 if dr and dc else 1.0)
    assert path.cost == pytest.approx(total, rel=1e-12, abs=1e-12)
    assert path.expanded >= 1 and path.explored.shape == (0, 2)
    names = [n for n, c in (("start", start), ("goal", goal)) if zone[c] and start != goal]
    notes = list(path.notes)
    if path.planner == "jps" and names:  # JPS hands zone queries to A*, and says so
        assert "this query was searched with A* (weight 1) on it" in notes.pop()
    assert len(notes) == len(names)
    for note, name in zip(notes, names, strict=True):
        assert note.startswith(name) and "inside the inflation radius" in note
    if zone[start] and not all(in_zone):
        assert f"leaves it along {k} step" in path.notes[0]


@st.composite
def zone_queries(draw: st.DrawFn) -> tuple[OccupancyGrid, float, tuple, tuple]:
    """A small random grid, a robot radius, and a start and/or goal inside the inflation zone."""
    rows, cols = draw(st.integers(2, 12)), draw(st.integers(2, 12))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    occ = rng.random((rows, cols)) < draw(st.floats(0.02, 0.25))
    occ[draw(st.integers(0, rows - 1)), draw(st.integers(0, cols - 1))] = True
    resolution = draw(st.sampled_from([1.0, 0.5]))
    radius = resolution * draw(st.sampled_from([1.0, 1.5, 2.0, 2.9]))
    grid = OccupancyGrid(occ, resolution=resolution)
    inflated = grid.inflated(radius).occupied
    assume((inflated & ~occ).any())

    def cells(mask: np.ndarray) -> list[tuple[int, int]]:
        return [tuple(int(v) for v in c) for c in np.argwhere(mask)]

    zone = cells(inflated & ~occ)
    other = cells(~inflated) or cells(~occ)  # outside the zone if there is such a cell
    which = draw(st.sampled_from(["start", "goal", "both"]))
    start = draw(st.sampled_from(zone if which != "goal" else other))
    goal = draw(st.sampled_from(zone if which != "start" else other))
    return grid, radius, start, goal


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(query=zone_queries(), model=st.sampled_from(MODELS))
def test_zone_cost_matches_product_graph_oracle(query, model) -> None:
    grid, radius, start, goal = query
    connectivity, corner_cutting = model
    kw = {"robot_radius": radius, "connectivity": connectivity, "corner_cutting": corner_cutting}
    best = zone_oracle(grid, radius, start, goal, connectivity, corner_cutting)
    for planner, weight in (("dijkstra", 0.0), ("astar", 1.0), ("astar", 1.5), ("astar", 3.0)):
        if not np.isfinite(best):
            with pytest.raises(NoPathFound):
                plan_cells(grid, start, goal, planner=planner, weight=weight, **kw)
            continue
        path = plan_cells(grid, start, goal, planner=planner, weight=weight, **kw)
        if weight <= 1.0:
            assert path.cost == pytest.approx(best, abs=1e-9)
        else:
            assert best - 1e-9 <= path.cost <= weight * best + 1e-9
        check_zone_path(grid, path, start, goal, radius, connectivity, corner_cutting)


def test_zone_queries_on_a_larger_grid_match_oracle_and_reuse_buffers() -> None:
    rng = np.random.default_rng(4)
    grid = OccupancyGrid(rng.random((24, 32)) < 0.06, resolution=0.5)
    radius = 0.8
    inflated = grid.inflated(radius).occupied
    zone = np.argwhere(inflated & ~grid.occupied)
    free = np.argwhere(~inflated)
    plain = oracle_costs(inflated, tuple(free[0]), resolution=0.5)
    for i in range(12):  # zone queries interleaved with plain ones on the same grid
        start = tuple(int(v) for v in zone[rng.integers(len(zone))])
        goal = tuple(int(v) for v in (zone if i % 2 else free)[rng.integers(len(free) // 4)])
        best = zone_oracle(grid, radius, start, goal)
        for planner in ("astar", "dijkstra"):
            if np.isfinite(best):
                path = plan_cells(grid, start, goal, planner=planner, robot_radius=radius)
                assert path.cost == pytest.approx(best, abs=1e-9)
                check_zone_path(grid, path, start, goal, radius)
            else:
                with pytest.raises(NoPathFound):
                    plan_cells(grid, start, goal, planner=planner, robot_radius=radius)
        target = tuple(int(v) for v in free[rng.integers(len(free))])
        if np.isfinite(plain[target]):
            path = plan_cells(grid, tuple(free[0]), target, robot_radius=radius)
            assert path.cost == pytest.approx(plain[target]) and path.notes == ()


def _wall_grid() -> OccupancyGrid:
    occ = np.zeros((6, 15), dtype=bool)
    occ[0] = True  # a long wall along the bottom row: clearance = row index
    return OccupancyGrid(occ)


@pytest.mark.parametrize("planner", sorted(GRID_PLANNERS))
def test_zone_cheapest_exit_is_diagonal_not_steepest(planner) -> None:
    # start next to the wall, goal along it outside the zone (robot_radius 2: rows 1, 2 in the
    # zone). Straight up is as steep as diagonally up, but only the diagonals are on the way:
    # the greedy ascent went (1, 2) -> (2, 2) -> (3, 2) then 10 cells along (cost 12).
    grid = _wall_grid()
    path = plan_cells(grid, (1, 2), (3, 12), planner=planner, robot_radius=2.0)
    assert path.cost == pytest.approx(8 + 2 * SQRT2)
    assert [tuple(c) for c in path.cells] == [(1, 2), (2, 3)] + [(3, c) for c in range(4, 13)]
    assert path.notes[:1] == (
        "start cell (1, 2) is inside the inflation radius (clearance 1.00 m <= robot_radius 2 m); "
        "the path leaves it along 2 steps of increasing clearance",
    )
    check_zone_path(grid, path, (1, 2), (3, 12), 2.0)
    if refuses(planner, 4):
        return
    four = plan_cells(grid, (1, 2), (3, 12), planner=planner, robot_radius=2.0, connectivity=4)
    assert four.cost == pytest.approx(12.0)


@pytest.mark.parametrize("planner", sorted(GRID_PLANNERS))
def test_zone_start_and_goal_along_a_wall(planner) -> None:
    grid = _wall_grid()
    # no sideways step inside the zone: up two rows, along, down two rows
    path = plan_cells(grid, (1, 2), (1, 12), planner=planner, robot_radius=2.0)
    assert path.cost == pytest.approx(6 + 4 * SQRT2)
    assert [tuple(c) for c in path.cells] == (
        [(1, 2), (2, 3)] + [(3, c) for c in range(4, 11)] + [(2, 11), (1, 12)]
    )
    assert "leaves it along 2 steps" in path.notes[0]
    assert path.notes[1].startswith("goal cell (1, 12)")
    assert "reaches it along 2 steps of decreasing clearance" in path.notes[1]
    # close enough to stay in the zone: one step up, one step down
    near = plan_cells(grid, (1, 2), (1, 4), planner=planner, robot_radius=2.0)
    assert near.cost == pytest.approx(2 * SQRT2)
    assert [tuple(c) for c in near.cells] == [(1, 2), (2, 3), (1, 4)]
    assert "climbs 1 step of increasing clearance, then descends" in near.notes[0]
    assert "reaches it along 1 step of decreasing clearance" in near.notes[1]
    check_zone_path(grid, near, (1, 2), (1, 4), 2.0)
    # side by side on one row: not sideways (cost 1) but up, then diagonally down
    side = plan_cells(grid, (1, 2), (1, 3), planner=planner, robot_radius=2.0)
    assert side.cost == pytest.approx(1 + SQRT2)
    assert len(side.cells) == 3 and side.cells[1][0] == 2
    check_zone_path(grid, side, (1, 2), (1, 3), 2.0)


def test_zone_goal_reached_from_outside_and_world_points() -> None:
    occ = np.zeros((15, 15), dtype=bool)
    occ[7, 7] = True
    grid = OccupancyGrid(occ, resolution=0.5, origin=(1.0, 2.0))
    path = plan(grid, (1.2, 2.2), (4.75, 5.25), robot_radius=1.25)  # goal cell (6, 7)
    assert tuple(path.cells[-1]) == (6, 7)
    np.testing.assert_allclose(path.points[-1], (4.75, 5.25))
    assert path.cost == pytest.approx(zone_oracle(grid, 1.25, (0, 0), (6, 7)))
    check_zone_path(grid, path, (0, 0), (6, 7), 1.25)
    assert path.notes[0].startswith("goal (4.75, 5.25) (cell (6, 7)) is inside")
    assert "clearance 0.50 m <= robot_radius 1.25 m" in path.notes[0]


def test_zone_start_equals_goal_and_notes_absent_without_radius() -> None:
    grid = _wall_grid()
    same = plan_cells(grid, (1, 4), (1, 4), robot_radius=2.0)
    assert same.cost == 0.0 and len(same.cells) == 1 and same.notes == ()
    assert plan_cells(grid, (1, 2), (1, 12)).notes == ()


def test_inflation_zone_start_boxed_in_raises_no_path() -> None:
    occ = np.zeros((9, 9), dtype=bool)
    occ[2, 2:7] = occ[6, 2:7] = occ[2:7, 2] = occ[2:7, 6] = True
    grid = OccupancyGrid(occ)
    with pytest.raises(NoPathFound, match="not connected"):
        plan_cells(grid, (3, 3), (0, 0), robot_radius=1.5)  # leaves its zone, still boxed in


CORRIDOR = "#######\n.......\n#######\n.......\n.......\n......."


@pytest.mark.parametrize("planner", sorted(GRID_PLANNERS))
def test_inflation_zone_narrow_corridor_cannot_be_left_or_entered(planner) -> None:
    # row 4 is a corridor one cell wide: every cell has clearance 1 = robot_radius
    grid = OccupancyGrid.from_ascii(CORRIDOR)
    with pytest.raises(
        NoPathFound,
        match=r"start cell \(4, 3\) is inside the inflation radius \(clearance 1.00 m <= "
        r"robot_radius 1 m\) and cannot leave it without getting closer to obstacles",
    ):
        plan_cells(grid, (4, 3), (0, 0), planner=planner, robot_radius=1.0)
    with pytest.raises(NoPathFound, match=r"goal cell \(4, 3\) is inside .* cannot be reached"):
        plan_cells(grid, (0, 0), (4, 3), planner=planner, robot_radius=1.0)
    with pytest.raises(NoPathFound, match=r"start cell \(4, 0\) .* cannot leave it"):
        plan_cells(grid, (4, 0), (4, 3), planner=planner, robot_radius=1.0)
    assert plan_cells(grid, (4, 3), (4, 0), planner=planner).cost == pytest.approx(3.0)


# ----------------------------------------------------------------- (4) MovingAI
SMALL_MAP_CELLS = 60_000
SAMPLE = 40


def _sample(problems: list[MovingAIProblem], cells: int) -> list[MovingAIProblem]:
    """All problems of small maps; for big ones every k-th row plus the last (longest) rows."""
    if cells <= SMALL_MAP_CELLS:
        return problems
    k = max(1, len(problems) // SAMPLE)
    picked = problems[::k] + problems[-5:]
    return list({id(p): p for p in picked}.values())


def test_movingai_optimal_lengths(shared_data: Path) -> None:
    root = shared_data / "movingai"
    maps = sorted(p for p in root.rglob("*.map") if p.with_name(p.name + ".scen").is_file())
    if not maps:
        pytest.skip(f"no .map with .map.scen under {root}")
    failures: list[str] = []
    checked = 0
    for map_path in maps:
        grid = load_map(map_path)
        problems = load_scenarios(map_path.with_name(map_path.name + ".scen"))
        for p in _sample(problems, grid.rows * grid.cols):
            assert (p.width, p.height) == (grid.cols, grid.rows)
            path = plan_cells(grid, p.start_cell, p.goal_cell)
            checked += 1
            if abs(path.cost - p.optimal_length) > 1e-2:
                failures.append(f"{map_path.name} {p}: got {path.cost:.5f}")
    assert not failures, "\n".join(failures[:20])
    assert checked > 0


def test_movingai_dijkstra_agrees_on_a_sample(shared_data: Path) -> None:
    map_path = shared_data / "movingai" / "dao" / "den312d.map"
    if not map_path.is_file():
        pytest.skip(f"{map_path} not found")
    grid = load_map(map_path)
    for p in load_scenarios(str(map_path) + ".scen")[::25]:
        path = plan_cells(grid, p.start_cell, p.goal_cell, planner="dijkstra")
        assert path.cost == pytest.approx(p.optimal_length, abs=1e-2)


def test_movingai_all_maps_load(shared_data: Path) -> None:
    for map_path in sorted((shared_data / "movingai").rglob("*.map")):
        grid = load_map(map_path)
        header = map_path.read_text().splitlines()[:3]
        assert header[1].split() == ["height", str(grid.rows)]
        assert header[2].split() == ["width", str(grid.cols)]


# ----------------------------------------------------------------- MovingAI loader
TINY_MAP = "type octile\nheight 3\nwidth 4\nmap\n@..T\n.GS.\nOW..\n"


def _write(tmp_path: Path, name: str, text: str) -> Path:
    p = tmp_path / name
    p.write_bytes(text.encode("ascii"))
    return p


@pytest.mark.parametrize(
    "text",
    [
        TINY_MAP,
        TINY_MAP.replace("\n", "\r\n"),
        TINY_MAP.rstrip("\n"),
        TINY_MAP.replace("\n", "\r\n").rstrip("\r\n"),
    ],
    ids=["lf", "crlf", "lf-no-final-newline", "crlf-no-final-newline"],
)
def test_load_map_layout(tmp_path, text) -> None:
    grid = load_map(_write(tmp_path, "tiny.map", text))
    assert grid.shape == (3, 4) and grid.resolution == 1.0 and grid.origin == (0.0, 0.0)
    expected_top_first = [
        [True, False, False, True],
        [False, False, False, False],
        [True, True, False, False],
    ]
    np.testing.assert_array_equal(grid.occupied, np.array(expected_top_first)[::-1])
    assert grid.occupied[2, 0] and grid.occupied[0, 1] and not grid.occupied[1, 1]


def test_load_map_reads_real_crlf_file(shared_data: Path) -> None:
    p = shared_data / "movingai" / "street" / "Boston_0_512.map"
    if not p.is_file():
        pytest.skip(f"{p} not found")
    assert b"\r\n" in p.read_bytes()[:40]
    assert load_map(p).shape == (512, 512)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("type grid\nheight 1\nwidth 1\nmap\n.\n", r"line 1 must be 'type octile'"),
        ("", r"line 1 must be 'type octile'"),
        ("type octile\nwidth 1\nheight 1\nmap\n.\n", r"line 2 must be 'height"),
        ("type octile\nheight x\nwidth 1\nmap\n.\n", r"line 2 must be 'height"),
        ("type octile\nheight 0\nwidth 1\nmap\n.\n", r"line 2: height must be > 0"),
        ("type octile\nheight 1\nwidth -3\nmap\n.\n", r"line 3 must be 'width"),
        ("type octile\nheight 1\nwidth 1\nmaps\n.\n", r"line 4 must be 'map'"),
        ("type octile\nheight 2\nwidth 2\nmap\n..\n", r"expected 2 map rows.*found 1"),
        ("type octile\nheight 1\nwidth 2\nmap\n..\n..\n", r"expected 1 map rows.*found 2"),
        ("type octile\nheight 2\nwidth 3\nmap\n...\n..\n", r"line 6 has 2 characters, expected"),
        ("type octile\nheight 2\nwidth 2\nmap\n..\n.x\n", r"line 6, column 2: unknown character"),
        ("type octile\nheight 100000\nwidth 100000\nmap\n", r"exceeds the limit"),
    ],
)
def test_load_map_errors(tmp_path, text, match) -> None:
    p = _write(tmp_path, "bad.map", text)
    with pytest.raises(MapError, match=match) as info:
        load_map(p)
    assert "bad.map" in str(info.value)


def test_load_map_missing_file(tmp_path) -> None:
    with pytest.raises(MapError, match="nope.map"):
        load_map(tmp_path / "nope.map")


SCEN = (
    "version 1\n"
    "0\ttiny.map\t4\t3\t1\t1\t2\t1\t1.00000000\n"
    "1\ttiny.map\t4\t3\t3\t2\t3\t2\t0\n"
    "2\ttiny.map\t4\t3\t2\t2\t1\t0\t2.41421\n"
)


@pytest.mark.parametrize("crlf", [False, True])
@pytest.mark.parametrize("final_newline", [True, False])
def test_load_scenarios(tmp_path, crlf, final_newline) -> None:
    text = SCEN if final_newline else SCEN.rstrip("\n")
    if crlf:
        text = text.replace("\n", "\r\n")
    probs = load_scenarios(_write(tmp_path, "tiny.map.scen", text))
    assert len(probs) == 3
    p0, p1, p2 = probs
    assert (p0.bucket, p0.map_name, p0.width, p0.height) == (0, "tiny.map", 4, 3)
    assert p0.start_xy == (1, 1) and p0.goal_xy == (2, 1)
    assert p0.start_cell == (1, 1) and p0.goal_cell == (1, 2)
    assert p1.start_xy == p1.goal_xy and p1.optimal_length == 0.0
    assert p2.start_cell == (0, 2) and p2.goal_cell == (2, 1)
    with pytest.raises(AttributeError):
        p0.bucket = 5  # frozen


def test_scenarios_solve_tiny_map(tmp_path) -> None:
    grid = load_map(_write(tmp_path, "tiny.map", TINY_MAP))
    for p in load_scenarios(_write(tmp_path, "tiny.map.scen", SCEN)):
        path = plan_cells(grid, p.start_cell, p.goal_cell)
        assert path.cost == pytest.approx(p.optimal_length, abs=1e-2)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("version 2\n", r"line 1 must be 'version 1'"),
        ("", r"line 1 must be 'version 1'"),
        ("version 1\n0\tm.map\t4\t3\t1\t1\t2\t1\n", r"line 2 has 8 tab-separated fields"),
        ("version 1\n0 m.map 4 3 1 1 2 1 1.0\n", r"line 2 has 1 tab-separated fields"),
        (
            "version 1\n0\tm.map\t4\t3\t1\t1\t2\t1\t1\n0\tm.map\t4\t3\ta\t1\t2\t1\t1\n",
            r"line 3: start_x must be an integer, got 'a'",
        ),
        ("version 1\n0\tm.map\t4\t3\t1\t1\t2\t1\tfast\n", r"line 2: optimal_length"),
        ("version 1\n0\tm.map\t4\t3\t1\t1\t2\t1\tnan\n", r"line 2: optimal_length"),
        ("version 1\n0\tm.map\t4\t3\t4\t1\t2\t1\t1\n", r"line 2: start_x = 4 is outside 0..3"),
        ("version 1\n0\tm.map\t4\t3\t1\t1\t2\t3\t1\n", r"line 2: goal_y = 3 is outside 0..2"),
        ("version 1\n0\tm.map\t4\t3\t-1\t1\t2\t1\t1\n", r"line 2: start_x must be >= 0"),
    ],
)
def test_load_scenarios_errors(tmp_path, text, match) -> None:
    p = _write(tmp_path, "bad.map.scen", text)
    with pytest.raises(MapError, match=match) as info:
        load_scenarios(p)
    assert "bad.map.scen" in str(info.value)
