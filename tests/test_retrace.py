"""The retrace recovery: a robot that cannot turn where it stands drives back along its track."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pytest

import groundnav as gn
from groundnav.geometry import Pose, Twist
from groundnav.navigation.build import build
from groundnav.navigation.recovery import (
    Retrace,
    retrace_targets,
    reverse_commands,
    rotation_profile,
)
from groundnav.robot import KinematicLimits, RobotModel
from groundnav.scenarios.scenario import validate_dict

DT = 0.1
LIMITS = KinematicLimits(max_speed=1.0, min_speed=-0.5, max_yaw_rate=0.7, max_accel=0.2,
                         max_delta_yaw_rate=math.radians(40.0))
BOX = RobotModel(limits=LIMITS, shape="rectangle", length=0.6, width=0.4)


def _drive(seed: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """A recorded drive within the limits: arcs forward, braking to a stop, turns in place
    one way and back, a reverse, and steps standing still; (poses (N+1, 3), twists (N+1, 2))."""
    rng = np.random.default_rng(seed)
    plan = ([(0.6, None)] * 40 + [(0.0, 0.0)] * 32 + [(0.0, 0.5)] * 12 + [(0.0, -0.4)] * 20
            + [(0.0, 0.0)] * 3 + [(-0.3, None)] * 25 + [(0.0, 0.0)] * 25)
    v, w, poses, twists = 0.0, 0.0, [np.array([1.0, 2.0, 0.3])], [(0.0, 0.0)]
    for target_v, target_w in plan:
        if target_w is None:
            target_w = rng.uniform(-0.7, 0.7)
        v = float(np.clip(target_v, v - LIMITS.max_accel * DT, v + LIMITS.max_accel * DT))
        dw = LIMITS.max_delta_yaw_rate * DT
        w = float(np.clip(target_w, w - dw, w + dw))
        poses.append(BOX.step_array(poses[-1], np.array([v, w]), DT))
        twists.append((v, w))
    return np.asarray(poses), np.asarray(twists)


def test_the_recorded_drive_has_turns_in_place_reverses_and_standstills() -> None:
    _, tw = _drive()
    assert ((tw[:, 0] == 0.0) & (np.abs(tw[:, 1]) > 0.1)).sum() >= 20  # turns in place
    assert (tw[:, 0] < 0).sum() >= 20 and ((tw[:, 0] == 0.0) & (tw[:, 1] == 0.0)).sum() >= 10


def _replay(start: np.ndarray, cmds: np.ndarray) -> np.ndarray:
    out = [np.asarray(start, dtype=float)]
    for cmd in cmds:
        out.append(BOX.step_array(out[-1], cmd, DT))
    return np.asarray(out)


def _off_track(points: np.ndarray, poses: np.ndarray) -> np.ndarray:
    """Each point's distance (m) to the polyline through the recorded positions."""
    a, ab = poses[:-1, :2], np.diff(poses[:, :2], axis=0)
    out = []
    for p in points:
        t = np.clip(np.einsum("ij,ij->i", p - a, ab)
                    / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-18), 0.0, 1.0)
        out.append(np.hypot(*(a + t[:, None] * ab - p).T).min())
    return np.asarray(out)


def test_reverse_commands_drive_the_robot_exactly_back_to_where_it_started() -> None:
    poses, twists = _drive()
    cmds = reverse_commands(twists, math.inf, DT)
    back = _replay(poses[-1], cmds)
    np.testing.assert_allclose(back[-1], poses[0], atol=1e-9)
    # every pose of the way back stands where the robot once stood
    gaps = np.hypot(*(back[:, None, :2] - poses[None, :, :2]).transpose(2, 0, 1)).min(axis=1)
    assert gaps.max() < 1e-9
    # steps without motion are dropped
    assert not ((cmds[:, 0] == 0.0) & (cmds[:, 1] == 0.0)).any()


def test_reverse_commands_stop_once_the_distance_is_driven_back() -> None:
    poses, twists = _drive()
    step = np.abs(twists[:, 0]) * DT
    back_arc = np.cumsum(step[::-1])  # metres driven back after undoing step N, N-1, ...
    i = len(twists) - 1 - int(np.searchsorted(back_arc, 1.0))  # the step undone last
    end = _replay(poses[-1], reverse_commands(twists, 1.0, DT))[-1]
    np.testing.assert_allclose(end, poses[i - 1], atol=1e-9)


@pytest.mark.parametrize("angle", [0.05, -1.3, 2 * math.pi])
def test_rotation_profile_turns_by_the_angle_within_the_limits(angle: float) -> None:
    rates = np.asarray(rotation_profile(angle, 0.7, 0.7, DT))
    assert sum(rates) * DT == pytest.approx(angle, abs=1e-12)
    assert (np.sign(rates) == np.sign(angle)).all()
    assert np.abs(rates).max() <= 0.7 + 1e-12
    steps = np.diff(np.concatenate([[0.0], rates, [0.0]]))
    # ramped both ways: each change at most max_delta_yaw_rate * dt (the last step stops
    # from what is left, less than one ramp step)
    assert np.abs(steps[:-1]).max() <= 0.7 * DT + 1e-12
    assert abs(steps[-1]) <= 0.7 * DT + 1e-12


