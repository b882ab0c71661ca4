import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from groundnav.control import DWAConfig, DWAPlanner
from groundnav.control.window import axis_samples, dynamic_window, sample_window
from groundnav.errors import ConfigError
from groundnav.geometry import Pose, Twist
from groundnav.grid import OccupancyGrid
from groundnav.sim.world import World

OBS = np.array([(-1, -1), (0, 2), (4, 2), (5, 4), (5, 5), (5, 6), (5, 9), (8, 9), (7, 9),
                (8, 10), (9, 11), (12, 13), (12, 12), (15, 15), (13, 13)], float)
START, GOAL = Pose(0.0, 0.0, math.pi / 8), (10.0, 10.0)
FAST = {"yaw_rate_resolution": math.radians(1.0), "v_resolution": 0.02}


def grid_path(points, start, goal, clearance):
    """Dijkstra (csgraph) path on an 8-connected, inflated 0.25 m grid: the ROS global plan."""
    grid = OccupancyGrid.from_points(points[:, 0], points[:, 1], 0.25, (-3, 17, -3, 17))
    free = ~grid.inflated(clearance).occupied
    rows, cols = free.shape
    idx = np.arange(rows * cols).reshape(rows, cols)
    src, dst, w = [], [], []
    for dr, dc in [(0, 1), (1, 0), (1, 1), (1, -1)]:
        a = idx[max(0, -dr):rows - max(0, dr), max(0, -dc):cols - max(0, dc)]
        b = idx[max(0, dr):rows - max(0, -dr) or None, max(0, dc):cols - max(0, -dc) or None]
        ok = free.ravel()[a.ravel()] & free.ravel()[b.ravel()]
        src += list(a.ravel()[ok])
        dst += list(b.ravel()[ok])
        w += [0.25 * math.hypot(dr, dc)] * int(ok.sum())
    g = coo_matrix((w, (src, dst)), shape=(rows * cols,) * 2).tocsr()
    s = idx[grid.world_to_cell(*start)]
    t = idx[grid.world_to_cell(*goal)]
    _, pred = dijkstra(g, directed=False, indices=s, return_predecessors=True)
    cells = [t]
    while cells[-1] != s:
        cells.append(pred[cells[-1]])
    r, c = np.divmod(np.array(cells[::-1]), cols)
    return np.column_stack(grid.cell_to_world(r, c))


def drive(cfg, path=None, max_steps=1500):
    """Plain loop: planner.command + robot.step; collisions checked by brute force."""
    planner, robot = DWAPlanner(cfg), cfg.robot()
    pose, twist = START, Twist()
    min_clear = away = np.inf
    for step in range(1, max_steps + 1):
        twist, _ = planner.command(pose, twist, GOAL, OBS, path=path)
        pose = robot.step(pose, twist, cfg.dt)
        centre = np.hypot(*(OBS - pose.xy).T).min()
        min_clear = min(min_clear, centre - cfg.robot_radius)
        if pose.distance_to(*START.xy) > 2.0:
            away = min(away, centre)
        assert min_clear > 0, f"collision at step {step}: {pose}"
        if pose.distance_to(*GOAL) <= 1.0:
            return step, min_clear, away
    pytest.fail(f"goal not reached in {max_steps} steps, stopped at {pose}")


@pytest.mark.parametrize("objective", ["pythonrobotics", "fox1997", "ros"])
def test_classic_dwa_field_reaches_goal(objective):
    cfg = DWAConfig(objective=objective)
    path = grid_path(OBS, START.xy, GOAL, 1.3) if objective == "ros" else None
    steps, min_clear, _ = drive(cfg, path)
    assert steps < 1500 and min_clear > 0


def test_higher_speed_arrives_sooner_and_bigger_robot_keeps_clearance():
    slow, _, _ = drive(DWAConfig(max_speed=0.6, **FAST))
    fast, _, _ = drive(DWAConfig(max_speed=1.0, **FAST))
    assert fast < slow
    # once away from the start (1.41 m from (-1, -1)) a bigger robot keeps its centre farther
    _, _, small = drive(DWAConfig(objective="fox1997", robot_radius=0.5, **FAST))
    _, _, big = drive(DWAConfig(objective="fox1997", robot_radius=1.0, **FAST))
    assert big > small


