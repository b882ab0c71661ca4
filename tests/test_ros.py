"""ROS message dicts (round trips, REP 103/105 conventions) and the rosbag2 MCAP export."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import groundnav as gn
from groundnav.cli import app
from groundnav.errors import ConfigError
from groundnav.geometry import Pose, Twist
from groundnav.grid import OccupancyGrid
from groundnav.navigation.navigator import Navigator
from groundnav.ros import messages as m
from groundnav.sim.scan import ScanGeometry

angles = st.floats(-math.pi + 1e-9, math.pi, allow_nan=False)
coords = st.floats(-1e3, 1e3, allow_nan=False)


def _same_grid(a: OccupancyGrid, b: OccupancyGrid) -> None:
    np.testing.assert_array_equal(a.occupied, b.occupied)
    assert a.resolution == b.resolution and tuple(a.origin) == tuple(b.origin)
    if a.unknown is None:
        assert b.unknown is None
    else:
        np.testing.assert_array_equal(a.unknown, b.unknown)


def test_grid_round_trip_and_row_major_from_the_lower_left() -> None:
    occ = np.zeros((3, 4), dtype=bool)
    occ[0, 1] = True  # bottom row, second column: cell (x in [0.5, 1.0], y in [2, 2.5])
    unknown = np.zeros_like(occ)
    unknown[2, 3] = True
    grid = OccupancyGrid.from_array(occ | unknown, 0.5, (0.0, 2.0), unknown=unknown)
    msg = m.occupancy_grid_msg(grid, t=1.5)
    assert msg["data"].dtype == np.int8
    assert msg["data"].tolist() == [0, 100, 0, 0, 0, 0, 0, 0, 0, 0, 0, -1]
    assert msg["info"]["origin"]["position"] == {"x": 0.0, "y": 2.0, "z": 0.0}
    assert msg["header"] == {"stamp": {"sec": 1, "nanosec": 500_000_000}, "frame_id": "map"}
    _same_grid(grid, m.from_occupancy_grid_msg(msg))
    plain = OccupancyGrid.from_array(occ, 0.25, (-3.0, 1.5))
    _same_grid(plain, m.from_occupancy_grid_msg(m.occupancy_grid_msg(plain)))
    free = m.from_occupancy_grid_msg(msg, unknown_is_free=True)
    assert not free.occupied[2, 3] and free.unknown[2, 3]


def test_scenario_map_round_trip() -> None:
    from groundnav.navigation.build import build

    grid = build(gn.get_scenario("subgoal-12x12")).grid
    _same_grid(grid, m.from_occupancy_grid_msg(m.occupancy_grid_msg(grid)))


def test_bad_grid_messages_are_refused() -> None:
    msg = m.occupancy_grid_msg(OccupancyGrid.from_ascii(["..#"]))
    msg["data"] = msg["data"][:2]
    with pytest.raises(ConfigError, match="width \\* height"):
        m.from_occupancy_grid_msg(msg)
    msg = m.occupancy_grid_msg(OccupancyGrid.from_ascii(["..#"]))
    msg["info"]["origin"]["orientation"] = m.quaternion_from_yaw(0.3)
    with pytest.raises(ConfigError, match="yaw"):
        m.from_occupancy_grid_msg(msg)


@given(coords, coords, angles)
def test_pose_round_trip(x: float, y: float, yaw: float) -> None:
    q = m.quaternion_from_yaw(yaw)
    assert math.isclose(sum(v * v for v in q.values()), 1.0, rel_tol=1e-12)
    back = m.from_pose_msg(m.pose_msg(Pose(x, y, yaw)))
    assert (back.x, back.y) == (x, y)
    assert abs(math.remainder(back.yaw - yaw, 2 * math.pi)) < 1e-9


def test_quaternion_conventions() -> None:
    # REP 103: yaw is counter-clockwise about +z; a quarter turn left is q = (0, 0, s, s)
    q = m.quaternion_from_yaw(math.pi / 2)
    assert q["z"] == pytest.approx(math.sqrt(0.5)) and q["w"] == pytest.approx(math.sqrt(0.5))
    # a half turn: z = -1, w = 0 is the same rotation as z = 1 (q and -q)
    yaw = m.yaw_from_quaternion({"x": 0.0, "y": 0.0, "z": -1.0, "w": 0.0})
    assert abs(math.remainder(yaw - math.pi, 2 * math.pi)) < 1e-12


@given(st.floats(0.0, 1e6, allow_nan=False))
def test_stamp_round_trip(t: float) -> None:
    s = m.stamp(t)
    assert 0 <= s["nanosec"] < 1_000_000_000
    assert abs(m.time_of(s) - t) <= 1e-9 + 1e-15 * t


def test_negative_stamps_are_refused() -> None:
    with pytest.raises(ConfigError, match="stamp time"):
        m.stamp(-0.1)


def test_path_twist_odometry_round_trips() -> None:
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    poses = m.from_path_msg(m.path_msg(pts, 2.0))
    np.testing.assert_allclose(poses[:, :2], pts)
    np.testing.assert_allclose(poses[:, 2], [0.0, math.pi / 2, math.pi / 2])  # heads onwards
    full = np.array([[0.0, 1.0, 0.3], [2.0, -1.0, -2.5]])
    np.testing.assert_allclose(m.from_path_msg(m.path_msg(full)), full, atol=1e-12)
    tw = m.from_twist_msg(m.twist_msg(Twist(0.4, -0.2)))
    assert (tw.v, tw.omega) == (0.4, -0.2)
    msg = m.odometry_msg(Pose(1.0, 2.0, 0.5), Twist(0.3, 0.1), 4.2)
    assert msg["header"]["frame_id"] == "odom" and msg["child_frame_id"] == "base_link"
    pose, twist, t = m.from_odometry_msg(msg)
    assert (pose.x, pose.y) == (1.0, 2.0) and pose.yaw == pytest.approx(0.5)
    assert (twist.v, twist.omega, t) == (0.3, 0.1, pytest.approx(4.2))


def test_tf_chain_map_odom_base_link() -> None:
    msg = m.tf_msg(Pose(3.0, -1.0, 2.0), 0.7)
    chain = m.from_tf_msg(msg)
    assert set(chain) == {("map", "odom"), ("odom", "base_link")}
    assert chain[("map", "odom")] == Pose(0.0, 0.0, 0.0)
    p = m.base_pose_in_map(msg)
    assert (p.x, p.y) == (3.0, -1.0) and p.yaw == pytest.approx(2.0)


def test_laser_scan_round_trip() -> None:
    g = ScanGeometry.full_circle(8, 3.0)
    ranges = np.array([np.inf, 1.0, 2.5, np.inf, 0.5, 3.0, np.inf, 1.25])
    msg = m.laser_scan_msg(g, ranges, 1.0, 0.1)
    assert msg["angle_min"] == -math.pi and msg["angle_max"] == pytest.approx(
        math.pi - math.pi / 4)
    g2, r2 = m.from_laser_scan_msg(msg)
    assert g2.beams == 8 and g2.range_max == 3.0
    np.testing.assert_allclose(g2.angles(), g.angles())
    np.testing.assert_array_equal(r2, ranges)
    with pytest.raises(ConfigError, match="ranges for 8 beams"):
        m.laser_scan_msg(g, ranges[:3], 0.0)


def test_candidate_colours_follow_cost() -> None:
    traj = np.zeros((3, 4, 3))
    msg = m.candidates_msg(traj, np.array([1.0, 3.0, np.inf]), 0.0, 0.1)
    cols = [mk["color"] for mk in msg["markers"]]
    assert cols[0]["g"] == 1.0 and cols[1]["r"] == 1.0 and cols[2]["a"] < 0.5
    assert [mk["id"] for mk in msg["markers"]] == [0, 1, 2]


# --------------------------------------------------------------------------- bags
rosbags = pytest.importorskip("rosbags")


@pytest.fixture(scope="module")
def bag_run(tmp_path_factory):
    """``groundnav run subgoal-12x12 --bag run.mcap --show-samples`` and the same run's trace."""
    from typer.testing import CliRunner

    from groundnav.ros.bag import read_bag

    path = tmp_path_factory.mktemp("bag") / "run.mcap"
    res = CliRunner().invoke(app, ["run", "subgoal-12x12", "--bag", str(path), "--show-samples"])
    assert res.exit_code == 0, res.output
    nav = Navigator(gn.get_scenario("subgoal-12x12"), record_scan=True)
    return read_bag(path), nav.run(), nav.parts


