import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from groundnav.control.obstacles import PointObstacles, point_rectangle_distance
from groundnav.errors import ConfigError
from groundnav.geometry import Pose, Twist
from groundnav.grid import OccupancyGrid
from groundnav.robot import RobotModel
from groundnav.sim.world import World, arc_box_min, segment_box_min

coord = st.floats(-3, 3, allow_nan=False)
RECT = RobotModel(shape="rectangle", length=1.2, width=0.5)


def boundary(pose, length, width, n=4000):
    """Dense samples of the rectangle boundary (world frame)."""
    t = np.linspace(0, 1, n)
    hl, hw = length / 2, width / 2
    edges = [np.column_stack([-hl + 2 * hl * t, np.full(n, s * hw)]) for s in (-1, 1)]
    edges += [np.column_stack([np.full(n, s * hl), -hw + 2 * hw * t]) for s in (-1, 1)]
    local = np.vstack(edges)
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return local @ np.array([[c, s], [-s, c]]) + pose[:2]


def inside(p, pose, length, width):
    c, s = math.cos(pose[2]), math.sin(pose[2])
    d = p - pose[:2]
    return abs(c * d[0] + s * d[1]) < length / 2 and abs(-s * d[0] + c * d[1]) < width / 2


@settings(max_examples=60, deadline=None)
@given(coord, coord, coord, coord, st.floats(-math.pi, math.pi))
def test_rectangle_distance_vs_dense_boundary(px, py, x, y, yaw):
    pose = np.array([x, y, yaw])
    p = np.array([px, py])
    brute = np.hypot(*(boundary(pose, 1.2, 0.5) - p).T).min()
    if inside(p, pose, 1.2, 0.5):
        brute = -brute
    exact = point_rectangle_distance(p[None], pose, 1.2, 0.5)[0]
    assert exact == pytest.approx(brute, abs=1e-3)
    world = World([p])
    assert world.clearance(pose, RECT)[0] == pytest.approx(exact, abs=1e-12)
    planner_side = PointObstacles([p]).clearance(pose[None], RECT)[0]
    assert planner_side == pytest.approx(exact, abs=1e-9)


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 10_000), st.sampled_from(["circle", "rectangle"]), st.floats(0, 0.3))
def test_world_matches_planner_obstacles(seed, shape, radius):
    rng = np.random.default_rng(seed)
    pts = rng.uniform(-5, 5, size=(40, 2))
    poses = np.column_stack([rng.uniform(-5, 5, size=(50, 2)), rng.uniform(-4, 4, 50)])
    robot = RobotModel(shape=shape, radius=0.7)
    a = World(pts, radius).clearance(poses, robot)
    b = PointObstacles(pts, radius).clearance(poses, robot)
    np.testing.assert_allclose(a, b, atol=1e-9)
    c = PointObstacles(pts, radius).clearance(poses, robot, max_range=1.0)
    close = a < 1.0
    np.testing.assert_allclose(c[close], a[close], atol=1e-9)
    assert np.all(np.isinf(c[~close]))


def test_empty_world_and_bad_points():
    assert np.isinf(World([]).clearance(np.zeros(3), RobotModel())[0])
    assert np.isinf(PointObstacles([]).clearance(np.zeros((4, 3)), RobotModel())).all()
    with pytest.raises(ConfigError):
        World([[0.0, float("nan")]])
    with pytest.raises(ConfigError, match="finite"):
        PointObstacles([[0.0, float("nan")]])


def test_grid_cells_are_squares():
    grid = OccupancyGrid.from_ascii("...\n.#.\n...", resolution=1.0)  # the cell [1, 2] x [1, 2]
    world = World([], grid=grid)
    robot = RobotModel(radius=0.5)
    poses = np.array([[1.5, 3.5, 0.0], [3.5, 3.5, 0.0], [1.5, 1.7, 0.0]])
    np.testing.assert_allclose(world.clearance(poses, robot),
                               [1.5 - 0.5, math.hypot(1.5, 1.5) - 0.5, -0.5], atol=1e-12)
    # rectangle 1.2 x 0.5 heading +x, its right edge 0.3 m left of the cell
    assert world.clearance(np.array([[0.1, 1.5, 0.0]]), RECT)[0] == pytest.approx(0.3)
    assert world.clearance(np.array([[0.5, 1.5, 0.0]]), RECT)[0] == pytest.approx(-0.25)


