"""Each critic and selector against hand-computed values on tiny trajectories."""

from __future__ import annotations

import math

import numpy as np
import pytest

from groundnav.control.critics import (
    AlignmentCritic,
    BaseCritic,
    Critic,
    CriticContext,
    FoxAdmissibilityCritic,
    FoxDistanceCritic,
    FoxHeadingCritic,
    FoxVelocityCritic,
    GoalDistanceCritic,
    GoalFrontCritic,
    ObstacleCritic,
    OccDistCritic,
    OscillationCritic,
    PathDistanceCritic,
    Selector,
    SpeedCritic,
    StuckTurnSelector,
    ToGoalHeadingCritic,
    free_arc_distance,
    local_goal,
)
from groundnav.control.obstacles import PointObstacles
from groundnav.errors import GroundnavError
from groundnav.geometry import Twist
from groundnav.robot import KinematicLimits, RobotModel


def straight(x0, y0, yaw, length=1.0, n=4):
    """(n, 3) poses along a straight segment from (x0, y0) heading ``yaw``."""
    s = np.linspace(length / n, length, n)
    return np.column_stack([x0 + s * math.cos(yaw), y0 + s * math.sin(yaw), np.full(n, yaw)])


def ctx(samples=None, clearance=None, goal=(5.0, 0.0), **kw):
    samples = np.zeros((1, 2)) if samples is None else np.asarray(samples, float)
    clearance = np.ones(len(samples)) if clearance is None else np.asarray(clearance, float)
    return CriticContext(np.zeros(3), np.asarray(goal, float), samples, clearance, **kw)


def scored(critic, trajectories, context):
    critic.prepare(context)
    return critic.score(np.asarray(trajectories, float))


def test_every_critic_and_selector_satisfies_its_protocol():
    critics = [ToGoalHeadingCritic(), SpeedCritic(), ObstacleCritic(), FoxAdmissibilityCritic(1, 1),
               FoxHeadingCritic(), FoxDistanceCritic(), FoxVelocityCritic(), PathDistanceCritic(),
               GoalDistanceCritic(), AlignmentCritic(), GoalFrontCritic(), OccDistCritic(),
               OscillationCritic()]
    assert all(isinstance(c, Critic) for c in critics)
    assert len({c.name for c in critics}) == len(critics)
    assert [c.name for c in critics if c.hard] == ["fox_admissible", "oscillation"]
    assert [c.name for c in critics if c.relaxable] == ["oscillation"]
    assert isinstance(StuckTurnSelector(), Selector)


def test_score_before_prepare_is_refused():
    with pytest.raises(GroundnavError, match="to_goal.*before prepare"):
        ToGoalHeadingCritic().score(np.zeros((1, 1, 3)))


def test_heading_cost_is_the_goal_angle_at_the_final_pose():
    # three trajectories ending at (1, 0): facing +x (goal (1, 2) is 90 deg to the left),
    # facing +y (straight at it), facing -x (90 deg to the right)
    trajs = np.stack([straight(0, 0, 0.0), straight(1, -1, math.pi / 2),
                      straight(2, 0, math.pi)])
    c = scored(ToGoalHeadingCritic(), trajs, ctx(np.zeros((3, 2)), goal=(1.0, 2.0)))
    np.testing.assert_allclose(c, [math.pi / 2, 0.0, math.pi / 2], atol=1e-12)
    fox = scored(FoxHeadingCritic(), trajs, ctx(np.zeros((3, 2)), goal=(1.0, 2.0)))
    np.testing.assert_allclose(fox, [0.5, 0.0, 0.5], atol=1e-12)


def test_heading_cost_is_zero_for_a_trajectory_passing_through_the_goal_region():
    traj = straight(0, 0, 0.0, length=2.0)[None]  # passes (1, 0) and ends facing away from it
    context = ctx(goal=(1.0, 0.1))
    assert scored(ToGoalHeadingCritic(reach_radius=0.0), traj, context)[0] == pytest.approx(
        math.pi - math.atan2(0.1, 1.0))
    assert scored(ToGoalHeadingCritic(reach_radius=0.2), traj, context)[0] == 0.0