def test_window_sample_counts_by_hand():
    cfg = DWAConfig()
    window = dynamic_window(cfg.limits(), 0.0, 0.0, cfg.dt)
    assert window == pytest.approx((-0.02, 0.02, -math.radians(4), math.radians(4)))
    samples = sample_window(window, cfg.v_resolution, cfg.yaw_rate_resolution)
    assert len(samples) == 5 * 81
    _, ev = DWAPlanner(cfg).command(START, Twist(), GOAL, OBS)
    assert ev.trajectories.shape == (405, 30, 3)
    _, ev = DWAPlanner(cfg.replace(predict_time=1.5)).command(START, Twist(), GOAL, OBS)
    assert ev.trajectories.shape == (405, 15, 3)
    _, ev = DWAPlanner(cfg.replace(yaw_rate_resolution=math.radians(1.0))).command(
        START, Twist(), GOAL, OBS)
    assert len(ev.samples) == 5 * 9
    # near the speed limit the window is clipped; the upper end is still sampled
    window = dynamic_window(cfg.limits(), 0.995, 0.0, cfg.dt)
    assert window[1] == 1.0
    vs = axis_samples(window[0], window[1], 0.01)
    assert vs[0] == pytest.approx(0.975) and vs[-1] == 1.0 and len(vs) == 4


@given(st.floats(0, 1), st.floats(0, 0.3))
def test_axis_samples_include_both_ends(lo, span):
    vs = axis_samples(lo, lo + span, 0.01)
    assert vs[0] == pytest.approx(lo, abs=1e-7) and vs[-1] == pytest.approx(lo + span, abs=1e-7)
    assert np.all(np.diff(vs) > 0) and np.all(np.diff(vs) <= 0.01 + 1e-9)


state = st.tuples(
    st.floats(-2, 8), st.floats(-2, 8), st.floats(-math.pi, math.pi),
    st.floats(-0.6, 1.2), st.floats(-1.0, 1.0),
)


@settings(max_examples=40, deadline=None)
@given(state, st.sampled_from(["pythonrobotics", "fox1997", "ros"]),
       st.sampled_from(["circle", "rectangle"]))
def test_command_inside_window_and_never_colliding(s, objective, shape):
    x, y, yaw, v, w = s
    cfg = DWAConfig(objective=objective, robot_type=shape, robot_radius=0.5, **FAST)
    pose, twist = Pose(x, y, yaw), Twist(v, w)
    cmd, ev = DWAPlanner(cfg).command(pose, twist, GOAL, OBS)
    lo_v, hi_v, lo_w, hi_w = dynamic_window(cfg.limits(), v, w, cfg.dt)
    tol = 1e-7
    assert lo_v - tol <= cmd.v <= hi_v + tol and lo_w - tol <= cmd.omega <= hi_w + tol
    assert (cmd.v, cmd.omega) == tuple(ev.samples[ev.chosen])
    truth = World(OBS).clearance(ev.trajectories.reshape(-1, 3), cfg.robot())
    truth = truth.reshape(ev.trajectories.shape[:2]).min(axis=1)
    assert np.all(truth[ev.admissible] > 0)
    if ev.admissible.any():
        assert not ev.stopped and ev.admissible[ev.chosen] and truth[ev.chosen] > 0
    else:
        assert ev.stopped and "no admissible" in ev.reason


def test_no_admissible_trajectory_stops_safely():
    ring = np.column_stack([np.cos(np.linspace(0, 2 * np.pi, 72)),
                            np.sin(np.linspace(0, 2 * np.pi, 72))]) * 1.05
    cfg = DWAConfig(**FAST)
    cmd, ev = DWAPlanner(cfg).command(Pose(0, 0, 0), Twist(0.5, 0.0), GOAL, ring)
    assert ev.stopped and not ev.admissible.any()
    assert "no admissible" in ev.reason
    assert cmd.v == pytest.approx(0.48)  # every stop hits the ring: brake hardest
    # among the strongest decelerations, the one whose stop (brute force) keeps the most
    robot = cfg.robot_model
    ties = ev.samples[np.isclose(ev.samples[:, 0], 0.48)]
    truth = [_stopping_clearance(robot, np.zeros(3), v, w, cfg.dt, cfg.max_accel,
                                 cfg.max_delta_yaw_rate, ring) for v, w in ties]
    mine = _stopping_clearance(robot, np.zeros(3), cmd.v, cmd.omega, cfg.dt, cfg.max_accel,
                               cfg.max_delta_yaw_rate, ring)
    assert mine >= max(truth) - 2e-3  # the bound is within a chord shortfall of the truth


def test_stuck_fix_turns_in_place_only_for_pythonrobotics():
    wall = np.column_stack([np.full(41, 1.3), np.linspace(-2, 2, 41)])
    cfg = DWAConfig(**FAST)
    cmd, ev = DWAPlanner(cfg).command(Pose(0, 0, 0), Twist(0.0, 0.0), (5, 0), wall)
    if abs(ev.samples[np.argmin(ev.cost), 0]) < cfg.stuck_speed:
        assert "stuck" in ev.reason and cmd.omega == pytest.approx(-math.radians(4))


