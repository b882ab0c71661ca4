"""A robot pinned against what it knows first moves clear (issue 9: stuck where a path exists).

The truths are hand geometry: a disc beside one point obstacle (clearance |centre - point| -
radii) and a rectangle facing a straight wall (clearance: the wall's x less the footprint's
largest corner x), each with the move worked out on paper in the test.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pytest

from groundnav.geometry import Pose, Twist
from groundnav.navigation.recovery import GetClear, Override
from groundnav.robot import KinematicLimits, RobotModel

DISC = RobotModel(shape="circle", radius=0.2)
OBSTACLE = np.array([0.0, 0.32])  # 0.02 m from the disc at the origin (point radius 0.1)


def _disc_clearance(poses: np.ndarray) -> np.ndarray:
    return np.hypot(*(poses[:, :2] - OBSTACLE).T) - 0.2 - 0.1


WALL_X = 0.32  # a wall x = 0.32 in front of a 0.6 x 0.4 rectangle facing +x: 0.02 m gap


def _box_clearance(poses: np.ndarray) -> np.ndarray:
    out = []
    for x, _y, yaw in poses:
        corners = [x + a * math.cos(yaw) - b * math.sin(yaw)
                   for a in (-0.3, 0.3) for b in (-0.2, 0.2)]
        out.append(WALL_X - max(corners))
    return np.array(out)


@dataclass
class _Ctx:
    robot: RobotModel
    clear: object
    sub: tuple[float, float] = (3.0, 0.0)
    pose: Pose = field(default_factory=lambda: Pose(0.0, 0.0, 0.0))
    twist: Twist = field(default_factory=lambda: Twist(0.0, 0.0))
    t: float = 0.0
    dt: float = 0.1

    def subgoal(self) -> np.ndarray:
        return np.array(self.sub)

    def clearance(self, poses: np.ndarray) -> np.ndarray:
        return self.clear(np.asarray(poses, dtype=float).reshape(-1, 3))


def test_a_disc_beside_an_obstacle_moves_off_it_towards_its_subgoal() -> None:
    # Moving 0.3 m at angle phi ends |p - o|^2 = 0.1924 - 0.192 sin(phi) from the point, so
    # the 0.15 m aimed at (|p - o| >= 0.45) needs sin(phi) <= -0.0526: straight ahead gains
    # only 0.1386 m. Of the 16 headings, -22.5 degrees forwards is the one that gets 0.15 m
    # and moves most towards the sub-goal ahead (+x).
    heading, sign = GetClear().plan(_Ctx(DISC, _disc_clearance))
    assert heading == pytest.approx(-math.pi / 8)
    assert sign == 1.0


def test_with_the_subgoal_behind_the_disc_backs_off_instead_of_turning_round() -> None:
    # Sub-goal at -x: reversing on heading +22.5 degrees moves along 202.5 degrees (sin < 0,
    # gains 0.15 m) with a small turn; forwards would need a 157.5 degree turn.
    heading, sign = GetClear().plan(_Ctx(DISC, _disc_clearance, sub=(-3.0, 0.0)))
    assert heading == pytest.approx(math.pi / 8)
    assert sign == -1.0


def test_a_rectangle_at_a_wall_that_it_cannot_turn_at_backs_straight_out() -> None:
    # Any turn swings a front corner (0.36 m from the centre) past x = 0.32; forwards closes
    # the gap; straight back gains the whole 0.3 m (counted up to 0.15).
    box = RobotModel(shape="rectangle", length=0.6, width=0.4)
    assert GetClear().plan(_Ctx(box, _box_clearance)) == (0.0, -1.0)
    forward_only = RobotModel(shape="rectangle", length=0.6, width=0.4,
                              limits=KinematicLimits(min_speed=0.0))
    assert GetClear().plan(_Ctx(forward_only, _box_clearance)) is None
    assert GetClear().start(_Ctx(forward_only, _box_clearance)) is None


def test_a_robot_already_clear_gets_no_move() -> None:
    far = lambda poses: np.full(len(poses), 0.5)  # noqa: E731 - clear everywhere
    assert GetClear().plan(_Ctx(DISC, far)) is None


def test_the_override_turns_to_the_heading_then_drives_the_distance_and_ends() -> None:
    ctx = _Ctx(DISC, _disc_clearance)
    override = GetClear().start(ctx)
    assert isinstance(override, Override) and override.steer is not None
    first = override.steer(ctx)
    assert first.v == 0.0 and first.omega < 0.0  # turns right, towards -22.5 degrees
    ctx.pose = Pose(0.0, 0.0, -math.pi / 8)
    drive = override.steer(ctx)
    assert drive == Twist(0.2, 0.0)
    ctx.pose = Pose(0.3 * math.cos(-math.pi / 8), 0.3 * math.sin(-math.pi / 8), -math.pi / 8)
    assert override.steer(ctx) is None  # 0.3 m driven: done


@pytest.mark.slow
@pytest.mark.parametrize("index", [1567, 4083])
def test_soak_robots_pinned_where_a_path_exists_get_clear_and_reach_the_goal(soak_run,
                                                                             index) -> None:
    # 1567: a ros circle (A*) creeps up a wall to its end and stands there 1-2 cm off it;
    # 4083: a rectangle (fox1997, then ros; Dijkstra) brakes into a wall it sensed late and
    # is pinned in the corner it makes with a known one. Without get_clear every recovery
    # stops at its first step ("would hit a known obstacle") and both time out, although the
    # soak's independent check finds a path with 0.2 m spare; with it both reach the goal.
    def get_clear(on: bool):
        return lambda data: data["navigation"].update(get_clear=on)

    stuck = soak_run(index, get_clear(False))
    assert stuck.outcome.value == "timeout"
    freed = soak_run(index, get_clear(True))
    assert freed.outcome.value == "reached", freed.reason
    assert any(e.kind == "recovery" and e.message.startswith("get_clear")
               for e in freed.events)
