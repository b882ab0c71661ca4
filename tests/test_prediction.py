"""Prediction of moving obstacles in the controllers: the space-time rollout check, DWA with
and without moving obstacles, and prediction on the crossing scenario."""

from __future__ import annotations

import math

import numpy as np
import pytest

import groundnav as gn
from groundnav.control.config import DWAConfig
from groundnav.control.dwa import DWAPlanner
from groundnav.control.obstacles import MovingObstacles, predicted_clearance
from groundnav.control.window import rollout
from groundnav.errors import ConfigError
from groundnav.geometry import Pose, Twist
from groundnav.robot import KinematicLimits, RobotModel
from groundnav.sim.world import box_sdist

ROBOTS = [RobotModel(KinematicLimits(max_speed=2.0), "circle", radius=0.3),
          RobotModel(KinematicLimits(max_speed=2.0), "rectangle", length=0.8, width=0.4)]


def _dense(mo, pose, traj, robot, dt, horizon, rate, n=200) -> np.ndarray:
    """Oracle: each piece between rollout poses as ``robot.step`` moves: the turn in place at
    the piece's start (disc where it is then), then the straight drive at the new yaw with the
    discs moving linearly in time; the clearance of every sample, each disc grown by ``rate``
    times the piece's end time."""
    k, n_t = traj.shape[:2]
    full = np.concatenate([np.broadcast_to(pose, (k, 1, 3)), traj], axis=1)
    out = np.full(k, np.inf)
    u = np.linspace(0.0, 1.0, n)
    for j in range(n_t):
        if j * dt >= horizon - 1e-9:
            break
        a, b = full[:, j], full[:, j + 1]
        drive = a[:, None, :] + u[None, :, None] * (b - a)[:, None, :]        # (K, n, 3)
        drive[..., 2] = b[:, None, 2]
        turn = np.repeat(a[:, None, :], n, axis=1)
        turn[..., 2] = a[:, None, 2] + u[None, :] * (b[:, None, 2] - a[:, None, 2])
        p = np.concatenate([turn, drive], axis=1)                             # (K, 2n, 3)
        q = np.concatenate([np.repeat(mo.positions_at([dt * j]), n, axis=0),
                            mo.positions_at(dt * (j + u))])                   # (2n, M, 2)
        rel = q[None] - p[:, :, None, :2]                                     # (K, n, M, 2)
        if robot.shape == "circle":
            d = np.hypot(rel[..., 0], rel[..., 1]) - robot.radius
        else:
            c, s = np.cos(p[..., 2])[..., None], np.sin(p[..., 2])[..., None]
            d = box_sdist(c * rel[..., 0] + s * rel[..., 1], c * rel[..., 1] - s * rel[..., 0],
                          0.5 * robot.length, 0.5 * robot.width)
        d = d - mo.radii - rate * dt * (j + 1)
        out = np.minimum(out, d.min(axis=(1, 2)))
    return out


@pytest.mark.parametrize("robot", ROBOTS, ids=["circle", "rectangle"])
def test_predicted_clearance_against_dense_sampling(robot):
    rng = np.random.default_rng(3)
    for _ in range(15):
        m = int(rng.integers(1, 4))
        mo = MovingObstacles(rng.uniform(-2, 2, (m, 2)), rng.uniform(-1.5, 1.5, (m, 2)),
                             rng.uniform(0.05, 0.3, m))
        pose = np.array([*rng.uniform(-0.5, 0.5, 2), rng.uniform(-math.pi, math.pi)])
        samples = np.column_stack([rng.uniform(-0.5, 2.0, 12), rng.uniform(-2.0, 2.0, 12)])
        dt, horizon, rate = 0.2, float(rng.uniform(0.5, 3.0)), float(rng.uniform(0, 0.3))
        traj = rollout(pose, samples, dt, 10)
        got = predicted_clearance(mo, pose, traj, robot, dt, horizon, rate)
        want = _dense(mo, pose, traj, robot, dt, horizon, rate)
        assert np.all(got <= want + 1e-9)  # never optimistic
        if robot.shape == "circle":  # exact for a disc (linear relative motion per piece)
            np.testing.assert_allclose(got, want, atol=2e-3)
        else:  # a lower bound, within half the piece's relative motion (<= 0.5 m here)
            assert np.all(want - got <= 0.5)


