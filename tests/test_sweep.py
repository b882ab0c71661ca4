"""The rectangle's swept-clearance bound of the override check (issue 9: rectangles braked
against a wall could not move at all).

Truths are hand geometry: the distance from a point to an axis-aligned box, evaluated densely
along the motion; the bound must never exceed it, and must be close to it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from groundnav.control.obstacles import PointObstacles
from groundnav.geometry import Twist
from groundnav.navigation.navigator import Navigator
from groundnav.navigation.recovery import Override, override_command
from groundnav.navigation.sweep import (
    between_bound,
    box_sweep_bound,
    escapes,
    motion_bound,
    segment_box_distance,
)
from groundnav.robot import RobotModel
from groundnav.scenarios.scenario import validate_dict

HL, HW = 0.25, 0.2
BOX = RobotModel(shape="rectangle", length=2 * HL, width=2 * HW, radius=HW)


def _outside(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Hand geometry: distance from points (box frame) to the box, 0 inside."""
    return np.hypot(np.maximum(np.abs(x) - HL, 0.0), np.maximum(np.abs(y) - HW, 0.0))


def _clearance(poses: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Hand geometry: distance from each pose's box to the nearest point, negative inside."""
    x, y, yaw = (poses[:, i:i + 1] for i in range(3))
    dx, dy = pts[None, :, 0] - x, pts[None, :, 1] - y
    u = np.abs(np.cos(yaw) * dx + np.sin(yaw) * dy) - HL
    v = np.abs(-np.sin(yaw) * dx + np.cos(yaw) * dy) - HW
    out = np.where((u > 0) | (v > 0), np.hypot(np.maximum(u, 0), np.maximum(v, 0)),
                   np.maximum(u, v))
    return out.min(axis=1)


def test_segment_box_distance_matches_dense_sampling() -> None:
    rng = np.random.default_rng(3)
    a, b = rng.uniform(-1.0, 1.0, (400, 2)), rng.uniform(-1.0, 1.0, (400, 2))
    got = segment_box_distance(a[:, 0], a[:, 1], b[:, 0], b[:, 1], HL, HW)
    t = np.linspace(0.0, 1.0, 4001)[:, None]
    for k in range(len(a)):
        line = a[k] + t * (b[k] - a[k])
        truth = _outside(line[:, 0], line[:, 1]).min()
        step = np.hypot(*(b[k] - a[k])) / 4000
        assert got[k] <= truth + 1e-12
        assert got[k] >= truth - step  # the sampled minimum is within a step of the true one
    assert (got == 0.0).sum() > 50  # many segments cross or touch the box


def _motion(rng: np.random.Generator) -> np.ndarray:
    """Poses of a few Euler steps (a turn in place, then a straight drive), finely sampled."""
    pose, out = np.zeros(3), [np.zeros((1, 3))]
    for _ in range(3):
        turn, drive = rng.uniform(-0.6, 0.6), rng.uniform(-0.3, 0.3)
        yaws = pose[2] + np.linspace(0.0, turn, 30)
        out.append(np.column_stack([np.full(30, pose[0]), np.full(30, pose[1]), yaws]))
        pose = np.array([pose[0], pose[1], pose[2] + turn])
        end = pose + [drive * math.cos(pose[2]), drive * math.sin(pose[2]), 0.0]
        t = np.linspace(0.0, 1.0, 30)[:, None]
        out.append(pose + t * (end - pose))
        pose = end
    return np.vstack(out)


def _dense(poses: np.ndarray) -> np.ndarray:
    """The same motion at 50 times the samples (each piece is a turn or a straight drive)."""
    t = np.linspace(0.0, 1.0, 51)[:-1, None]
    pieces = [p + t * (q - p) for p, q in zip(poses[:-1], poses[1:], strict=True)]
    return np.vstack(pieces + [poses[-1:]])


@pytest.mark.parametrize("seed", range(8))
def test_the_box_bound_never_exceeds_the_swept_truth_and_is_tight(seed: int) -> None:
    rng = np.random.default_rng(seed)
    poses = _motion(rng)
    pts = rng.uniform(-0.9, 0.9, (60, 2))
    dense = _dense(poses)
    # a contact is all the bound reports for a point the box sweeps over: keep the others
    pts = pts[np.array([_clearance(dense, p[None]).min() > 0.0 for p in pts])]
    if not len(pts):
        pytest.skip("every random point was swept over")
    obs = PointObstacles(pts, radius=0.0)
    clear = _clearance(poses, pts)
    truth = _clearance(dense, pts).min()
    got = box_sweep_bound(poses, clear, obs, BOX, cap=5.0)
    assert got <= truth + 1e-9
    assert got >= truth - 1e-4  # the arcs' sagitta, far below the Lipschitz slack
    assert motion_bound(poses, clear, BOX, obs) <= truth + 1e-9


def test_a_rectangle_braked_against_a_wall_may_drive_along_it() -> None:
    # a wall of points 0.1 mm beside the box's left side; driving straight keeps that 0.1 mm
    gap = 1e-4
    wall = np.column_stack([np.arange(-2.0, 2.0, 0.05), np.full(80, HW + gap)])
    obs = PointObstacles(wall)
    x = np.linspace(0.0, -0.3, 61)
    drive = np.column_stack([x, np.zeros_like(x), np.zeros_like(x)])
    clear = _clearance(drive, wall)
    assert clear == pytest.approx(gap)
    assert between_bound(drive, clear, BOX.footprint_radius) < 0.0  # the cheap bound refuses
    assert motion_bound(drive, clear, BOX, obs) == pytest.approx(gap, abs=1e-12)
    assert escapes(clear, motion_bound(drive, clear, BOX, obs))
    # turning in place swings a corner into the wall: refused, as the dense truth says
    yaws = np.linspace(0.0, 0.05, 11)
    turn = np.column_stack([np.zeros(11), np.zeros(11), yaws])
    assert _clearance(_dense(turn), wall).min() < 0.0
    assert not escapes(_clearance(turn, wall), motion_bound(turn, _clearance(turn, wall),
                                                            BOX, obs))


def test_the_navigator_lets_a_rectangle_beside_a_wall_back_out_but_not_turn() -> None:
    gap = 1e-4
    wall = [[x, HW + gap] for x in np.arange(-2.0, 2.0, 0.05)]
    data = {
        "name": "beside-wall",
        "map": {"obstacles": wall},
        "start": [0.0, 0.0, 0.0],
        "goal": [1.5, 1.5],
        "robot": {"shape": "rectangle", "length": 2 * HL, "width": 2 * HW, "radius": HW,
                  "max_speed": 1.0, "min_speed": -0.3, "max_yaw_rate_deg": 90,
                  "max_accel": 1.0, "max_delta_yaw_rate_deg": 180},
        "global_planner": {"type": "none"},
        "local_planner": {"type": "dwa", "objective": "ros",
                          "params": {"safety_margin": 0.05}},
        "navigation": {"follow_global": False, "max_time": 5.0},
    }
    stepper = Navigator(validate_dict(data, source="beside-wall")).stepper()
    assert stepper.begin() is None
    run = stepper._run
    assert run._can_stop_safely(Twist(-0.2, 0.0))
    assert run._can_stop_safely(Twist(0.2, 0.0))
    assert not run._can_stop_safely(Twist(0.0, math.radians(30)))
    assert not run._can_stop_safely(Twist(0.0, -math.radians(30)))


def test_a_steered_override_whose_arc_would_hit_drives_straight() -> None:
    # follow_path's pure-pursuit arc swings a corner into the wall beside it; the straight
    # drive at the same speed does not: that is taken, and the override kept
    follow = Override("follow_path", Twist(0.3, 0.4), until=9.0, steer=lambda ctx: None)
    now = Twist(0.0, 0.0)

    def limited(cur: Twist, tgt: Twist) -> Twist:
        return Twist(float(np.clip(tgt.v, cur.v - 0.02, cur.v + 0.02)),
                     float(np.clip(tgt.omega, cur.omega - 0.07, cur.omega + 0.07)))

    def straight_only(cmd: Twist) -> bool:
        return cmd.omega == 0.0

    cmd, kept = override_command(follow, now, limited, straight_only)
    assert kept is follow and cmd == Twist(0.02, 0.0)
    # an override that is not steered (back_up, rotate) stops instead, as before
    plain = Override("rotate", Twist(0.3, 0.4), until=9.0)
    assert override_command(plain, now, limited, straight_only)[1] is None
    # and nothing is taken when the straight drive would hit too
    assert override_command(follow, now, limited, lambda cmd: False)[1] is None


@pytest.mark.slow
@pytest.mark.parametrize("episode", [1272, 6778, 8154, 9670])
def test_soak_rectangles_braked_against_a_wall_now_reach_the_goal(soak, episode: int) -> None:
    # each timed out at its wall: every recovery motion was refused at 0.1 mm of clearance.
    # (A fifth, 9812, meets its wall at another angle since the ros goal-front critic's fix
    # and times out pinned there: it is one of the soak's listed timeouts.)
    record, _ = soak.run_episode(0, episode)
    assert record["outcome"] == "reached", record["reason"]
    assert record["silent_collisions"] == 0