def test_fox_heading_through_an_intermediate_sub_goal_aims_along_the_path_beyond():
    # sub-goal (1, 0); the path turns north there (to the final goal (1, 3)). Both rollouts
    # pass through the sub-goal: one ends at (1, 0.5) heading north, at the path point 2 m past
    # the sub-goal, (1, 2); the other ends at (0.5, 0) heading west, away from it
    path = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [1.0, 2.0], [1.0, 3.0]])
    north = np.vstack([straight(0, 0, 0.0, length=1.0), straight(1, 0, math.pi / 2, 0.5)])
    west = np.vstack([straight(0, 0, 0.0, length=1.0), straight(1, 0, math.pi, 0.5)])
    trajs = np.stack([north, west])
    critic = FoxHeadingCritic(reach_radius=0.25, carrot=2.0)
    got = scored(critic, trajs, ctx(np.zeros((2, 2)), goal=(1.0, 0.0), path=path))
    west_angle = math.pi - math.atan2(2.0, 0.5)  # heading pi, bearing to (1, 2) from (0.5, 0)
    np.testing.assert_allclose(got, [0.0, west_angle / math.pi], atol=1e-12)
    # the final goal (the path ends there): passing through it is arriving, both score 0
    final = scored(critic, trajs, ctx(np.zeros((2, 2)), goal=(1.0, 0.0), path=path[:2]))
    np.testing.assert_allclose(final, [0.0, 0.0])
    # without a path there is nothing beyond: the plain rule
    np.testing.assert_allclose(scored(critic, trajs, ctx(np.zeros((2, 2)), goal=(1.0, 0.0))),
                               [0.0, 0.0])


def test_speed_cost_prefers_max_speed_or_the_arrive_speed():
    samples = [[0.2, 0.0], [0.5, 0.1], [1.0, 0.0]]
    robot = RobotModel(KinematicLimits(max_speed=1.0))
    trajs = np.zeros((3, 2, 3))
    np.testing.assert_allclose(scored(SpeedCritic(), trajs, ctx(samples, robot=robot)),
                               [0.8, 0.5, 0.0])
    np.testing.assert_allclose(
        scored(SpeedCritic(), trajs, ctx(samples, robot=robot, target_speed=0.4)),
        [0.2, 0.1, 0.6])


def test_obstacle_cost_is_inverse_centre_distance_and_rejects_inside_the_margin():
    context = ctx(np.zeros((4, 2)), clearance=[0.5, 0.05, 0.1, -0.2])
    out = scored(ObstacleCritic(offset=0.5, safety_margin=0.1), np.zeros((4, 2, 3)), context)
    assert out[0] == pytest.approx(1.0) and out[1] == np.inf
    assert out[2] == np.inf and out[3] == np.inf
    plain = scored(ObstacleCritic(), np.zeros((4, 2, 3)), context)
    assert plain[0] == pytest.approx(2.0) and plain[1] == pytest.approx(20.0)


def test_obstacle_cost_does_not_drop_to_zero_where_a_rollout_leaves_the_obstacle_range():
    # clearances beyond obstacle_range are not measured (inf); a rollout 4.99 m clear must not
    # cost more than one that is not measured at all, or DWA stays at the range's edge
    # (soak 7256: a circle in the open turned on the spot for 20 s, 5.0 m from everything)
    context = ctx(np.zeros((4, 2)), clearance=[1.0, 4.99, 5.0, np.inf], obstacle_range=5.0)
    out = scored(ObstacleCritic(offset=0.3), np.zeros((4, 2, 3)), context)
    assert out == pytest.approx([1 / 1.3, 1 / 5.29, 1 / 5.3, 1 / 5.3])
    assert np.all(np.diff(out) <= 0.0)


def test_free_arc_distance_along_a_circle_matches_the_chord_geometry():
    # v = omega = 1: the centre runs the unit circle about (0, 1); the point (1, 1) lies on it
    # at arc length pi/2, and a 0.25 m disc touches it when the chord to it is 0.25 m
    robot = RobotModel(radius=0.25)
    obs = PointObstacles(np.array([[1.0, 1.0]]))
    d = free_arc_distance(np.zeros(3), np.array([[1.0, 1.0]]), obs, robot, cap=3.0)
    touch = math.pi / 2 - 2.0 * math.asin(0.125)
    ds = 0.25 / 4
    assert touch - ds - 1e-12 <= d[0] <= touch
    # reversing along the same curvature (v = -1, omega = -1) moves away from the point
    back = free_arc_distance(np.zeros(3), np.array([[-1.0, -1.0]]), obs, robot, cap=3.0)
    assert back[0] == 3.0


