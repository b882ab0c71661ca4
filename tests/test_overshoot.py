"""A robot that drives past its final goal brakes and turns back to it (issue 9 item 4).

Soak seed 0 episodes 385, 388, 402, 548, 552, 597, 638 and 757 timed out after passing within
1-3 m of the goal at close to full speed: DWA's constant-twist rollouts, centred on a yaw rate
turning away from the goal, found no turn back at that speed, and with the goal behind the
speed term won, so the robot drove off and looped round at a distance for the rest of the run.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from groundnav.geometry import Pose, Twist
from groundnav.navigation.navigator import OVERSHOOT_TIME, Navigator
from groundnav.navigation.recovery import Override, override_command
from groundnav.scenarios.scenario import validate_dict
from groundnav.sim.trace import Outcome

MAX_ACCEL = 0.2  # m/s^2, the robot default
MAX_YAW_RATE = math.radians(40.0)  # rad/s, the robot default


class StraightOn:
    """A controller that never steers: full speed along the heading, within the acceleration
    limit. It stands for one that finds no turn back once the goal is behind."""

    def reset(self) -> None:
        """Nothing to forget."""

    def command(self, pose: Pose, twist: Twist, goal, obstacles, path=None) -> Twist:
        return Twist(min(twist.v + MAX_ACCEL * 0.1, 1.0), 0.0)


def _room(objective: str = "fox1997"):
    # the goal 1.5 m to the side of the straight line the robot starts on, 11 m ahead
    return validate_dict({
        "name": "pass-the-goal", "map": {"bounds": [0, 30, 0, 30], "resolution": 0.25,
                                         "walls": True},
        "start": [3.0, 15.0, 0.0], "goal": [14.0, 16.5], "robot": {"radius": 0.3},
        "global_planner": {"type": "none"}, "local_planner": {"objective": objective},
        "navigation": {"follow_global": False, "max_time": 60.0}}, source="pass-the-goal")


def test_a_robot_that_drives_past_the_goal_turns_back_to_it() -> None:
    trace = Navigator(_room(), local_planner=StraightOn()).run()
    # without the overshoot check the robot drives on into the wall at x = 30
    assert trace.outcome == Outcome.REACHED, trace.reason
    kinds = [e.message for e in trace.events if e.kind == "recovery"]
    assert kinds and kinds[0].startswith("face_subgoal (overshot")
    # hand geometry: the goal falls behind at x = 14 (1.5 m abeam, inside the 2.86 m turning
    # diameter at 1 m/s); the robot then drives OVERSHOOT_TIME s on and brakes (2.5 m from
    # 1 m/s), so it gets no farther than 14 + 1 + 2.5 m along x before it turns back
    assert trace.poses[:, 0].max() <= 14.0 + OVERSHOOT_TIME * 1.0 + 1.0 / (2 * MAX_ACCEL) + 0.1
    assert trace.metrics.collisions == 0


def test_a_robot_turning_back_by_itself_is_left_alone() -> None:
    # DWA passing the same goal turns back to it at once: no recovery, no slower arrival
    sc = _room()
    st = Navigator(sc).stepper()
    st.begin()
    while st.pose.x < 15.0:
        st.advance(Twist(1.0, 0.0))
    while not st.done:
        st.advance()
    assert st.trace.outcome == Outcome.REACHED, st.trace.reason
    assert not [e for e in st.trace.events if e.kind == "recovery"]


def test_a_braking_turn_that_would_hit_brakes_along_the_current_turn() -> None:
    face = Override("face_subgoal", Twist(0.0, -0.5), until=9.0, faces_subgoal=True)
    now = Twist(1.0, 0.6)

    def limited(cur: Twist, tgt: Twist) -> Twist:
        return Twist(max(cur.v - 0.02, tgt.v), cur.omega + float(np.clip(tgt.omega - cur.omega,
                                                                        -0.07, 0.07)))

    def keeps_turning_left(cmd: Twist) -> bool:
        return cmd.omega >= 0.6  # only the current left turn is clear

    cmd, kept = override_command(face, now, limited, keeps_turning_left)
    assert kept is face and cmd == Twist(0.98, 0.6)
    # an override that does not brake while turning stops instead
    plain = Override("face_subgoal", Twist(0.0, -0.5), until=9.0)
    assert override_command(plain, now, limited, keeps_turning_left)[1] is None


@pytest.mark.slow
@pytest.mark.parametrize("episode", [548, 638, 757])
def test_soak_episodes_that_drove_past_the_goal_now_reach_it(soak, episode: int) -> None:
    # 548: rectangle, dijkstra, fox1997; 638: circle, no global planner, fox1997; 757:
    # rectangle, astar, fox1997 (all timed out before)
    record, _ = soak.run_episode(0, episode)
    assert record["outcome"] == "reached", record["reason"]
    assert record["silent_collisions"] == 0 and record["goal_left_m"] <= 0.5


def test_the_override_check_bounds_a_disc_between_its_sampled_poses() -> None:
    from groundnav.navigation.sweep import chord_bound

    # a 1 m disc driving from (-0.5, 0) to (0.5, 0) past a point at (0, 1.2): 0.3 m clear at
    # both ends, 0.2 m at the middle, which the chord bound finds exactly
    poses = np.array([[-0.5, 0.0, 0.0], [0.5, 0.0, 0.0]])
    ends = np.hypot(poses[:, 0], 1.2) - 1.0
    assert ends == pytest.approx([0.3, 0.3])
    assert chord_bound(poses, ends, 1.0) == pytest.approx(0.2)
    # standing still (a turn in place) loses nothing
    assert chord_bound(poses[[0, 0]], ends, 1.0) == pytest.approx(0.3)
