"""Theta* and Lazy Theta*: exact line of sight, lengths against octile A* and against the true
Euclidean shortest path (a visibility-graph oracle written here), the shared planner contract."""

from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np
import pytest
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra as cs_dijkstra

from groundnav.errors import ConfigError, GoalOccupied, NoPathFound, OutOfBounds, StartOccupied
from groundnav.grid import OccupancyGrid
from groundnav.navigation.build import known_map
from groundnav.planning import AStar, LazyThetaStar, ThetaStar, grid_planner, make_planner, plan
from groundnav.scenarios import get_scenario

PLANNERS = [ThetaStar, LazyThetaStar]
# Theta* and Lazy Theta* are not optimal: their vertices are cell centres and parents are chosen
# greedily. The oracle below is the Euclidean shortest path that may touch the blocked squares'
# boundaries (an infimum: the planners' segments may not touch them). On 24 x 24 maps with 10 %
# of the cells blocked the measured ratio is 1.025 on average and 1.046 at worst (Theta*; Lazy
# Theta* 1.026 / 1.046; octile A* 1.071 / 1.088); on cluttered maps (22 % blocked, 16 x 16) the
# touching allowed to the oracle is worth more: 1.098 / 1.209 (A* 1.150 / 1.254).
ORACLE_MEAN_TOLERANCE = 1.04
ORACLE_MAX_TOLERANCE = 1.08


def random_grid(seed: int, rows: int = 24, cols: int = 24, density: float = 0.25) -> np.ndarray:
    rng = np.random.default_rng(seed)
    occ = rng.random((rows, cols)) < density
    occ[0, 0] = occ[-1, -1] = False
    return occ


# ------------------------------------------------------------------ independent checks
def touches_blocked(blocked: np.ndarray, a: np.ndarray, b: np.ndarray, eps: float = 1e-9) -> bool:
    """Whether segment a-b (cell units, x = col, y = row) touches any blocked cell's closed
    square (each grown by ``eps``): Liang-Barsky clipping against every blocked square."""
    r, c = np.nonzero(blocked)
    d = b - a
    lo = np.zeros(len(r))
    hi = np.ones(len(r))
    for axis, (low, high) in enumerate(((c, c + 1), (r, r + 1))):
        low = low - eps
        high = high + eps
        if d[axis] == 0:
            inside = (a[axis] >= low) & (a[axis] <= high)
            lo = np.where(inside, lo, 2.0)
            continue
        t1 = (low - a[axis]) / d[axis]
        t2 = (high - a[axis]) / d[axis]
        lo = np.maximum(lo, np.minimum(t1, t2))
        hi = np.minimum(hi, np.maximum(t1, t2))
    return bool((lo <= hi).any())


def segments_cell_units(grid: OccupancyGrid, points: np.ndarray) -> np.ndarray:
    return (np.asarray(points, dtype=float) - grid.origin) / grid.resolution


def assert_collision_free(grid: OccupancyGrid, radius: float, path) -> None:
    """Every segment misses every blocked square of the inflated grid (the segments joining an
    exact end point to its own cell's centre excepted: they stay inside that free cell)."""
    blocked = grid.inflated(radius).occupied
    pts = segments_cell_units(grid, path.points)
    for k, (a, b) in enumerate(itertools.pairwise(pts)):
        same_cell = (k == 0 or k == len(pts) - 2) and (np.floor(a) == np.floor(b)).all()
        if same_cell:
            continue
        assert not touches_blocked(blocked, a, b), f"segment {k} {a} -> {b} touches an obstacle"


