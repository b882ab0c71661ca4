"""Progress checker, oscillation and circling detectors, behaviours and the recovery ladder."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from groundnav.geometry import Pose, Twist
from groundnav.navigation.recovery import (
    LADDER,
    CirclingDetector,
    FaceSubgoal,
    OscillationDetector,
    PlanOnSensed,
    ProgressChecker,
    RecoveryLadder,
    default_behaviours,
)


def test_progress_checker_fires_after_period_without_progress() -> None:
    pc = ProgressChecker(distance=0.5, period=10.0)
    assert not pc.stuck((0.0, 0.0), 0.0)
    assert not pc.stuck((0.3, 0.0), 9.9)
    assert pc.stuck((0.4, 0.0), 10.0)


def test_progress_resets_the_clock() -> None:
    pc = ProgressChecker(distance=0.5, period=10.0)
    pc.stuck((0.0, 0.0), 0.0)
    assert not pc.stuck((0.6, 0.0), 8.0)
    assert pc.progressed
    assert not pc.stuck((0.6, 0.0), 17.0)
    assert pc.stuck((0.6, 0.0), 18.0)


def test_oscillation_detector_sees_sign_flips_in_place() -> None:
    od = OscillationDetector(window=6.0, flips=6, radius=0.5)
    fired = False
    for k in range(80):
        t = 0.1 * k
        fired = od.update(t, (0.01 * math.sin(k), 0.0), 0.0, 0.5 if (k // 5) % 2 else -0.5) or fired
    assert fired


def test_oscillation_detector_quiet_when_moving() -> None:
    od = OscillationDetector(window=6.0, flips=6, radius=0.5)
    for k in range(80):
        t = 0.1 * k
        assert not od.update(t, (0.1 * k, 0.0), 1.0, 0.5 if (k // 5) % 2 else -0.5)


def test_ladder_escalates_then_exhausts() -> None:
    lad = RecoveryLadder()
    assert [lad.next().name for _ in LADDER] == list(LADDER)
    assert lad.next() is None
    lad.reset()
    assert lad.next().name == LADDER[0]


def _orbit(cd: CirclingDetector, centre, radius, sub, goal, loops, n=200, clockwise=False):
    """Drive ``loops`` loops round ``centre``; the step at which the detector fired (or None)."""
    sign = -1.0 if clockwise else 1.0
    for k, a in enumerate(np.linspace(0.0, sign * 2 * math.pi * loops, n)):
        xy = (centre[0] + radius * math.cos(a), centre[1] + radius * math.sin(a))
        if cd.update(xy, a + sign * math.pi / 2, sub, goal):
            return k
    return None


@pytest.mark.parametrize("clockwise", [False, True])
def test_circling_fires_after_one_loop_round_the_goal(clockwise: bool) -> None:
    # orbit the goal at 1 m: the distance never falls, the heading turns a full loop
    k = _orbit(CirclingDetector(0.5), (0.0, 0.0), 1.0, (0.0, 0.0), (0.0, 0.0), 1.5,
               n=150, clockwise=clockwise)
    assert k is not None and abs(k - 100) <= 2  # 2 pi of the 3 pi happen at step ~100


def test_circling_quiet_while_approaching_or_turning_less_than_a_loop() -> None:
    cd = CirclingDetector(0.5)
    # a spiral closing in on the goal: progress every half loop
    for k, a in enumerate(np.linspace(0.0, 6 * math.pi, 300)):
        r = 6.0 - 5.0 * k / 299
        assert not cd.update((r * math.cos(a), r * math.sin(a)), a + math.pi / 2,
                             (0.0, 0.0), (0.0, 0.0))
    # three quarters of a loop without progress
    assert _orbit(CirclingDetector(0.5), (5.0, 0.0), 1.0, (20.0, 0.0), (20.0, 0.0), 0.75) is None


def test_circling_fires_while_the_subgoal_keeps_changing() -> None:
    # orbit the origin at 1 m, 3.6 m from the goal; the sub-goal flips between two points on
    # either side of the orbit every quarter loop (re-targeted as the robot loops): each new
    # one is neared by 0.5 m within the quarter, which is not progress; one loop is circling
    cd, goal, subs = CirclingDetector(0.5), (3.0, 3.0), [(1.5, 0.0), (-1.5, 0.0)]
    fired = None
    for k, a in enumerate(np.linspace(0.0, 4 * math.pi, 400)):
        if cd.update((math.cos(a), math.sin(a)), a + math.pi / 2, subs[(k // 50) % 2], goal):
            fired = k
            break
    assert fired is not None and abs(fired - 200) <= 2  # 2 pi after the start


def test_circling_quiet_while_the_robot_follows_a_winding_path() -> None:
    # the same loop, but it is the path: a detour that winds round an obstacle, the length
    # left along it falling as the robot drives (20 m to go at the start)
    cd, goal, subs = CirclingDetector(0.5), (3.0, 3.0), [(1.5, 0.0), (-1.5, 0.0)]
    for k, a in enumerate(np.linspace(0.0, 4 * math.pi, 400)):
        assert not cd.update((math.cos(a), math.sin(a)), a + math.pi / 2,
                             subs[(k // 50) % 2], goal, to_go=20.0 - a)


def test_circling_fires_when_the_length_left_along_the_path_does_not_fall() -> None:
    # an orbit beside the path: the length left along it rises and falls by the orbit's
    # diameter and never falls 0.5 m below where the count started, after each replan too
    cd, goal, subs = CirclingDetector(0.5), (3.0, 3.0), [(1.5, 0.0), (-1.5, 0.0)]
    fired = [cd.update((math.cos(a), math.sin(a)), a + math.pi / 2, subs[(k // 50) % 2],
                       goal, to_go=8.0 + math.cos(a) + 0.1 * (k // 50))
             for k, a in enumerate(np.linspace(0.0, 4 * math.pi, 400))]
    assert any(fired)


def test_face_subgoal_turns_towards_the_subgoal_for_the_bearing() -> None:
    limits = SimpleNamespace(max_yaw_rate=0.5, max_delta_yaw_rate=1.0, max_accel=0.2)
    ctx = SimpleNamespace(t=3.0, pose=Pose(0.0, 0.0, 0.0), twist=Twist(0.0, 0.0),
                          robot=SimpleNamespace(limits=limits),
                          subgoal=lambda: np.array([0.0, -2.0]))
    ov = FaceSubgoal().start(ctx)
    assert ov.twist.v == 0.0 and ov.twist.omega == -0.5  # the sub-goal is to the right
    assert ov.until == pytest.approx(3.0 + (math.pi / 2) / 0.5 + 0.5 / 1.0)
    # still driving at 0.8 m/s: 4 s of braking first, the quarter turn spread over them and
    # the pi s it takes at full rate
    ctx.twist = Twist(0.8, 0.5)
    moving = FaceSubgoal().start(ctx)
    assert moving.until == pytest.approx(3.0 + 4.0 + math.pi + 0.5)
    assert moving.twist.omega * (4.0 + math.pi) == pytest.approx(-math.pi / 2)
    ctx.subgoal = lambda: np.array([2.0, 0.01])
    assert FaceSubgoal().start(ctx) is None  # already facing it


def test_ladder_skips_behaviours_that_do_not_apply_without_taking_a_turn() -> None:
    planned = SimpleNamespace(global_planning=True)
    lad = RecoveryLadder(default_behaviours(("plan_on_sensed", "replan", "wait")))
    assert lad.names_for(planned) == ("replan", "wait")
    assert [lad.next(planned).name, lad.next(planned).name, lad.next(planned)] == [
        "replan", "wait", None]
    lad.reset()
    assert lad.next(SimpleNamespace(global_planning=False)).name == "plan_on_sensed"


def test_plan_on_sensed_turns_to_the_first_subgoal_only_when_a_path_was_found() -> None:
    limits = SimpleNamespace(max_yaw_rate=0.5, max_delta_yaw_rate=1.0, max_accel=0.2)
    ctx = SimpleNamespace(t=1.0, pose=Pose(0.0, 0.0, 0.0), twist=Twist(0.0, 0.0),
                          robot=SimpleNamespace(limits=limits), global_planning=False,
                          subgoal=lambda: np.array([0.0, 2.0]), plan_on_sensed=lambda: False)
    assert PlanOnSensed().start(ctx) is None  # no path: nothing to turn to, the ladder goes on
    ctx.plan_on_sensed = lambda: True
    ov = PlanOnSensed().start(ctx)
    assert ov.twist.omega == 0.5 and ov.until == pytest.approx(1.0 + math.pi + 0.5)


@pytest.mark.slow
@pytest.mark.parametrize("episode", [580, 3979, 8859, 9292])
def test_soak_runs_that_looped_now_reach_the_goal(soak, episode: int) -> None:
    # 3979: a ros circle on a detour that winds a full loop; timed out while nothing but
    # nearing the goal or the first sub-goal reset the count. 580, 9292 (fox1997 rectangles)
    # and 8859 (a pythonrobotics circle) looped while replans re-targeted them to waypoints
    # they then reached; timed out while a count of waypoints reached reset it
    record, _ = soak.run_episode(0, episode)
    assert record["outcome"] == "reached", record["reason"]
    assert record["silent_collisions"] == 0