def test_fox_admissibility_is_v_at_most_sqrt_2_d_vb_at_the_free_distance():
    # a 0.5 m disc facing a point 3 m ahead: free for 2.5 m, the last arc sample (every
    # 0.125 m) before touching is 2.375 m, so v <= sqrt(2 * 2.375 * 0.2) = 0.9747 m/s
    v_max = math.sqrt(2 * 2.375 * 0.2)
    samples = np.array([[v_max - 1e-6, 0.0], [v_max + 1e-3, 0.0], [0.0, 0.9], [0.0, 1.1],
                        [0.5, 0.0]])
    context = ctx(samples, clearance=[1, 1, 1, 1, 0.0], robot=RobotModel(radius=0.5),
                  obstacles=PointObstacles(np.array([[3.0, 0.0]])))
    critic = FoxAdmissibilityCritic(brake_decel=0.2, brake_yaw_decel=0.5)
    out = scored(critic, np.zeros((5, 2, 3)), context)
    assert critic.free_distance[:2] == pytest.approx([2.375, 2.375])
    # turning in place does not translate: d = cap = 3, omega <= sqrt(2 * 3 * 0.5) = 1.732
    assert critic.free_distance[2] == 3.0
    np.testing.assert_array_equal(out, [0.0, np.inf, 0.0, 0.0, np.inf])  # last: collides
    tight = FoxAdmissibilityCritic(brake_decel=0.2, brake_yaw_decel=0.2)  # omega <= 1.095
    np.testing.assert_array_equal(scored(tight, np.zeros((5, 2, 3)), context)[2:4], [0, np.inf])


def test_fox_distance_and_velocity_terms_are_normalised():
    context = ctx([[1.0, 0.0], [-0.5, 0.0], [0.25, 0.0]], clearance=[0.0, 1.5, 5.0],
                  robot=RobotModel(KinematicLimits(max_speed=1.0, min_speed=-0.5)))
    trajs = np.zeros((3, 2, 3))
    np.testing.assert_allclose(scored(FoxDistanceCritic(cap=3.0), trajs, context),
                               [1.0, 0.5, 0.0])
    np.testing.assert_allclose(scored(FoxVelocityCritic(), trajs, context), [0.0, 1.0, 0.5])


def test_ros_path_goal_and_forward_point_costs():
    # endpoints (2, 1) facing +x and (3, 0) facing +y; path along the x axis; goal (4, 0)
    trajs = np.array([[[1.0, 1.0, 0.0], [2.0, 1.0, 0.0]],
                      [[3.0, -1.0, math.pi / 2], [3.0, 0.0, math.pi / 2]]])
    path = np.array([[0.0, 0.0], [10.0, 0.0]])
    context = ctx(np.zeros((2, 2)), goal=(4.0, 0.0), path=path)
    np.testing.assert_allclose(scored(PathDistanceCritic(), trajs, context), [1.0, 0.0])
    np.testing.assert_allclose(scored(GoalDistanceCritic(), trajs, context),
                               [math.hypot(2, 1), 1.0])
    # forward points 0.5 m ahead: (2.5, 1) and (3, 0.5)
    np.testing.assert_allclose(scored(AlignmentCritic(forward_point_distance=0.5), trajs,
                                      context), [1.0, 0.5])
    # ROS's nose goal: the goal moved 0.5 m on along robot (0, 0) -> goal, to (4.5, 0)
    np.testing.assert_allclose(scored(GoalFrontCritic(forward_point_distance=0.5), trajs,
                                      context), [math.hypot(2, 1), math.hypot(1.5, 0.5)])
    # without a path the reference is the straight line robot (0, 0) -> goal (4, 0)
    no_path = ctx(np.zeros((2, 2)), goal=(4.0, 0.0))
    np.testing.assert_allclose(scored(PathDistanceCritic(), trajs, no_path), [1.0, 0.0])
    # within forward_point_distance of the goal the alignment term is off
    near = CriticContext(np.array([3.8, 0.0, 0.0]), np.array([4.0, 0.0]), np.zeros((2, 2)),
                         np.ones(2), path=path)
    np.testing.assert_array_equal(scored(AlignmentCritic(forward_point_distance=0.5), trajs,
                                         near), [0.0, 0.0])


