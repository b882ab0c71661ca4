"""A robot that creeps or stalls short of an obstacle its path passes gets going again
(issue 9 item 4: no creeping, no stalling where a wide path exists).

Soak seed 0 episodes 175, 294, 469, 643, 691, 792 and 797 timed out (or ended stuck) after
the controller crept to a halt beside an obstacle the global path passes close by (its
obstacle term over the whole horizon outweighing its speed term), or at a bend where its goal
terms pulled it against a wall; 402 and 569 (no global planner) crept for 10 s before the
progress checker let ``plan_on_sensed`` plan a path. A creeping robot now follows its path
(``follow_path``: pure pursuit on a path replanned with room for its corners), or plans one
on the sensed map when it has none.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from groundnav.geometry import Pose, Twist
from groundnav.navigation.navigator import CREEP_TIME, Navigator
from groundnav.navigation.recovery import FollowPath
from groundnav.scenarios.scenario import validate_dict
from groundnav.sim.trace import Outcome

LIMITS = SimpleNamespace(max_speed=1.0, max_yaw_rate=0.7, max_delta_yaw_rate=0.7,
                         max_accel=0.2)


def _ctx(pose: Pose, path: np.ndarray) -> SimpleNamespace:
    return SimpleNamespace(t=0.0, pose=pose, twist=Twist(0.0, 0.0), global_planning=True,
                           controller_follows_path=False,
                           robot=SimpleNamespace(limits=LIMITS, footprint_radius=0.3,
                                                 inscribed_radius=0.3),
                           remaining_path=lambda: path,
                           replan_with_clearance=lambda margin, halvings=0: False)


def test_follow_path_steers_on_the_pure_pursuit_arc() -> None:
    # the path runs parallel to the heading, 0.3 m to the left; pure pursuit (Coulter 1992)
    # aims where it meets the circle of the 0.6 m look-ahead round the robot, at
    # (sqrt(0.6^2 - 0.3^2), 0.3): the arc through it has curvature 2 y / l^2 = 0.6 / 0.36
    path = np.array([[0.0, 0.3], [5.0, 0.3]])
    twist = FollowPath().steer(_ctx(Pose(0.0, 0.0, 0.0), path), origin=(0.0, 0.0))
    assert twist.v == pytest.approx(0.3)
    assert twist.omega == pytest.approx(0.3 * 0.6 / 0.36)
    # a 0.45 m look-ahead (the target 41.8 degrees off the heading, inside turn_in_place):
    # curvature 0.6 / 0.2025 needs 0.89 rad/s at 0.3 m/s, more than the 0.7 there is:
    # slower on the same arc
    tight = FollowPath(lookahead=0.45).steer(_ctx(Pose(0.0, 0.0, 0.0), path), (0.0, 0.0))
    assert tight.omega == pytest.approx(LIMITS.max_yaw_rate)
    assert tight.v == pytest.approx(LIMITS.max_yaw_rate / (0.6 / 0.2025))
    # 0.2 m: the circle does not reach the path; the target is its nearest point, 90 degrees
    # off the heading, past the 45 of turn_in_place
    turn = FollowPath(lookahead=0.2).steer(_ctx(Pose(0.0, 0.0, 0.0), path), (0.0, 0.0))
    assert turn.v == 0.0 and turn.omega > 0.0


def test_follow_path_replans_with_room_for_the_corners_first() -> None:
    calls: list[tuple[float, int]] = []
    ctx = _ctx(Pose(0.0, 0.0, 0.0), np.array([[0.0, 0.0], [5.0, 0.0]]))
    ctx.robot.footprint_radius, ctx.robot.inscribed_radius = 0.5, 0.3  # a 0.8 x 0.6 box
    ctx.replan_with_clearance = lambda margin, halvings=0: calls.append((margin,
                                                                         halvings)) or True
    override = FollowPath().start(ctx)
    assert [m for m, _ in calls] == [pytest.approx(0.2 + FollowPath().clearance)]
    # and it lets the margin be halved where a gap is too narrow for it, not dropped
    assert [h for _, h in calls] == [FollowPath().halvings] and FollowPath().halvings == 2
    assert override.twist == Twist(0.3, 0.0) and override.steer is not None


def test_follow_path_turns_in_place_to_a_path_behind_and_ends_after_its_distance() -> None:
    path = np.array([[0.0, 0.0], [-5.0, 0.0]])  # the path leads back past the robot
    twist = FollowPath().steer(_ctx(Pose(0.0, 0.0, 0.0), path), origin=(0.0, 0.0))
    assert twist.v == 0.0 and abs(twist.omega) == pytest.approx(LIMITS.max_yaw_rate)
    ahead = np.array([[1.5, 0.0], [5.0, 0.0]])
    assert FollowPath().steer(_ctx(Pose(1.5, 0.0, 0.0), ahead), origin=(0.0, 0.0)) is None


class Creeper:
    """A controller that only ever creeps (2 cm/s straight on): it stands for a DWA objective
    stalled in a local minimum."""

    def reset(self) -> None:
        """Nothing to forget."""

    def command(self, pose: Pose, twist: Twist, goal, obstacles, path=None) -> Twist:
        return Twist(max(twist.v - 0.02, 0.02), 0.0)


#: A 10 m room split by a wall at x = 5 with a 1.4 m gap at 4.3 <= y <= 5.7; the robot starts
#: facing the wall below the gap, the goal is beyond it.
ROOM = (0.0, 10.0, 0.0, 10.0)
WALLS = [(5.0, 0.0, 5.0, 4.3), (5.0, 5.7, 5.0, 10.0)]


def _split_room(**navigation):
    return validate_dict({
        "name": "split-room", "map": {"bounds": list(ROOM), "resolution": 0.1, "walls": True,
                                      "segments": [list(w) for w in WALLS]},
        "robot": {"radius": 0.3}, "start": [2.0, 2.0, 0.0], "goal": [8.0, 8.0],
        "global_planner": {"type": "dijkstra"},
        "navigation": {"max_time": 120.0, **navigation}}, source="split-room")


def _segment_distance(xy: np.ndarray, seg: tuple[float, float, float, float]) -> np.ndarray:
    a, b = np.array(seg[:2]), np.array(seg[2:])
    t = np.clip((xy - a) @ (b - a) / float((b - a) @ (b - a)), 0.0, 1.0)
    return np.hypot(*(xy - (a + t[:, None] * (b - a))).T)


@pytest.mark.slow
def test_a_creeping_controller_is_carried_along_its_path_through_the_gap() -> None:
    old_ladder = ["replan", "rotate", "back_up", "skip_subgoal"]
    before = Navigator(_split_room(recovery_behaviours=old_ladder),
                       local_planner=Creeper()).run()
    assert before.outcome in (Outcome.STUCK, Outcome.TIMEOUT)
    trace = Navigator(_split_room(), local_planner=Creeper()).run()
    assert trace.outcome == Outcome.REACHED, trace.reason
    creeps = [e for e in trace.events if e.kind == "recovery" and "creeping" in e.message]
    assert creeps and creeps[0].message.startswith("follow_path")
    # the first follow_path starts CREEP_TIME s after the creeping began (at once here)
    assert creeps[0].time == pytest.approx(CREEP_TIME + 0.1, abs=0.11)
    # through the gap: it crossed x = 5 between the wall ends, clear of the walls as drawn
    p = trace.poses[:, :2]
    k = int(np.argmax(p[:, 0] >= 5.0))
    assert 4.3 + 0.3 <= p[k, 1] <= 5.7 - 0.3
    x0, x1, y0, y1 = ROOM
    walls = WALLS + [(x0, y0, x1, y0), (x1, y0, x1, y1), (x1, y1, x0, y1), (x0, y1, x0, y0)]
    f = np.linspace(0.0, 1.0, 11)[None, :, None]
    xy = (p[:-1, None] + f * (p[1:, None] - p[:-1, None])).reshape(-1, 2)
    assert min(float(_segment_distance(xy, w).min()) for w in walls) > 0.3 - 5e-3
    assert trace.metrics.collisions == 0


@pytest.mark.slow
@pytest.mark.parametrize("episode", [294, 569, 792, 797, 4479])
def test_soak_episodes_that_crept_to_a_halt_now_reach_the_goal(soak, episode: int) -> None:
    # 294: rectangle, dijkstra, pythonrobotics; 569: circle, no global planner, ros; 792:
    # circle, dijkstra, ros (a U-turn round a wall end); 797: rectangle, astar, fox1997;
    # 4479: circle, no global planner, ros (follow_path's margin, too wide for the gap, is
    # now halved, not dropped)
    record, _ = soak.run_episode(0, episode)
    assert record["outcome"] == "reached", record["reason"]
    assert record["silent_collisions"] == 0 and record["goal_left_m"] <= 0.5
    assert not math.isnan(record["travelled_m"])


def test_follow_path_applies_only_with_a_path_and_a_controller_that_does_not_track_it() -> None:
    ctx = _ctx(Pose(0.0, 0.0, 0.0), np.zeros((0, 2)))
    assert FollowPath().applies(ctx)
    ctx.controller_follows_path = True  # Regulated Pure Pursuit tracks the path itself
    assert not FollowPath().applies(ctx)
    ctx.controller_follows_path, ctx.global_planning = False, False
    assert not FollowPath().applies(ctx)
