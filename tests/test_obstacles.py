"""What controllers know of obstacles: exact clearance for points, conservative for grids."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from groundnav.control.obstacles import (
    GridObstacles,
    PointObstacles,
    as_obstacles,
    point_rectangle_distance,
    trajectory_clearance,
)
from groundnav.errors import ConfigError
from groundnav.grid import OccupancyGrid
from groundnav.robot import RobotModel

DISC = RobotModel(radius=0.5)
BOX = RobotModel(shape="rectangle", length=1.0, width=0.4)


def test_circle_clearance_by_hand() -> None:
    obs = PointObstacles([[3.0, 4.0], [10.0, 0.0]], radius=0.25)
    # nearest centre 5 m away, minus the robot's 0.5 m and the obstacle's 0.25 m
    assert obs.clearance(np.array([[0.0, 0.0, 1.0]]), DISC)[0] == pytest.approx(4.25)


def test_rectangle_clearance_by_hand() -> None:
    obs = PointObstacles([[2.0, 0.0], [0.0, 1.2]])
    pose = np.array([[0.0, 0.0, 0.0]])  # length 1 along x: the front face is at x = 0.5
    assert obs.clearance(pose, BOX)[0] == pytest.approx(1.0)  # the side face is at y = 0.2
    turned = np.array([[0.0, 0.0, math.pi / 2]])  # now the front faces +y, at y = 0.5
    assert obs.clearance(turned, BOX)[0] == pytest.approx(0.7)


def test_empty_obstacles_are_infinitely_far() -> None:
    assert np.isinf(PointObstacles(np.zeros((0, 2))).clearance(np.zeros((2, 3)), DISC)).all()


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000), rect=st.booleans())
def test_trajectory_clearance_is_the_minimum_over_poses(seed: int, rect: bool) -> None:
    rng = np.random.default_rng(seed)
    robot = BOX if rect else DISC
    obs = PointObstacles(rng.uniform(-5, 5, (30, 2)), radius=0.1)
    traj = np.concatenate([rng.uniform(-5, 5, (6, 8, 2)), rng.uniform(-3, 3, (6, 8, 1))], -1)
    steps = rng.integers(1, 9, 6)
    got = trajectory_clearance(obs, traj, robot, steps=steps)
    per_pose = obs.clearance(traj.reshape(-1, 3), robot).reshape(6, 8)
    want = [per_pose[i, : steps[i]].min() for i in range(6)]
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_grid_clearance_never_exceeds_the_true_clearance(seed: int) -> None:
    rng = np.random.default_rng(seed)
    grid = OccupancyGrid(rng.random((20, 20)) < 0.05, resolution=0.25, origin=(-2.5, -2.5))
    poses = np.column_stack([rng.uniform(-2.4, 2.4, 50), rng.uniform(-2.4, 2.4, 50),
                             rng.uniform(-3, 3, 50)])
    got = GridObstacles(grid).clearance(poses, DISC)
    if not grid.occupied.any():
        assert np.isinf(got).all()
        return
    # true clearance of the disc to the occupied squares (exact point-square distance)
    centres = grid.occupied_points()
    h = 0.5 * grid.resolution
    dx = np.maximum(np.abs(poses[:, None, 0] - centres[None, :, 0]) - h, 0.0)
    dy = np.maximum(np.abs(poses[:, None, 1] - centres[None, :, 1]) - h, 0.0)
    true = np.hypot(dx, dy).min(axis=1) - DISC.radius
    assert np.all(got <= true + 1e-9)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_grid_clearance_is_the_distance_to_every_cell_disc_and_close_to_the_squares(
        seed: int) -> None:
    # the model drops interior cells: it must still equal the clearance to the circumscribed
    # disc of every occupied cell (brute force, all cells), and lie within 0.21 of a cell of
    # the clearance to the squares themselves, for a disc and for a rectangle
    rng = np.random.default_rng(seed)
    occ = rng.random((16, 16)) < 0.1
    occ[4:9, 5:12] = True  # a block with an interior
    grid = OccupancyGrid(occ, resolution=0.2, origin=(-1.6, -1.6))
    poses = np.column_stack([rng.uniform(-1.55, 1.55, 40), rng.uniform(-1.55, 1.55, 40),
                             rng.uniform(-3, 3, 40)])
    centres = grid.occupied_points()
    hd = 0.5 * math.sqrt(2.0) * grid.resolution
    r, c = grid.world_to_cell(poses[:, 0], poses[:, 1])
    in_cell = grid.occupied[r, c]
    for robot in (RobotModel(radius=0.15), RobotModel(shape="rectangle", length=0.5,
                                                      width=0.2)):
        got = GridObstacles(grid).clearance(poses, robot)
        discs = PointObstacles(centres, radius=hd).clearance(poses, robot)
        clear = discs > 0  # the pruned model is exact wherever the footprint is clear
        np.testing.assert_allclose(got[clear], discs[clear], rtol=0, atol=1e-12)
        assert np.all(got[~clear] <= 0) and np.all(got[in_cell] == -math.inf)
    got = GridObstacles(grid).clearance(poses, RobotModel(radius=0.15))
    h = 0.5 * grid.resolution
    dx = np.maximum(np.abs(poses[:, None, 0] - centres[None, :, 0]) - h, 0.0)
    dy = np.maximum(np.abs(poses[:, None, 1] - centres[None, :, 1]) - h, 0.0)
    true = np.hypot(dx, dy).min(axis=1) - 0.15
    free = got > 0
    assert free.sum() >= 3
    assert np.all(got[free] >= true[free] - (hd - h) - 1e-12)


def test_grid_clearance_is_continuous_across_cells() -> None:
    # a disc driven along a wall of cells in 1 mm steps: clearance changes by at most the step
    # (1-Lipschitz). The old field lookup jumped by up to a cell diagonal at each cell edge,
    # and a DWA braking beside a wall could stop where its model said "touching".
    occ = np.zeros((10, 40), bool)
    occ[0, :] = True
    grid = OccupancyGrid(occ, resolution=0.05)
    xs = np.arange(0.2, 1.8, 0.001)
    poses = np.column_stack([xs, 0.2 + 0.03 * np.sin(7 * xs), np.zeros_like(xs)])
    clear = GridObstacles(grid).clearance(poses, RobotModel(radius=0.1))
    step = np.hypot(np.diff(poses[:, 0]), np.diff(poses[:, 1]))
    assert np.all(np.abs(np.diff(clear)) <= step + 1e-12)


def test_grid_trajectories_that_leave_the_map_are_blocked() -> None:
    grid = OccupancyGrid(np.zeros((10, 10), bool), resolution=0.1)
    grid = grid.with_occupied(np.array([0.55]), np.array([0.55]))
    obs = GridObstacles(grid)
    inside = np.array([[0.1, 0.1, 0.0], [0.2, 0.1, 0.0], [0.3, 0.1, 0.0]])
    leaving = inside + [0.75, 0.0, 0.0]  # the last pose at x = 1.05, off the 1 m map
    traj = np.stack([inside, leaving])
    got = obs.min_clearance(traj, DISC)
    assert math.isfinite(got[0]) and got[1] == -math.inf
    # counted only within each row's steps
    assert obs.min_clearance(traj, DISC, steps=np.array([3, 2]))[1] > -math.inf
    circle = RobotModel(radius=0.05)
    hits = obs.first_hits(traj[:, :, 0], traj[:, :, 1], circle, 0.0)
    assert hits is not None and list(hits) == [3, 2]


def test_grid_outside_the_map_is_blocked_and_as_obstacles_dispatches() -> None:
    grid = OccupancyGrid(np.zeros((4, 4), dtype=bool))
    grid = grid.with_occupied(np.array([0.5]), np.array([0.5]))
    obs = as_obstacles(grid)
    assert isinstance(obs, GridObstacles)
    assert obs.clearance(np.array([[10.0, 10.0, 0.0]]), DISC)[0] == -math.inf
    assert isinstance(as_obstacles([[1.0, 2.0]]), PointObstacles)
    with pytest.raises(ConfigError):
        GridObstacles("not a grid")  # type: ignore[arg-type]


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), n=st.integers(1, 300), rect=st.booleans(),
       max_range=st.sampled_from([math.inf, 0.5, 3.0]), spread=st.floats(0.5, 30.0))
def test_culled_min_clearance_is_the_brute_force_minimum(seed: int, n: int, rect: bool,
                                                         max_range: float,
                                                         spread: float) -> None:
    """The once-per-step horizon cull drops only points that cannot be any row's minimum:
    the result equals the minimum over every pose and every point."""
    rng = np.random.default_rng(seed)
    robot = BOX if rect else DISC
    pts = rng.uniform(-spread, spread, size=(n, 2))
    obs = PointObstacles(pts, radius=0.1)
    traj = np.cumsum(rng.normal(0.0, 0.1, size=(7, 12, 3)), axis=1)
    got = obs.min_clearance(traj, robot, max_range)
    poses = traj.reshape(-1, 3)
    if rect:
        d = np.array([point_rectangle_distance(pts, p, 1.0, 0.4).min() for p in poses])
    else:
        d = np.hypot(*(poses[:, None, :2] - pts[None]).transpose(2, 0, 1)).min(axis=1) - 0.5
    want = (d - 0.1).reshape(7, 12).min(axis=1)
    want[want >= max_range] = np.inf
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), n=st.integers(1, 300), rect=st.booleans(),
       spread=st.floats(0.5, 30.0))
def test_culled_pose_clearance_is_the_brute_force_clearance(seed: int, n: int, rect: bool,
                                                            spread: float) -> None:
    """Without a range, ``clearance`` culls the points that cannot be any pose's nearest:
    each pose's clearance equals the minimum over every point."""
    rng = np.random.default_rng(seed)
    robot = BOX if rect else DISC
    pts = rng.uniform(-spread, spread, size=(n, 2))
    poses = np.cumsum(rng.normal(0.0, 0.3, size=(40, 3)), axis=0)
    got = PointObstacles(pts, radius=0.1).clearance(poses, robot)
    if rect:
        d = np.array([point_rectangle_distance(pts, p, 1.0, 0.4).min() for p in poses])
    else:
        d = np.hypot(*(poses[:, None, :2] - pts[None]).transpose(2, 0, 1)).min(axis=1) - 0.5
    np.testing.assert_allclose(got, d - 0.1, rtol=0, atol=1e-12)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), n=st.integers(0, 300),
       margin=st.sampled_from([0.0, 0.05, 0.3]), max_range=st.sampled_from([math.inf, 2.0]))