def test_grid_obstacles():
    grid = OccupancyGrid.from_points(OBS[:, 0], OBS[:, 1], 0.25, (-3, 17, -3, 17))
    cfg = DWAConfig(robot_radius=0.5, **FAST)
    cmd, ev = DWAPlanner(cfg).command(START, Twist(), GOAL, grid)
    assert ev.admissible.any() and not ev.stopped
    assert set(ev.scores) == {"to_goal", "speed", "obstacle"}


@pytest.mark.parametrize(
    "kwargs, field",
    [({"max_speed": float("nan")}, "max_speed"), ({"dt": -0.1}, "dt"),
     ({"min_speed": 2.0}, "min_speed"), ({"v_resolution": 0.5}, "v_resolution"),
     ({"yaw_rate_resolution": 1.0}, "yaw_rate_resolution"), ({"predict_time": 0.05},
                                                              "predict_time"),
     ({"robot_radius": 0.0}, "robot_radius"), ({"objective": "magic"}, "objective"),
     ({"to_goal_cost_gain": -1.0}, "to_goal_cost_gain"), ({"brake_decel": -1.0}, "brake_decel")],
)
def test_bad_config_raises_naming_field(kwargs, field):
    with pytest.raises(ConfigError, match=field):
        DWAConfig(**kwargs)


def test_from_dict_and_bad_inputs():
    with pytest.raises(ConfigError, match="bogus"):
        DWAConfig.from_dict({"bogus": 1})
    assert DWAConfig.from_dict({"max_speed": 2.0}).max_speed == 2.0
    with pytest.raises(ConfigError, match="finite"):
        DWAPlanner().command(START, Twist(), GOAL, [[0.0, float("nan")]])


def test_arrive_speed_braking_and_turning_limits():
    import math

    from groundnav.control.dwa import arrive_speed

    w = math.radians(40)
    # straight ahead: only braking limits, sqrt(2 * 0.2 * 2)
    assert arrive_speed(np.array([0.0, 0.0, 0.0]), np.array([2.0, 0.0]), 1.0, 0.2, w) == (
        pytest.approx(math.sqrt(0.8)))
    # 90 degrees to the side, 1 m away: the circle through it has R = 0.5 m -> v <= w * 0.5
    assert arrive_speed(np.array([0.0, 0.0, 0.0]), np.array([0.0, 1.0]), 1.0, 0.2, w) == (
        pytest.approx(w * 0.5))
    # far ahead: max_speed
    assert arrive_speed(np.array([0.0, 0.0, 0.0]), np.array([50.0, 0.0]), 1.0, 0.2, w) == 1.0


def test_free_arc_distance_matches_hand_geometry():
    from groundnav.control.dwa import free_arc_distance
    from groundnav.control.obstacles import PointObstacles

    robot = DWAConfig(robot_radius=0.5).robot()
    ds = robot.footprint_radius / 4
    obs = PointObstacles(np.array([[3.0, 0.0]]))
    samples = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 0.5], [1.0, 1.0]])
    d = free_arc_distance(np.array([0.0, 0.0, 0.0]), samples, obs, robot, cap=5.0)
    # straight ahead the disc touches the point after 3 - 0.5 = 2.5 m (sampled every ds m)
    assert 2.5 - ds - 1e-9 <= d[0] <= 2.5
    assert d[1] == 5.0  # reversing: nothing behind
    assert d[2] == 5.0  # turning in place does not translate
    # on the unit circle (omega / v = 1) the centre stays within 2 m of the origin: the
    # point at (3, 0) is at least 1 m away, never touched
    assert d[3] == 5.0


def test_fox_admissibility_uses_braking_distance_along_the_arc():
    wall = np.column_stack([np.full(21, 2.0), np.linspace(-1, 1, 21)])
    # a 1 s horizon: driving straight at 0.9 m/s stays clear of the wall within the rollout...
    cfg = DWAConfig(objective="fox1997", robot_radius=0.5, predict_time=1.0, **FAST)
    _, ev = DWAPlanner(cfg).command(Pose(0, 0, 0), Twist(0.9, 0.0), (5.0, 0.0), wall)
    straight = np.isclose(ev.samples[:, 1], 0.0)
    fast = straight & (ev.samples[:, 0] > 0.8)
    assert fast.any() and np.all(ev.min_clearance[fast] > 0.3)
    # ...but the free distance along that line is about 1.5 m, and the robot can only brake
    # to a stop within it from v <= sqrt(2 * 1.5 * 0.2) = 0.77 m/s: not admissible
    assert not ev.admissible[fast].any()


