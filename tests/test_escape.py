"""A robot that ended inside its safety margin may still back away (issue 10, BARN rectangle).

The truth here is hand-checked geometry: a 0.5 x 0.4 m rectangle at the origin facing +x, one
point obstacle of radius 0.1 m straight ahead, its surface ``gap`` m from the front edge.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from groundnav.geometry import Twist
from groundnav.navigation.navigator import Navigator
from groundnav.navigation.sweep import between_bound, escapes, motion_bound
from groundnav.robot import RobotModel
from groundnav.scenarios.scenario import validate_dict

MARGIN = 0.05


def _run(gap: float):
    """The run of a rectangle ``gap`` m (front edge to obstacle surface) short of an obstacle."""
    data = {
        "name": "escape",
        "map": {"obstacles": [[0.25 + gap + 0.1, 0.0]], "obstacle_radius": 0.1},
        "start": [0.0, 0.0, 0.0],
        "goal": [3.0, 0.0],
        "robot": {"shape": "rectangle", "length": 0.5, "width": 0.4, "radius": 0.2,
                  "max_speed": 1.0, "min_speed": -0.3, "max_yaw_rate_deg": 90,
                  "max_accel": 1.0, "max_delta_yaw_rate_deg": 180},
        "global_planner": {"type": "none"},
        "local_planner": {"type": "dwa", "objective": "ros",
                          "params": {"safety_margin": MARGIN}},
        "navigation": {"follow_global": False, "max_time": 5.0},
    }
    stepper = Navigator(validate_dict(data, source="escape")).stepper()
    assert stepper.begin() is None
    return stepper._run


def test_a_robot_inside_its_margin_may_back_away_but_not_close_in_or_turn() -> None:
    run = _run(gap=0.02)  # inside the 0.05 m margin
    assert run._can_stop_safely(Twist(-0.3, 0.0))  # straight back: the gap only grows
    assert not run._can_stop_safely(Twist(0.1, 0.0))  # forward: closer than now
    # turning in place swings a front corner (0.32 m from the centre) into the obstacle
    assert not run._can_stop_safely(Twist(0.0, math.radians(90)))


def test_outside_the_margin_the_margin_rule_is_unchanged() -> None:
    run = _run(gap=0.3)
    assert run._can_stop_safely(Twist(0.1, 0.0))
    # 0.3 m away: driving at 0.9 m/s and braking at 1 m/s^2 needs 0.09 + 0.36 m
    assert not run._can_stop_safely(Twist(0.9, 0.0))


def _escapes_disc(poses: np.ndarray, clear: np.ndarray, radius: float) -> bool:
    return escapes(clear, motion_bound(poses, clear, RobotModel(shape="circle", radius=radius)))


def test_escapes_refuses_a_dip_between_samples() -> None:
    radius = 0.2  # a disc
    poses = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    # both ends 0.03 m clear, but 1 m apart: a point 0.23 m from both ends may lie on the
    # chord between them, so the motion might pass through an obstacle
    assert not _escapes_disc(poses, np.array([0.03, 0.03]), radius)
    fine = np.column_stack([np.linspace(0.0, -0.05, 6), np.zeros(6), np.zeros(6)])
    assert _escapes_disc(fine, np.linspace(0.03, 0.08, 6), radius)
    assert not _escapes_disc(fine, np.linspace(0.03, 0.0, 6), radius)  # closes in: touches


@pytest.mark.parametrize("turn", [0.1, 0.2])
def test_escapes_counts_the_corner_sweep_of_a_turn(turn: float) -> None:
    # a rectangle's turn of `turn` rad moves a corner 0.32 * turn m; with 0.01 m of clearance
    # at both ends that is only safe when 0.02 > 0.32 * turn
    poses = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, turn]])
    clear = np.array([0.01, 0.01])
    assert escapes(clear, between_bound(poses, clear, 0.32)) == (0.02 > 0.32 * turn)


@pytest.mark.parametrize("turn", [0.1, 1.0, 3.0])
def test_a_disc_turning_in_place_keeps_its_clearance(turn: float) -> None:
    # a disc's boundary does not move when it turns in place: 1 mm of clearance stays 1 mm
    poses = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, turn]])
    clear = np.array([0.001, 0.001])
    disc = RobotModel(shape="circle", radius=0.3)
    assert motion_bound(poses, clear, disc) == pytest.approx(0.001)
    assert escapes(clear, motion_bound(poses, clear, disc))


def test_the_disc_bound_holds_on_an_arc_between_samples() -> None:
    # a disc of 0.3 m whose centre runs a quarter circle of radius 1 about the origin, sampled
    # only at its ends; a point obstacle just outside the disc at the arc's middle (the
    # centre passes (cos 45, sin 45)), not near either end: the bound must not exceed the true
    # clearance there, which the chord alone (farther from that point than the arc) overstates
    mid = np.array([math.cos(math.pi / 4), math.sin(math.pi / 4)])
    point = mid * (1.0 + 0.3 + 0.01)  # 0.01 m outside the disc at the arc's middle
    poses = np.array([[1.0, 0.0, math.pi / 2], [0.0, 1.0, math.pi]])
    ends = np.hypot(*(poses[:, :2] - point).T) - 0.3
    true_min = min(np.hypot(*(np.column_stack([np.cos(a), np.sin(a)]) - point).T).min() - 0.3
                   for a in [np.linspace(0.0, math.pi / 2, 10001)])
    assert true_min == pytest.approx(0.01, abs=1e-6)
    assert motion_bound(poses, ends, RobotModel(shape="circle", radius=0.3)) <= true_min + 1e-12


def _corner_run(theta: float, inside: float):
    """A 0.5 x 0.4 rectangle at the origin facing +x, one point just inside the arc its front
    left corner sweeps when it turns left by ``theta`` rad, at the middle of that arc; the
    robot brakes a turn within one 0.1 s step (max_delta_yaw_rate 10 * turn rate)."""
    corner = math.hypot(0.25, 0.2)
    ang = math.atan2(0.2, 0.25) + theta / 2
    pt = [corner * (1 - inside) * math.cos(ang), corner * (1 - inside) * math.sin(ang)]
    w_deg = math.degrees(theta / 0.1)
    data = {
        "name": "corner",
        "map": {"obstacles": [pt]},
        "start": [0.0, 0.0, 0.0],
        "goal": [3.0, 0.0],
        "robot": {"shape": "rectangle", "length": 0.5, "width": 0.4, "radius": 0.2,
                  "max_speed": 1.0, "min_speed": -0.3, "max_yaw_rate_deg": w_deg,
                  "max_accel": 1.0, "max_delta_yaw_rate_deg": 10 * w_deg},
        "global_planner": {"type": "none"},
        "local_planner": {"type": "dwa", "objective": "ros"},
        "navigation": {"follow_global": False, "max_time": 5.0},
    }
    stepper = Navigator(validate_dict(data, source="corner")).stepper()
    assert stepper.begin() is None
    return stepper._run, np.array([pt])


def _box_clearance(pose, pts, hl=0.25, hw=0.2):
    """Hand geometry: distance from points to a hl x hw half-size box at ``pose`` (negative
    inside)."""
    x, y, yaw = pose
    c, s = math.cos(yaw), math.sin(yaw)
    dx, dy = pts[:, 0] - x, pts[:, 1] - y
    lx, ly = np.abs(c * dx + s * dy) - hl, np.abs(-s * dx + c * dy) - hw
    out = np.hypot(np.maximum(lx, 0), np.maximum(ly, 0))
    return np.where((lx > 0) | (ly > 0), out, np.maximum(lx, ly))


def test_a_turn_whose_corner_dips_into_a_point_between_its_ends_is_refused() -> None:
    theta = 0.03  # one 0.1 s step at 0.3 rad/s, then braked at once
    run, pt = _corner_run(theta, inside=1e-4)
    # both end poses are clear (the point lies beyond the corner's start and end) ...
    assert _box_clearance((0, 0, 0), pt)[0] > 0 and _box_clearance((0, 0, theta), pt)[0] > 0
    # ... but mid-turn the corner passes inside it
    mid = min(_box_clearance((0, 0, a), pt)[0] for a in np.linspace(0, theta, 301))
    assert mid < 0
    assert not run._can_stop_safely(Twist(0.0, theta / 0.1))
    run_far, _ = _corner_run(theta, inside=-0.05)  # 1.6 cm outside the arc: a clear turn
    assert run_far._can_stop_safely(Twist(0.0, theta / 0.1))


def test_a_robot_pinned_against_a_wall_starts_recovery_when_it_stands_still() -> None:
    # a 0.8 x 0.5 rectangle 1 cm short of a dead end's wall, goal behind it: DWA stands still,
    # and the ladder starts after StandstillDetector.period (2 s), not after stuck_time (10 s)
    import groundnav as gn
    from groundnav.navigation.recovery import StandstillDetector

    xs = np.arange(-3.0, 0.81, 0.05)
    walls = ([[x, 0.32] for x in xs] + [[x, -0.32] for x in xs]
             + [[0.8, y] for y in np.arange(-0.3, 0.31, 0.05)])
    data = {"name": "pinned", "map": {"obstacles": walls, "resolution": 0.05},
            "start": [0.39, 0.0, 0.0], "goal": [3.0, 0.0],
            "robot": {"shape": "rectangle", "length": 0.8, "width": 0.5, "radius": 0.25},
            "global_planner": {"type": "none"},
            "local_planner": {"type": "dwa", "objective": "pythonrobotics"},
            "navigation": {"follow_global": False, "max_time": 4.0}}
    trace = gn.run(validate_dict(data, source="pinned"))
    first = next(e for e in trace.events if e.kind == "recovery")
    assert first.message.endswith("(standing still)")
    assert StandstillDetector().period <= first.time <= StandstillDetector().period + 0.3
    assert _box_clearance(tuple(trace.poses[0]), np.array(walls), 0.4, 0.25).min() < 0.05