def test_first_hits_match_the_pose_by_pose_clearance(seed: int, n: int, margin: float,
                                                     max_range: float) -> None:
    rng = np.random.default_rng(seed)
    obs = PointObstacles(rng.uniform(-4.0, 4.0, size=(n, 2)), radius=0.05)
    xs = np.cumsum(rng.normal(0.0, 0.2, size=(9, 20)), axis=1)
    ys = np.cumsum(rng.normal(0.0, 0.2, size=(9, 20)), axis=1)
    got = obs.first_hits(xs, ys, DISC, margin, max_range)
    poses = np.column_stack([xs.ravel(), ys.ravel(), np.zeros(xs.size)])
    hit = (obs.clearance(poses, DISC, max_range) <= margin).reshape(9, 20)
    want = np.where(hit.any(axis=1), hit.argmax(axis=1), 20)
    assert got.tolist() == want.tolist()
    assert obs.first_hits(xs, ys, BOX, margin) is None  # rectangles take the general path


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), layout=st.sampled_from(
    ["uniform", "far poses", "one spot", "wide", "lattice", "line"]))
def test_rectangle_grid_search_is_the_brute_force_minimum(seed: int, layout: str) -> None:
    """The rectangle kernel's ring search over its cell grid finds every pose's nearest
    point, also for poses far outside the grid, coincident points, a grid 10 km wide and
    points on cell borders: the result equals the minimum over all points."""
    rng = np.random.default_rng(seed)
    n, m = int(rng.integers(1, 120)), 40
    pts = rng.uniform(-5.0, 5.0, (n, 2))
    poses = np.column_stack([rng.uniform(-6.0, 6.0, (m, 2)), rng.uniform(-4.0, 4.0, m)])
    if layout == "far poses":
        poses[:, :2] *= 100.0
    elif layout == "one spot":
        pts[:] = pts[0]
    elif layout == "wide":
        pts[:, 0] *= 1000.0
        poses[:, 0] *= 1000.0
    elif layout == "lattice":
        pts = np.round(pts * 2.0) / 2.0
        poses[:, :2] = np.round(poses[:, :2] * 4.0) / 4.0
        poses[:, 2] = np.round(poses[:, 2] / (math.pi / 2)) * (math.pi / 2)
    elif layout == "line":
        pts = np.column_stack([np.linspace(-5.0, 5.0, n), np.zeros(n)])
    got = PointObstacles(pts).clearance(poses, BOX)
    want = np.array([point_rectangle_distance(pts, p, 1.0, 0.4).min() for p in poses])
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