def test_motion_clearance_sees_obstacle_mid_step():
    robot = RobotModel(radius=0.1)
    world = World([[0.5, 0.0]])
    pose, twist = Pose(0.0, 0.0, 0.0), Twist(10.0, 0.0)
    end = robot.step(pose, twist, 0.1)
    ends = world.clearance(np.array([pose.as_array(), end.as_array()]), robot)
    assert ends.min() > 0
    assert world.motion_clearance(pose, twist, 0.1, robot) <= 0
    poses = world.motion_poses(pose, twist, 0.1, robot)
    assert np.hypot(*np.diff(poses[:, :2], axis=0).T).max() <= robot.footprint_radius / 4 + 1e-12


def test_motion_clearance_rectangle_turn_in_place():
    world = World([[0.0, 0.55]])
    pose = Pose(0.0, 0.0, 0.0)
    twist = Twist(0.0, math.pi / 2 / 0.1 / 2)
    poses = world.motion_poses(pose, twist, 0.1, RECT)
    assert np.abs(np.diff(poses[:, 2])).max() <= 0.25 + 1e-12
    assert world.motion_clearance(pose, twist, 0.1, RECT) < world.clearance(
        pose.as_array(), RECT
    )[0]


# ---------------------------------------------------------------- closed-form motion checks
def rect_sdist(qx, qy, x, y, yaw, hl, hw):
    """Signed distance of points to a rectangle by clamping in its frame (test oracle)."""
    c, s = np.cos(yaw), np.sin(yaw)
    u, v = c * (qx - x) + s * (qy - y), c * (qy - y) - s * (qx - x)
    cu, cv = np.clip(u, -hl, hl), np.clip(v, -hw, hw)
    outside = np.hypot(u - cu, v - cv)
    depth = np.minimum(hl - np.abs(u), hw - np.abs(v))
    return np.where(outside > 0, outside, -depth)


def step_poses(pose, twist, dt, robot, n=601):
    """Dense poses of one step: turn in place, then drive straight (robot.py's model)."""
    end = robot.step(pose, twist, dt)
    t = np.linspace(0.0, 1.0, n)
    turn = np.column_stack([np.full(n, pose.x), np.full(n, pose.y),
                            pose.yaw + t * (end.yaw - pose.yaw)])
    drive = np.column_stack([pose.x + t * (end.x - pose.x), pose.y + t * (end.y - pose.y),
                             np.full(n, end.yaw)])
    return np.vstack([turn, drive])


def test_robot_step_is_turn_then_drive():
    # motion_clearance assumes this model; if robot.py changes, World must change with it
    robot = RobotModel()
    end = robot.step(Pose(1.0, 2.0, 0.3), Twist(0.7, -1.1), 0.2)
    yaw = 0.3 - 1.1 * 0.2
    assert end.yaw == pytest.approx(yaw)
    assert (end.x, end.y) == pytest.approx((1.0 + 0.14 * math.cos(yaw), 2.0 + 0.14 * math.sin(yaw)))


def test_straight_step_grazes_point_at_known_distance():
    robot = RobotModel(radius=0.5)
    world = World([[0.37, 0.7]])
    pose, twist = Pose(0.0, 0.0, 0.0), Twist(10.0, 0.0)  # (0, 0) -> (1, 0)
    assert world.motion_clearance(pose, twist, 0.1, robot) == pytest.approx(0.2, abs=1e-12)
    ends = world.clearance(np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]), robot)
    assert ends.min() > 0.29
    # obstacle behind the start: the closest approach is the start itself
    assert World([[-0.3, 0.4]]).motion_clearance(pose, twist, 0.1, robot) == pytest.approx(0.0)


def test_short_step_penetrating_half_a_millimetre_is_reported():
    robot = RobotModel(radius=0.15)
    world = World([[0.015, 0.1495]])  # 0.1495 m from the middle of a 0.03 m step
    pose, twist = Pose(0.0, 0.0, 0.0), Twist(0.3, 0.0)
    poses = world.motion_poses(pose, twist, 0.1, robot)
    assert len(poses) == 2  # footprint/4 sampling sees only the end points ...
    assert world.clearance(poses, robot).min() > 0  # ... which are clear
    assert world.motion_clearance(pose, twist, 0.1, robot) == pytest.approx(-0.0005, abs=1e-12)