def test_bag_topics_and_counts(bag_run) -> None:
    bag, trace, _ = bag_run
    n = trace.steps
    assert n > 100
    counts = {k: len(v) for k, v in bag.items()}
    assert counts == {"/map": 1, "/plan": 1 + trace.metrics.replans, "/cmd_vel": n, "/odom": n,
                      "/tf": n, "/scan": n, "/local_plan": n, "/candidates": n}
    stamps = [ns for ns, _ in bag["/odom"]]
    assert stamps == [round(k * trace.dt * 1e9) for k in range(n)]


def test_bag_messages_carry_the_run(bag_run) -> None:
    bag, trace, _ = bag_run
    _same_grid(trace.grid, m.from_occupancy_grid_msg(bag["/map"][0][1]))
    for (ns, msg), (step, pts) in zip(bag["/plan"], trace.global_paths, strict=True):
        assert ns == round(step * trace.dt * 1e9)
        np.testing.assert_allclose(m.from_path_msg(msg)[:, :2], pts)
    for k in (0, 50, trace.steps - 1):
        pose, twist, _ = m.from_odometry_msg(bag["/odom"][k][1])
        np.testing.assert_allclose([pose.x, pose.y], trace.poses[k, :2])
        assert abs(math.remainder(pose.yaw - trace.poses[k, 2], 2 * math.pi)) < 1e-9
        cmd = m.from_twist_msg(bag["/cmd_vel"][k][1])
        np.testing.assert_allclose([cmd.v, cmd.omega], trace.twists[k + 1])
        tf_pose = m.base_pose_in_map(bag["/tf"][k][1])
        np.testing.assert_allclose([tf_pose.x, tf_pose.y], trace.poses[k, :2])
        local = m.from_path_msg(bag["/local_plan"][k][1])
        np.testing.assert_allclose(local[:, :2], trace.predicted[k][:, :2])
        assert len(bag["/candidates"][k][1]["markers"]) > 1


