"""Getting unstuck: a progress checker, an oscillation detector, recovery behaviours and the
ladder that runs them.

Modelled on ROS navigation (move_base's recovery behaviours, Nav2's behavior server): when the
robot makes no progress for a while, escalate through the behaviours, then abort with the
reason. A behaviour is an object with a ``name`` and ``start(context)``; it either acts at once
through the :class:`RecoveryContext` (replan, skip a sub-goal, clear sensed obstacles) or
returns an :class:`Override`, a twist the navigator drives instead of the local planner until a
deadline, each step checked against the obstacles the robot knows (:func:`override_command`).
Behaviours are registered by name (``groundnav.registry.RECOVERIES``; a scenario picks its
ladder with ``navigation.recovery_behaviours``), so users can add their own.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any, Protocol, Self

import numpy as np

from groundnav.control.rpp import carrot_point
from groundnav.geometry import Pose, Twist, wrap_angle
from groundnav.navigation.sweep import ESCAPE_TOLERANCE
from groundnav.registry import DEFAULT_RECOVERIES, RECOVERIES
from groundnav.robot import RobotModel

LADDER = DEFAULT_RECOVERIES
#: :class:`GetClear` checks its turns every TURN_STEP rad and its moves every MOVE_STEP m,
#: and its turn ends within FACING rad of the heading it turns to.
TURN_STEP = 0.02
MOVE_STEP = 0.01
FACING = 0.03


@dataclass
class ProgressChecker:
    """Stuck when the robot has not moved ``distance`` m from a reference within ``period`` s.

    Parameters
    ----------
    distance : float
        Progress in m that resets the reference.
    period : float
        Time in s without that progress after which the robot is stuck.

    Examples
    --------
    >>> pc = ProgressChecker(distance=0.5, period=10.0)
    >>> pc.stuck((0.0, 0.0), 0.0), pc.stuck((0.1, 0.0), 9.0), pc.stuck((0.1, 0.0), 10.0)
    (False, False, True)
    >>> pc.stuck((0.7, 0.0), 11.0), pc.progressed
    (False, True)
    """

    distance: float = 0.5
    period: float = 10.0
    progressed: bool = False
    _ref_xy: tuple[float, float] | None = None
    _ref_t: float = 0.0

    def reset(self, xy: tuple[float, float], t: float) -> None:
        """Take position ``xy`` (m) at sim time ``t`` (s) as the new reference."""
        self._ref_xy, self._ref_t = (float(xy[0]), float(xy[1])), float(t)

    def stuck(self, xy: tuple[float, float], t: float) -> bool:
        """True when no progress was made in the last ``period`` seconds.

        ``progressed`` is set when this call saw ``distance`` m of progress (the reference moved).

        Parameters
        ----------
        xy : tuple of float
            Robot position (x, y) in m.
        t : float
            Sim time in s.

        Returns
        -------
        bool
        """
        self.progressed = False
        if self._ref_xy is None:
            self.reset(xy, t)
            return False
        if math.hypot(xy[0] - self._ref_xy[0], xy[1] - self._ref_xy[1]) >= self.distance:
            self.reset(xy, t)
            self.progressed = True
            return False
        return t - self._ref_t >= self.period


@dataclass
class StandstillDetector:
    """Standing still when every command of the last ``period`` s had |v| <= ``speed`` and
    |omega| <= ``yaw_rate``: the controller itself has given up (a robot that braked against
    an obstacle it must back away from, whose objective scores standing best), so recovery
    need not wait for the ``stuck_time`` progress check. With a higher ``speed`` and a longer
    ``period`` the same timer tells a robot that creeps (the navigator's creeping trigger).

    Examples
    --------
    >>> sd = StandstillDetector(period=1.0)
    >>> [sd.update(0.1 * k, 0.0, 0.0) for k in range(12)][9:]
    [False, True, True]
    >>> sd.update(1.2, 0.3, 0.0), sd.update(1.3, 0.0, 0.0)
    (False, False)
    """

    period: float = 2.0
    speed: float = 0.01
    yaw_rate: float = 0.05
    _since: float | None = None

    def reset(self) -> None:
        """Forget when the robot stopped."""
        self._since = None

    def update(self, t: float, v: float, omega: float) -> bool:
        """Record the command of sim time ``t`` (s) and say whether every command has been
        that slow for ``period`` s."""
        if abs(v) > self.speed or abs(omega) > self.yaw_rate:
            self._since = None
            return False
        if self._since is None:
            self._since = t
        return t - self._since >= self.period - 1e-9


@dataclass
class OscillationDetector:
    """Oscillating when the commanded yaw rate (or speed) flips sign ``flips`` times in ``window`` s
    while the robot stays within ``radius`` m.

    Parameters
    ----------
    window : float
        Length in s of the history looked at (it must be at least 90 % full).
    flips : int
        Sign flips of the commands (yaw rate plus speed) that count as oscillating.
    radius : float
        Largest distance in m from the latest position over the window.

    Examples
    --------
    >>> od = OscillationDetector(window=6.0, flips=6, radius=0.5)
    >>> [od.update(0.5 * k, (0.0, 0.0), 0.0, 0.5 * (-1) ** k) for k in range(12)][-2:]
    [False, True]
    """

    window: float = 6.0
    flips: int = 6
    radius: float = 0.5
    _hist: list[tuple[float, float, float, float, float]] = field(default_factory=list)

    def reset(self) -> None:
        """Forget the command history."""
        self._hist.clear()

    def update(self, t: float, xy: tuple[float, float], v: float, omega: float) -> bool:
        """Record one step and say whether the robot is oscillating.

        Parameters
        ----------
        t : float
            Sim time in s (non-decreasing).
        xy : tuple of float
            Robot position (x, y) in m.
        v : float
            Commanded speed in m/s.
        omega : float
            Commanded yaw rate in rad/s.

        Returns
        -------
        bool
        """
        self._hist.append((t, xy[0], xy[1], v, omega))
        while self._hist and self._hist[0][0] < t - self.window:
            self._hist.pop(0)
        if len(self._hist) < 3 or self._hist[-1][0] - self._hist[0][0] < 0.9 * self.window:
            return False
        h = np.asarray(self._hist)
        spread = np.hypot(h[:, 1] - h[-1, 1], h[:, 2] - h[-1, 2]).max()
        if spread > self.radius:
            return False
        w = h[:, 4][np.abs(h[:, 4]) > 1e-3]
        v = h[:, 3][np.abs(h[:, 3]) > 1e-3]
        sign_flips = int((np.diff(np.sign(w)) != 0).sum() + (np.diff(np.sign(v)) != 0).sum())
        return sign_flips >= self.flips


@dataclass
class CirclingDetector:
    """Circling when the robot has turned a full loop (net heading change of ``turns`` x 2 pi in
    one direction) without getting ``distance`` m closer to its sub-goal or to the goal.

    A DWA that keeps its speed up while the goal lies inside its turning circle orbits the goal
    forever while the progress checker sees it moving: this catches that. ``distance`` m of
    approach to the final goal, or to the sub-goal the count started with, starts the count
    again, and so does as much progress along the path (``to_go``, the length left along it,
    fell by ``distance``): a detour that winds a full loop round an obstacle is not an orbit.
    Merely nearing a sub-goal that became current since does not count, nor does a count of
    waypoints reached: a replan re-targets an orbiting robot to a waypoint near it (which it
    then reaches), and every new sub-goal would otherwise be neared by half a loop of the
    orbit.

    Parameters
    ----------
    distance : float
        Approach (m) that counts as progress.
    turns : float
        Loops (net, in one direction) that count as circling.

    Examples
    --------
    >>> cd = CirclingDetector(distance=0.5)
    >>> goal = (10.0, 0.0)
    >>> # orbit a point 3 m away from the goal: the distance to it never falls by 0.5 m
    >>> seen = [cd.update((3 + math.cos(a), math.sin(a)), a + math.pi / 2, goal, goal)
    ...         for a in np.linspace(0, 2.2 * math.pi, 60)]
    >>> seen.index(True) > 50, cd.update((9.0, 0.0), 0.0, goal, goal)
    (True, False)
    """

    distance: float = 0.5
    turns: float = 1.0
    _sub: tuple[float, float] | None = None
    _sub_ref: float = math.inf
    _goal_ref: float = math.inf
    _turned: float = 0.0
    _yaw: float | None = None
    _to_go_ref: float = math.inf
    _last_to_go: float = math.inf
    _path: Any = None

    def reset(self) -> None:
        """Start counting again."""
        self._sub, self._sub_ref, self._goal_ref = None, math.inf, math.inf
        self._turned, self._yaw, self._to_go_ref = 0.0, None, math.inf

    def update(self, xy: tuple[float, float], yaw: float, subgoal: Any, goal: Any,
               to_go: float = math.inf, path: Any = None) -> bool:
        """Record one pose and say whether the robot is circling.

        Parameters
        ----------
        xy : tuple of float
            Robot position (m).
        yaw : float
            Robot heading (rad).
        subgoal, goal : (x, y)
            The current sub-goal and the final goal (m).
        to_go : float
            Length (m) left along the path: to its nearest point, then along it to the goal
            (inf without a path).
        path : object
            The path ``to_go`` is measured along. On a different one (a replan) the
            reference moves by the change of ``to_go``, so the count goes on.

        Returns
        -------
        bool
        """
        sub = (float(subgoal[0]), float(subgoal[1]))
        d_sub = math.hypot(sub[0] - xy[0], sub[1] - xy[1])
        d_goal = math.hypot(float(goal[0]) - xy[0], float(goal[1]) - xy[1])
        first = self._yaw is None
        if path is not self._path:
            # a replan: shift the reference by what the new path adds to (or saves of) the
            # way left from here, so only the robot's own progress along it counts
            shift = to_go - self._last_to_go
            self._path = path
            self._to_go_ref = self._to_go_ref + shift if math.isfinite(shift) else to_go
        self._last_to_go = to_go
        nearer_sub = sub == self._sub and d_sub <= self._sub_ref - self.distance
        along = math.isfinite(to_go) and to_go <= self._to_go_ref - self.distance
        nearer_goal = d_goal <= self._goal_ref - self.distance
        # each measure keeps its own reference: taking the others' afresh at every reset
        # would let the orbit's near side re-arm them, and one loop would never complete
        if nearer_goal or first:
            self._goal_ref = d_goal
        if along or first:
            self._to_go_ref = to_go
        if nearer_sub or along or nearer_goal or first:
            self._sub, self._sub_ref, self._turned = sub, d_sub, 0.0
        else:
            self._turned += wrap_angle(yaw - self._yaw)
        self._yaw = float(yaw)
        return abs(self._turned) >= 2.0 * math.pi * self.turns


@dataclass
class DetourMeter:
    """Metres driven since the robot last came ``distance`` m nearer the goal along its path;
    a detour when that exceeds ``limit``.

    A goal-heading DWA that turns away from a gap its path takes (its obstacle term outweighs
    its heading term there) flies off at speed. The progress checker sees it moving, and the
    circling detector sees no loop while it drives off and back. ``to_go`` (the length left
    along the path) does not fall all that while. A new path starts the count again.

    Examples
    --------
    >>> meter = DetourMeter(distance=0.5, limit=9.0)
    >>> path = object()
    >>> [meter.update(to_go, 1.0, path) for to_go in (10.0, 9.8, 10.5, 11.0)]
    [False, False, False, False]
    >>> any(meter.update(12.0, 1.0, path) for _ in range(7)), meter.update(9.0, 1.0, path)
    (True, False)
    """

    distance: float = 0.5
    limit: float = 9.0
    _best: float = math.inf
    _driven: float = 0.0
    _path: Any = None

    def reset(self) -> None:
        """Start counting again (at the next update)."""
        self._best, self._driven, self._path = math.inf, 0.0, None

    def update(self, to_go: float, moved: float, path: Any) -> bool:
        """Record ``moved`` m driven with ``to_go`` m left along ``path``; True on a detour."""
        if path is not self._path or to_go <= self._best - self.distance:
            self._best, self._driven, self._path = to_go, 0.0, path
        else:
            self._driven += moved
        return self._driven > self.limit


class RecoveryContext(Protocol):
    """What a behaviour may read and do: the navigator's run implements it."""

    t: float
    dt: float
    pose: Pose
    twist: Twist
    robot: RobotModel

    def subgoal(self) -> np.ndarray:
        """The current sub-goal (x, y) in metres."""
        ...

    def replan(self, why: str) -> bool:
        """Plan a new global path from the robot's position; whether one was adopted."""
        ...

    def skip_subgoal(self) -> bool:
        """Advance past the current sub-goal; whether there was one to skip."""
        ...

    def clear_sensed(self) -> int:
        """Forget sensed obstacles the sensor does not see now; how many were forgotten."""
        ...

    @property
    def global_planning(self) -> bool:
        """Whether the run plans global paths (a global planner, or a path adopted by
        :class:`PlanOnSensed`)."""
        ...

    def plan_on_sensed(self) -> bool:
        """Plan a grid path to the goal on the known + sensed map and follow it with
        sub-goals for the rest of the run; whether one was found."""
        ...

    def remaining_path(self) -> np.ndarray:
        """The rest of the global path (N, 2) m, from the point of it nearest the robot."""
        ...

    @property
    def controller_follows_path(self) -> bool:
        """Whether the controller tracks the global path itself (Regulated Pure Pursuit)."""
        ...

    def can_spin(self) -> bool:
        """Whether the robot can turn a full circle in place here (the disc its footprint
        sweeps is clear of what it knows)."""
        ...

    def driven(self) -> tuple[np.ndarray, np.ndarray]:
        """The poses (N + 1, 3) the robot has been at so far, the start first, and the
        commands (N + 1, 2) that moved it there (``[i]`` moved pose i - 1 to pose i)."""
        ...

    def replan_with_clearance(self, margin: float, halvings: int = 0) -> bool:
        """Plan a global path from the robot preferring ``margin`` m more clearance than the
        run's planner keeps (halved up to ``halvings`` times where it closes the way), and
        adopt it; whether one was adopted."""
        ...

    def clearance(self, poses: np.ndarray) -> np.ndarray:
        """The footprint's clearance (M,) m at ``poses`` (M, 3) from what the robot knows."""
        ...


@dataclass
class Override:
    """A behaviour driving the robot directly: ``twist`` until sim time ``until`` (s).

    ``reversible`` behaviours (turning in place) may drive the opposite twist when theirs would
    hit something. With ``steer`` the navigator asks ``steer(context)`` for the twist every
    step (None: the behaviour is done). ``then(t)`` gives the override to go on with once
    this one ends at sim time ``t`` (it ran first, as :class:`GetClear` runs before the
    recovery it makes room for). A ``faces_subgoal`` override (:class:`FaceSubgoal`:
    v = 0, it brakes while it turns) is checked braking at the yaw rate it commands, and when
    its turn is not safe it brakes along the robot's current turn instead (see
    :func:`override_command`).
    """

    kind: str
    twist: Twist
    until: float
    reversible: bool = False
    faces_subgoal: bool = False
    steer: Callable[[Any], Twist | None] | None = None
    then: Callable[[float], Override | None] | None = None


def override_command(
    override: Override,
    twist: Twist,
    limited: Callable[[Twist, Twist], Twist],
    safe: Callable[[Twist], bool],
) -> tuple[Twist, Override | None]:
    """The command of an active override for one step, and the override to keep (None: it
    stopped because neither its twist nor, if reversible, the opposite one is safe).

    ``limited(current, target)`` applies the acceleration limits; ``safe(cmd)`` says whether
    driving ``cmd`` and then braking keeps clear of what the robot knows.

    A moving ``faces_subgoal`` override whose turn is not safe brakes at the current yaw rate
    instead (and is kept): when ``safe`` brakes such an override at the yaw rate of ``cmd``,
    that is the stop the previous step's check found clear, so a braking turn once started
    never has to be abandoned at speed. A steered override (``follow_path``) whose arc is not
    safe drives straight at its speed instead when that is (and is kept): a rectangle beside
    a wall swings a corner into it on any arc, but may drive along it.

    Parameters
    ----------
    override : Override
        The active override.
    twist : Twist
        The robot's current twist (m/s, rad/s).
    limited, safe : callable
        See above.

    Returns
    -------
    tuple
        (command Twist, override to keep or None).

    Examples
    --------
    >>> from groundnav.geometry import Twist
    >>> spin = Override("rotate", Twist(0.0, 1.0), until=3.0, reversible=True)
    >>> keep_left_clear = lambda cmd: cmd.omega <= 0  # only turning right is safe
    >>> cmd, kept = override_command(spin, Twist(0.0, 0.0), lambda cur, tgt: tgt,
    ...                              keep_left_clear)
    >>> cmd, kept.twist
    (Twist(v=-0.0, omega=-1.0), Twist(v=-0.0, omega=-1.0))
    """
    cmd = limited(twist, override.twist)
    if safe(cmd):
        return cmd, override
    if override.reversible:
        flipped = Twist(-override.twist.v, -override.twist.omega)
        alt = limited(twist, flipped)
        if safe(alt):
            return alt, replace(override, twist=flipped)
    if override.faces_subgoal and twist.v != 0.0:
        alt = limited(twist, Twist(0.0, twist.omega))
        if safe(alt):
            return alt, override
    if override.steer is not None and override.twist.v != 0.0 and override.twist.omega != 0.0:
        alt = limited(twist, Twist(override.twist.v, 0.0))
        if safe(alt):
            return alt, override
    return limited(twist, Twist(0.0, 0.0)), None


class AtDefaults:
    """Mixin of the built-in recovery behaviours: the registry builds each one with
    :meth:`from_scenario`, which gives it its defaults (no scenario key sets them)."""

    @classmethod
    def from_scenario(cls, scenario: Any) -> Self:
        """The behaviour with its defaults (the scenario sets nothing for it)."""
        return cls()


@dataclass(frozen=True)
class Replan(AtDefaults):
    """Plan the global path again from where the robot is (move_base's first resort)."""

    name: str = "replan"

    def start(self, ctx: RecoveryContext) -> Override | None:
        """Ask ``ctx`` to replan; acts at once, so returns None."""
        ctx.replan("recovery")
        return None


@dataclass(frozen=True)
class Rotate(AtDefaults):
    """Turn in place at the maximum yaw rate for ``duration`` s, towards the sub-goal's side
    (Nav2's Spin); the other way round when that side is blocked."""

    duration: float = 3.0
    name: str = "rotate"

    def start(self, ctx: RecoveryContext) -> Override | None:
        """A reversible in-place turn at ``max_yaw_rate`` (rad/s) until ``ctx.t + duration``."""
        sub = ctx.subgoal()
        bearing = math.atan2(sub[1] - ctx.pose.y, sub[0] - ctx.pose.x) - ctx.pose.yaw
        sign = 1.0 if math.sin(bearing) >= 0 else -1.0
        return Override(self.name, Twist(0.0, sign * ctx.robot.limits.max_yaw_rate),
                        ctx.t + self.duration, reversible=True)


@dataclass(frozen=True)
class FaceSubgoal(AtDefaults):
    """Turn in place until the robot faces its sub-goal (the rotate-to-heading of Regulated
    Pure Pursuit, as a recovery): breaks an orbit, since the controller then starts slow and
    pointed at the sub-goal. The turn is checked like every override (stopped when it would
    hit something the robot knows); it is re-aimed every step (:meth:`steer`) and ends once
    the robot faces the sub-goal."""

    name: str = "face_subgoal"
    #: Bearing (rad) within which the robot faces its sub-goal.
    facing: float = 0.1

    def steer(self, ctx: RecoveryContext) -> Twist | None:
        """The twist towards the sub-goal from where the robot is now, or None when it faces
        it.

        A robot still moving has to brake first (|v| / max_accel: 5 s from 1 m/s at 0.2
        m/s^2), turning all the while; the yaw rate is lowered so that the turn spread over
        braking and turning is the bearing. It is also capped by sqrt(2 max_delta_yaw_rate
        |bearing|), the rate from which the turn can still stop facing the sub-goal.
        """
        bearing = self._bearing(ctx)
        if abs(bearing) < self.facing:
            return None
        lim = ctx.robot.limits
        brake = abs(ctx.twist.v) / lim.max_accel
        turn = abs(bearing) / lim.max_yaw_rate
        rate = min(lim.max_yaw_rate * turn / (brake + turn),
                   math.sqrt(2.0 * lim.max_delta_yaw_rate * abs(bearing)))
        return Twist(0.0, math.copysign(rate, bearing))

    @staticmethod
    def _bearing(ctx: RecoveryContext) -> float:
        """The sub-goal's bearing (rad, counter-clockwise from the heading, in [-pi, pi))."""
        sub = ctx.subgoal()
        return float(wrap_angle(math.atan2(sub[1] - ctx.pose.y, sub[0] - ctx.pose.x)
                                - ctx.pose.yaw))

    def start(self, ctx: RecoveryContext) -> Override | None:
        """An in-place turn towards the sub-goal (:meth:`steer`) until the robot faces it, at
        most for braking, the bearing at ``max_yaw_rate`` and the time to stop turning; None
        when already facing it. Without the braking time the override ends while the robot
        still drives at most of its speed, and the orbit goes on.
        """
        twist = self.steer(ctx)
        if twist is None:
            return None
        lim = ctx.robot.limits
        brake = abs(ctx.twist.v) / lim.max_accel
        duration = (brake + abs(self._bearing(ctx)) / lim.max_yaw_rate
                    + lim.max_yaw_rate / lim.max_delta_yaw_rate)
        return Override(self.name, twist, ctx.t + duration, faces_subgoal=True,
                        steer=self.steer)


def turn_in_place(angle: float, lim: Any) -> Twist:
    """The in-place turn towards ``angle`` rad (counter-clockwise positive): max_yaw_rate, capped
    by sqrt(2 max_delta_yaw_rate |angle|), the rate from which the turn can still stop there."""
    rate = min(lim.max_yaw_rate, math.sqrt(2.0 * lim.max_delta_yaw_rate * abs(angle)))
    return Twist(0.0, math.copysign(rate, angle))


@dataclass(frozen=True)
class FollowPath(AtDefaults):
    """Drive along the global path with a pure-pursuit tracker for ``distance`` m, slowly,
    every step checked like every override.

    A DWA objective can stall in front of an obstacle its path passes close by (the obstacle
    term over the whole horizon outweighs the speed term: the robot creeps to a halt), or at
    a bend where the goal terms pull it against a wall; the global path, planned clear of the
    inflated obstacles, gets it past. Pure pursuit (R. C. Coulter, "Implementation of the
    Pure Pursuit Path Tracking Algorithm", CMU-RI-TR-92-01, 1992): steer on the arc through
    the pursuit target, where the path leaves the circle of radius ``lookahead`` round the
    robot (:func:`~groundnav.control.rpp.carrot_point`, as RPP's), curvature 2 y / l^2 (y the
    target's lateral offset, l its distance); a point more than ``turn_in_place`` rad off the
    heading is turned to in place first. The path followed is planned afresh from the robot
    preferring the footprint's circumradius less its inscribed radius (what a rectangle's
    corners need in any heading, 0 for a disc) plus ``clearance`` m more than the run's
    planner keeps (the plain path hugs the inflated obstacles: what the controller stalled
    beside); where that margin closes the way, half of it, then a quarter (``halvings``), so a
    gap too narrow for the whole margin is still passed near its middle; the plain path only
    where even that closes the way. Applies only to runs with a
    global path and a controller that does not track it itself (a path follower stalled on
    it gains nothing from another).
    """

    distance: float = 1.5
    speed: float = 0.3
    lookahead: float = 0.6
    turn_in_place: float = math.pi / 4
    clearance: float = 0.15
    halvings: int = 2
    name: str = "follow_path"

    def applies(self, ctx: RecoveryContext) -> bool:
        """Only with a global path to follow, by a controller that does not follow it."""
        return ctx.global_planning and not ctx.controller_follows_path

    def start(self, ctx: RecoveryContext) -> Override | None:
        """Track the path from where the robot is until it is ``distance`` m away from here
        or the path ends (at most long enough for twice the distance at ``speed``, plus turns
        and braking); None when there is no path ahead."""
        origin = (float(ctx.pose.x), float(ctx.pose.y))
        robot = ctx.robot
        corners = getattr(robot, "footprint_radius", 0.0) - getattr(robot, "inscribed_radius",
                                                                     0.0)
        ctx.replan_with_clearance(max(corners, 0.0) + self.clearance, self.halvings)

        def steer(c: RecoveryContext) -> Twist | None:
            return self.steer(c, origin)

        twist = steer(ctx)
        if twist is None:
            return None
        lim = ctx.robot.limits
        duration = (2.0 * self.distance / self._speed(lim) + 2.0 * math.pi / lim.max_yaw_rate
                    + abs(ctx.twist.v) / lim.max_accel)
        return Override(self.name, twist, ctx.t + duration, steer=steer)

    def _speed(self, lim: Any) -> float:
        return min(self.speed, lim.max_speed)

    def steer(self, ctx: RecoveryContext, origin: tuple[float, float]) -> Twist | None:
        """The pure-pursuit twist for the robot now, or None once it is ``distance`` m from
        ``origin`` or no path is left ahead."""
        x, y, yaw = ctx.pose.x, ctx.pose.y, ctx.pose.yaw
        path = np.asarray(ctx.remaining_path(), dtype=float).reshape(-1, 2)
        if math.hypot(x - origin[0], y - origin[1]) >= self.distance or len(path) < 2:
            return None
        carrot, rest = carrot_point(path, np.array([x, y]), self.lookahead)
        if rest < 1e-9:
            return None
        dx, dy = float(carrot[0]) - x, float(carrot[1]) - y
        ahead = dx * math.cos(yaw) + dy * math.sin(yaw)
        side = dy * math.cos(yaw) - dx * math.sin(yaw)
        alpha = math.atan2(side, ahead)
        lim = ctx.robot.limits
        if abs(alpha) > self.turn_in_place:
            return turn_in_place(alpha, lim)
        v = self._speed(lim)
        curvature = 2.0 * side / max(dx * dx + dy * dy, 1e-12)
        if abs(v * curvature) > lim.max_yaw_rate:
            v = lim.max_yaw_rate / abs(curvature)
        return Twist(v, v * curvature)


@dataclass(frozen=True)
class BackUp(AtDefaults):
    """Reverse straight at ``speed`` m/s (capped by min_speed) for ``duration`` s (Nav2's
    BackUp); skipped by robots that cannot reverse."""

    duration: float = 1.5
    speed: float = 0.3
    name: str = "back_up"

    def start(self, ctx: RecoveryContext) -> Override | None:
        """A straight reverse until ``ctx.t + duration``, or None when min_speed >= 0."""
        min_speed = ctx.robot.limits.min_speed
        if min_speed >= 0:
            return None
        return Override(self.name, Twist(max(min_speed, -self.speed), 0.0),
                        ctx.t + self.duration)


def rotation_profile(angle: float, max_rate: float, max_delta_rate: float,
                     dt: float) -> list[float]:
    """Yaw rates (rad/s), one per step of ``dt`` s, that turn a standing robot by ``angle``
    rad and stop: the shortest profile that ramps up and down by ``max_delta_rate``
    (rad/s^2) per second and is capped by ``max_rate``, scaled down to sum to ``angle``
    (scaling keeps both limits).

    Examples
    --------
    >>> rates = rotation_profile(0.1, 1.0, 1.0, 0.1)
    >>> [round(r, 3) for r in rates], round(sum(rates) * 0.1, 12)
    ([0.083, 0.167, 0.25, 0.25, 0.167, 0.083], 0.1)
    """
    if angle == 0.0:
        return []
    ramp = max_delta_rate * dt

    def shape(n: int) -> np.ndarray:
        k = np.arange(1, n + 1)
        return np.minimum(max_rate, ramp * np.minimum(k, n + 1 - k))

    def short(n: int) -> bool:  # n steps turn less than the angle
        return float(shape(n).sum()) * dt < abs(angle)

    hi = 1
    while short(hi) and hi < 1 << 24:
        hi *= 2
    lo = hi // 2  # short(lo) or lo == 0; the fewest steps lie in (lo, hi]
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (mid, hi) if short(mid) else (lo, mid)
    rates = shape(hi)
    rates *= abs(angle) / (rates.sum() * dt)
    return [math.copysign(float(r), angle) for r in rates]


def reverse_commands(twists: np.ndarray, distance: float, dt: float) -> np.ndarray:
    """The commands (M, 2) (m/s, rad/s) that drive a robot exactly back along the last
    ``distance`` m it drove, from the step commands ``twists`` (N + 1, 2) that brought it
    here (``twists[i]`` moved pose i - 1 to pose i; ``twists[0]`` is the start's).

    The step model turns first and then translates along the new heading (Euler, yaw first:
    :meth:`groundnav.robot.RobotModel.step`), so the reverse pairs each step's translation
    with the turn of the step after it: reverse step j is ``(-v[N - j], -omega[N - j + 1])``
    and brings the robot back to the position it had before step N - j; a last turn restores
    the heading it had there. Steps without motion are dropped.

    Examples
    --------
    >>> reverse_commands(np.array([[0.0, 0.0], [0.5, 0.1], [0.5, 0.2]]), 9.0, 0.1).tolist()
    [[-0.5, 0.0], [-0.5, -0.2], [0.0, -0.1]]
    """
    tw = np.asarray(twists, dtype=float).reshape(-1, 2)
    n = len(tw) - 1
    out: list[tuple[float, float]] = []
    back = 0.0
    for j in range(n):
        i = n - j
        out.append((-tw[i, 0], -tw[i + 1, 1] if i < n else 0.0))
        back += abs(tw[i, 0]) * dt
        if back >= distance or i == 1:
            out.append((0.0, -tw[i, 1]))
            break
    cmds = np.asarray(out, dtype=float).reshape(-1, 2)
    return cmds[(cmds[:, 0] != 0.0) | (cmds[:, 1] != 0.0)]


def retrace_targets(start: np.ndarray, cmds: np.ndarray, robot: RobotModel, dt: float,
                    speed: float) -> np.ndarray:
    """Poses (M, 3), one per control step, that take the robot from ``start`` along the
    motion of ``cmds`` (:func:`reverse_commands`) at a pace within its limits.

    The exact poses of the motion are split into legs: straight-line driving in one
    direction, and turns in place (a run of them becomes one turn by its net angle: every
    heading in between was turned through there). A drive leg is re-timed along its arc
    length: the speed ramps up and down by ``max_accel`` a second (less on a bend, where a
    change of speed changes the yaw rate: at most ``max_delta_yaw_rate`` over the leg's
    sharpest curvature), braking so that it stops exactly at the leg's end, and is capped by
    ``speed``, by ``min_speed`` in reverse and by ``max_yaw_rate`` over that curvature;
    every leg ends at a standstill at its exact end pose. A turn leg uses
    :func:`rotation_profile`.
    """
    lim = robot.limits
    poses = [np.asarray(start, dtype=float)]
    for cmd in cmds:
        poses.append(robot.step_array(poses[-1], cmd, dt))
    q = np.asarray(poses)
    sign = np.sign(cmds[:, 0])
    targets: list[np.ndarray] = []
    k = 0
    while k < len(cmds):
        e = k
        while e + 1 < len(cmds) and sign[e + 1] == sign[k]:
            e += 1
        a, b = q[k], q[e + 1]
        first = len(targets)
        if sign[k] == 0:
            rates = rotation_profile(b[2] - a[2], lim.max_yaw_rate, lim.max_delta_yaw_rate, dt)
            yaw = a[2] + np.cumsum(rates) * dt
            targets.extend(np.array([a[0], a[1], y]) for y in yaw)
        else:
            leg = q[k:e + 2]
            step = np.hypot(*np.diff(leg[:, :2], axis=0).T)
            s = np.concatenate([[0.0], np.cumsum(step)])
            bend = np.abs(np.diff(leg[:, 2])) / np.maximum(step, 1e-12)
            sharpest = float(bend.max())
            # the whole leg at the speed its sharpest bend allows: on a bend of curvature c
            # a yaw rate w needs speed w / c, and a speed change dv changes the yaw rate by c dv
            cap = min(speed, lim.max_speed if sign[k] > 0 else -lim.min_speed,
                      lim.max_yaw_rate / max(sharpest, 1e-12))
            ramp = min(lim.max_accel, lim.max_delta_yaw_rate / max(sharpest, 1e-12)) * dt
            pos, v = 0.0, 0.0
            while s[-1] - pos > 1e-9 and len(targets) < 1_000_000:
                left = s[-1] - pos
                v = max(min(cap, v + ramp, _brake_speed(left, ramp, dt), left / dt), 1e-6)
                pos = min(pos + v * dt, s[-1])
                targets.append(np.array([np.interp(pos, s, leg[:, c]) for c in range(3)]))
        if len(targets) > first:  # each leg ends exactly at its end pose
            targets[-1] = b.copy()
        k = e + 1
    return np.asarray(targets, dtype=float).reshape(-1, 3)


def _brake_speed(left: float, ramp: float, dt: float) -> float:
    """The fastest speed v from which steps of v, v - ramp, v - 2 ramp, ... (each held dt
    s) cover no more than ``left`` m before stopping.

    With n = floor(v / ramp) further steps they cover dt ((n + 1) v - ramp n (n + 1) / 2).

    Examples
    --------
    >>> round(_brake_speed(0.06, 0.1, 0.1), 12)  # 0.3, 0.2, 0.1: 0.06 m
    0.3
    """
    guess = int(0.5 * (math.sqrt(1.0 + 8.0 * left / (ramp * dt)) - 1.0))
    best = 0.0
    for n in range(max(guess - 1, 0), guess + 2):
        v = (left / dt + ramp * n * (n + 1) / 2.0) / (n + 1)
        if n * ramp <= v + 1e-15:
            best = max(best, min(v, (n + 1) * ramp))
    return best


@dataclass(frozen=True)
class Retrace(AtDefaults):
    """Drive back along the robot's own track (forwards where it had reversed) for
    ``distance`` m, or until it could turn round in place, then brake and hand back.

    A rectangle that drove into a wedge between two walls, or crept up to a wall at an
    angle, can neither turn in place nor back straight out: every turn swings a corner into
    a wall, and its last moves were turns. The way it came in was clear, so the way back is:
    :func:`reverse_commands` gives the exact reverse of its motion, :func:`retrace_targets`
    re-times it at up to ``speed`` m/s within the limits, and each step is aimed at the next
    of those poses (so small slips from the acceleration limits do not add up) and checked
    like every override. Skipped by robots that cannot reverse and by robots that can turn
    round where they stand (``rotate`` is the behaviour for them).
    """

    distance: float = 1.5
    speed: float = 0.3
    name: str = "retrace"

    def start(self, ctx: RecoveryContext) -> Override | None:
        """Replay the track back from the current pose; None when the robot cannot reverse,
        can turn round here, or has hardly moved."""
        lim = ctx.robot.limits
        if lim.min_speed >= 0 or ctx.can_spin():
            return None
        poses, twists = ctx.driven()
        if len(poses) < 2 or np.hypot(*np.diff(poses[:, :2], axis=0).T).sum() < 0.05:
            return None
        cmds = reverse_commands(twists, self.distance, ctx.dt)
        if len(cmds) == 0:
            return None
        targets = retrace_targets(ctx.pose.as_array(), cmds, ctx.robot, ctx.dt, self.speed)
        if len(targets) == 0:
            return None
        left: dict[str, Any] = {"k": 0, "free": False}

        def steer(c: RecoveryContext) -> Twist | None:
            k = left["k"]
            if k < len(targets) and not left["free"] and c.can_spin():
                left["free"] = True  # out far enough to turn round: brake and hand back
            if left["free"] or k >= len(targets):  # brake, then hand back standing
                moving = abs(c.twist.v) > 1e-9 or abs(c.twist.omega) > 1e-9
                return Twist(0.0, 0.0) if moving else None
            left["k"] = k + 1
            return _aim(c.pose, targets[k], c.dt, lim)

        twist = _aim(ctx.pose, targets[0], ctx.dt, lim)
        return Override(self.name, twist, ctx.t + (len(targets) + 2) * ctx.dt, steer=steer)


def _aim(pose: Pose, target: np.ndarray, dt: float, lim: Any) -> Twist:
    """The one-step command (within the speed limits) from ``pose`` to ``target`` (x, y,
    yaw): the turn to its heading, then the move along that heading."""
    w = (float(target[2]) - pose.yaw) / dt
    c, s = math.cos(float(target[2])), math.sin(float(target[2]))
    v = ((float(target[0]) - pose.x) * c + (float(target[1]) - pose.y) * s) / dt
    return Twist(float(np.clip(v, lim.min_speed, lim.max_speed)),
                 float(np.clip(w, -lim.max_yaw_rate, lim.max_yaw_rate)))


@dataclass(frozen=True)
class GetClear(AtDefaults):
    """Move a robot pinned against what it knows out of contact before a recovery drives it:
    the short straight move, forwards or backwards after a clear turn in place, that most
    increases its clearance.

    A robot that braked against an obstacle, or crept up to one, stands within a few cm of it.
    Every recovery that drives (``follow_path``, ``rotate``, ``back_up``, a turn to the
    sub-goal) is checked to keep clear of what the robot knows, braking included, so from there
    a path that leads round the obstacle, an arc that swings the footprint towards it or a
    reverse into the obstacle behind stops at its first steps, and the ladder runs out where the
    robot stands. Moving clear first gives those behaviours room. The move is searched, not
    guessed: for ``headings`` headings round the robot reachable by a turn in place that never
    comes closer to an obstacle than now (every turn, for a disc), a straight move of
    ``distance`` m forwards, and backwards where the robot can reverse, that never comes closer
    either; the one whose end is clearest wins, clearance counted up to ``clearance`` m, and
    among those that reach that much the one that moves most towards the sub-goal (then the
    smaller turn, then forwards). None when no move gains 1 cm.
    """

    distance: float = 0.3
    clearance: float = 0.15
    speed: float = 0.2
    headings: int = 16
    name: str = "get_clear"

    def plan(self, ctx: RecoveryContext) -> tuple[float, float] | None:
        """(heading rad, direction +1 forwards or -1 backwards) of the move, or None."""
        pose = ctx.pose.as_array()
        here = float(ctx.clearance(pose[None, :])[0])
        lim = ctx.robot.limits
        turns = np.array([wrap_angle(2.0 * math.pi * k / self.headings)
                          for k in range(self.headings)])
        sweeps = [np.linspace(0.0, a, max(2, math.ceil(abs(a) / TURN_STEP) + 1)) for a in turns]
        turned = np.repeat(pose[None, :], sum(len(s) for s in sweeps), axis=0)
        turned[:, 2] += np.concatenate(sweeps)
        clear = ctx.clearance(turned)
        bounds = np.cumsum([0] + [len(s) for s in sweeps])
        reachable = [clear[a:b].min() >= here - ESCAPE_TOLERANCE
                     for a, b in zip(bounds[:-1], bounds[1:], strict=True)]
        signs = (1.0, -1.0) if lim.min_speed < 0.0 else (1.0,)
        along = np.linspace(0.0, self.distance, int(round(self.distance / MOVE_STEP)) + 1)
        sub = np.asarray(ctx.subgoal(), dtype=float) - pose[:2]
        towards = sub / max(float(np.hypot(*sub)), 1e-12)
        best: tuple[tuple[float, float], float, float] | None = None
        for turn, ok in zip(turns, reachable, strict=True):
            if not ok:
                continue
            heading = pose[2] + turn
            unit = np.array([math.cos(heading), math.sin(heading)])
            for sign in signs:
                moved = np.column_stack([pose[0] + sign * along * unit[0],
                                         pose[1] + sign * along * unit[1],
                                         np.full(len(along), heading)])
                line = ctx.clearance(moved)
                end = min(float(line[-1]), self.clearance)
                if line.min() < here - ESCAPE_TOLERANCE or end <= here + 0.01:
                    continue
                score = (round(end, 4), float(sign * unit @ towards) - 0.1 * abs(turn)
                         + (0.05 if sign > 0 else 0.0))
                if best is None or score > best[0]:
                    best = (score, float(heading), sign)
        return None if best is None else (best[1], best[2])

    def start(self, ctx: RecoveryContext) -> Override | None:
        """Turn to the move's heading, then drive ``distance`` m along it at ``speed`` m/s
        (capped by the speed limits) and hand back; None when :meth:`plan` finds no move."""
        move = self.plan(ctx)
        if move is None:
            return None
        heading, sign = move
        lim = ctx.robot.limits
        speed = min(self.speed, lim.max_speed if sign > 0 else -lim.min_speed)
        began: list[tuple[float, float]] = []

        def steer(c: RecoveryContext) -> Twist | None:
            if not began:
                bearing = float(wrap_angle(heading - c.pose.yaw))
                if abs(bearing) > FACING:
                    return turn_in_place(bearing, lim)
                began.append((c.pose.x, c.pose.y))
            if math.hypot(c.pose.x - began[0][0], c.pose.y - began[0][1]) >= self.distance:
                return None
            return Twist(sign * speed, 0.0)

        duration = math.pi / lim.max_yaw_rate + 2.0 * self.distance / speed + 3.0
        return Override(self.name, Twist(0.0, 0.0), ctx.t + duration, steer=steer)


@dataclass(frozen=True)
class Wait(AtDefaults):
    """Stand still for ``duration`` s (Nav2's Wait): lets the world change, e.g. a crossing
    obstacle pass."""

    duration: float = 2.0
    name: str = "wait"

    def start(self, ctx: RecoveryContext) -> Override | None:
        """A zero twist until ``ctx.t + duration``."""
        return Override(self.name, Twist(0.0, 0.0), ctx.t + self.duration)


@dataclass(frozen=True)
class SkipSubgoal(AtDefaults):
    """Give up the current sub-goal and aim at the next one."""

    name: str = "skip_subgoal"

    def start(self, ctx: RecoveryContext) -> Override | None:
        """Ask ``ctx`` to skip the current sub-goal; acts at once, so returns None."""
        ctx.skip_subgoal()
        return None


@dataclass(frozen=True)
class ClearSensed(AtDefaults):
    """Forget the sensed obstacles the sensor does not see right now (Nav2's ClearCostmap
    around the robot): stale marks stop blocking the planners; what is really there is sensed
    again."""

    name: str = "clear"

    def start(self, ctx: RecoveryContext) -> Override | None:
        """Ask ``ctx`` to forget unseen sensed obstacles; acts at once, so returns None."""
        ctx.clear_sensed()
        return None


@dataclass(frozen=True)
class PlanOnSensed(AtDefaults):
    """For a run with no global planner: plan an A* path on what the robot knows and has
    sensed, and steer along it by sub-goals from then on.

    Pure DWA aiming straight at the goal stalls before a wall or disc lying across the line to
    it, a local minimum of its objective (Fox et al. 1997 note DWA alone is not complete; the
    usual remedy is a global path, as in move_base). The behaviour applies only while the run
    has no global path, so runs with a global planner never see it (their ladder is unchanged),
    and a run that never gets stuck is untouched.
    """

    name: str = "plan_on_sensed"

    def applies(self, ctx: RecoveryContext) -> bool:
        """Only while the run has no global path to follow."""
        return not ctx.global_planning

    def start(self, ctx: RecoveryContext) -> Override | None:
        """Ask ``ctx`` to plan on the sensed map; with a path, turn to face its first sub-goal
        (:class:`FaceSubgoal`: the robot stalled facing the obstacle, and a controller pointed
        at the sub-goal drives off); without one, None (the ladder goes on at the next stall)."""
        if not ctx.plan_on_sensed():
            return None
        return FaceSubgoal().start(ctx)


def applies(behaviour: Any, ctx: Any) -> bool:
    """Whether ``behaviour`` applies to the run ``ctx`` (a behaviour without an ``applies``
    method always does; with ``ctx`` None every one does)."""
    check = getattr(behaviour, "applies", None)
    return ctx is None or check is None or bool(check(ctx))


def default_behaviours(names: Sequence[str] = DEFAULT_RECOVERIES,
                       scenario: Any = None) -> tuple[Any, ...]:
    """Behaviour objects for ``names`` from the registry.

    Parameters
    ----------
    names : sequence of str
        Registered behaviour names, in escalation order.
    scenario : Scenario or None
        Passed to each behaviour's factory.

    Returns
    -------
    tuple

    Raises
    ------
    ConfigError
        If a name is not registered.

    Examples
    --------
    >>> default_behaviours(("replan", "wait"))
    (Replan(name='replan'), Wait(duration=2.0, name='wait'))
    """
    return tuple(RECOVERIES.make(n, scenario) for n in names)


@dataclass
class RecoveryLadder:
    """Escalating recovery behaviours; ``next(ctx)`` returns the next one that applies to the
    run ``ctx`` (see :func:`applies`), or None when exhausted.

    Examples
    --------
    >>> ladder = RecoveryLadder()
    >>> [ladder.next().name for _ in range(6)], ladder.next()
    (['plan_on_sensed', 'follow_path', 'replan', 'rotate', 'back_up', 'skip_subgoal'], None)
    """

    behaviours: tuple[Any, ...] = field(default_factory=default_behaviours)
    level: int = 0

    @property
    def names(self) -> tuple[str, ...]:
        """The behaviours' names, in escalation order."""
        return tuple(b.name for b in self.behaviours)

    def names_for(self, ctx: Any) -> tuple[str, ...]:
        """The names of the behaviours that apply to the run ``ctx``, in escalation order."""
        return tuple(b.name for b in self.behaviours if applies(b, ctx))

    def next(self, ctx: Any = None) -> Any | None:
        """The next behaviour that applies to ``ctx`` (skipped ones take no turn), or None
        when all have been tried."""
        while self.level < len(self.behaviours):
            b = self.behaviours[self.level]
            self.level += 1
            if applies(b, ctx):
                return b
        return None

    def reset(self) -> None:
        """Start again from the first behaviour (after the robot made progress)."""
        self.level = 0