def test_retrace_targets_keep_the_limits_and_end_where_the_exact_reverse_ends() -> None:
    poses, twists = _drive()
    cmds = reverse_commands(twists, 2.0, DT)
    exact = _replay(poses[-1], cmds)
    targets = retrace_targets(poses[-1], cmds, BOX, DT, speed=0.3)
    np.testing.assert_allclose(targets[-1], exact[-1], atol=1e-12)
    path = np.vstack([poses[-1], targets])
    move = np.hypot(*np.diff(path[:, :2], axis=0).T)
    assert move.max() <= 0.3 * DT + 1e-9  # the speed cap (0.3 < -min_speed)
    assert np.abs(np.diff(path[:, 2])).max() <= LIMITS.max_yaw_rate * DT + 1e-9
    # the speed ramps by at most max_accel per step (measured on chords: where a step spans
    # a corner of the recorded polyline its chord is a few micrometres short of the arc)
    assert np.abs(np.diff(move / DT)).max() <= LIMITS.max_accel * DT + 1e-4
    # every target lies on the track the robot drove (the polyline of its recorded poses)
    assert _off_track(targets[:, :2], poses).max() < 1e-9


@dataclass
class _Ctx:
    """A recovery context for a robot that obeys every command within the limits."""

    poses: np.ndarray
    twists: np.ndarray
    spin_after: int = 10**9
    t: float = 0.0
    dt: float = DT
    robot: RobotModel = BOX
    pose: Pose = field(init=False)
    twist: Twist = field(default_factory=lambda: Twist(0.0, 0.0))
    steps: int = 0

    def __post_init__(self) -> None:
        self.pose = Pose(*map(float, self.poses[-1]))

    def driven(self) -> tuple[np.ndarray, np.ndarray]:
        return self.poses, self.twists

    def can_spin(self) -> bool:
        return self.steps >= self.spin_after

    def apply(self, target: Twist) -> None:
        lim = self.robot.limits
        v = float(np.clip(target.v, self.twist.v - lim.max_accel * DT,
                          self.twist.v + lim.max_accel * DT))
        dw = lim.max_delta_yaw_rate * DT
        w = float(np.clip(target.omega, self.twist.omega - dw, self.twist.omega + dw))
        self.twist = Twist(v, w)
        self.pose = self.robot.step(self.pose, self.twist, DT)
        self.t += DT
        self.steps += 1


def _drive_override(ctx: _Ctx, limit: int = 5000) -> list[np.ndarray]:
    override = Retrace().start(ctx)
    assert override is not None and override.kind == "retrace"
    seen = []
    for _ in range(limit):
        aim = override.steer(ctx)
        if aim is None:
            return seen
        ctx.apply(aim)
        seen.append(ctx.pose.as_array())
    raise AssertionError("the retrace did not end")


def test_retrace_drives_back_along_the_track_for_its_distance() -> None:
    poses, twists = _drive()
    ctx = _Ctx(poses, twists)
    seen = np.asarray(_drive_override(ctx))
    # it ends 1.5 m back along the track: the pose the exact reverse ends at
    goal = _replay(poses[-1], reverse_commands(twists, Retrace().distance, DT))[-1]
    assert math.hypot(*(seen[-1, :2] - goal[:2])) < 0.01
    assert abs(seen[-1, 2] - goal[2]) < 0.01
    assert _off_track(seen[:, :2], poses).max() < 0.005  # within 5 mm of the track
    assert ctx.twist == Twist(0.0, 0.0) or abs(ctx.twist.v) < 1e-9


def test_retrace_brakes_and_ends_once_the_robot_can_turn_round() -> None:
    poses, twists = _drive()
    full = len(_drive_override(_Ctx(poses, twists)))
    ctx = _Ctx(poses, twists, spin_after=40)
    seen = _drive_override(ctx)
    assert len(seen) < full
    assert abs(ctx.twist.v) < 1e-9 and abs(ctx.twist.omega) < 1e-9


def test_retrace_does_not_start_where_it_cannot_help() -> None:
    poses, twists = _drive()
    assert Retrace().start(_Ctx(poses, twists, spin_after=0)) is None  # it can turn round
    forward_only = RobotModel(limits=KinematicLimits(min_speed=0.0), shape="rectangle",
                              length=0.6, width=0.4)
    assert Retrace().start(_Ctx(poses, twists, robot=forward_only)) is None
    assert Retrace().start(_Ctx(poses[:1], twists[:1])) is None  # nothing driven yet


def test_retrace_is_a_registered_behaviour_a_scenario_can_name() -> None:
    data = gn.get_scenario("subgoal-12x12").model_dump(mode="json")
    data["navigation"]["recovery_behaviours"] = ["retrace", "rotate"]
    parts = build(validate_dict(data, source="t"))
    assert [b.name for b in parts.behaviours] == ["retrace", "rotate"]
    assert isinstance(parts.behaviours[0], Retrace)