def test_bag_scan_ranges_match_the_sensor(bag_run) -> None:
    bag, trace, parts = bag_run
    sensed = 0
    for k in range(0, trace.steps, 5):
        geom, ranges = m.from_laser_scan_msg(bag["/scan"][k][1])
        assert geom.range_max == parts.sensor.range and geom.beams == trace.scan_geometry.beams
        np.testing.assert_array_equal(ranges, trace.scans[k].astype(np.float32))
        pose = trace.poses[k]
        seen = parts.sensor.visible(pose[:2], parts.unknown, occluders=parts.world.points)
        rel = parts.unknown - pose[:2]
        beam = geom.beam_of(np.arctan2(rel[:, 1], rel[:, 0]) - pose[2])
        dist = np.hypot(*rel.T)
        for i in np.flatnonzero(seen):
            assert ranges[beam[i]] <= dist[i] + 1e-5
            sensed += 1
        assert np.all(np.isinf(ranges) | (ranges <= parts.sensor.range))
    assert sensed > 10


def test_trace_to_bag_without_samples(tmp_path) -> None:
    from groundnav.costmap import Costmap
    from groundnav.ros.bag import read_bag

    sc = gn.get_scenario("two-walls")
    trace = Navigator(sc).run()
    grid = trace.grid
    path = trace.to_bag(tmp_path / "plain.mcap", costmap=Costmap(grid, inscribed_radius=0.3))
    bag = read_bag(path)
    assert "/scan" not in bag and "/candidates" not in bag  # not recorded
    assert len(bag["/global_costmap"]) == 1 and len(bag["/odom"]) == trace.steps
    data = bag["/global_costmap"][0][1]["data"]
    assert set(np.unique(data)) <= set(range(0, 101))
    np.testing.assert_array_equal(data == 100, grid.occupied.reshape(-1))


def test_bag_option_checks_up_front(tmp_path, monkeypatch) -> None:
    from typer.testing import CliRunner

    res = CliRunner().invoke(app, ["run", "subgoal-12x12", "--bag", str(tmp_path / "run.bag")])
    assert res.exit_code == 2 and "--bag" in res.output and ".mcap" in res.output
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "rosbags" else real(name, *a))
    res = CliRunner().invoke(app, ["run", "subgoal-12x12", "--bag", str(tmp_path / "r.mcap")])
    assert res.exit_code == 2 and "groundnav[ros]" in res.output
    assert len(res.output.strip().splitlines()) == 1
