"""Objective presets: the built-in critic sets with their gains, and user-registered objectives."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pytest

import groundnav.control
from groundnav.control import DWAConfig, DWAPlanner, make_controller, register_objective
from groundnav.control.critics import (
    BaseCritic,
    CriticContext,
    FoxAdmissibilityCritic,
    GoalDistanceCritic,
    ObstacleCritic,
    OscillationCritic,
    StuckTurnSelector,
)
from groundnav.control.presets import Preset, fox1997, make_preset, pythonrobotics, ros
from groundnav.errors import ConfigError
from groundnav.geometry import Pose, Twist
from groundnav.registry import OBJECTIVES
from groundnav.scenarios.scenario import validate_dict

FAST = {"yaw_rate_resolution": math.radians(1.0), "v_resolution": 0.02}


def summary(preset: Preset) -> list[tuple[str, float]]:
    return [(c.name, c.weight) for c in preset.critics]


def test_pythonrobotics_preset_critics_gains_and_stuck_fix():
    cfg = DWAConfig(to_goal_cost_gain=0.3, speed_cost_gain=2.0, obstacle_cost_gain=0.5,
                    stuck_speed=0.01, robot_radius=0.4, goal_radius=0.25, safety_margin=0.05)
    p = pythonrobotics(cfg)
    # obstacle weight = gain x footprint radius: the term is r / (clearance + r)
    assert summary(p) == [("to_goal", 0.3), ("speed", 2.0), ("obstacle", 0.5 * 0.4)]
    heading, _, obstacle = p.critics
    assert heading.reach_radius == 0.25
    assert (obstacle.offset, obstacle.safety_margin) == (0.4, 0.05)
    assert p.selectors == (StuckTurnSelector(0.01),)


def test_fox_preset_critics_gains_and_brakes():
    cfg = DWAConfig(objective="fox1997", heading_gain=0.5, distance_gain=0.3, velocity_gain=0.7,
                    distance_cap=2.0, max_accel=0.4, max_delta_yaw_rate=1.5, safety_margin=0.1)
    p = fox1997(cfg)
    assert summary(p) == [("fox_admissible", 1.0), ("fox_heading", 0.5), ("fox_distance", 0.3),
                          ("fox_velocity", 0.7)]
    assert p.critics[0] == FoxAdmissibilityCritic(0.4, 1.5, 0.1, 2.0)  # brakes = accel limits
    assert p.critics[2].cap == 2.0 and p.selectors == ()
    braked = fox1997(cfg.replace(brake_decel=0.1, brake_yaw_decel=0.2)).critics[0]
    assert (braked.brake_decel, braked.brake_yaw_decel) == (0.1, 0.2)


def test_ros_preset_critics_gains():
    cfg = DWAConfig(objective="ros", path_distance_bias=10.0, goal_distance_bias=5.0,
                    occdist_scale=0.02, forward_point_distance=0.4, oscillation_reset_dist=0.1,
                    oscillation_reset_angle=0.3, cost_scaling_factor=5.0,
                    inflation_clearance=0.8)
    p = ros(cfg)
    assert summary(p) == [("occdist", 0.02), ("oscillation", 1.0), ("path_distance", 10.0),
                          ("goal_distance", 5.0), ("alignment", 10.0), ("goal_front", 5.0),
                          ("min_vel_x", 1.0)]
    occ, osc, _, goal, align, front, min_vel = p.critics
    assert min_vel.min_vel == 0.0  # a circle, min_vel_x unset: no backing
    assert (occ.cost_scaling_factor, occ.inflation_clearance) == (5.0, 0.8)
    # the local goal lies as far along the path as the fastest rollout reaches: 1 m/s x 3 s
    assert goal.lookahead == front.lookahead == 3.0
    assert (osc.reset_dist, osc.reset_angle) == (0.1, 0.3)
    assert align.forward_point_distance == front.forward_point_distance == 0.4


def test_every_planner_gets_its_own_critics():
    cfg = DWAConfig(objective="ros")
    a, b = DWAPlanner(cfg), DWAPlanner(cfg)
    assert [c.name for c in a.critics] == [c.name for c in b.critics]
    assert all(x is not y for x, y in zip(a.critics, b.critics, strict=True))


@dataclass
class PreferRightTurns(BaseCritic):
    """Cost = omega (rad/s): the most negative yaw rate wins. Records its lifecycle calls."""

    weight: float = 1.0
    name: str = "prefer_right"
    calls: list = field(default_factory=list)

    def prepare(self, context):
        super().prepare(context)
        self.calls.append("prepare")

    def score(self, trajectories):
        self.calls.append("score")
        return self.context.samples[:, 1].copy()

    def debrief(self, chosen):
        self.calls.append(("debrief", chosen))

    def reset(self):
        self.calls.append("reset")


@pytest.fixture
def right_turns():
    made: list[PreferRightTurns] = []

    def factory(config):
        made.append(PreferRightTurns())
        return [ObstacleCritic(1e-6, config.window.safety_margin), made[-1]]

    register_objective("right-turns", factory)
    yield made
    OBJECTIVES.unregister("right-turns")


def test_a_registered_objective_drives_the_planner(right_turns):
    cfg = DWAConfig(objective="right-turns", **FAST)
    planner = DWAPlanner(cfg)
    assert [c.name for c in planner.critics] == ["obstacle", "prefer_right"]
    cmd, ev = planner.command(Pose(0, 0, 0), Twist(0.5, 0.0), (5.0, 5.0), [[20.0, 20.0]])
    # the window's lowest yaw rate is -max_delta_yaw_rate * dt = -4 deg/s
    assert cmd.omega == pytest.approx(-math.radians(4.0))
    assert set(ev.scores) == {"obstacle", "prefer_right"}
    np.testing.assert_array_equal(ev.scores["prefer_right"], ev.samples[:, 1])
    critic = right_turns[-1]
    assert critic.calls == ["prepare", "score", ("debrief", cmd)]
    planner.reset()
    assert critic.calls[-1] == "reset"


def test_a_registered_objective_is_valid_in_a_scenario(right_turns):
    data = {"start": [0, 0, 0], "goal": [5, 0], "global_planner": {"type": "none"},
            "local_planner": {"objective": "right-turns", "v_resolution": 0.02,
                              "yaw_rate_resolution_deg": 1.0}}
    planner = make_controller("dwa", validate_dict(data, source="test"))
    assert [c.name for c in planner.critics] == ["obstacle", "prefer_right"]


def test_factories_returning_bad_presets_are_refused():
    try:
        register_objective("broken", lambda cfg: 42)
        with pytest.raises(ConfigError, match="'broken'.*Preset or a list"):
            DWAPlanner(DWAConfig(objective="broken"))
        register_objective("not-critics", lambda cfg: ["obstacle"], replace=True)
        with pytest.raises(ConfigError, match="'not-critics'.*is not a Critic"):
            make_preset(DWAConfig(objective="not-critics"))
        register_objective("twice", lambda cfg: [GoalDistanceCritic(), GoalDistanceCritic()])
        with pytest.raises(ConfigError, match=r"unique.*\['goal_distance'\]"):
            make_preset(DWAConfig(objective="twice"))
        with pytest.raises(ConfigError, match="already registered"):
            register_objective("ros", ros)
    finally:
        for name in ("broken", "not-critics", "twice"):
            OBJECTIVES.unregister(name)


def test_a_preset_with_selectors_and_a_relaxable_critic():
    def osc_only(config):
        return Preset((OscillationCritic(), GoalDistanceCritic(1.0)),
                      (StuckTurnSelector(0.001),))

    register_objective("osc-only", osc_only)
    try:
        planner = DWAPlanner(DWAConfig(objective="osc-only", **FAST))
        assert [s.name for s in planner.selectors] == ["stuck_turn"]
        # flag "rotate left only", then start turning right fast: every sample has omega < 0,
        # so the relaxable oscillation critic is reset and the planner still drives
        osc = planner.critics[0]
        osc.state.rot_pos_only = True
        cmd, ev = planner.command(Pose(0, 0, 0), Twist(0.3, -0.5), (5.0, 0.0), np.zeros((0, 2)))
        assert np.all(ev.samples[:, 1] < 0)
        assert not ev.stopped and ev.admissible.all()
        np.testing.assert_array_equal(ev.scores["oscillation"], 0.0)
        assert not osc.state.rot_pos_only
    finally:
        OBJECTIVES.unregister("osc-only")


def test_public_helpers_are_exported():
    assert groundnav.control.register_objective is register_objective
    assert groundnav.control.OBJECTIVES is OBJECTIVES
    assert {"fox1997", "pythonrobotics", "ros"} <= set(OBJECTIVES.names())


def test_pythonrobotics_obstacle_term_is_scale_free():
    # the same clearances in robot radii cost the same for a 0.1 m and a 1 m robot, and the
    # 1 m robot keeps PythonRobotics' 1 / centre distance
    costs = []
    for r in (0.1, 1.0):
        obstacle = pythonrobotics(DWAConfig(robot_radius=r)).critics[2]
        clearance = np.array([0.5, 2.0]) * r
        obstacle.prepare(CriticContext(np.zeros(3), np.array([5.0, 0.0]), np.zeros((2, 2)),
                                       clearance))
        costs.append(obstacle.weight * obstacle.score(np.zeros((2, 1, 3))))
    np.testing.assert_allclose(costs[0], costs[1])
    np.testing.assert_allclose(costs[1], [1 / 1.5, 1 / 3.0])
