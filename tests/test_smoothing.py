"""Footprint-safe smoothing: never longer, every new segment at least the clearance from every
occupied cell (checked here by brute force over all cells, exactly and by dense sampling)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from groundnav.errors import ConfigError, NoPathFound
from groundnav.grid import OccupancyGrid
from groundnav.navigation.build import known_map
from groundnav.planning import AStar, ThetaStar, make_planner
from groundnav.planning.smoothing import Smoothed, smooth_path
from groundnav.scenarios import get_scenario


def length(points: np.ndarray) -> float:
    return float(np.hypot(*np.diff(np.asarray(points), axis=0).T).sum())


def squares(grid: OccupancyGrid) -> np.ndarray:
    """(K, 4) x0, y0, x1, y1 of every occupied cell (m)."""
    r, c = np.nonzero(grid.occupied)
    x0 = grid.origin[0] + c * grid.resolution
    y0 = grid.origin[1] + r * grid.resolution
    return np.column_stack([x0, y0, x0 + grid.resolution, y0 + grid.resolution])


def point_box(p: np.ndarray, box: np.ndarray) -> np.ndarray:
    """Distances (P, K) from points (P, 2) to boxes (K, 4)."""
    ex = np.maximum.reduce([box[None, :, 0] - p[:, None, 0], np.zeros((len(p), len(box))),
                            p[:, None, 0] - box[None, :, 2]])
    ey = np.maximum.reduce([box[None, :, 1] - p[:, None, 1], np.zeros((len(p), len(box))),
                            p[:, None, 1] - box[None, :, 3]])
    return np.hypot(ex, ey)


def point_own_box(p: np.ndarray, box: np.ndarray) -> np.ndarray:
    """Distances (K,) from point k to box k."""
    ex = np.maximum(np.maximum(box[:, 0] - p[:, 0], p[:, 0] - box[:, 2]), 0.0)
    ey = np.maximum(np.maximum(box[:, 1] - p[:, 1], p[:, 1] - box[:, 3]), 0.0)
    return np.hypot(ex, ey)


def segment_clearance(a: np.ndarray, b: np.ndarray, box: np.ndarray) -> float:
    """Exact distance from segment a-b to the nearest box (0 if it meets one), by ternary
    search of the convex function t -> distance(a + t (b - a), box) for each box."""
    if len(box) == 0:
        return np.inf
    lo = np.zeros(len(box))
    hi = np.ones(len(box))
    for _ in range(100):
        m1 = lo + (hi - lo) / 3
        m2 = hi - (hi - lo) / 3
        f1 = point_own_box(a + m1[:, None] * (b - a), box)
        f2 = point_own_box(a + m2[:, None] * (b - a), box)
        left = f1 < f2
        hi = np.where(left, m2, hi)
        lo = np.where(left, lo, m1)
    return float(point_own_box(a + lo[:, None] * (b - a), box).min())


def sampled_clearance(a: np.ndarray, b: np.ndarray, box: np.ndarray, step: float) -> float:
    k = max(int(np.ceil(np.hypot(*(b - a)) / step)), 1)
    pts = a + (b - a) * np.linspace(0.0, 1.0, k + 1)[:, None]
    return float(point_box(pts, box).min()) if len(box) else np.inf


def on_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray, tol: float = 1e-9) -> bool:
    d = b - a
    cross = d[0] * (p[1] - a[1]) - d[1] * (p[0] - a[0])
    t = np.dot(p - a, d) / max(np.dot(d, d), 1e-300)
    return abs(cross) <= tol * max(np.hypot(*d), 1.0) and -tol <= t <= 1 + tol


def check_smoothed(grid: OccupancyGrid, raw, smooth, clearance: float) -> None:
    box = squares(grid)
    assert np.array_equal(smooth.points[0], raw.points[0])
    assert np.array_equal(smooth.points[-1], raw.points[-1])
    assert length(smooth.points) <= length(raw.points) + 1e-12
    assert smooth.cost == pytest.approx(length(smooth.points))
    raw_pts = np.asarray(raw.points)
    raw_min = min(segment_clearance(a, b, box) for a, b in itertools.pairwise(raw_pts))
    for a, b in itertools.pairwise(np.asarray(smooth.points)):
        exact = segment_clearance(a, b, box)
        assert sampled_clearance(a, b, box, grid.resolution / 20) >= exact - 1e-9
        if exact >= clearance - 1e-9:
            continue
        # closer than asked: only where the input itself was (a piece of an input segment)
        assert any(on_segment(a, p, q) and on_segment(b, p, q)
                   for p, q in itertools.pairwise(raw_pts)), (a, b, exact)
        assert exact >= min(clearance, raw_min) - 1e-9


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10_000), density=st.floats(0.05, 0.3),
       radius=st.sampled_from([0.0, 0.3, 0.6, 1.0]), margin=st.sampled_from([0.0, 0.25]),
       resolution=st.sampled_from([0.5, 1.0]), any_angle=st.booleans())
def test_smoothing_is_safe_and_never_longer(seed, density, radius, margin, resolution,
                                            any_angle) -> None:
    rng = np.random.default_rng(seed)
    occ = rng.random((20, 20)) < density
    occ[0, 0] = occ[-1, -1] = False
    grid = OccupancyGrid.from_array(occ, resolution=resolution)
    planner = (ThetaStar if any_angle else AStar)(robot_radius=radius)
    try:
        raw = planner.plan_cells(grid, (0, 0), (19, 19))
    except NoPathFound:
        return
    smooth = smooth_path(grid, raw, radius + margin)
    check_smoothed(grid, raw, smooth, radius + margin)


def test_two_walls_is_shorter_and_keeps_the_radius() -> None:
    sc = get_scenario("two-walls")
    grid, _, _ = known_map(sc)
    raw = AStar(robot_radius=1.0).plan(grid, sc.start[:2], sc.goal)
    smooth = smooth_path(grid, raw, 1.0)
    check_smoothed(grid, raw, smooth, 1.0)
    assert length(smooth.points) < 0.95 * length(raw.points)
    box = squares(grid)
    assert min(segment_clearance(a, b, box)
               for a, b in itertools.pairwise(smooth.points)) >= 1.0 - 1e-9
    # ignoring the radius (clearance 0) cuts closer to the walls: the bug class this prevents
    naive = smooth_path(grid, raw, 0.0)
    assert min(segment_clearance(a, b, box) for a, b in itertools.pairwise(naive.points)) < 1.0


def test_the_smoothing_pass_rounds_corners_with_slack() -> None:
    occ = np.zeros((40, 40), dtype=bool)
    occ[10:30, 18:22] = True  # a block to go around; a fine grid leaves slack at the corners
    grid = OccupancyGrid.from_array(occ, resolution=0.25)
    raw = AStar(robot_radius=0.5).plan_cells(grid, (20, 2), (20, 37))
    short = smooth_path(grid, raw, 0.5, sweeps=0)
    smooth = smooth_path(grid, raw, 0.5)
    check_smoothed(grid, raw, short, 0.5)
    check_smoothed(grid, raw, smooth, 0.5)
    assert length(smooth.points) < length(short.points) - 1e-3
    turns = np.diff(np.unwrap(np.arctan2(*np.diff(smooth.points, axis=0).T[::-1])))
    short_turns = np.diff(np.unwrap(np.arctan2(*np.diff(short.points, axis=0).T[::-1])))
    assert np.abs(turns).max() < np.abs(short_turns).max()


def test_smooth_flag_in_the_scenario() -> None:
    sc = get_scenario("two-walls")
    assert not sc.global_planner.smooth  # classic scenarios keep their paths
    assert not isinstance(make_planner("astar", sc), Smoothed)
    on = sc.with_overrides({"global_planner.smooth": True, "global_planner.type": "theta*"})
    planner = make_planner("theta*", on)
    assert isinstance(planner, Smoothed) and planner.clearance == 1.0
    assert planner.name == "theta*"
    grid, _, _ = known_map(on)
    path = planner.plan(grid, on.start[:2], on.goal)
    assert path.notes[-1].startswith("smoothed at clearance 1 m")


def test_bad_options() -> None:
    grid = OccupancyGrid.from_ascii(["....", "...."])
    raw = AStar().plan_cells(grid, (0, 0), (1, 3))
    with pytest.raises(ConfigError, match="clearance"):
        smooth_path(grid, raw, -1.0)
    with pytest.raises(ConfigError, match="sweeps"):
        smooth_path(grid, raw, 0.0, sweeps=-2)
    with pytest.raises(ConfigError, match="spacing"):
        smooth_path(grid, raw, 0.0, spacing=0.0)
    with pytest.raises(ConfigError, match="clearance"):
        Smoothed(AStar(), clearance=float("nan"))