def test_positions_at_and_validation():
    mo = MovingObstacles([[1.0, 2.0], [0.0, 0.0]], [[0.5, 0.0], [0.0, -1.0]], [0.1, 0.2])
    np.testing.assert_allclose(mo.positions_at([1.0])[0], [[1.5, 2.0], [0.0, -1.0]])
    with pytest.raises(ConfigError, match="velocities must have shape"):
        MovingObstacles([[0.0, 0.0]], [[0.0, 0.0], [1.0, 1.0]], 0.1)
    with pytest.raises(ConfigError, match="positions must be finite"):
        MovingObstacles([[np.nan, 0.0]], [[0.0, 0.0]], 0.1)
    with pytest.raises(ConfigError, match="radii must be >= 0"):
        MovingObstacles([[0.0, 0.0]], [[0.0, 0.0]], -0.1)


def test_prediction_settings_are_validated():
    assert DWAConfig(prediction=False, prediction_horizon=1.0).prediction is False
    with pytest.raises(ConfigError, match="prediction must be true or false"):
        DWAConfig(prediction=1)
    with pytest.raises(ConfigError, match="prediction_horizon"):
        DWAConfig(prediction_horizon=0.0)
    with pytest.raises(ConfigError, match="prediction_inflation_rate"):
        DWAConfig(prediction_inflation_rate=-0.1)
    with pytest.raises(ConfigError, match="moving must be MovingObstacles"):
        DWAPlanner().command(Pose(0, 0, 0), Twist(0, 0), (3, 0), [[5.0, 5.0]],
                             moving=[[1.0, 0.0]])


def test_empty_moving_obstacles_change_nothing():
    planner = DWAPlanner(DWAConfig(v_resolution=0.02, yaw_rate_resolution=0.02))
    args = (Pose(0, 0, 0.3), Twist(0.5, 0.1), (5.0, 1.0), [[2.0, 1.0], [3.0, -1.0]])
    a_cmd, a_ev = planner.command(*args)
    b_cmd, b_ev = planner.command(*args, moving=MovingObstacles.empty())
    assert a_cmd == b_cmd and a_ev.chosen == b_ev.chosen
    np.testing.assert_array_equal(a_ev.cost, b_ev.cost)


def test_dwa_avoids_where_a_crossing_disc_will_be_not_where_it_is():
    """A disc 2 m ahead and 2 m to the left walks across the robot's line at 1 m/s: now it
    is off the path, in 2 s it is on it, where the robot would be at full speed."""
    cfg = DWAConfig(v_resolution=0.05, yaw_rate_resolution=0.05, max_accel=5.0,
                    max_speed=1.0, robot_radius=0.3, predict_time=3.0, prediction_horizon=3.0,
                    prediction_inflation_rate=0.0)
    mover = MovingObstacles([[2.0, 2.0]], [[0.0, -1.0]], 0.3)
    pose, twist, goal = Pose(0, 0, 0), Twist(0.5, 0.0), (6.0, 0.0)
    _, ev_on = DWAPlanner(cfg).command(pose, twist, goal, None, moving=mover)
    _, ev_off = DWAPlanner(cfg.replace(prediction=False)).command(pose, twist, goal, None,
                                                                   moving=mover)
    straight_on = ev_on.min_clearance[np.argmin(np.abs(ev_on.samples[:, 1]) +
                                                np.abs(ev_on.samples[:, 0] - 1.0))]
    assert straight_on <= 0.0  # driving on at 1 m/s meets it
    assert ev_on.min_clearance[ev_on.chosen] > 0.0
    # without prediction the disc stays 1.5 m to the side: driving straight on looks safe
    chosen_off = ev_off.samples[ev_off.chosen]
    assert abs(chosen_off[1]) < 0.1 and chosen_off[0] > 0.9