NAN, INF = float("nan"), float("inf")


@pytest.mark.parametrize("objective", ["pythonrobotics", "fox1997", "ros"])
@pytest.mark.parametrize(
    "twist, field",
    [(Twist(NAN, 0.0), "twist.v"), (Twist(0.0, INF), "twist.omega"),
     (Twist(1e308, 0.0), "twist.v"), (Twist(0.0, -NAN), "twist.omega")],
)
def test_command_refuses_a_non_finite_twist_in_one_line(objective, twist, field):
    # Twist(nan, 0) used to command v = 1.0; Twist(0, inf) with ros: "negative dimensions"
    planner = DWAPlanner(DWAConfig(objective=objective, **FAST))
    with pytest.raises(ConfigError, match=rf"^{field} must be a finite number within") as err:
        planner.command(START, twist, GOAL, OBS)
    assert "\n" not in str(err.value) and repr(getattr(twist, field[6:])) in str(err.value)


def _raw_pose(x, y, yaw):
    """A Pose that skipped its own validation (as a duck-typed or unpickled one may)."""
    pose = object.__new__(Pose)
    for name, value in zip(("x", "y", "yaw"), (x, y, yaw), strict=True):
        object.__setattr__(pose, name, value)
    return pose


@pytest.mark.parametrize(
    "pose, field",
    [(_raw_pose(NAN, 0.0, 0.0), "pose.x"), (_raw_pose(0.0, INF, 0.0), "pose.y"),
     (_raw_pose(0.0, 0.0, NAN), "pose.yaw"), (Pose(1e308, 0.0, 0.0), "pose.x"),
     ((0.0, 0.0, 0.0), "pose must be a Pose")],
)
def test_command_refuses_a_bad_pose_in_one_line(pose, field):
    with pytest.raises(ConfigError, match=rf"^{field}") as err:
        DWAPlanner(DWAConfig(**FAST)).command(pose, Twist(), GOAL, OBS)
    assert "\n" not in str(err.value)


@pytest.mark.parametrize(
    "goal, path, field",
    [((NAN, 1.0), None, "goal"), ((1e7, 0.0), None, "goal"), ("ab", None, "goal"),
     ((1.0,), None, "goal"), ((1.0, 2.0), [[0.0, 0.0], [INF, 1.0]], "path"),
     ((1.0, 2.0), [[0.0, 0.0], [0.0, NAN]], "path"), ((1.0, 2.0), [[1.0, 2.0, 3.0]], "path")],
)
def test_command_refuses_a_bad_goal_or_path_in_one_line(goal, path, field):
    with pytest.raises(ConfigError, match=rf"^{field} must") as err:
        DWAPlanner(DWAConfig(objective="ros", **FAST)).command(START, Twist(), goal, OBS, path)
    assert "\n" not in str(err.value)


def test_command_accepts_an_empty_path_and_a_current_speed_beyond_the_limits():
    planner = DWAPlanner(DWAConfig(objective="ros", **FAST))
    cmd, ev = planner.command(START, Twist(), GOAL, OBS, np.zeros((0, 2)))
    assert ev.admissible.any()
    # faster than max_speed (1 m/s) is physical: the window collapses to the nearest reachable
    cmd, ev = planner.command(START, Twist(3.0, 0.0), GOAL, OBS)
    assert ev.window[:2] == pytest.approx((2.98, 2.98)) and cmd.v == pytest.approx(2.98)


def test_pass_speed_is_the_turning_limit_for_intermediate_sub_goals():
    from groundnav.control.dwa import arrive_speed, pass_speed

    w = math.radians(40)
    pose = np.zeros(3)
    # 90 degrees to the side, 1 m away: the circle through it has R = 0.5 m
    assert pass_speed(pose, np.array([0.0, 1.0]), 1.0, w) == pytest.approx(0.5 * w)
    # straight ahead: max_speed, however close (no braking: the robot need not stop there)
    assert pass_speed(pose, np.array([0.1, 0.0]), 1.0, w) == 1.0
    assert arrive_speed(pose, np.array([0.1, 0.0]), 1.0, 0.2, w) == pytest.approx(0.2)
    # the planner prefers it for an intermediate sub-goal: beside the robot, it does not speed
    # up towards max_speed (it used to, and orbited the sub-goal)
    planner = DWAPlanner(DWAConfig(**FAST))
    side = (0.0, 0.5)  # pass speed 0.25 m x 40 deg/s = 0.17 m/s, below the window's 0.28
    cmd, _ = planner.command(Pose(0.0, 0.0, 0.0), Twist(0.3, 0.0), side, np.zeros((0, 2)))
    assert cmd.v == pytest.approx(0.28)
    cmd, _ = planner.command(Pose(0.0, 0.0, 0.0), Twist(0.3, 0.0), (5.0, 0.0), np.zeros((0, 2)))
    assert cmd.v == pytest.approx(0.32)