def open_square_hits(blocked: np.ndarray, p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """For segments p[k]-q[k] (K, 2): whether each enters the open interior of a blocked
    square (Liang-Barsky with strict inequalities, vectorised over segments and squares)."""
    r, c = np.nonzero(blocked)
    d = (q - p)[:, None, :]
    p = p[:, None, :]
    lo = np.zeros((len(d), len(r)))
    hi = np.ones((len(d), len(r)))
    ok = np.ones((len(d), len(r)), dtype=bool)
    with np.errstate(divide="ignore", invalid="ignore"):
        for axis, low in enumerate((c, r)):
            da, pa = d[..., axis], p[..., axis]
            flat = da == 0
            ok &= ~flat | ((pa > low) & (pa < low + 1))
            t1 = np.where(flat, -np.inf, (low - pa) / da)
            t2 = np.where(flat, np.inf, (low + 1 - pa) / da)
            lo = np.maximum(lo, np.minimum(t1, t2))
            hi = np.minimum(hi, np.maximum(t1, t2))
    return (ok & (lo < hi)).any(axis=1)


def _along_blocked_edge(b: np.ndarray, a: np.ndarray, e: np.ndarray) -> bool:
    """Whether an axis-parallel segment on a grid line runs between two blocked squares."""
    axis = 0 if a[0] == e[0] else 1 if a[1] == e[1] else -1
    if axis < 0 or a[axis] != round(a[axis]):
        return False
    line = round(a[axis])
    lo, hi = sorted((a[1 - axis], e[1 - axis]))
    for m in range(math.floor(lo), math.ceil(hi)):
        sides = (b[m, line - 1], b[m, line]) if axis == 0 else (b[line - 1, m], b[line, m])
        if all(sides):
            return True
    return False


def euclidean_shortest(occ: np.ndarray, s: tuple[int, int], g: tuple[int, int]) -> float:
    """Length (cells) of the Euclidean shortest path between two cell centres that avoids the
    interiors of the blocked squares (and the map's outside), may touch their boundaries, and
    never squeezes through a point where two blocked squares meet diagonally: the infimum of
    any-angle path lengths. Visibility graph on the convex obstacle corners, csgraph Dijkstra."""
    b = np.pad(occ, 1, constant_values=True)
    rows, cols = b.shape
    pinch, nodes = [], [(s[1] + 1.5, s[0] + 1.5), (g[1] + 1.5, g[0] + 1.5)]
    for y in range(1, rows):
        for x in range(1, cols):
            ll, lr, ul, ur = b[y - 1, x - 1], b[y - 1, x], b[y, x - 1], b[y, x]
            if (ll and ur and not lr and not ul) or (lr and ul and not ll and not ur):
                pinch.append((x, y))
            elif ll + lr + ul + ur == 1:
                nodes.append((x, y))
    pts = np.array(nodes, dtype=float)
    pinch_pts = np.array(pinch, dtype=float).reshape(-1, 2)
    n = len(pts)
    w = np.zeros((n, n))
    for i in range(n - 1):
        p = np.repeat(pts[i:i + 1], n - i - 1, axis=0)
        q = pts[i + 1:]
        ok = ~open_square_hits(b, p, q)
        if len(pinch_pts):  # exact: the coordinates are integers and half-integers
            d = q - p
            rel = pinch_pts[None, :, :] - p[:, None, :]
            cross = d[:, None, 0] * rel[..., 1] - d[:, None, 1] * rel[..., 0]
            dot = (rel * d[:, None, :]).sum(axis=2)
            on = (cross == 0) & (dot >= 0) & (dot <= (d * d).sum(axis=1)[:, None])
            ok &= ~on.any(axis=1)
        for k in np.flatnonzero(ok & ((p[:, 0] == q[:, 0]) | (p[:, 1] == q[:, 1]))):
            ok[k] = not _along_blocked_edge(b, p[k], q[k])
        j = np.flatnonzero(ok) + i + 1
        w[i, j] = w[j, i] = np.maximum(np.hypot(*(pts[j] - pts[i]).T), 1e-12)
    return float(cs_dijkstra(csr_matrix(w), indices=0)[1])


def test_oracle_on_a_hand_checked_map() -> None:
    # a 2-cell block in a 3 x 6 field: around its corners, 2 * sqrt(1.5^2 + 0.5^2) + 2
    occ = np.zeros((3, 6), dtype=bool)
    occ[1, 2:4] = True
    assert euclidean_shortest(occ, (1, 0), (1, 5)) == pytest.approx(2 * math.hypot(1.5, 0.5) + 2)
    # two diagonal blocks: no squeezing through their shared corner
    occ = np.zeros((2, 2), dtype=bool)
    occ[0, 0] = occ[1, 1] = True
    assert math.isinf(euclidean_shortest(occ, (0, 1), (1, 0)))


# ------------------------------------------------------------------ line of sight
def test_line_of_sight_counts_both_cells_at_a_corner_crossing() -> None:
    from groundnav.planning._anyangle_kernel import line_of_sight

    blocked = np.zeros((2, 2), dtype=np.uint8)
    blocked[0, 1] = 1  # one side cell of the diagonal through the corner (1, 1)
    assert not line_of_sight(blocked, 0.5, 0.5, 1.5, 1.5)
    assert line_of_sight(np.zeros((2, 2), dtype=np.uint8), 0.5, 0.5, 1.5, 1.5)


@pytest.mark.parametrize("seed", range(6))
def test_line_of_sight_matches_the_independent_check(seed: int) -> None:
    from groundnav.planning._anyangle_kernel import line_of_sight

    occ = random_grid(seed, 14, 17, 0.15).astype(np.uint8)
    free = np.argwhere(occ == 0)
    rng = np.random.default_rng(seed)
    for _ in range(300):
        (r0, c0), (r1, c1) = free[rng.integers(len(free), size=2)]
        a, b = np.array([c0 + 0.5, r0 + 0.5]), np.array([c1 + 0.5, r1 + 0.5])
        assert line_of_sight(occ, *a, *b) == (not touches_blocked(occ, a, b)), (a, b)


# ------------------------------------------------------------------ lengths
@pytest.mark.parametrize("cls", PLANNERS)
@pytest.mark.parametrize("seed", range(20))
def test_collision_free_and_no_longer_than_octile_astar(cls, seed: int) -> None:
    occ = random_grid(seed, 30, 30, 0.3)
    grid = OccupancyGrid.from_array(occ, resolution=0.5)
    try:
        ref = AStar().plan_cells(grid, (0, 0), (29, 29))
    except NoPathFound:
        with pytest.raises(NoPathFound):
            cls().plan_cells(grid, (0, 0), (29, 29))
        return
    path = cls().plan_cells(grid, (0, 0), (29, 29))
    assert_collision_free(grid, 0.0, path)
    assert path.cost == pytest.approx(float(np.hypot(*np.diff(path.points, axis=0).T).sum()))
    assert path.cost <= ref.cost + 1e-9


def test_length_against_the_euclidean_shortest_path() -> None:
    ratios = {cls.name: [] for cls in PLANNERS}
    for seed in range(12):
        occ = random_grid(100 + seed, 24, 24, 0.1)
        grid = OccupancyGrid.from_array(occ)
        best = euclidean_shortest(occ, (0, 0), (23, 23))
        for cls in PLANNERS:
            if math.isinf(best):
                with pytest.raises(NoPathFound):
                    cls().plan_cells(grid, (0, 0), (23, 23))
                continue
            path = cls().plan_cells(grid, (0, 0), (23, 23))
            assert path.cost >= best - 1e-9  # the oracle is a lower bound
            ratios[cls.name].append(path.cost / best)
    for name, r in ratios.items():
        assert len(r) >= 6, name
        assert max(r) <= ORACLE_MAX_TOLERANCE, (name, max(r))
        assert np.mean(r) <= ORACLE_MEAN_TOLERANCE, (name, np.mean(r))


@pytest.mark.parametrize("cls", PLANNERS)
def test_inflated_grid_and_exact_end_points(cls) -> None:
    sc = get_scenario("two-walls")
    grid, _, _ = known_map(sc)
    path = cls(robot_radius=1.0).plan(grid, sc.start[:2], sc.goal)
    assert path.points[0].tolist() == list(sc.start[:2])
    assert path.points[-1].tolist() == list(sc.goal)
    assert_collision_free(grid, 1.0, path)
    assert path.cost < AStar(robot_radius=1.0).plan(grid, sc.start[:2], sc.goal).cost


# ------------------------------------------------------------------ the planner contract
@pytest.mark.parametrize("cls", PLANNERS)
def test_same_errors_as_astar(cls) -> None:
    grid = OccupancyGrid.from_ascii([".#.", ".#.", ".#."])
    for query, err in ((((0.5, 0.5), (9.0, 0.5)), OutOfBounds),
                       (((1.5, 0.5), (0.5, 0.5)), StartOccupied),
                       (((0.5, 0.5), (1.5, 1.5)), GoalOccupied),
                       (((0.5, 0.5), (2.5, 0.5)), NoPathFound)):
        with pytest.raises(err) as ours:
            cls().plan(grid, *query)
        with pytest.raises(err) as theirs:
            AStar().plan(grid, *query)
        assert str(ours.value) == str(theirs.value)
    with pytest.raises(ConfigError, match="start must be"):
        cls().plan(grid, "x", (0.5, 0.5))
    with pytest.raises(ConfigError, match="robot_radius"):
        cls(robot_radius=-1.0)


@pytest.mark.parametrize("cls", PLANNERS)
def test_start_inside_the_inflation_zone_leaves_it_like_astar(cls) -> None:
    occ = np.zeros((12, 12), dtype=bool)
    occ[5, 4:8] = True
    grid = OccupancyGrid.from_array(occ)
    start, goal = (5.5, 6.6), (10.5, 10.5)  # 1.1 m above the wall, radius 1.5
    ref = AStar(robot_radius=1.5).plan(grid, start, goal)
    path = cls(robot_radius=1.5).plan(grid, start, goal)
    assert path.notes == ref.notes and path.notes
    assert path.points[0].tolist() == list(start) and path.points[-1].tolist() == list(goal)
    blocked = grid.inflated(1.5).occupied
    first_free = next(i for i, (r, c) in enumerate(path.cells) if not blocked[r, c])
    assert_collision_free(grid, 1.5, dataclasses.replace(path, points=path.points[first_free:]))
    assert path.cost <= float(np.hypot(*np.diff(ref.points, axis=0).T).sum()) + 1e-9


@pytest.mark.parametrize("name", ["theta*", "lazy-theta*"])
def test_registered_and_in_the_facade(name: str) -> None:
    sc = get_scenario("subgoal-12x12")
    planner = make_planner(name, sc)
    assert planner.name == name and planner.robot_radius == 0.5
    grid = OccupancyGrid.from_ascii(["....", ".##.", "...."])
    assert plan(grid, (0.5, 0.5), (3.5, 2.5), planner=name).planner == name
    with pytest.raises(ConfigError, match="8-connected"):
        grid_planner(name, connectivity=4)
    same = plan(grid, (0.5, 0.5), (0.7, 0.9), planner=name)
    assert same.cost == pytest.approx(math.hypot(0.2, 0.4)) and len(same.points) == 2


def test_lazy_theta_star_checks_line_of_sight_on_expansion_only() -> None:
    occ = random_grid(7, 40, 40, 0.2)
    grid = OccupancyGrid.from_array(occ)
    eager = ThetaStar().plan_cells(grid, (0, 0), (39, 39))
    lazy = LazyThetaStar().plan_cells(grid, (0, 0), (39, 39))
    assert_collision_free(grid, 0.0, lazy)
    assert lazy.cost == pytest.approx(eager.cost, rel=0.02)


# ------------------------------------------------------------------ MovingAI dao maps
def test_movingai_dao_paths_are_free_and_shorter(shared_data) -> None:
    from groundnav.maps.movingai import load_map, load_scenarios

    dao = shared_data / "movingai" / "dao"
    ratios = []
    for mp in sorted(dao.glob("*.map"))[:3]:
        grid = load_map(mp)
        problems = load_scenarios(mp.with_name(mp.name + ".scen"))[::40][:6]
        for q in problems:
            ref = AStar().plan_cells(grid, q.start_cell, q.goal_cell)
            for cls in PLANNERS:
                path = cls().plan_cells(grid, q.start_cell, q.goal_cell)
                assert_collision_free(grid, 0.0, path)
                assert path.cost <= ref.cost + 1e-9
                ratios.append(path.cost / max(ref.cost, 1e-12))
    assert len(ratios) >= 20
    assert np.mean(ratios) < 0.98


# ------------------------------------------------------------------ command line and figure
def test_cli_compare_with_any_angle_planners(tmp_path) -> None:
    import json

    from typer.testing import CliRunner

    from groundnav.cli import app

    runner = CliRunner()
    out = tmp_path / "cmp.png"
    r = runner.invoke(app, ["plan", "two-walls", "--compare", "dijkstra", "astar:1", "theta*",
                            "lazy-theta*", "--plot", str(out)])
    assert r.exit_code == 0, r.output
    assert out.stat().st_size > 0
    assert "lazy-theta*" in r.stdout and "theta*" in r.stdout
    r = runner.invoke(app, ["plan", "two-walls", "--compare", "astar:1", "theta*", "--json"])
    rows = {row["planner"]: row for row in json.loads(r.stdout)["planners"]}
    assert rows["theta*"]["length"] < rows["astar w=1"]["length"]
    assert rows["theta*"]["cost"] == pytest.approx(rows["theta*"]["length"], abs=1e-6)
    r = runner.invoke(app, ["plan", "two-walls", "--compare", "theta*:2"])
    assert r.exit_code != 0 and "takes no weight" in r.output
    r = runner.invoke(app, ["plan", "two-walls", "--planner", "lazy-theta*", "--json"])
    assert r.exit_code == 0 and json.loads(r.stdout)["planner"] == "lazy-theta*"


def test_plot_compare_table() -> None:
    from groundnav.experiments.planning import compare_planners, scenario_problem
    from groundnav.viz.plot import plot_compare

    res = compare_planners(scenario_problem(get_scenario("two-walls")),
                           [("astar", 1.0), ("theta*", 1.0)])
    fig = plot_compare(res.grid, res.paths, labels=res.labels, table=res.rows())
    (table,) = [t for ax in fig.axes for t in ax.tables]
    texts = {c.get_text().get_text() for c in table.get_celld().values()}
    assert {"planner", "cost", "length", "expanded", "time_ms", "theta*", "astar w=1"} <= texts
    with pytest.raises(ConfigError, match="table"):
        plot_compare(res.grid, res.paths, table=res.rows()[:1])


def test_bench_movingai_labels_and_ratios(shared_data) -> None:
    from groundnav.experiments.movingai import bench_movingai

    res = bench_movingai([shared_data / "movingai" / "dao" / "arena.map"],
                         [("astar", 1.0), ("theta*", 1.0), ("lazy-theta*", 1.0)], sample=8)
    total = {r["planner"]: r for r in res["total"]}
    assert set(total) == {"astar:1", "theta*", "lazy-theta*"}
    assert total["astar:1"]["mean_ratio"] == pytest.approx(1.0, abs=1e-2)
    for name in ("theta*", "lazy-theta*"):  # any-angle: shorter than the octile optimum
        assert total[name]["mean_ratio"] < 0.99 and total[name]["max_ratio"] <= 1.0 + 1e-2


def test_prefer_clearance_wraps_an_any_angle_planner() -> None:
    from groundnav.planning.factories import PreferClearance

    sc = get_scenario("two-walls").with_overrides({"global_planner.inflation_margin": 0.5})
    planner = make_planner("lazy-theta*", sc)
    assert isinstance(planner, PreferClearance) and planner.name == "lazy-theta*"
    grid, _, _ = known_map(sc)
    path = planner.plan(grid, sc.start[:2], sc.goal)
    assert_collision_free(grid, 1.5, path)