def _crossing(prediction: bool, seed: int):
    """The crossing scenario with the pedestrians' phases drawn from ``seed``."""
    sc = gn.get_scenario("crossing")
    rng = np.random.default_rng(seed)
    movers = [{**m.model_dump(), "phase": float(rng.uniform(0.0, 10.0))}
              for m in sc.moving_obstacles]
    return sc.with_overrides({"moving_obstacles": movers, "seed": seed,
                              "local_planner.params.prediction": prediction})


@pytest.mark.slow
def test_prediction_matters_on_the_crossing_scenario():
    """Same ten seeds with prediction on and off: off, the robot collides or gives up far
    more often. (On, a pedestrian that turns round at the wall just ahead of the robot can
    still walk into it: constant-velocity prediction cannot see the turn coming.)"""
    reached = {True: 0, False: 0}
    bad = {True: 0, False: 0}
    for prediction in (True, False):
        for seed in range(10):
            trace = gn.run(_crossing(prediction, seed))
            stops = sum(e.kind == "dwa_stop" for e in trace.events)
            reached[prediction] += trace.outcome.value == "reached"
            bad[prediction] += trace.outcome.value != "reached" or stops > 3
    assert reached[True] >= 8 and reached[False] <= 3, reached
    assert bad[False] >= bad[True] + 5, bad


@pytest.mark.slow
def test_tracked_and_oracle_runs_both_reach_and_the_trace_round_trips(tmp_path):
    # the first seeded phases of the crossing test above (with the scenario's own phases
    # pedestrian 3 turns round at the wall 1.3 m ahead of the robot and walks into its swerve)
    sc = _crossing(True, 0)
    tracked = gn.run(sc)
    oracle = gn.run(sc.with_overrides({"tracking.oracle": True}))
    assert tracked.outcome.value == oracle.outcome.value == "reached"
    assert tracked.metrics.collisions == 0 and tracked.metrics.min_clearance > 0
    # the tracker only knows what the sensor saw; the oracle knows every pedestrian
    assert len(tracked.track_rows) < len(oracle.track_rows)
    assert tracked.mover_positions.shape == (len(tracked.times), 5, 2)
    tracked.save(tmp_path / "run.npz")
    back = gn.Trace.load(tmp_path / "run.npz")
    np.testing.assert_array_equal(back.mover_positions, tracked.mover_positions)
    np.testing.assert_array_equal(back.track_rows, tracked.track_rows)
    np.testing.assert_array_equal(back.mover_radii, [0.25] * 5)
    from groundnav.viz.animate import animate_run
    from groundnav.viz.plot import plot_run

    plot_run(back)
    short = gn.run(sc.with_overrides({"navigation.max_time": 2.0}))
    animate_run(short, tmp_path / "run.gif", max_frames=5)
    assert (tmp_path / "run.gif").stat().st_size > 0


def test_a_disc_running_into_a_stopped_robot_is_counted_apart():
    """The robot may not move at all (max_speed tiny): a disc walks into it."""
    sc = gn.get_scenario("crossing").with_overrides({
        "moving_obstacles": [{"radius": 0.25, "start": [1.0, 0.8], "velocity": [0.0, 1.0]}],
        "navigation.max_time": 5.0, "local_planner.params.prediction": False,
    })
    trace = gn.run(sc)
    assert trace.outcome.value == "collision"
    # the start is 1.2 m from the disc: it arrives after about (1.2 - 0.55) s
    assert trace.metrics.time <= 1.0
    assert trace.metrics.collision_kind in ("robot_stopped", "robot_moving")
    stopped = gn.run(sc.with_overrides({"robot.max_speed": 0.01, "robot.min_speed": -0.01,
                                        "local_planner.v_resolution": 0.005}))
    assert stopped.outcome.value == "collision"
    assert stopped.metrics.collision_kind == "robot_stopped"
    assert "ran into the stopped robot" in stopped.reason


