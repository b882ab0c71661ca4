"""MPPI: critics against hand-checked values, the compiled pass against the exact clearance of
obstacles.py and the simulator, determinism, the no-collision property, and scenario runs."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import groundnav as gn
from groundnav.control import CONTROLLERS, make_controller
from groundnav.control.mppi import MPPIConfig, MPPIPlanner, savgol_weights
from groundnav.control.mppi_critics import (
    ConstraintCritic,
    CostCritic,
    GoalAngleCritic,
    GoalCritic,
    MPPIContext,
    ObstacleCritic,
    PathAlignCritic,
    PathFollowCritic,
    PreferForwardCritic,
    _pairwise_sum,
    local_path,
)
from groundnav.control.mppi_rollout import (
    SMALL_TURN,
    ObstacleHash,
    evaluate,
    polyline_distance,
    pursuit_sequences,
    sample_evaluate,
)
from groundnav.control.obstacles import PointObstacles
from groundnav.costmap import Costmap
from groundnav.errors import ConfigError
from groundnav.geometry import Pose, Twist
from groundnav.grid import OccupancyGrid
from groundnav.navigation.navigator import Navigator
from groundnav.robot import KinematicLimits, RobotModel
from groundnav.sim.world import World

DISC = RobotModel(KinematicLimits(1.0, -0.5, 1.0, 0.5, 2.0), radius=0.25)
BOX = RobotModel(KinematicLimits(1.0, -0.5, 1.0, 0.5, 2.0), shape="rectangle", length=0.6,
                 width=0.4)


def ctx(traj, *, pose=(0.0, 0.0, 0.0), goal=(10.0, 0.0), path=None, clearance=None, hit=None,
        raw=None, controls=None, robot=DISC, dt=0.1, costmap=None) -> MPPIContext:
    traj = np.asarray(traj, dtype=float)
    k, n_t = traj.shape[:2]
    path = np.array([pose[:2], goal]) if path is None else np.asarray(path, float)
    controls = np.zeros((k, n_t, 2)) if controls is None else np.asarray(controls, float)
    return MPPIContext(np.asarray(pose, float), np.asarray(goal, float), path,
                       controls if raw is None else np.asarray(raw, float), controls,
                       np.full((k, n_t), 10.0) if clearance is None else np.asarray(clearance),
                       np.ones(k), np.full(k, n_t) if hit is None else np.asarray(hit), robot,
                       dt, costmap)


def scored(critic, traj, **kw) -> np.ndarray:
    critic.prepare(ctx(traj, **kw))
    return critic.score(np.asarray(traj, dtype=float))


# ---------------------------------------------------------------------------- critics
def test_obstacle_critic_repulsion_and_collision_by_hand():
    traj = np.zeros((3, 3, 3))
    clear = np.array([[0.3, 0.15, 0.0], [0.6, 0.6, 0.6], [0.6, 0.6, 0.6]])
    out = scored(ObstacleCritic(repulsion_distance=0.3, collision_cost=6.0), traj,
                 clearance=clear, hit=[3, 1, 0])
    # repulsion (0 + 0.5 + 1) / 3; a collision at step 1 of 3 costs 6 * (2/3)^2; at 0 inf
    assert out[0] == pytest.approx(0.5)
    assert out[1] == pytest.approx(6.0 * 4 / 9)
    assert out[2] == math.inf


def test_cost_critic_points_uses_the_inflation_formula_on_clearance():
    traj = np.zeros((1, 3, 3))
    out = scored(CostCritic(inflation_radius=0.55, cost_scaling_factor=3.0), traj,
                 clearance=[[0.0, 0.1, 1.0]])
    # span = 0.55 - 0.25 (disc inscribed radius): exp(0), exp(-0.3), beyond the span 0
    assert out[0] == pytest.approx((1.0 + math.exp(-0.3) + 0.0) / 3)


def test_cost_critic_reads_the_costmap_on_grids():
    g = OccupancyGrid.from_ascii(["....", "...#"], resolution=0.5)
    cm = Costmap(g, inscribed_radius=0.3, inflation_radius=1.0, cost_scaling_factor=3.0)
    # bottom row costs [0, 30, 138, 254] (Costmap's doctest)
    traj = np.array([[[0.25, 0.25, 0.0], [0.75, 0.25, 0.0], [1.25, 0.25, 0.0],
                      [1.75, 0.25, 0.0]]])
    out = scored(CostCritic(), traj, costmap=cm)
    assert out[0] == pytest.approx((0 + 30 / 252 + 138 / 252 + 1.0) / 4)


def test_path_follow_distance_to_the_lookahead_point():
    traj = np.zeros((2, 2, 3))
    traj[0, -1, :2] = (3.0, 4.0)
    out = scored(PathFollowCritic(lookahead=3.0, goal_threshold=1.0), traj)
    # target (3, 0) on the x-axis path: poses (0, 0), (3, 4) -> (3 + 4) / 2; (0, 0) twice -> 3
    assert out.tolist() == pytest.approx([3.5, 3.0])
    near = scored(PathFollowCritic(lookahead=3.0, goal_threshold=1.0), traj, goal=(0.5, 0.0))
    assert near.tolist() == [0.0, 0.0]


def test_path_align_mean_distance_of_strided_poses():
    traj = np.zeros((1, 4, 3))
    traj[0, :, 1] = [5.0, 1.0, 5.0, 2.0]  # stride 2 measures poses 1 and 3
    out = scored(PathAlignCritic(length=20.0, stride=2), traj)
    assert out[0] == pytest.approx(1.5)


def test_goal_critic_only_near_the_goal():
    traj = np.array([[[1.0, 0.0, 0.0], [1.0, 1.0, 0.0]]])
    assert scored(GoalCritic(threshold=1.4), traj, goal=(1.0, 0.0))[0] == pytest.approx(0.5)
    assert scored(GoalCritic(threshold=1.4), traj, goal=(2.0, 0.0))[0] == 0.0


def test_goal_angle_heading_error_skips_arrived_poses():
    traj = np.array([[[0.0, 0.0, math.pi], [0.0, 0.0, math.pi / 2], [0.95, 0.0, 2.0]]])
    out = scored(GoalAngleCritic(threshold=1.4, arrival=0.25), traj, goal=(1.0, 0.0))
    assert out[0] == pytest.approx((math.pi + math.pi / 2) / 2)


def test_prefer_forward_and_constraint_by_hand():
    controls = np.array([[[-0.5, 0.0], [0.5, 0.0], [-1.0, 0.0]]])
    traj = np.zeros((1, 3, 3))
    assert scored(PreferForwardCritic(), traj, controls=controls)[0] == pytest.approx(0.15)
    raw = controls + np.array([[[0.2, -0.1], [0.0, 0.0], [0.0, 0.3]]])
    out = scored(ConstraintCritic(), traj, controls=controls, raw=raw)
    assert out[0] == pytest.approx((0.3 + 0.3) * 0.1)


@pytest.mark.parametrize("n", [*range(0, 40), 127, 128, 129, 255, 256, 1000, 4099])
def test_compiled_sum_is_numpys_sum_bit_for_bit(n):
    x = np.random.default_rng(n).standard_normal(n) * 10.0 ** np.linspace(-6, 6, n)
    assert _pairwise_sum(x, 0, n) == x.sum()


def test_compiled_critics_equal_the_numpy_formulas():
    rng = np.random.default_rng(5)
    k, n_t, dt = 50, 30, 0.1
    traj = rng.uniform(-2, 2, (k, n_t, 3))
    clear = rng.uniform(-0.1, 0.5, (k, n_t))
    hit = rng.integers(0, n_t + 1, k)
    controls = rng.uniform(-1, 1, (k, n_t, 2))
    raw = controls + rng.normal(0, 0.3, (k, n_t, 2))
    kw = {"clearance": clear, "hit": hit, "raw": raw, "controls": controls}
    late = (n_t - hit) / n_t
    rep = np.maximum(0.0, 1.0 - np.maximum(clear, 0.0) / 0.3).mean(axis=1)
    want = rep + np.where(hit < n_t, 20.0 * late * late, 0.0)
    want[hit == 0] = np.inf
    np.testing.assert_array_equal(scored(ObstacleCritic(1.0, 0.3, 20.0), traj, **kw), want)
    c = np.maximum(clear, 0.0)
    want = np.where(c <= 0.3, np.exp(-3.0 * c), 0.0).mean(axis=1)
    np.testing.assert_array_equal(scored(CostCritic(1.0, 0.55, 3.0), traj, **kw), want)
    want = np.hypot(traj[:, :, 0] - 1.0, traj[:, :, 1]).mean(axis=1)
    got = scored(GoalCritic(threshold=20.0), traj, goal=(1.0, 0.0), **kw)
    np.testing.assert_allclose(got, want, rtol=1e-14, atol=0.0)  # sqrt(dx^2 + dy^2), not hypot
    want = np.maximum(-controls[:, :, 0], 0.0).sum(axis=1) * dt
    np.testing.assert_array_equal(scored(PreferForwardCritic(), traj, **kw), want)
    want = np.abs(raw - controls).sum(axis=(1, 2)) * dt
    np.testing.assert_array_equal(scored(ConstraintCritic(), traj, **kw), want)


def test_local_path_cut_and_resampled():
    p = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]])
    assert local_path(p, 3.0).tolist() == [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0]]
    dense = np.column_stack([np.arange(9.0), np.zeros(9)])  # 8 segments of 1 m
    assert local_path(dense, 6.0, segments=2).tolist() == [[0.0, 0.0], [3.0, 0.0], [6.0, 0.0]]
    assert len(local_path(p, 4.0, segments=4)) == 3  # never upsampled


def test_savgol_weights_reproduce_polynomials():
    w = savgol_weights(9, 3)
    x = np.arange(-4, 5, dtype=float)
    assert float(w @ (2 - x + 0.5 * x**2 - 0.1 * x**3)) == pytest.approx(2.0)
    assert w.sum() == pytest.approx(1.0)


# ---------------------------------------------------------------------------- compiled pass
@pytest.mark.parametrize("robot", [DISC, BOX], ids=["circle", "rectangle"])
def test_pose_clearance_matches_obstacles_py(robot):
    rng = np.random.default_rng(3)
    pts = rng.uniform(-4, 4, (40, 2))
    raw = rng.normal(0.5, 0.5, (40, 12, 2))
    state = np.array([0.1, -0.2, 0.3, 0.2, 0.0])
    lim = np.array([-0.5, 1.0, 1.0, 0.5, 2.0])
    r = robot
    geom = np.array([0.0 if r.shape == "circle" else 1.0, r.radius, r.length / 2, r.width / 2,
                     r.footprint_radius, 0.05])
    h = ObstacleHash(pts, 0.05, cell=0.4)
    u, traj, clear, slack, hit = evaluate(state, raw, lim, 0.1, h, geom, 0.02, np.zeros(3), 0.5)
    truth = PointObstacles(pts, radius=0.05).clearance(traj.reshape(-1, 3), r).reshape(clear.shape)
    near = truth < 0.5
    assert near.any() and (~near).any()
    np.testing.assert_allclose(clear[near], truth[near], atol=1e-9)
    assert np.all(clear[~near] == 0.5)
    # clipped to the limits and the accelerations (from the current twist)
    dv = np.diff(np.concatenate([np.full((40, 1), 0.2), u[:, :, 0]], axis=1), axis=1)
    dw = np.diff(np.concatenate([np.zeros((40, 1)), u[:, :, 1]], axis=1), axis=1)
    assert np.all(np.abs(dv) <= 0.05 + 1e-12) and np.all(np.abs(dw) <= 0.2 + 1e-12)
    assert u[:, :, 0].min() >= -0.5 and u[:, :, 0].max() <= 1.0
    # the rollout is robot.step applied in sequence
    p = np.tile(state[:3], (40, 1))
    for t in range(12):
        p = r.step_array(p, u[:, t], 0.1)
        np.testing.assert_allclose(traj[:, t], p, atol=1e-12)
    assert np.all((hit < 12) == (slack <= 0))


@pytest.mark.parametrize("dt", [0.1, 0.6])  # turns below and above SMALL_TURN
def test_rollout_is_robot_step_for_small_and_large_turns(dt):
    rng = np.random.default_rng(8)
    raw = rng.normal(0.0, 2.0, (30, 20, 2))
    lim = np.array([-0.5, 1.0, 2.5, 2.0, 10.0])
    state = np.array([0.3, -0.1, 2.0, 0.2, 0.5])
    geom = np.array([0.0, 0.25, 0.0, 0.0, 0.25, 0.05])
    u, traj, *_ = evaluate(state, raw, lim, dt, ObstacleHash(np.zeros((0, 2)), 0.05, 1.0),
                           geom, 0.02, np.zeros(3), 0.5)
    turns = np.abs(u[:, :, 1]) * dt
    assert (turns > SMALL_TURN).any() == (dt > 0.5) and (turns <= SMALL_TURN).any()
    p = np.tile(state[:3], (30, 1))
    for t in range(20):
        p = DISC.step_array(p, u[:, t], dt)
        np.testing.assert_allclose(traj[:, t, :2], p[:, :2], rtol=0, atol=1e-13)
        np.testing.assert_array_equal(traj[:, t, 2], p[:, 2])


@pytest.mark.parametrize("robot", [DISC, BOX], ids=["circle", "rectangle"])
def test_sums_of_the_pass_are_what_the_critics_compute(robot):
    """The obstacle, prefer-forward and constraint critics give the same numbers from the
    compiled pass's sums as from the arrays (which the tests above check by hand and
    against NumPy), serial and threaded, with collisions and reversing in the batch."""
    rng = np.random.default_rng(4)
    pts = rng.uniform(-1.5, 1.5, (60, 2))
    pts = pts[np.hypot(*pts.T) > 0.6]
    lim = np.array([-0.5, 1.0, 1.0, 0.5, 2.0])
    r = robot
    geom = np.array([0.0 if r.shape == "circle" else 1.0, r.radius, r.length / 2, r.width / 2,
                     r.footprint_radius, 0.05])
    mean = np.tile([0.2, 0.0], (15, 1))
    state = np.array([0.0, 0.0, 0.4, 0.1, 0.0])
    out = [sample_evaluate(state, mean[None], mean, np.array([0.6, 0.8]), 3, 400, lim, 0.1,
                           ObstacleHash(pts, 0.05, 0.6), geom, 0.02, np.zeros(3), 0.45, par,
                           0.3) for par in (False, True)]
    for a, b in zip(*out, strict=True):
        np.testing.assert_array_equal(a, b)
    raw, u, traj, clear, slack, hit, sums = out[0]
    assert (hit < 15).any() and (hit == 15).any() and (u[:, :, 0] < 0).any()
    for critic in (ObstacleCritic(1.0, 0.3, 20.0), PreferForwardCritic(), ConstraintCritic()):
        got = []
        for s in (None, sums):
            critic.prepare(MPPIContext(state[:3], np.zeros(2), np.zeros((2, 2)), raw, u, clear,
                                       slack, hit, r, 0.1, None, s, 0.3))
            got.append(critic.score(traj))
        np.testing.assert_array_equal(got[0], got[1])


def test_polyline_distance_against_brute_force():
    rng = np.random.default_rng(0)
    traj = rng.uniform(-2, 2, (5, 6, 3))
    poly = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    got = polyline_distance(traj, poly, stride=2)
    ts = np.linspace(0, 1, 20001)
    dense = np.vstack([np.column_stack([ts, 0 * ts]), np.column_stack([0 * ts + 1, ts])])
    for k in range(5):
        for i, t in enumerate((1, 3, 5)):
            d = np.hypot(*(dense - traj[k, t, :2]).T).min()
            assert got[k, i] == pytest.approx(d, abs=1e-4)


def test_pursuit_turns_in_place_towards_a_point_behind():
    lim = np.array([-0.5, 1.0, 1.0, 0.5, 2.0])
    seq = pursuit_sequences(np.zeros(5), lim, 0.1, 30, np.array([[0.0, 0.0], [-5.0, 0.0]]),
                            np.array([1.0]))
    assert seq[0, :5, 0].max() < 0.01 and abs(seq[0, 5, 1]) > 0.9  # turns first, not drives
    assert seq[0, -1, 0] > 0.5  # then goes


# ---------------------------------------------------------------------------- planner
def small(**kw) -> MPPIPlanner:
    return MPPIPlanner(MPPIConfig(**{"robot": DISC, "batch_size": 300, "time_steps": 15, **kw}))


def test_deterministic_for_a_seed_and_reset_replays():
    obs = PointObstacles(np.array([[1.5, 0.1], [2.0, -0.6], [3.0, 0.5]]), radius=0.1)

    def drive(planner, steps=8):
        pose, twist, out = Pose(0, 0, 0), Twist(0, 0), []
        for _ in range(steps):
            twist, _ = planner.command(pose, twist, (5.0, 0.0), obs)
            pose = DISC.step(pose, twist, 0.1)
            out.append((twist.v, twist.omega))
        return out

    a, b = small(seed=7), small(seed=7)
    first = drive(a)
    assert first == drive(b)
    a.reset()
    assert drive(a) == first
    assert drive(small(seed=8)) != first


def test_reaches_full_speed_in_the_open():
    lim = KinematicLimits(2.0, -0.3, 2.0, 1.0, 6.0)
    robot = RobotModel(lim, radius=0.25)
    planner = MPPIPlanner(MPPIConfig(robot=robot, batch_size=500))
    path = np.column_stack([np.linspace(0, 30, 61), np.zeros(61)])
    pose, twist = Pose(0, 0, 0), Twist(0, 0)
    for _ in range(40):
        twist, _ = planner.command(pose, twist, (30.0, 0.0), None, path)
        pose = robot.step(pose, twist, 0.1)
    assert twist.v > 0.9 * lim.max_speed  # 4 s at 1 m/s^2: time-optimal needs ~2 m/s
    assert abs(pose.y) < 0.2


def test_brakes_when_everything_collides():
    wall = np.column_stack([np.full(41, 0.6), np.linspace(-2, 2, 41)])
    planner = small()
    twist, ev = planner.command(Pose(0, 0, 0), Twist(1.0, 0.0), (5.0, 0.0),
                                PointObstacles(wall, 0.05))
    assert ev.stopped and twist.v == pytest.approx(1.0 - 0.5 * 0.1)


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**31 - 1), n=st.integers(5, 60),
       shape=st.sampled_from(["circle", "rectangle"]))
def test_no_executed_step_collides(seed, n, shape):
    rng = np.random.default_rng(seed)
    pts = rng.uniform(-1.0, 6.0, (n, 2))
    robot = DISC if shape == "circle" else BOX
    world = World(pts, obstacle_radius=0.1)
    start = Pose(0.0, 0.0, float(rng.uniform(-math.pi, math.pi)))
    if world.clearance(start.as_array()[None], robot)[0] <= 0.05:
        return
    planner = MPPIPlanner(MPPIConfig(robot=robot, batch_size=200, time_steps=15, seed=seed))
    obs = PointObstacles(pts, radius=0.1)
    pose, twist = start, Twist(0.0, 0.0)
    for _ in range(40):
        twist, _ = planner.command(pose, twist, (5.0, 5.0), obs)
        assert world.motion_clearance(pose, twist, 0.1, robot) > 0.0
        pose = robot.step(pose, twist, 0.1)


# ---------------------------------------------------------------------------- configuration
def test_registered_and_built_from_scenarios():
    assert "mppi" in CONTROLLERS.names()
    sc = gn.get_scenario("dwa-field").with_overrides(
        {"local_planner.type": "mppi", "local_planner.params.batch_size": 500})
    planner = make_controller("mppi", sc)
    assert planner.config.batch_size == 500 and planner.robot.radius == 1.0


@pytest.mark.parametrize(("key", "value", "match"), [
    ("batch_size", 0, r"local_planner.params.batch_size must be an integer in 3 .. 100000"),
    ("temperature", 0.0, r"local_planner.params.temperature must be a number > 0"),
    ("sg_window", 4, r"local_planner.params.sg_window must be odd"),
    ("cost_weight", -1.0, r"local_planner.params.cost_weight must be a number >= 0"),
    ("no_such", 1, r"unknown key\(s\) \['no_such'\] for mppi"),
])
def test_bad_params_name_the_field(key, value, match):
    sc = gn.get_scenario("dwa-field").with_overrides(
        {"local_planner.type": "mppi", f"local_planner.params.{key}": value})
    with pytest.raises(ConfigError, match=match):
        make_controller("mppi", sc)


def test_bad_state_is_one_line_error():
    with pytest.raises(ConfigError, match="twist.v must be a finite number"):
        small().command(Pose(0, 0, 0), Twist(math.nan, 0.0), (1.0, 0.0), None)


# ---------------------------------------------------------------------------- scenarios
@pytest.mark.parametrize("name", ["dwa-field", "subgoal-12x12"])
def test_classic_scenarios_reach_the_goal_with_mppi(name):
    sc = gn.get_scenario(name).with_overrides({"local_planner.type": "mppi"})
    trace = Navigator(sc).run()
    assert trace.outcome == gn.Outcome.REACHED, trace.reason
    assert min(trace.clearances) > 0.0
    notes = [e.message for e in trace.events if e.kind == "controller"]
    if name == "dwa-field":  # no global planner: the controller says what it followed
        assert notes == ["mppi: no global path; following the straight line from the robot "
                         "to the goal"]
    else:
        assert notes == []