def test_arc_kernel_closest_approach():
    # unit arc about the origin from 0 to pi/2, point (2, 2): closest at pi/4
    got = arc_box_min(-2.0, -2.0, 1.0, 0.0, math.pi / 2, 0.0, 0.0)
    assert got == pytest.approx(2 * math.sqrt(2) - 1, abs=1e-12)
    # stopping short of pi/4 the end point is closest; swept clockwise the start is
    short = arc_box_min(-2.0, -2.0, 1.0, 0.0, math.pi / 8, 0.0, 0.0)
    assert short == pytest.approx(math.hypot(2 - math.cos(math.pi / 8), 2 - math.sin(math.pi / 8)))
    back = arc_box_min(-2.0, -2.0, 1.0, 0.0, -math.pi / 2, 0.0, 0.0)
    assert back == pytest.approx(math.hypot(1.0, 2.0))


def test_rectangle_turning_in_place_passes_point_with_its_corner():
    corner = math.atan2(0.25, 0.6)  # RECT's front-left corner, 0.65 m from the centre
    q = 0.66 * np.array([math.cos(corner + 0.05), math.sin(corner + 0.05)])
    world = World([q])
    pose, twist = Pose(0.0, 0.0, 0.0), Twist(0.0, 1.0)  # turns 0.1 rad: the corner sweeps past q
    assert world.motion_clearance(pose, twist, 0.1, RECT) == pytest.approx(0.01, abs=1e-12)
    ends = world.clearance(np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.1]]), RECT)
    assert ends.min() > 0.011


def test_wall_segments():
    robot = RobotModel(radius=0.2)
    world = World([], segments=[[1.0, -1.0, 1.0, 1.0]])
    pose = Pose(0.0, 0.5, 0.0)
    assert world.clearance(pose.as_array(), robot)[0] == pytest.approx(0.8)
    assert world.motion_clearance(pose, Twist(5.0, 0.0), 0.1, robot) == pytest.approx(0.3)
    wall_end = World([], segments=[[1.0, 0.45, 3.0, 0.45]])
    got = wall_end.motion_clearance(Pose(0.0, 0.0, 0.0), Twist(4.0, 0.0), 0.1, RECT)
    assert got == pytest.approx(0.2)  # the top edge y = 0.25 slides under the wall y = 0.45
    # crossing the wall is contact: minus the inscribed radius
    assert wall_end.motion_clearance(Pose(1.5, 0.0, 0.0), Twist(0.0, 2.0), 0.5, RECT) == \
        pytest.approx(-0.25)


def _dense_obstacles(pts, grid, segments):
    """Obstacle point clouds: points as given, cell boundaries and segments densely."""
    clouds = [pts]
    t = np.linspace(0.0, 1.0, 601)[:, None]
    if grid is not None:
        h = 0.5 * grid.resolution
        s = np.linspace(-h, h, 161)
        ring = np.vstack([np.column_stack([s, np.full_like(s, e)]) for e in (-h, h)]
                         + [np.column_stack([np.full_like(s, e), s]) for e in (-h, h)])
        clouds += [ring + c for c in grid.occupied_points()]
    for x0, y0, x1, y1 in segments:
        clouds.append(np.column_stack([x0 + t[:, 0] * (x1 - x0), y0 + t[:, 0] * (y1 - y0)]))
    return clouds


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from(["circle", "rectangle"]),
       st.sampled_from(["points", "cells", "segments"]))