class _Recording:
    """Wraps DWA and records what the navigator passed as ``moving``."""

    def __init__(self, inner: DWAPlanner) -> None:
        self.inner, self.seen = inner, []
        self.config = inner.config

    def reset(self) -> None:
        self.inner.reset()

    def command(self, pose, twist, goal, obstacles, path=None, *, stop_at_goal=False,
                moving=None):
        self.seen.append(moving)
        return self.inner.command(pose, twist, goal, obstacles, path,
                                  stop_at_goal=stop_at_goal, moving=moving)


def test_moving_keyword_only_with_movers_and_movers_never_reach_the_map():
    from groundnav.control.dwa import from_scenario
    from groundnav.navigation.navigator import Navigator

    static = gn.get_scenario("subgoal-12x12")
    rec = _Recording(from_scenario(static))
    Navigator(static, local_planner=rec).run()
    assert rec.seen and all(m is None for m in rec.seen)

    sc = gn.get_scenario("crossing").with_overrides({"navigation.max_time": 6.0})
    rec = _Recording(from_scenario(sc))
    nav = Navigator(sc, local_planner=rec)
    trace = nav.run()
    assert all(isinstance(m, MovingObstacles) for m in rec.seen)
    assert max(len(m) for m in rec.seen) >= 2
    # pedestrians crossed the global path, yet it was never replanned around them
    assert len(trace.global_paths) == 1 and trace.metrics.replans == 0
    assert trace.metrics.sensed_unknown == 0
    assert not any(e.kind == "sensed" for e in trace.events)


@pytest.mark.slow
def test_mppi_prediction_matters_on_the_crossing_scenario():
    """MPPI drops samples that meet a predicted pedestrian: with prediction it reaches the end
    of the corridor; with a snapshot of where they stand it runs into them."""
    outcomes = {True: [], False: []}
    for prediction in (True, False):
        for seed in range(3):
            sc = _crossing(prediction, seed).with_overrides({"local_planner.type": "mppi"})
            outcomes[prediction].append(gn.run(sc).outcome.value)
    assert outcomes[True] == ["reached"] * 3, outcomes
    assert outcomes[False].count("collision") >= 2, outcomes


@pytest.mark.slow
def test_rpp_waits_for_predicted_pedestrians_instead_of_driving_into_them():
    """RPP brakes when its arc meets a pedestrian's predicted sweep (Nav2's RPP stops for what
    its collision checker sees; it does not swerve): with prediction no collision happens while
    the robot moves, without it the robot drives into them."""
    kinds = {True: [], False: []}
    for prediction in (True, False):
        for seed in range(3):
            sc = _crossing(prediction, seed).with_overrides({"local_planner.type": "rpp"})
            kinds[prediction].append(gn.run(sc).metrics.collision_kind)
    assert "robot_moving" not in kinds[True], kinds
    assert kinds[False].count("robot_moving") >= 2, kinds


def test_every_controller_checks_prediction_settings_against_the_same_ranges():
    from groundnav.control.config import PredictionSettings
    from groundnav.control.mppi import MPPIConfig
    from groundnav.control.rpp import RPPConfig
    from groundnav.robot import RobotModel

    makers = [lambda **kw: DWAConfig(**kw), lambda **kw: MPPIConfig(robot=RobotModel(), **kw),
              lambda **kw: RPPConfig(robot=RobotModel(), **kw)]
    for make in makers:
        ok = make(prediction_horizon=60.0, prediction_inflation_rate=100.0, prediction=False)
        assert ok.motion_prediction == PredictionSettings(False, 60.0, 100.0)
        for bad in ({"prediction_horizon": 60.5}, {"prediction_horizon": 0.0},
                    {"prediction_inflation_rate": 100.5}, {"prediction_inflation_rate": -0.1},
                    {"prediction": "yes"}):
            name = next(iter(bad))
            with pytest.raises(ConfigError, match=rf"{name} must be"):
                make(**bad)