def test_chord_shortfall_bounds_the_clearance_between_rollout_poses():
    # a disc whose centre moves along a chord: clear by c at both ends means clear by at least
    # c - shortfall all along it (checked densely against random points)
    from groundnav.control.dwa import chord_shortfall
    from groundnav.robot import RobotModel

    rng = np.random.default_rng(7)
    disc, dt = RobotModel(radius=0.3), 0.2
    for _ in range(2000):
        v = rng.uniform(-2.0, 2.0)
        a = rng.uniform(-1, 1, 2)
        t = rng.uniform(0, 2 * math.pi)
        b = a + abs(v) * dt * np.array([math.cos(t), math.sin(t)])
        p = rng.uniform(-1.5, 1.5, 2)
        ends = min(np.hypot(*(a - p)), np.hypot(*(b - p))) - disc.radius
        along = min(np.hypot(*(a + s * (b - a) - p)) for s in np.linspace(0, 1, 201))
        if ends >= 0:
            bound = ends - float(chord_shortfall(np.array([v]), dt, disc)[0])
            assert along - disc.radius >= bound - 1e-12
    assert chord_shortfall(np.array([1.0]), 0.1, RobotModel(shape="rectangle")) == 0.0


def _drive_at_wall(brake_check: bool, objective: str) -> float:
    """Closest approach (m, footprint) of a robot driving at 2 m/s at a wall 3 m ahead with a
    0.5 s horizon and 1 m/s^2 of braking (2 m to stop), goal behind the wall."""
    import numpy as np

    import groundnav as gn

    wall = np.column_stack([np.full(41, 3.5), np.linspace(-2.0, 2.0, 41)])
    cfg = gn.DWAConfig(max_speed=2.0, min_speed=0.0, max_accel=1.0, predict_time=0.5, dt=0.1,
                       v_resolution=0.1, yaw_rate_resolution=0.1, robot_radius=0.3,
                       objective=objective, brake_check=brake_check)
    planner = gn.DWAPlanner(cfg)
    pose, twist = gn.Pose(0.0, 0.0, 0.0), gn.Twist(2.0, 0.0)
    closest = np.inf
    for _ in range(60):
        twist, _ = planner.command(pose, twist, (8.0, 0.0), wall)
        pose = cfg.robot_model.step(pose, twist, 0.1)
        closest = min(closest, float(np.hypot(*(wall - [pose.x, pose.y]).T).min()) - 0.3)
    return closest


@pytest.mark.parametrize("objective", ["pythonrobotics", "ros"])
def test_brake_check_stops_before_a_wall_a_short_horizon_cannot_see(objective: str) -> None:
    assert _drive_at_wall(False, objective) <= 0.0  # the classic check sees 1 m: too late
    assert _drive_at_wall(True, objective) > 0.0


def _dense_step_clearance(robot, pose, v, w, dt, pts, n=4000):
    """Brute force: the rectangle's clearance to points over the step, sampled n times per
    phase (turn in place, then drive along the new heading), with an independent box distance."""
    import numpy as np

    hl, hw = robot.length / 2, robot.width / 2
    x0, y0, yaw0 = pose
    t = np.linspace(0.0, 1.0, n)
    yaws = np.concatenate([yaw0 + w * dt * t, np.full(n, yaw0 + w * dt)])
    xs = np.concatenate([np.full(n, x0), x0 + v * dt * t * np.cos(yaw0 + w * dt)])
    ys = np.concatenate([np.full(n, y0), y0 + v * dt * t * np.sin(yaw0 + w * dt)])
    dx = pts[None, :, 0] - xs[:, None]
    dy = pts[None, :, 1] - ys[:, None]
    c, s = np.cos(yaws)[:, None], np.sin(yaws)[:, None]
    lx, ly = np.abs(c * dx + s * dy) - hl, np.abs(-s * dx + c * dy) - hw
    outside = np.hypot(np.maximum(lx, 0), np.maximum(ly, 0))
    return float(np.where((lx > 0) | (ly > 0), outside, np.maximum(lx, ly)).min())