def test_occdist_is_the_inflation_cost_and_rejects_collisions():
    context = ctx(np.zeros((4, 2)), clearance=[0.1, 0.55, 0.6, 0.0])
    out = scored(OccDistCritic(cost_scaling_factor=10.0, inflation_clearance=0.55),
                 np.zeros((4, 2, 3)), context)
    np.testing.assert_allclose(out[:3], [252 * math.exp(-1.0), 252 * math.exp(-5.5), 0.0])
    assert out[3] == np.inf


def test_oscillation_memory_rejects_the_old_sign_until_the_reset_distance():
    samples = np.array([[0.1, 0.5], [0.1, -0.5], [0.1, 0.0]])
    trajs = np.zeros((3, 2, 3))
    osc = OscillationCritic(reset_dist=0.05, reset_angle=0.2)

    def at(x):
        return CriticContext(np.array([x, 0.0, 0.0]), np.array([5.0, 0.0]), samples,
                             np.ones(3))

    for w in (0.5, -0.5):  # +omega, then -omega at the same place: the sign flipped
        osc.prepare(at(0.0))
        osc.debrief(Twist(0.1, w))
    for x in (0.0, 0.03, 0.049):  # not yet 0.05 m from where it flipped
        np.testing.assert_array_equal(scored(osc, trajs, at(x)), [np.inf, 0.0, 0.0])
        osc.debrief(Twist(0.1, -0.5))
    osc.prepare(at(0.06))
    osc.debrief(Twist(0.1, -0.5))  # 0.06 m from the flip: the flags clear
    np.testing.assert_array_equal(scored(osc, trajs, at(0.06)), [0.0, 0.0, 0.0])


def test_oscillation_flags_on_v_clear_by_turning_and_reset_forgets():
    samples = np.array([[0.2, 0.0], [-0.2, 0.0]])
    trajs = np.zeros((2, 2, 3))
    osc = OscillationCritic(reset_dist=0.05, reset_angle=0.2)
    context = ctx(samples)
    for v in (0.2, -0.2):  # forward, then backward: only backward allowed now
        osc.prepare(context)
        osc.debrief(Twist(v, 0.0))
    np.testing.assert_array_equal(scored(osc, trajs, context), [np.inf, 0.0])
    turned = CriticContext(np.array([0.0, 0.0, 0.25]), context.goal, samples, np.ones(2))
    osc.prepare(turned)
    osc.debrief(Twist(-0.2, 0.0))  # turned 0.25 rad >= 0.2: cleared
    np.testing.assert_array_equal(scored(osc, trajs, turned), [0.0, 0.0])
    for v in (0.2, -0.2):
        osc.prepare(context)
        osc.debrief(Twist(v, 0.0))
    osc.reset()
    np.testing.assert_array_equal(scored(osc, trajs, context), [0.0, 0.0])


def test_stuck_turn_selector_turns_clockwise_only_when_stuck_and_admissible():
    samples = np.array([[0.0, -0.2], [0.0, -0.1], [0.0, 0.0], [0.01, 0.0]])
    robot = RobotModel(KinematicLimits(max_delta_yaw_rate=0.18))
    sel = StuckTurnSelector(stuck_speed=0.001)
    cost = np.array([1.0, 1.0, 0.5, 0.7])
    # the target yaw rate is -max_delta_yaw_rate = -0.18: among the v = 0 samples the nearest
    # is -0.2 (index 0), although the argmin (index 2) does not turn
    assert sel.select(ctx(samples, robot=robot), cost, 2) == (
        0, "stuck (v ~ 0): turning in place clockwise")
    assert sel.select(ctx(samples, robot=robot, twist=Twist(0.01, 0.0)), cost, 2) is None
    assert sel.select(ctx(samples, robot=robot), cost, 3) is None  # best v is not ~0
    blocked = np.array([np.inf, 1.0, 0.5, 0.7])
    assert sel.select(ctx(samples, robot=robot), blocked, 2) is None


def test_base_critic_lifecycle_defaults():
    class Const(BaseCritic):
        name, weight = "const", 1.0

        def score(self, trajectories):
            return np.full(len(self.context.samples), 2.0)

    c = Const()
    assert isinstance(c, Critic) and not c.hard and not c.relaxable
    assert scored(c, np.zeros((3, 1, 3)), ctx(np.zeros((3, 2)))).tolist() == [2.0] * 3
    c.debrief(Twist(0.0, 0.0))
    c.reset()