@pytest.mark.slow
def test_soak_rectangle_pinned_at_a_wall_retraces_and_reaches_the_goal(soak_run) -> None:
    # 9961: a rectangle (fox1997 until it falls back to ros; Dijkstra's path) stops against
    # a wall it cannot turn at; it times out with the default ladder although the soak's
    # independent check finds a path with 0.2 m spare; with retrace after back_up it backs
    # out along its track and reaches the goal, with under 1 s of its 60.7 s to spare. (The
    # first pin, 1756, reaches with the default ladder since the ros goal-front critic draws
    # the centre onto the goal: it no longer creeps into the wall.)
    from groundnav.registry import DEFAULT_RECOVERIES

    outcomes = {}
    for ladder in (list(DEFAULT_RECOVERIES), [*DEFAULT_RECOVERIES[:-1], "retrace", "skip_subgoal"]):
        # get_clear off: get_clear alone frees it too (README soak row); and at the robot's
        # own top speed, as when pinned (the sensor speed limit changes the run before that)
        outcomes["retrace" in ladder] = soak_run(9961, lambda data, ladder=ladder: data[
            "navigation"].update(get_clear=False, recovery_behaviours=ladder,
                                 sensor_speed_limit=False))
    assert outcomes[False].outcome.value == "timeout"
    assert outcomes[True].outcome.value == "reached", outcomes[True].reason
    assert any(e.kind == "recovery" and e.message.startswith("retrace")
               for e in outcomes[True].events)

def _wedge_run():
    """A 0.8 x 0.4 rectangle driven (by the caller's commands) straight into a wedge whose
    walls meet at (3, 0), 22 degrees either side of its axis, until it stands 1-2 cm short of
    them: its corners (0.447 m from its centre) cannot swing round there."""
    from groundnav.navigation.navigator import Navigator

    data = {
        "name": "wedge",
        "map": {"bounds": [-4.0, 4.0, -2.0, 2.0], "resolution": 0.02,
                "segments": [[3.0, 0.0, 0.5, 1.0], [3.0, 0.0, 0.5, -1.0]]},
        "start": [0.0, 0.0, 0.0],
        "goal": [-3.0, 0.0],
        "robot": {"shape": "rectangle", "length": 0.8, "width": 0.4, "max_speed": 1.0,
                  "min_speed": -0.5, "max_accel": 1.0},
        "global_planner": {"type": "none"},
        "local_planner": {"type": "dwa", "objective": "ros"},
        "navigation": {"max_time": 60.0, "recovery_behaviours": ["rotate", "retrace"]},
    }
    stepper = Navigator(validate_dict(data, source="wedge")).stepper()
    assert stepper.begin() is None
    while stepper.pose.x < 2.0:
        assert stepper.advance(Twist(0.2, 0.0)) is None
    while stepper.twist.v > 0.0:
        assert stepper.advance(Twist(0.0, 0.0)) is None
    return stepper


def test_a_rectangle_hemmed_in_a_wedge_retraces_until_it_can_turn_round() -> None:
    stepper = _wedge_run()
    run = stepper._run
    x_in = stepper.pose.x
    assert not run.can_spin()
    # turning either way would swing a corner into a wall: hemmed in, so it retraces
    assert run._retrace_hemmed("follow_path")
    assert run.override.kind == "retrace" and run.retraced
    assert not run._retrace_hemmed("follow_path")  # once until it makes progress
    xs = [(stepper.pose.x, stepper.pose.y, stepper.twist.v)]
    while run.override is not None and run.override.kind == "retrace":
        xs.append((stepper.pose.x, stepper.pose.y, stepper.twist.v))
        assert stepper.advance() is None  # the step that ends the override is DWA's
    xs = np.asarray(xs)
    # straight back out along the axis it drove in on, never forward, and standing where
    # its corners clear the walls (the centre 0.447 m from each wall: x = 3 - 0.447 /
    # sin(21.8 deg) = 1.80 m), no further back than braking takes
    assert np.abs(xs[:, 1]).max() < 1e-9 and (xs[:, 2] <= 1e-12).all()
    assert abs(xs[-1, 2]) < 1e-9
    assert 1.6 < xs[-1, 0] < 1.80 < x_in


def test_retrace_targets_skip_a_leg_too_short_to_drive() -> None:
    # a translation of 1e-12 m before and between turns: no step for it, and every turn
    # still ends exactly at its own end pose
    cmds = np.array([[1e-11, 0.0], [0.0, 0.3], [1e-11, 0.0], [0.0, -0.3]])
    exact = _replay(np.zeros(3), cmds)
    targets = retrace_targets(np.zeros(3), cmds, BOX, DT, speed=0.3)
    assert any(np.array_equal(t, exact[2]) for t in targets)
    np.testing.assert_array_equal(targets[-1], exact[-1])