@pytest.mark.parametrize("seed", range(6))
def test_rectangle_first_step_bound_never_exceeds_the_swept_clearance(seed: int) -> None:
    import numpy as np

    import groundnav as gn

    rng = np.random.default_rng(seed)
    cfg = gn.DWAConfig(robot_type="rectangle", robot_length=0.51, robot_width=0.43,
                       max_yaw_rate=3.0, max_delta_yaw_rate=30.0, max_speed=2.0, dt=0.1)
    planner = gn.DWAPlanner(cfg)
    pose = np.array([0.0, 0.0, rng.uniform(-np.pi, np.pi)])
    samples = np.column_stack([rng.uniform(-0.5, 2.0, 40), rng.uniform(-3.0, 3.0, 40)])
    # obstacles close around the corners, where a turn sweeps outside the end poses
    ang = rng.uniform(0, 2 * np.pi, 60)
    pts = np.column_stack(np.array([np.cos(ang), np.sin(ang)]) * rng.uniform(0.3, 0.45, 60))
    obs = gn.control.as_obstacles(pts)
    bound = planner._first_step_clearance(obs, pose, samples)
    for (v, w), b in zip(samples, bound, strict=True):
        truth = _dense_step_clearance(cfg.robot_model, pose, v, w, 0.1, pts)
        assert b <= max(truth, 0.0) + 1e-9  # never more clearance than the swept footprint has


def test_stop_ahead_caps_the_preferred_speed_by_the_braking_distance():
    # sub-goal 1 m straight ahead, the final goal 0.2 m beyond it: braking from v needs
    # v^2 / (2 * 0.2 m/s^2) <= 1.2 m, so v <= 0.69 m/s and the robot at 1 m/s must brake
    planner = DWAPlanner(DWAConfig(objective="pythonrobotics", **FAST))
    free = np.zeros((0, 2))
    cmd, _ = planner.command(Pose(0, 0, 0), Twist(1.0, 0.0), (1.0, 0.0), free)
    assert cmd.v == pytest.approx(1.0)  # no stop known ahead: the classic pass speed
    cmd, ev = planner.command(Pose(0, 0, 0), Twist(1.0, 0.0), (1.0, 0.0), free, stop_ahead=0.2)
    assert cmd.v == pytest.approx(0.98)
    # far enough from the stop, nothing changes
    cmd, _ = planner.command(Pose(0, 0, 0), Twist(1.0, 0.0), (1.0, 0.0), free, stop_ahead=5.0)
    assert cmd.v == pytest.approx(1.0)
    with pytest.raises(ConfigError, match=r"^stop_ahead must be .* got -1\.0$"):
        planner.command(Pose(0, 0, 0), Twist(1.0, 0.0), (1.0, 0.0), free, stop_ahead=-1.0)


@pytest.mark.parametrize("objective", ["pythonrobotics", "fox1997", "ros"])
def test_no_admissible_step_grazes_through_a_point_the_robot_already_touches(objective):
    # a 0.5 m disc at 1 m/s leaves a point it touches (clearance 1e-8 m): the point is 0.4999
    # m above the chord of a straight step, so driving on passes 0.1 mm inside it mid-step,
    # though every rollout pose (the first 0.1 m ahead) is clear by more than the chord bound
    point = np.array([[0.01, 0.4999]])
    cfg = DWAConfig(objective=objective, robot_radius=0.5, **FAST)
    _, ev = DWAPlanner(cfg).command(Pose(0, 0, 0), Twist(1.0, 0.0), GOAL, point)
    ends = ev.trajectories[:, 0, :2]  # where each sample's next step ends (the centre moves
    t = np.clip(ends @ point[0] / (ends * ends).sum(1), 0.0, 1.0)  # straight from the origin)
    gap = np.hypot(*(point[0] - t[:, None] * ends).T) - 0.5  # hand geometry: point to chord
    assert gap.min() < 0  # some steps do pass through it
    assert np.all(gap[ev.admissible] > 0)