def test_motion_clearance_never_exceeds_dense_truth(seed, shape, kind):
    """Reported <= dense-sampled truth (which is >= the true clearance) and, when clear, within
    the sampling error of it: exact for points and circles, never loose for the rectangle."""
    rng = np.random.default_rng(seed)
    robot = RobotModel(shape=shape, radius=rng.uniform(0.1, 0.6), length=rng.uniform(0.3, 1.4),
                       width=rng.uniform(0.2, 0.6))
    pts, grid, segs, rad = np.zeros((0, 2)), None, np.zeros((0, 4)), 0.0
    if kind == "points":
        pts, rad = rng.uniform(-2.5, 2.5, (8, 2)), rng.uniform(0.0, 0.2)
    elif kind == "cells":
        res = rng.uniform(0.1, 0.5)
        grid = OccupancyGrid.from_array(rng.random((10, 10)) < 0.06, resolution=res,
                                        origin=(-5 * res, -5 * res))
    else:
        segs = rng.uniform(-2.0, 2.0, (3, 4))
    world = World(pts, rad, grid=grid, segments=segs)
    pose = Pose(*rng.uniform(-0.5, 0.5, 2), rng.uniform(-math.pi, math.pi))
    twist, dt = Twist(rng.uniform(-1.0, 3.0), rng.uniform(-3.0, 3.0)), rng.uniform(0.05, 0.3)
    got = world.motion_clearance(pose, twist, dt, robot)
    poses = step_poses(pose, twist, dt, robot)
    truth = math.inf
    for cloud in _dense_obstacles(pts, grid, segs):
        if len(cloud) == 0:
            continue
        qx, qy = cloud[None, :, 0], cloud[None, :, 1]
        x, y, yaw = poses[:, 0:1], poses[:, 1:2], poses[:, 2:3]
        if shape == "circle":
            d = np.hypot(qx - x, qy - y) - robot.radius
        else:
            d = rect_sdist(qx, qy, x, y, yaw, 0.5 * robot.length, 0.5 * robot.width)
        truth = min(truth, float(d.min()) - rad)
    if not math.isfinite(truth):
        assert got == math.inf
        return
    assert got <= truth + 1e-9
    if truth > 0.0:
        end = robot.step(pose, twist, dt)
        gap = (robot.footprint_radius * abs(end.yaw - pose.yaw)
               + math.hypot(end.x - pose.x, end.y - pose.y)) / 1200
        if grid is not None:
            gap += grid.resolution / 320
        if len(segs):
            gap += np.hypot(segs[:, 2] - segs[:, 0], segs[:, 3] - segs[:, 1]).max() / 1200
        assert got >= truth - gap - 1e-9


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_kernels_match_dense_sampling(seed):
    rng = np.random.default_rng(seed)
    a, b = rng.uniform(0.0, 1.0, 2) * (rng.random(2) > 0.25)
    x0, y0, x1, y1 = rng.uniform(-2.0, 2.0, 4)
    t = np.linspace(0.0, 1.0, 20001)
    dense = rect_sdist(x0 + t * (x1 - x0), y0 + t * (y1 - y0), 0.0, 0.0, 0.0, a, b).min()
    got = segment_box_min(x0, y0, x1, y1, a, b)
    assert dense - math.hypot(x1 - x0, y1 - y0) / 20000 - 1e-12 <= got <= dense + 1e-12
    cx, cy, r = *rng.uniform(-2.0, 2.0, 2), rng.uniform(0.0, 2.0)
    phi0, sweep = rng.uniform(-7.0, 7.0), rng.uniform(-7.0, 7.0)
    p = np.linspace(phi0, phi0 + sweep, 40001)
    dense = rect_sdist(cx + r * np.cos(p), cy + r * np.sin(p), 0.0, 0.0, 0.0, a, b).min()
    got = arc_box_min(cx, cy, r, phi0, sweep, a, b)
    assert dense - r * abs(sweep) / 40000 - 1e-12 <= got <= dense + 1e-12


def test_far_obstacles_do_not_change_the_answer():
    rng = np.random.default_rng(5)
    near = rng.uniform(-1.5, 1.5, (30, 2))
    far = rng.uniform(-40.0, 40.0, (3000, 2))
    far = far[np.hypot(far[:, 0], far[:, 1]) > 5.0]
    grid = OccupancyGrid.from_array(rng.random((60, 60)) < 0.3, resolution=0.5, origin=(10, 10))
    for robot in (RobotModel(radius=0.3), RECT):
        for _ in range(20):
            pose = Pose(*rng.uniform(-1.0, 1.0, 2), rng.uniform(-3.0, 3.0))
            twist = Twist(rng.uniform(-0.5, 1.0), rng.uniform(-1.0, 1.0))
            alone = World(near, 0.05).motion_clearance(pose, twist, 0.1, robot)
            crowd = World(np.vstack([near, far]), 0.05, grid=grid)
            assert crowd.motion_clearance(pose, twist, 0.1, robot) == alone