def test_local_goal_is_the_path_point_at_the_lookahead_or_the_path_end():
    # an L-shaped path: (0,0) -> (4,0) -> (4,4) at 1 m spacing; the robot stands at (0.9, 0.1)
    path = np.array([[x, 0.0] for x in range(5)] + [[4.0, y] for y in range(1, 5)], float)
    c = CriticContext(np.array([0.9, 0.1, 0.0]), np.array([1.5, 0.0]), np.zeros((1, 2)),
                      np.ones(1), path=path)
    # nearest vertex (1, 0); 3 m along the path from it is (4, 0); 4.5 m is past (4, 1)
    np.testing.assert_array_equal(local_goal(c, 3.0), [4.0, 0.0])
    np.testing.assert_array_equal(local_goal(c, 4.5), [4.0, 2.0])
    np.testing.assert_array_equal(local_goal(c, 50.0), [4.0, 4.0])
    np.testing.assert_array_equal(local_goal(c, None), [1.5, 0.0])  # the sub-goal itself
    no_path = CriticContext(np.zeros(3), np.array([1.5, 0.0]), np.zeros((1, 2)), np.ones(1))
    np.testing.assert_array_equal(local_goal(no_path, 3.0), [1.5, 0.0])
    # the goal critics measure to it: an endpoint at (4, 0) is 0 m from the local goal
    trajs = np.array([[[2.0, 0.0, 0.0], [4.0, 0.0, 0.0]]])
    assert scored(GoalDistanceCritic(lookahead=3.0), trajs, c)[0] == 0.0
    assert scored(GoalDistanceCritic(), trajs, c)[0] == 2.5
    # the nose goal: (4, 0) moved 0.5 m on along (0.9, 0.1) -> (4, 0); the nose is at (4.5, 0)
    front = GoalFrontCritic(forward_point_distance=0.5, lookahead=3.0)
    ux, uy = 3.1 / math.hypot(3.1, 0.1), -0.1 / math.hypot(3.1, 0.1)
    assert scored(front, trajs, c)[0] == pytest.approx(math.hypot(0.5 - 0.5 * ux, 0.5 * uy))


def test_goal_front_draws_the_centre_onto_the_goal_not_short_of_it():
    # straight approach along x to the goal (2, 0): endpoints at x = 1.0 ... 2.6, facing +x;
    # the nose (0.325 m ahead) is nearest the nose goal when the centre ends on the goal
    ends = np.linspace(1.0, 2.6, 17)
    trajs = np.array([[[0.0, 0.0, 0.0], [x, 0.0, 0.0]] for x in ends])
    cost = scored(GoalFrontCritic(), trajs, ctx(np.zeros((17, 2)), goal=(2.0, 0.0)))
    assert ends[int(np.argmin(cost))] == pytest.approx(2.0)
    np.testing.assert_allclose(cost, np.abs(ends - 2.0), atol=1e-12)
    # a robot standing on the goal: nothing to move the nose goal along, it is the goal
    on = CriticContext(np.array([2.0, 0.0, 0.0]), np.array([2.0, 0.0]), np.zeros((1, 2)),
                       np.ones(1))
    assert scored(GoalFrontCritic(), np.array([[[2.0, 0.0, 0.0]] * 2]), on)[0] == \
        pytest.approx(0.325)


def test_fox_velocity_prefers_the_target_speed_when_given():
    context = ctx([[1.0, 0.0], [0.4, 0.0], [0.0, 0.0]], target_speed=0.4,
                  robot=RobotModel(KinematicLimits(max_speed=1.0, min_speed=-0.5)))
    np.testing.assert_allclose(scored(FoxVelocityCritic(), np.zeros((3, 2, 3)), context),
                               [0.6 / 1.5, 0.0, 0.4 / 1.5])


@pytest.mark.slow
@pytest.mark.parametrize("episode", [1436, 7256])
def test_soak_runs_held_at_the_obstacle_range_now_reach_the_goal(soak, episode: int) -> None:
    # both pythonrobotics circles without a global planner, timed out before the fix above
    record, _ = soak.run_episode(0, episode)
    assert record["outcome"] == "reached", record["reason"]
    assert record["silent_collisions"] == 0
