"""Graded-cost planning (``cost_weight > 0``) checked against an independent csgraph oracle.

The oracle rebuilds everything from the raw occupancy with its own code: the obstacle distance
(``scipy.ndimage.distance_transform_edt``), the ROS inflation-layer cost
``floor(252 exp(-k (d - r)))`` for ``r < d <= inflation_radius``, the blocked cells
(``d <= r``), and the edge weight ``L (1 + w (c_u + c_v) / (2 neutral))`` of every allowed
move, then runs ``scipy.sparse.csgraph.dijkstra``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra as cs_dijkstra

from groundnav.errors import ConfigError
from groundnav.grid import OccupancyGrid
from groundnav.planning import AStar, Dijkstra, make_planner, plan_cells
from groundnav.planning._search import search
from groundnav.scenarios.scenario import get_scenario

SQRT2 = math.sqrt(2.0)


def oracle_cell_costs(occ, resolution, inscribed, inflation, k):
    """(blocked, cost 0..252 per free cell) of the raw grid, from scratch."""
    d = ndimage.distance_transform_edt(~occ, sampling=resolution)
    cost = np.where(d <= inflation, np.floor(252.0 * np.exp(-k * (d - inscribed))), 0.0)
    blocked = occ | (d <= inscribed + 1e-9)
    return blocked, np.where(blocked, 0.0, cost)


def oracle_graph(blocked, cost, resolution, weight, neutral, connectivity=8,
                 corner_cutting=False):
    rows, cols = blocked.shape
    moves = [(1, 0), (-1, 0), (0, 1), (0, -1)]
    if connectivity == 8:
        moves += [(1, 1), (1, -1), (-1, 1), (-1, -1)]
    src, dst, wts = [], [], []
    for r in range(rows):
        for c in range(cols):
            if blocked[r, c]:
                continue
            for dr, dc in moves:
                nr, nc = r + dr, c + dc
                if not (0 <= nr < rows and 0 <= nc < cols) or blocked[nr, nc]:
                    continue
                diagonal = dr != 0 and dc != 0
                if diagonal and not corner_cutting and (blocked[nr, c] or blocked[r, nc]):
                    continue
                length = resolution * (SQRT2 if diagonal else 1.0)
                src.append(r * cols + c)
                dst.append(nr * cols + nc)
                wts.append(length * (1.0 + weight * (cost[r, c] + cost[nr, nc]) / (2 * neutral)))
    n = rows * cols
    return coo_matrix((wts, (src, dst)), shape=(n, n)).tocsr()


def path_weighted_cost(cells, cost, resolution, weight, neutral):
    total = 0.0
    for a, b in zip(cells[:-1], cells[1:], strict=True):
        diagonal = a[0] != b[0] and a[1] != b[1]
        length = resolution * (SQRT2 if diagonal else 1.0)
        total += length * (1.0 + weight * (cost[tuple(a)] + cost[tuple(b)]) / (2 * neutral))
    return total


def path_length(cells, resolution):
    d = np.abs(np.diff(np.asarray(cells), axis=0))
    diagonal = np.count_nonzero((d[:, 0] > 0) & (d[:, 1] > 0))
    return resolution * (len(d) - diagonal + SQRT2 * diagonal)


@pytest.mark.parametrize(("connectivity", "corner_cutting"), [(8, False), (8, True), (4, False)])
@pytest.mark.parametrize(("cost_weight", "neutral"), [(3.0, 50.0), (1.0, 252.0), (40.0, 50.0)])
def test_weighted_costs_match_csgraph_oracle(connectivity, corner_cutting, cost_weight,
                                             neutral) -> None:
    rng = np.random.default_rng(3)
    occ = rng.random((40, 50)) < 0.12
    res, radius, inflation, k = 0.1, 0.15, 0.8, 3.0
    blocked, cost = oracle_cell_costs(occ, res, radius, inflation, k)
    graph = oracle_graph(blocked, cost, res, cost_weight, neutral, connectivity, corner_cutting)
    free = np.argwhere(~blocked)
    start = tuple(int(v) for v in free[0])
    dist = cs_dijkstra(graph, directed=True, indices=start[0] * 50 + start[1]).reshape(40, 50)
    reachable = np.argwhere(np.isfinite(dist))
    goals = reachable[rng.choice(len(reachable), size=8, replace=False)]
    grid = OccupancyGrid(occ, resolution=res)
    opts = {"robot_radius": radius, "connectivity": connectivity,
            "corner_cutting": corner_cutting, "cost_weight": cost_weight,
            "neutral_cost": neutral, "inflation_radius": inflation, "cost_scaling_factor": k}
    for goal in map(tuple, goals):
        best = dist[goal]
        for planner, weight in (("astar", 1.0), ("dijkstra", 0.0), ("astar", 2.0)):
            p = plan_cells(grid, start, goal, planner=planner, weight=weight, **opts)
            cells = np.asarray(p.cells)
            assert not blocked[cells[:, 0], cells[:, 1]].any()
            # the reported numbers describe the returned path, by the oracle's own sums
            assert p.weighted_cost == pytest.approx(
                path_weighted_cost(cells, cost, res, cost_weight, neutral), rel=1e-9, abs=1e-12)
            assert p.cost == pytest.approx(path_length(cells, res), rel=1e-12, abs=1e-12)
            if weight <= 1.0:
                assert p.weighted_cost == pytest.approx(best, rel=1e-9, abs=1e-12)
            else:
                assert best - 1e-9 <= p.weighted_cost <= weight * best + 1e-9


def test_kernel_all_cells_weighted_costs_match_oracle() -> None:
    occ = np.random.default_rng(11).random((25, 30)) < 0.25
    occ[3, 4] = False
    rng = np.random.default_rng(12)
    penalty = rng.uniform(0.0, 5.0, size=occ.shape)
    rows, cols = occ.shape
    # the oracle's penalty form: a step costs L (1 + (p_u + p_v) / 2)
    graph = oracle_graph(occ, penalty, 0.5, 1.0, 1.0)
    dist = cs_dijkstra(graph, directed=True, indices=3 * cols + 4)
    res = search(occ.ravel(), rows, cols, 3 * cols + 4, -1, 0.0, 8, False, 0.5, full=True,
                 penalty=penalty)
    np.testing.assert_allclose(res.costs, dist, rtol=1e-12, atol=1e-12)


def test_cost_weight_zero_is_the_plain_planner() -> None:
    occ = np.random.default_rng(4).random((60, 60)) < 0.2
    labels, _ = ndimage.label(~occ)  # 4-connected: connected under every move model
    cells = np.argwhere(labels == np.bincount(labels[labels > 0]).argmax())
    s, g = tuple(cells[0]), tuple(cells[-1])
    grid = OccupancyGrid(occ, resolution=0.2)
    for planner in ("astar", "dijkstra"):
        plain = plan_cells(grid, s, g, planner=planner)
        zero = plan_cells(grid, s, g, planner=planner, cost_weight=0.0,
                          inflation_radius=3.0, neutral_cost=7.0)
        assert zero.cost == plain.cost == plain.weighted_cost == zero.weighted_cost
        assert zero.expanded == plain.expanded
        np.testing.assert_array_equal(zero.cells, plain.cells)


def corridor() -> OccupancyGrid:
    """A 12 m x 3 m corridor at 0.1 m, walls one cell thick on every side."""
    occ = np.zeros((32, 122), dtype=bool)
    occ[0, :] = occ[-1, :] = occ[:, 0] = occ[:, -1] = True
    return OccupancyGrid(occ, resolution=0.1)


@pytest.mark.parametrize("planner", ["astar", "dijkstra"])
def test_cost_weight_keeps_clearance_in_a_corridor(planner) -> None:
    grid = corridor()
    start, goal = (0.5, 0.55), (11.5, 0.55)  # both 0.5 m above the bottom wall's centre line
    kw = {"planner": planner, "robot_radius": 0.3, "inflation_radius": 1.5}
    from groundnav.planning import plan

    short = plan(grid, start, goal, **kw)
    graded = plan(grid, start, goal, cost_weight=3.0, **kw)
    clear = grid.distance_field()
    c_short = clear[short.cells[:, 0], short.cells[:, 1]]
    c_graded = clear[graded.cells[:, 0], graded.cells[:, 1]]
    middle = slice(len(graded.cells) // 3, 2 * len(graded.cells) // 3)
    # the shortest path runs straight along the wall; the graded one moves to the middle
    assert c_short.max() == pytest.approx(0.5)
    assert c_graded[middle].min() >= 1.0
    assert graded.cost > short.cost and graded.cost == pytest.approx(
        path_length(graded.cells, 0.1))
    # optimal for the combined cost: cheaper than the shortest path under the same weights
    _, cost = oracle_cell_costs(np.asarray(grid.occupied), 0.1, 0.3, 1.5, 3.0)
    assert graded.weighted_cost < path_weighted_cost(short.cells, cost, 0.1, 3.0, 50.0)


def test_cost_options_are_validated_before_planning() -> None:
    with pytest.raises(ConfigError, match=r"^cost_weight must be finite"):
        AStar(cost_weight=float("nan"))
    with pytest.raises(ConfigError, match=r"^neutral_cost must be > 0"):
        Dijkstra(neutral_cost=0.0)
    with pytest.raises(ConfigError, match=r"^inflation_radius must be >= robot_radius \(0.6 m\)"):
        AStar(cost_weight=1.0, robot_radius=0.6)
    with pytest.raises(ConfigError, match=r"^record_explored must be True or False, got 1"):
        AStar(record_explored=1)
    assert AStar(robot_radius=0.6).inflation_radius == 0.55  # no cost: radius not checked


def test_scenario_cost_settings_reach_the_planner() -> None:
    sc = get_scenario("subgoal-12x12")
    graded = sc.with_overrides({"global_planner.cost_weight": 3.0,
                                "global_planner.inflation_radius": 1.5,
                                "global_planner.cost_scaling_factor": 2.0})
    p = make_planner("astar", graded)
    assert (p.cost_weight, p.inflation_radius, p.cost_scaling_factor) == (3.0, 1.5, 2.0)
    assert p.neutral_cost == 50.0 and not p.record_explored
    assert make_planner("dijkstra", sc).cost_weight == 0.0
    with pytest.raises(ConfigError, match=r"global_planner.inflation_radius must be >= the "
                                          r"planning radius 0.5 m"):
        sc.with_overrides({"global_planner.cost_weight": 1.0,
                           "global_planner.inflation_radius": 0.4})
    with pytest.raises(ConfigError, match=r"neutral_cost"):
        sc.with_overrides({"global_planner.neutral_cost": -1.0})


def test_plan_problem_of_a_scenario_keeps_its_cost_settings() -> None:
    from groundnav.experiments.planning import compare_planners, scenario_problem

    sc = get_scenario("subgoal-12x12")
    graded = sc.with_overrides({"global_planner.cost_weight": 5.0,
                                "global_planner.inflation_radius": 2.0})
    plain_problem, graded_problem = scenario_problem(sc), scenario_problem(graded)
    assert plain_problem.options == {}
    assert graded_problem.options["cost_weight"] == 5.0
    plain = compare_planners(plain_problem, [("astar", 1.0)]).paths[0]
    cost = compare_planners(graded_problem, [("astar", 1.0)]).paths[0]
    assert plain.weighted_cost == plain.cost
    assert cost.weighted_cost > cost.cost >= plain.cost
    assert cost.explored.shape == (0, 2)
    recorded = compare_planners(graded_problem, [("astar", 1.0)], record_explored=True).paths[0]
    assert len(recorded.explored) == recorded.expanded == cost.expanded


def test_prefer_clearance_moves_the_costmap_out_with_the_margin() -> None:
    from groundnav.navigation.build import known_map

    sc = get_scenario("subgoal-12x12").with_overrides({
        "global_planner.cost_weight": 2.0, "global_planner.inflation_radius": 1.0,
        "global_planner.inflation_margin": 0.3})
    planner = make_planner("astar", sc)
    grid, _, _ = known_map(sc)
    path = planner.plan(grid, sc.start[:2], sc.goal)
    wide = AStar(robot_radius=0.8, cost_weight=2.0, inflation_radius=1.3).plan(
        grid, sc.start[:2], sc.goal)
    assert path.weighted_cost == pytest.approx(wide.weighted_cost)
    np.testing.assert_array_equal(path.cells, wide.cells)