def _drive_at_wall_stop(stop_check: bool, objective: str, shape: str) -> float:
    """Closest approach (m, footprint, brute force) of a robot at 2 m/s towards a wall 3 m
    ahead, 0.5 s horizon, 1 m/s^2 braking (2 m to stop), goal behind the wall."""
    import groundnav as gn

    wall = np.column_stack([np.full(81, 3.5), np.linspace(-2.0, 2.0, 81)])
    cfg = gn.DWAConfig(max_speed=2.0, min_speed=0.0, max_accel=1.0, predict_time=0.5, dt=0.1,
                       v_resolution=0.1, yaw_rate_resolution=0.1, robot_radius=0.3,
                       robot_type=shape, robot_length=0.6, robot_width=0.4,
                       objective=objective, stop_check=stop_check)
    planner, robot = gn.DWAPlanner(cfg), cfg.robot_model
    pose, twist = gn.Pose(0.0, 0.0, 0.0), gn.Twist(2.0, 0.0)
    closest = np.inf
    for _ in range(60):
        twist, _ = planner.command(pose, twist, (8.0, 0.0), wall)
        if shape == "circle":
            new = robot.step(pose, twist, 0.1)
            closest = min(closest, float(np.hypot(*(wall - [new.x, new.y]).T).min()) - 0.3)
        else:
            closest = min(closest, _dense_step_clearance(robot, pose.as_array(), twist.v,
                                                         twist.omega, 0.1, wall, n=200))
            new = robot.step(pose, twist, 0.1)
        pose = new
    return closest


@pytest.mark.parametrize("shape", ["circle", "rectangle"])
@pytest.mark.parametrize("objective", ["pythonrobotics", "fox1997", "ros"])
def test_stop_check_stops_before_a_wall_a_short_horizon_cannot_see(objective, shape):
    assert _drive_at_wall_stop(False, objective, shape) <= 0.0  # classic: sees 1 m, too late
    assert _drive_at_wall_stop(True, objective, shape) > 0.0


def _stopping_clearance(robot, pose, v, w, dt, accel, yaw_accel, pts):
    """The better of the two stops (along the arc, each rate at its limit), brute force."""
    return max(_stop_brute(robot, pose, v, w, dt, accel, yaw_accel, pts, arc)
               for arc in (True, False))


def _stop_brute(robot, pose, v, w, dt, accel, yaw_accel, pts, arc):
    """Brute force: the footprint's least clearance over one step of (v, w) and then braking
    (along the arc, or each rate at its limit) until the robot stands (turn in place, then
    drive, each step), sampled densely; written apart from DWA's kernels."""
    import groundnav as gn

    p, best = gn.Pose(*pose), np.inf
    for _ in range(400):
        if shape_is_circle(robot):
            a = p.as_array()
            q = robot.step(p, gn.Twist(v, w), dt)
            seg = np.linspace(a[:2], q.as_array()[:2], 200)
            best = min(best, float(np.hypot(*(pts[None] - seg[:, None]).transpose(2, 0, 1))
                                   .min()) - robot.radius)
        else:
            best = min(best, _dense_step_clearance(robot, p.as_array(), v, w, dt, pts, n=200))
            q = robot.step(p, gn.Twist(v, w), dt)
        p = q
        if v == 0.0 and w == 0.0:
            break
        if arc:  # along the arc: both fall by one factor, within the tighter of the limits
            r = min([1.0] + ([accel * dt / abs(v)] if v else [])
                    + ([yaw_accel * dt / abs(w)] if w else []))
            v, w = v * (1 - r), w * (1 - r)
        else:
            v = max(v - accel * dt, 0.0) if v > 0 else min(v + accel * dt, 0.0)
            w = max(w - yaw_accel * dt, 0.0) if w > 0 else min(w + yaw_accel * dt, 0.0)
    return best


def shape_is_circle(robot) -> bool:
    return robot.shape == "circle"


@pytest.mark.parametrize("shape", ["circle", "rectangle"])
@pytest.mark.parametrize("seed", range(4))
def test_stop_clearance_never_exceeds_the_swept_clearance_of_stopping(shape, seed):
    import groundnav as gn

    rng = np.random.default_rng(seed)
    cfg = gn.DWAConfig(robot_type=shape, robot_radius=0.3, robot_length=0.6, robot_width=0.4,
                       max_speed=1.0, min_speed=-0.5, max_accel=0.5, max_yaw_rate=1.5,
                       max_delta_yaw_rate=2.0, dt=0.1, stop_check=True)
    planner = gn.DWAPlanner(cfg)
    pose = np.array([0.0, 0.0, rng.uniform(-np.pi, np.pi)])
    samples = np.column_stack([rng.uniform(-0.5, 1.0, 30), rng.uniform(-1.5, 1.5, 30)])
    ang = rng.uniform(0, 2 * np.pi, 80)
    pts = np.column_stack(np.array([np.cos(ang), np.sin(ang)]) * rng.uniform(0.45, 1.2, 80))
    obs = gn.control.as_obstacles(pts)
    from groundnav.control.window import rollout
    traj = rollout(pose, samples, 0.1, 5)
    bound = planner._stop_clearance(obs, pose, traj, samples)
    assert np.isfinite(bound).all()  # obstacles this near are never skipped
    for (v, w), b in zip(samples, bound, strict=True):
        truth = _stopping_clearance(cfg.robot_model, pose, v, w, 0.1, 0.5, 2.0, pts)
        assert b <= max(truth, 0.0) + 1e-9


