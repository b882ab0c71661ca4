"""A robot that ended inside its safety margin may still back away (issue 10, BARN rectangle).

The truth here is hand-checked geometry: a 0.5 x 0.4 m rectangle at the origin facing +x, one
point obstacle of radius 0.1 m straight ahead, its surface ``gap`` m from the front edge.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from groundnav.geometry import Twist
from groundnav.navigation.navigator import Navigator, _escapes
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


def test_escapes_refuses_a_dip_between_samples() -> None:
    radius = 0.2  # a circle's footprint radius
    poses = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    # both ends 0.03 m clear, but 1 m apart: the clearance between them is only known to be
    # >= (0.03 + 0.03 - 1) / 2 < 0, so the motion might pass through an obstacle
    assert not _escapes(poses, np.array([0.03, 0.03]), radius)
    fine = np.column_stack([np.linspace(0.0, -0.05, 6), np.zeros(6), np.zeros(6)])
    assert _escapes(fine, np.linspace(0.03, 0.08, 6), radius)
    assert not _escapes(fine, np.linspace(0.03, 0.0, 6), radius)  # closes in: touches


@pytest.mark.parametrize("turn", [0.1, 0.2])
def test_escapes_counts_the_corner_sweep_of_a_turn(turn: float) -> None:
    # a turn of `turn` rad moves a corner 0.32 * turn m; with 0.01 m of clearance at both ends
    # that is only safe when 0.02 > 0.32 * turn
    poses = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, turn]])
    assert _escapes(poses, np.array([0.01, 0.01]), 0.32) == (0.02 > 0.32 * turn)