def test_stop_check_refuses_a_turn_in_place_it_cannot_stop_before_a_corner_hits():
    # a 0.6 x 0.4 rectangle turning clockwise at 0.3 rad/s; braking at 0.7 rad/s^2 turns it
    # 0.3^2 / (2 * 0.7) + 0.03 = 0.094 rad more. A point just outside the corner's arc that far
    # on: the classic check (turns sampled at the poses) admits keeping on, stop_check not
    import groundnav as gn

    kw = dict(robot_type="rectangle", robot_length=0.6, robot_width=0.4, max_speed=0.5,
              min_speed=0.0, max_accel=0.2, max_yaw_rate=0.7, max_delta_yaw_rate=0.7,
              dt=0.1, predict_time=0.2, v_resolution=0.02, yaw_rate_resolution=0.01,
              objective="pythonrobotics")
    corner = math.hypot(0.3, 0.2)
    ang = math.atan2(-0.2, 0.3) - 0.07  # 0.07 rad on along the clockwise turn
    pt = np.array([[corner * math.cos(ang), corner * math.sin(ang)]]) * 0.999
    twist = Twist(0.0, -0.3)
    classic = gn.DWAPlanner(gn.DWAConfig(**kw))
    safe = gn.DWAPlanner(gn.DWAConfig(stop_check=True, **kw))
    _, ev = classic.command(Pose(0, 0, 0), twist, (0.0, -3.0), pt)
    cmd, ev_safe = safe.command(Pose(0, 0, 0), twist, (0.0, -3.0), pt)
    keep = np.flatnonzero(np.isclose(ev.samples[:, 1], -0.3) & np.isclose(ev.samples[:, 0], 0.0))
    assert keep.size and ev.admissible[keep].all()
    assert (safe._stop_clearance(gn.control.as_obstacles(pt), np.zeros(3), ev.trajectories[keep],
                                 ev.samples[keep]) <= 0).all()
    truth = _stopping_clearance(safe.robot, np.zeros(3), 0.0, -0.3, 0.1, 0.2, 0.7, pt)
    assert truth < 0  # the refused motion does hit the point
    # what stop_check commands instead does stop clear of it (brute force)
    assert _stopping_clearance(safe.robot, np.zeros(3), cmd.v, cmd.omega, 0.1, 0.2, 0.7, pt) > 0


def test_lazy_stop_check_chooses_what_checking_every_sample_would():
    import groundnav as gn

    filtered = 0
    for seed in range(40):
        rng = np.random.default_rng(seed)
        kw = dict(robot_type=("circle", "rectangle")[seed % 2], robot_radius=0.3,
                  robot_length=0.6, robot_width=0.4,
                  objective=("pythonrobotics", "fox1997", "ros")[seed % 3], predict_time=1.0,
                  **FAST)  # a 1 s horizon: the classic check admits stops that do not fit
        classic = gn.DWAPlanner(gn.DWAConfig(**kw))
        lazy = gn.DWAPlanner(gn.DWAConfig(stop_check=True, **kw))
        pts = rng.uniform(-1.0, 3.0, (30, 2))
        pts = pts[np.hypot(*pts.T) > 1.0][:12]
        twist = gn.Twist(float(rng.uniform(0.5, 1.0)), float(rng.uniform(-0.5, 0.5)))
        _, ev = classic.command(gn.Pose(0, 0, 0), twist, (4.0, 1.0), pts)
        cmd, ev_lazy = lazy.command(gn.Pose(0, 0, 0), twist, (4.0, 1.0), pts)
        # every sample's stop checked at once, the unsafe ones dropped, then argmin
        full = lazy._stop_clearance(gn.control.as_obstacles(pts), np.zeros(3),
                                    ev.trajectories, ev.samples)
        cost = np.where(full > 0.0, ev.cost, np.inf)
        filtered += int(np.isfinite(ev.cost).sum() > np.isfinite(cost).sum())
        if np.isfinite(cost).any():
            want = ev.samples[int(np.argmin(cost))]
            assert not ev_lazy.stopped and (cmd.v, cmd.omega) == pytest.approx(tuple(want))
        else:
            assert ev_lazy.stopped
    assert filtered >= 4  # the scenes do drop samples the classic check admits
