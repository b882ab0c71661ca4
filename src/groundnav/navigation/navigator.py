"""Navigator: the loop that runs a scenario from start to one Outcome.

The parts come from :func:`groundnav.navigation.build.build` (the scenario through the
registries), or are passed in: ``Navigator(scenario, global_planner=..., local_planner=...)``
takes any objects satisfying :class:`~groundnav.planning.GlobalPlanner` and
:class:`~groundnav.control.LocalPlanner`. Each control step (``local_planner.dt`` seconds) is a
sequence of small steps of :class:`_Run`:

1. **sense**: the range sensor reveals unknown obstacles (line of sight against the true world);
   sensed ones go to the local planner at once and are stamped into the global map; moving
   discs it sees go to the tracker (:mod:`groundnav.navigation.tracking`), whose tracks (or,
   with ``tracking.oracle``, the true states) reach the controller as
   :class:`~groundnav.control.obstacles.MovingObstacles` through ``command(..., moving=...)``
   when its ``command`` takes that keyword; they are never stamped into the map (the global
   planner treats them as temporary: it never sees them);
2. **replan** when the remaining path now crosses an inflated obstacle (and, optionally, every
   ``replan_period`` s, switching only when the new route is shorter by ``replan_margin``:
   hysteresis against flip-flopping between two routes);
3. **sub-goals**: the sub-goal manager advances (stride / lookahead / final goal only) and skips
   a sub-goal that became occupied or that the robot cannot turn into; with
   ``navigation.lookahead_sight`` the look-ahead target is one the robot sees in a straight line;
4. **command**: the local planner picks a command towards the current sub-goal, or an active
   recovery behaviour overrides it;
5. **move**: the robot moves (unicycle model) and the true world checks the motion for collision
   (static obstacles, and the moving discs in space-time); a moving disc running into a
   stopped robot is told apart (``metrics.collision_kind``);
6. **progress**: no progress (or oscillation) escalates through the recovery ladder; a full
   loop without nearing the sub-goal (orbiting), or driving past the final goal without
   turning back (overshooting), brakes and turns the robot to face it; creeping for
   ``CREEP_TIME`` s starts the ladder's ``follow_path`` (``plan_on_sensed`` without a global
   path) at once; standing still within ``PINNED_CLEARANCE`` of an obstacle (it braked
   against it) takes the next rung at once; a standing robot whose turn or path-following
   override stops at once and that cannot turn in place by ``HEMMED_TURN`` either way is
   hemmed in and retraces its track at once (``retrace``, when the ladder has it); a run
   without a global path that has not come ``stuck_distance`` m closer to the goal in
   ``stuck_time`` s (DWA alone, moving but lost) plans one on the sensed map
   (``plan_on_sensed``). An override that has to stop for
   safety brakes to a standstill when that stop is clear, else the controller takes over.
   A DWA run that loses its way in any of these ways, or drives ``DETOUR_DRIVE`` m without
   coming ``stuck_distance`` m nearer the goal along its path, goes on with the objective
   ``local_planner.fallback_objective`` names (default ``ros``) for the rest of the run.

The run ends when the goal is within ``goal_tolerance`` (reached), on collision, at ``max_time``
(timeout), when the recovery ladder is exhausted (stuck) or when no global path exists
(no_path); a :class:`~groundnav.sim.trace.TraceRecorder` ends it exactly once. The loop is
deterministic: no randomness, no wall clock in control flow (step timings are only measured).
"""

from __future__ import annotations

import inspect
import math
import time
from collections.abc import Callable
from dataclasses import replace
from typing import Any

import numpy as np

from groundnav.control import LocalPlanner
from groundnav.control.dwa import DWAConfig, DWAPlanner, arrive_speed
from groundnav.control.obstacles import (
    GridObstacles,
    MovingObstacles,
    PointObstacles,
    predicted_clearance,
)
from groundnav.errors import MapError, NoPathFound, PlanningError, StartOccupied
from groundnav.geometry import Pose, Twist
from groundnav.grid import OccupancyGrid
from groundnav.navigation.build import (
    Parts,
    build,
    controller_path_planner,
    known_map,
    needs_path,
)
from groundnav.navigation.mapping import LiveMap
from groundnav.navigation.recovery import (
    CirclingDetector,
    DetourMeter,
    FaceSubgoal,
    GetClear,
    OscillationDetector,
    Override,
    ProgressChecker,
    RecoveryLadder,
    StandstillDetector,
    applies,
    override_command,
)
from groundnav.navigation.replanning import (
    EXPANDED_EVENT,
    IncrementalReplanner,
    plan_beside,
    plan_from_robot,
    require_grid_planner,
)
from groundnav.navigation.subgoals import SubgoalManager
from groundnav.navigation.sweep import escapes, motion_bound
from groundnav.navigation.tracking import Tracker
from groundnav.planning import GlobalPlanner
from groundnav.planning.factories import PreferClearance
from groundnav.planning.path import Path
from groundnav.robot import RobotModel
from groundnav.scenarios.scenario import Scenario
from groundnav.sim.scan import DEFAULT_BEAMS, ScanGeometry, cast_scan
from groundnav.sim.trace import Outcome, Trace, TraceRecorder

#: Below these speeds (m/s, rad/s) the footprint counts as stopped when a moving obstacle runs
#: into it (a turning circle does not move its footprint).
STOPPED_SPEED = 0.05
STOPPED_YAW_RATE = 0.05
#: A robot that has stood still (:class:`~groundnav.navigation.recovery.StandstillDetector`)
#: this close (m) to an obstacle it knows is pinned there: it braked against it and its
#: objective scores standing best, so recovery starts at once instead of after ``stuck_time``.
PINNED_CLEARANCE = 0.05
#: Overrides whose stop at their first step, from a standstill, in a robot that cannot turn in
#: place either, means it is hemmed in: it retraces its track (:meth:`_Run._retrace_hemmed`).
HEMMED_BY = ("follow_path", "face_subgoal", "rotate")
#: The turn in place (rad) either way a hemmed-in robot cannot make (:meth:`_Run._turn_clear`).
HEMMED_TURN = math.pi / 4
#: Overrides that drive the robot: a pinned robot gets clear before one of them goes on
#: (:meth:`_Run._clear_first`).
CLEAR_BEFORE = ("follow_path", "rotate", "back_up", "face_subgoal")
#: Spacing (m) of the poses at which a recovery motion and its braking are checked; the bound
#: between them (:func:`~groundnav.navigation.sweep.motion_bound`) is exact or costs at most
#: half of it.
STOP_CHECK_SPACING = 0.005
#: A robot past the final goal and not turning back to it for this long (s) brakes and turns
#: to face it (:meth:`_Run._overshot`).
OVERSHOOT_TIME = 0.5
#: A robot commanded no faster than CREEP_SPEED x max_speed, turning no faster than
#: CREEP_YAW_RATE x max_yaw_rate, for CREEP_TIME s follows its global path
#: (:meth:`_Run._creeping`).
CREEP_SPEED = 0.1
CREEP_YAW_RATE = 0.25
CREEP_TIME = 4.0
#: A DWA run that drives this far (m) without coming ``stuck_distance`` nearer the goal along
#: its path has lost its way (:class:`~groundnav.navigation.recovery.DetourMeter`): it goes on
#: with ``local_planner.fallback_objective`` (:meth:`_Run._fall_back`).
DETOUR_DRIVE = 9.0


class _Finished(Exception):
    """Raised by a step to end the run with ``outcome``."""

    def __init__(self, outcome: Outcome, reason: str) -> None:
        super().__init__(reason)
        self.outcome, self.reason = outcome, reason


def _accepts(fn: Callable[..., Any], keyword: str) -> bool:
    """Whether ``fn`` takes ``keyword`` (controllers may opt into extra navigator hints)."""
    try:
        params = inspect.signature(fn).parameters
    except (TypeError, ValueError):
        return False
    return keyword in params or any(p.kind is p.VAR_KEYWORD for p in params.values())


class Navigator:
    """Runs one scenario: ``Navigator(scenario).run() -> Trace``.

    Parameters
    ----------
    scenario : Scenario
        The validated task.
    global_planner : GlobalPlanner, optional
        Replaces the planner ``global_planner.type`` names (also when that is ``none``).
    local_planner : LocalPlanner, optional
        Replaces the controller ``local_planner.type`` names.
    record_samples : bool
        Keep every step's sampled trajectories and costs in the trace (for the animation's
        cost-coloured fan; costs memory).
    record_scan : bool
        Keep every step's laser scan of the true world (``scan_beams`` beams over the full
        circle, up to the sensor range; see :mod:`groundnav.sim.scan`) in ``trace.scans``.

    Examples
    --------
    >>> import groundnav as gn
    >>> trace = gn.Navigator(gn.get_scenario("subgoal-12x12")).run()
    >>> trace.outcome.value, trace.metrics.collisions
    ('reached', 0)
    """

    def __init__(
        self,
        scenario: Scenario,
        *,
        global_planner: GlobalPlanner | None = None,
        local_planner: LocalPlanner | None = None,
        record_samples: bool = False,
        record_scan: bool = False,
        scan_beams: int = DEFAULT_BEAMS,
    ) -> None:
        self.scenario = scenario
        self.record_samples = record_samples
        self.scan = ScanGeometry.full_circle(scan_beams, scenario.sensor.range) if (
            record_scan) else None
        self.parts: Parts = build(scenario, global_planner=global_planner,
                                  local_planner=local_planner)
        if scenario.navigation.replanner == "dstar-lite":
            require_grid_planner(self.parts.global_planner)

    def run(self) -> Trace:
        """Run the scenario to its outcome and return everything recorded."""
        return _Run(self.scenario, self.parts, self.record_samples, self.scan).execute()

    def stepper(self) -> RunStepper:
        """The run, advanced one control step at a time by the caller (see RunStepper)."""
        return RunStepper(_Run(self.scenario, self.parts, self.record_samples, self.scan))


class RunStepper:
    """One run advanced from outside, step by step, through the same steps as ``run()``.

    ``begin()`` checks the start and plans; each ``advance()`` is one control step, either the
    navigator's own (controller, recovery ladder) or, with ``command``, that twist limited to the
    dynamic window (one step of the acceleration limits within the speed limits) and no recovery
    ladder: the caller is in control. ``trace`` is None until the run ends with an Outcome.
    Stepping with ``command=None`` throughout gives exactly ``Navigator.run()``'s trace.
    """

    def __init__(self, run: _Run) -> None:
        self._run = run
        self.trace: Trace | None = None

    @property
    def done(self) -> bool:
        """Whether the run has ended (``trace`` holds it)."""
        return self.trace is not None

    @property
    def pose(self) -> Pose:
        return self._run.pose

    @property
    def twist(self) -> Twist:
        return self._run.twist

    @property
    def time(self) -> float:
        """Sim time (s) of the next step's start."""
        return self._run.steps_done * self._run.dt

    @property
    def dt(self) -> float:
        return self._run.dt

    @property
    def goal(self) -> np.ndarray:
        return self._run.goal

    @property
    def parts(self) -> Parts:
        return self._run.parts

    @property
    def controller(self) -> LocalPlanner:
        """The local planner of the next steps (replace it with :meth:`set_controller`)."""
        return self._run.controller

    def set_controller(self, controller: LocalPlanner) -> None:
        """Steer the next steps with ``controller`` (reset first), e.g. new DWA parameters."""
        controller.reset()
        self._run.controller = controller
        self._run.stop_hint = _accepts(controller.command, "stop_at_goal")
        self._run.ahead_hint = _accepts(controller.command, "stop_ahead")

    def window(self) -> tuple[float, float, float, float]:
        """The dynamic window (v_min, v_max, omega_min, omega_max) of the next step."""
        lim, tw, dt = self._run.robot.limits, self._run.twist, self._run.dt
        dv, dw = lim.max_accel * dt, lim.max_delta_yaw_rate * dt
        return (max(lim.min_speed, tw.v - dv), min(lim.max_speed, tw.v + dv),
                max(-lim.max_yaw_rate, tw.omega - dw), min(lim.max_yaw_rate, tw.omega + dw))

    def begin(self) -> Trace | None:
        """Start the run (the start check and first plan); the trace if that ended it."""
        self.trace = self._run.begin()
        return self.trace

    def advance(self, command: Twist | None = None) -> Trace | None:
        """One control step (see the class docstring); the trace once the run has ended."""
        if self.trace is None:
            if command is not None:
                lo_v, hi_v, lo_w, hi_w = self.window()
                command = Twist(float(np.clip(command.v, lo_v, hi_v)),
                                float(np.clip(command.omega, lo_w, hi_w)))
            self.trace = self._run.advance(command)
        return self.trace


class _Run:
    """The state of one run and its steps; also the context recovery behaviours act on."""

    def __init__(self, scenario: Scenario, parts: Parts, record_samples: bool,
                 scan: ScanGeometry | None = None) -> None:
        self.sc, self.parts = scenario, parts
        self.scan = scan
        self.nav = scenario.navigation
        self.robot = parts.robot
        self.dt = parts.dt
        self.controller = parts.local_planner
        self.stop_hint = _accepts(self.controller.command, "stop_at_goal")
        self.ahead_hint = _accepts(self.controller.command, "stop_ahead")
        self.goal = np.asarray(scenario.goal, dtype=float)
        self.pose = Pose(*scenario.start)
        self.twist = Twist(0.0, 0.0)
        self.t = 0.0
        self.k = 0
        self.use_global = parts.global_planner is not None
        self.planner = parts.global_planner  # or the one PlanOnSensed adopts when stuck
        self.follow = self.nav.follow_global and self.use_global and not parts.path_for_controller
        # a controller that follows a path gets the planned one even when sub-goals do not
        self.give_path = needs_path(self.controller) and self.use_global and not self.follow
        self.sensed = np.full(len(parts.unknown), -1, dtype=int)  # first step each was sensed
        self.active = np.zeros(len(parts.unknown), dtype=bool)  # sensed and not cleared
        self.map = LiveMap(parts.grid, parts.inflation_radius) if parts.grid is not None else None
        self.replanner = self._replanner()
        self.plan_work = 0  # nodes expanded by the plans of the current replan
        self.path: Path | None = None
        self.initial_plan: Path | None = None
        self.override: Override | None = None
        self.last_replan = 0.0
        self.stopping = False  # the controller found nothing admissible at the previous step
        self.ladder = RecoveryLadder(parts.behaviours)
        self.progress = ProgressChecker(self.nav.stuck_distance, self.nav.stuck_time)
        self.oscillation = OscillationDetector()
        self.standstill = StandstillDetector()
        self.pinned_early = False  # a pinned robot took early rungs since the last progress
        self.retraced = False  # retraced since the last progress (see _retrace_hemmed)
        self.cleared = False  # got clear since the last progress (see _clear_first)
        self.circling = CirclingDetector(self.nav.stuck_distance)
        self.detour = DetourMeter(self.nav.stuck_distance, DETOUR_DRIVE)
        self.closest: tuple[float, float] | None = None  # (distance to goal, since) _closing
        self.past_goal = False  # the robot drove past the final goal (see _overshot)
        self.overshoot_since: float | None = None  # since when it has not been turning back
        lim = self.robot.limits
        self.creep = StandstillDetector(CREEP_TIME, CREEP_SPEED * lim.max_speed,
                                        CREEP_YAW_RATE * lim.max_yaw_rate)  # see _creeping
        self.rec = TraceRecorder(self._trace_header(), record_samples)
        self.rec.trace.scan_geometry = scan
        self.local_obs = self._local_obstacles()
        self.max_steps = int(math.ceil(self.nav.max_time / self.dt - 1e-9))
        self.steps_done = 0
        self.mgr: SubgoalManager | None = None
        self.movers = parts.movers
        self.moving_hint = _accepts(self.controller.command, "moving")
        tk = scenario.tracking
        self.tracker = (Tracker(tk.gate, tk.max_coast, tk.noise, tk.accel_noise)
                        if self.movers is not None and not tk.oracle else None)
        self.rng = np.random.default_rng(scenario.seed)
        self.moving = MovingObstacles.empty()
        self.collision_kind = ""

    # ------------------------------------------------------------------ set-up and end
    def _replanner(self) -> IncrementalReplanner | None:
        """The D* Lite search kept for the run (``navigation.replanner: dstar-lite``)."""
        if self.nav.replanner != "dstar-lite":
            return None
        return IncrementalReplanner(self.parts.global_planner, self.parts.grid, self.sc.goal)

    def _trace_header(self) -> Trace:
        sc, p, robot = self.sc, self.parts, self.robot
        rect = (robot.length, robot.width) if robot.shape == "rectangle" else None
        return Trace(
            name=sc.name,
            outcome=Outcome.TIMEOUT,
            reason="",
            dt=self.dt,
            start=tuple(sc.start),
            goal=tuple(sc.goal),
            goal_tolerance=self.nav.goal_tolerance,
            robot_radius=robot.footprint_radius,
            robot_rect=rect,
            known_obstacles=p.known,
            unknown_obstacles=p.unknown,
            obstacle_radius=p.obstacle_radius,
            sensor_range=sc.sensor.range,
            mover_radii=(np.zeros(0) if p.movers is None else p.movers.radii.copy()),
            # point maps without a global planner are drawn as points, as in the classic demo
            grid=p.grid,
        )

    def execute(self) -> Trace:
        """Run to the outcome (see the module docstring for the steps)."""
        trace = self.begin()
        while trace is None:
            trace = self.advance()
        return trace

    def begin(self) -> Trace | None:
        """Reset the controller, check the start, plan; the trace if that ended the run."""
        self.controller.reset()
        try:
            self._start()
            self.mgr = self._subgoal_manager()
        except _Finished as end:
            return self._finish(end.outcome, end.reason)
        return self._after_step()

    def advance(self, command: Twist | None = None) -> Trace | None:
        """One control step (``command`` replaces the controller and the recovery ladder);
        the trace if the run ended."""
        try:
            self._step(self.steps_done, command)
        except _Finished as end:
            return self._finish(end.outcome, end.reason)
        self.steps_done += 1
        return self._after_step()

    def _after_step(self) -> Trace | None:
        """End the run once max_time is used up (reached if the last step got there)."""
        if self.steps_done < self.max_steps:
            return None
        if self._at_goal():
            return self._finish(Outcome.REACHED, "goal reached")
        return self._finish(Outcome.TIMEOUT,
                            f"goal not reached within max_time={self.nav.max_time:g} s")

    def _start(self) -> None:
        """Check the start pose, plan the first global path."""
        self.mgr = None
        world = self.parts.world
        if self.parts.speed_limit is not None:
            r, lim = self.sc.robot, self.robot.limits
            changed = [f"{name} {old:g} -> {new:.3g} m/s" for name, old, new in (
                ("max_speed", r.max_speed, lim.max_speed),
                ("min_speed", r.min_speed, lim.min_speed)) if new != old]
            self.rec.event(0.0, "speed_limit",
                           f"{', '.join(changed)}: braking at {r.max_accel:g} m/s^2 stops the "
                           f"robot before what its {self.sc.sensor.range:g} m sensor reveals "
                           "(navigation.sensor_speed_limit)")
        c0 = min(float(world.clearance(self.pose.as_array()[None], self.robot)[0]),
                 world.moving_pose_clearance(self.pose, self.robot, 0.0))
        if c0 <= 0.0:
            self.rec.state(self.pose.as_array(), (0.0, 0.0), c0)
            raise _Finished(Outcome.COLLISION,
                            f"the start pose ({self.pose.x:g}, {self.pose.y:g}) is inside an "
                            f"obstacle (footprint clearance {c0:.3f} m)")
        if self.use_global:
            try:
                self.path = self._plan(self.xy)
            except NoPathFound as exc:
                self.rec.poses.append(self.pose.as_array())
                self.rec.twists.append((0.0, 0.0))
                raise _Finished(Outcome.NO_PATH, str(exc)) from None
            self.initial_plan = self.path
            self.rec.global_path(0, self.path.points)
            if self.parts.path_for_controller:
                self.rec.event(0.0, "plan", f"{type(self.controller).__name__} needs a path and "
                               "the scenario has no global planner: A* on the known map (sensed "
                               "obstacles are added as they are seen, and the path is replanned "
                               "when they block it), inflated by "
                               f"{self.parts.inflation_radius:g} m")
            elif self.give_path:
                self.rec.event(0.0, "plan", f"{type(self.controller).__name__} needs a path: it "
                               "follows the global path (follow_global is false: the sub-goal "
                               "is the final goal)")
            for note in self.path.notes:
                self.rec.event(0.0, "plan", note)
        self.rec.state(self.pose.as_array(), (0.0, 0.0), c0)

    def _subgoal_manager(self) -> SubgoalManager:
        nav = self.nav
        return SubgoalManager(
            goal=tuple(self.goal),
            mode=nav.subgoal_mode if self.follow else "final",
            stride=nav.waypoint_stride,
            tolerance=nav.subgoal_tolerance,
            lookahead=nav.lookahead,
            path=self.path.points if (self.follow and self.path is not None) else None,
        )

    def _finish(self, outcome: Outcome, reason: str) -> Trace:
        plan0 = self.initial_plan
        ref = None
        if self.mgr is not None:
            ref = plan0.points if plan0 is not None else np.vstack([[self.sc.start[:2]],
                                                                    [self.goal]])
        mgr = self.mgr
        return self.rec.finish(
            outcome, reason,
            sensed_step=self.sensed,
            reference_path=ref,
            subgoals_reached=int(mgr.reached + mgr.passed) if mgr is not None else 0,
            plan_cost=None if plan0 is None else plan0.cost,
            plan_expanded=None if plan0 is None else plan0.expanded,
            collision_kind=self.collision_kind if outcome == Outcome.COLLISION else "",
            movers=self.movers,
        )

    # ------------------------------------------------------------------ the loop
    @property
    def xy(self) -> tuple[float, float]:
        return (self.pose.x, self.pose.y)

    def _step(self, k: int, external: Twist | None = None) -> None:
        """Control step ``k``: sense, replan, sub-goals, command, move, progress."""
        self.k, self.t = k, k * self.dt
        t0 = time.perf_counter()
        newly = self.sense()
        self.perceive()
        self.replan_if_needed(newly)
        sub = self.update_subgoals()
        if self._at_goal():
            raise _Finished(Outcome.REACHED, "goal reached")
        cmd, evaluation = self.command(sub) if external is None else (external, None)
        self.move(cmd, evaluation, sub, t0)
        if external is None:
            self.check_progress(cmd)

    def _at_goal(self) -> bool:
        return float(np.hypot(*(self.goal - self.xy))) <= self.nav.goal_tolerance

    # 1. sense
    def sense(self) -> np.ndarray:
        """Reveal unknown obstacles in view; indices of the newly sensed ones."""
        p = self.parts
        todo = np.flatnonzero(~self.active)
        if todo.size == 0:
            return todo
        seen = p.sensor.visible(self.xy, p.unknown[todo], obstacle_radius=p.obstacle_radius,
                                occluders=p.world.points, grid=p.file_grid)
        newly = todo[seen]
        if newly.size:
            self.sensed[newly[self.sensed[newly] < 0]] = self.k
            self.active[newly] = True
            self.rec.event(self.t, "sensed", f"{newly.size} unknown obstacle(s) sensed")
            if self.map is not None:
                self.map.add(p.unknown[newly])
            if self.replanner is not None:
                self.replanner.add(p.unknown[newly])
            self.local_obs = self._local_obstacles()
        return newly

    def perceive(self) -> None:
        """Moving discs: detect the ones in view, update the tracks (or take the truth)."""
        if self.movers is None:
            return
        p, t = self.parts, self.t
        if self.sc.tracking.oracle:
            self.moving = self.movers.oracle(t)
        else:
            pos = self.movers.positions(t)[0]
            seen = p.sensor.visible_discs(self.xy, pos, self.movers.radii,
                                          occluders=p.world.points,
                                          occluder_radius=p.obstacle_radius, grid=p.file_grid)
            z = pos[seen]
            if self.sc.tracking.noise > 0 and len(z):
                z = z + self.rng.normal(0.0, self.sc.tracking.noise, z.shape)
            self.tracker.update(t, z, self.movers.radii[seen])
            self.moving = self.tracker.obstacles(t)
        self.rec.tracks(self.k, self.moving)

    @property
    def grid(self) -> OccupancyGrid:
        """The global map as the robot knows it now."""
        return self.map.grid

    @property
    def inflated(self) -> OccupancyGrid:
        """The global map inflated by the planning radius."""
        return self.map.inflated

    def _local_obstacles(self) -> PointObstacles | GridObstacles:
        """What the controller knows: the known map plus every sensed unknown obstacle."""
        p = self.parts
        if p.file_grid is not None:  # the file map is the global map: it holds the stamps
            return GridObstacles(self.map.grid)
        seen = p.unknown[self.active]
        return PointObstacles(np.vstack([p.known, seen]), radius=p.obstacle_radius)

    def _blocked(self, x: float, y: float) -> bool:
        """Whether a world point lies in a blocked cell of the inflated map (none without a
        global map)."""
        if self.map is None:
            return False
        r, c = self.inflated.world_to_cell(x, y)
        return bool(self.inflated.in_bounds(r, c) and self.inflated.occupied[r, c])

    # 2. replan
    def replan_if_needed(self, newly: np.ndarray) -> None:
        """Replan when the path became blocked, or periodically (with hysteresis)."""
        if self.path is None:
            return
        nav, why = self.nav, None
        if newly.size and nav.replan_on_block and _path_blocked(
            self.inflated, np.vstack([[self.xy], self.controller_path()])
        ):
            why = "blocked"
        elif nav.replan_period and self.t - self.last_replan >= nav.replan_period:
            why = "periodic"
        if why:
            ahead = self._braking_point()
            new = self._replan(why, ahead)
            self.last_replan = self.t
            if new is not None:
                self._adopt(new, self.k)

    def _adopt(self, path: Path, step: int) -> None:
        self.path = path
        self.rec.replans += 1
        self.rec.global_path(step, path.points)
        if self.follow:
            self.mgr.set_path(path.points)

    def _plan(self, xy: tuple[float, float]) -> Path:
        """A global path from ``xy``; adds the nodes it expanded to ``plan_work``."""
        if self.replanner is not None:
            try:
                return self.replanner.plan(self.grid, xy)
            except StartOccupied as exc:  # beside an obstacle point, in its cell
                path, work = plan_beside(self.planner, self.grid, xy, self.sc.goal, exc)
                self.plan_work += work
                return path
            finally:
                self.plan_work += self.replanner.last_expanded
        try:
            path, work = plan_from_robot(self.planner, self.grid, xy, self.sc.goal)
        except PlanningError as exc:
            self.plan_work += exc.expanded
            raise
        self.plan_work += work
        return path

    def _replan(self, why: str, ahead: tuple[float, float] | None = None) -> Path | None:
        """:meth:`_replan_once`, recording the nodes its searches expanded, failed ones
        included (an ``EXPANDED_EVENT``)."""
        self.plan_work = 0
        try:
            return self._replan_once(why, ahead)
        finally:
            kind = self.nav.replanner
            self.rec.event(self.t, EXPANDED_EVENT,
                           f"{self.plan_work} nodes expanded ({kind}, {why})")

    def _replan_once(self, why: str, ahead: tuple[float, float] | None = None) -> Path | None:
        """A new global path from the robot, or None to keep the old one.

        A moving robot cannot stop where it is: the search starts from ``ahead``, the point it
        reaches while braking straight ahead (:meth:`_braking_point`), and the path is prefixed
        with the robot's position. Among near-equal routes this picks the one that continues
        the robot's motion instead of one that turns it around. When the old path is blocked
        the new one is taken whatever its cost; a periodic replan switches only when the new
        route is shorter than the rest of the old one by ``replan_margin`` (a fraction), so two
        near-equal routes do not alternate.
        """
        xy, new = self.xy, None
        if ahead is not None:
            try:
                tail = self._plan(ahead)
                r, c = self.grid.world_to_cell(xy[0], xy[1])
                new = replace(
                    tail,
                    points=np.vstack([np.asarray([xy], dtype=float), tail.points]),
                    cells=np.vstack([[[int(r), int(c)]], tail.cells]),
                    cost=tail.cost + math.hypot(ahead[0] - xy[0], ahead[1] - xy[1]),
                )
            except PlanningError:
                new = None
        if new is None:
            try:
                new = self._plan(xy)
            except PlanningError as exc:
                self.rec.event(self.t, "replan_failed", f"{why}: {exc}")
                return None
        if why == "periodic":
            old_cost = _remaining_length(self.path.points, xy)
            margin = self.nav.replan_margin
            if new.cost >= (1.0 - margin) * old_cost - self.grid.resolution:
                return None
        self.rec.event(self.t, "replan", f"{why}: new path of {new.cost:.2f} m")
        return new

    def _braking_point(self) -> tuple[float, float] | None:
        """Where the robot stops if it brakes now, when that is at least half a cell away and
        the straight stretch there is free in the inflated map; else None."""
        v, inflated = self.twist.v, self.inflated
        if v <= 0:
            return None
        d = min(v**2 / (2.0 * self.robot.limits.max_accel), 3.0)
        if d < 0.5 * inflated.resolution:
            return None
        xy, yaw = self.xy, self.pose.yaw
        ahead = (xy[0] + d * math.cos(yaw), xy[1] + d * math.sin(yaw))
        xs, ys = _resample(np.array([xy, ahead], dtype=float), 0.25 * inflated.resolution)
        r, c = inflated.world_to_cell(xs[1:], ys[1:])
        if not np.all(inflated.in_bounds(r, c)) or inflated.occupied[r, c].any():
            return None
        return ahead

    # 3. sub-goals
    def update_subgoals(self) -> np.ndarray:
        """Advance the sub-goal manager; the sub-goal to steer to."""
        sight = self._sees if self.nav.lookahead_sight and self.map is not None else None
        self.mgr.update(self.xy, blocked=self._blocked, sight=sight)
        self._skip_unturnable()
        return self.mgr.current()

    def _sees(self, x: float, y: float) -> bool:
        """Whether the straight line from the robot to (x, y) is free in the inflated map
        (cells next to the robot's own excepted, as for a blocked path)."""
        return not _path_blocked(self.inflated, np.array([self.xy, (x, y)], dtype=float))

    def _skip_unturnable(self) -> None:
        """Pass intermediate sub-goals the robot cannot turn into at its current speed.

        A sub-goal inside the robot's turning circle (arrive_speed's turning limit below the
        current speed) would make the controller orbit it; the robot aims at the next one
        instead, but only when the straight line to that one is free in the inflated map: the
        path bends at a sub-goal to keep clear of something, and cutting that corner (often
        straight at the final goal) steers the controller into what the path went round. The
        final goal is never skipped (the controller slows down for it).
        """
        state, lim, mgr = self.pose.as_array(), self.robot.limits, self.mgr
        for _ in range(3):
            sub = mgr.current()
            if mgr.done or np.allclose(sub, self.goal) or self.twist.v <= 0.1 * lim.max_speed:
                return
            if arrive_speed(state, sub, lim.max_speed, 1e9, lim.max_yaw_rate) >= abs(
                    self.twist.v):
                return
            if self.map is not None and _path_blocked(
                    self.inflated, np.vstack([[self.xy], mgr.waypoints[mgr.index + 1]])):
                return
            mgr.skip_passed()

    def controller_path(self) -> np.ndarray:
        """The path the controller is given: the sub-goal manager's rest of the global path,
        or (for a controller that needs a path while sub-goals are the final goal) the global
        path from the point nearest the robot on."""
        if self.give_path and self.path is not None:
            return _path_from(self.path.points, self.xy)
        return self.mgr.remaining_path()

    # 4. command
    def command(self, sub: np.ndarray) -> tuple[Twist, Any]:
        """The recovery override's command if one is active, else the controller's."""
        self._current_override()
        if self.override is not None:
            active = self.override
            kind, turning = active.kind, active.faces_subgoal
            cmd, self.override = override_command(
                active, self.twist, self._limited,
                lambda c: self._can_stop_safely(c, c.omega if turning else 0.0))
            if self.override is None:
                moving = cmd.v != 0.0 or cmd.omega != 0.0
                brake = moving and self._can_stop_safely(cmd)
                self.rec.event(self.t, "recovery",
                               f"{kind} stopped: it would hit a known obstacle"
                               + ("; braking to a stop" if brake else
                                  "; the controller takes over" if moving else ""))
                if not moving and active.then is None and self._retrace_hemmed(kind):
                    return self.command(sub)
                if brake:
                    self.override = replace(self._brake(cmd), then=active.then)
                elif active.then is not None:
                    self.override = active.then(self.t)
                if not moving or brake:
                    return cmd, None
            else:
                return cmd, None
        final = bool(np.allclose(sub, self.goal))
        kwargs: dict[str, Any] = {"stop_at_goal": final} if self.stop_hint else {}
        if self.ahead_hint and not final:
            kwargs["stop_ahead"] = self._stop_ahead(sub)
        if self.moving_hint and self.movers is not None:
            kwargs["moving"] = self.moving
        out = self.controller.command(self.pose, self.twist, tuple(sub), self.local_obs,
                                      self.controller_path(), **kwargs)
        cmd, evaluation = out if isinstance(out, tuple) else (out, None)
        note = getattr(evaluation, "note", None)
        if note:
            self.rec.event(self.t, "controller", str(note))
        stopped = bool(getattr(evaluation, "stopped", False))
        if stopped and not self.stopping:
            self.rec.event(self.t, "dwa_stop", getattr(evaluation, "reason", "stopped"))
        self.stopping = stopped
        return cmd, evaluation

    def _current_override(self) -> None:
        """Bring ``self.override`` up to now: one that ran out of time or whose ``steer``
        says it is done gives way to what it goes on with (``then``), if anything."""
        while self.override is not None:
            active = self.override
            aim = None
            if self.t < active.until:
                aim = active.twist if active.steer is None else active.steer(self)
            if aim is not None:
                self.override = replace(active, twist=aim)
                return
            self.override = None if active.then is None else active.then(self.t)

    def _clear_first(self, override: Override | None) -> Override | None:
        """The recovery ``override`` about to start, or, for a robot pinned against what it
        knows (:meth:`_pinned`) that it would drive (:data:`CLEAR_BEFORE`), a move clear
        first (:class:`GetClear`, once until the robot makes progress again) that then goes
        on with ``override`` for the time it had."""
        if (override is None or override.kind not in CLEAR_BEFORE or self.cleared
                or not self.nav.get_clear or not self._pinned()):
            return override
        clearing = GetClear().start(self)
        if clearing is None:
            return override
        self.cleared = True
        left = override.until - self.t
        self.rec.recoveries += 1
        self.rec.event(self.t, "recovery",
                       f"get_clear (pinned {self._known_clearance():.3f} m from a known "
                       f"obstacle before {override.kind})")
        return replace(clearing, then=lambda t: replace(override, until=t + left))

    def _stop_ahead(self, sub: np.ndarray) -> float:
        """Path length (m) from the intermediate sub-goal ``sub`` to the final goal, where the
        robot must stop: along the rest of the global path, or straight when there is none."""
        rest = self.mgr.remaining_path()
        if len(rest) >= 2 and np.allclose(rest[-1], self.goal):
            return _remaining_length(rest, (float(sub[0]), float(sub[1])))
        return float(np.hypot(*(self.goal - sub)))

    def _brake(self, cmd: Twist) -> Override:
        """Brake to a standstill after ``cmd`` (an override that stopped for safety, when that
        stop is clear: :meth:`_can_stop_safely`), rather than handing a moving robot back to
        a controller that may steer it elsewhere while it slows. When braking straight is not
        clear the controller takes over at once: its own fallback picks the clearest stop."""
        lim = self.robot.limits
        stop = max(abs(cmd.v) / lim.max_accel, abs(cmd.omega) / lim.max_delta_yaw_rate)
        steps = 1 + math.ceil(stop / self.dt - 1e-9)
        return Override("brake", Twist(0.0, 0.0), self.t + steps * self.dt - 1e-9)

    def _limited(self, twist: Twist, target: Twist) -> Twist:
        """Move ``twist`` towards ``target`` within one step of the acceleration limits."""
        lim = self.robot.limits
        dv = lim.max_accel * self.dt
        dw = lim.max_delta_yaw_rate * self.dt
        v = float(np.clip(target.v, twist.v - dv, twist.v + dv))
        w = float(np.clip(target.omega, twist.omega - dw, twist.omega + dw))
        return Twist(v, w)

    def _can_stop_safely(self, cmd: Twist, turn: float = 0.0) -> bool:
        """Whether driving ``cmd`` for one step and then braking to a stop within the
        acceleration limits keeps the footprint clear of the obstacles the robot knows.
        With ``turn`` (rad/s) the braking holds that yaw rate until the robot stands, then
        stops turning: the motion of an override that brakes while it turns.

        Recovery behaviours (rotate, back up) bypass the controller, so they get this check
        instead: a rectangle turning in place sweeps its corners, a robot backing up cannot see
        behind. Tracked moving obstacles are checked at their predicted positions.

        A robot already closer than ``safety_margin`` to a static obstacle (it braked beside
        one it sensed late) may still make a motion that never brings it closer than it is
        now: backing away from what it faces is how it gets out, not a risk.
        """
        world, robot, dt = self.parts.world, self.robot, self.dt
        p, tw, poses, ends = self.pose, cmd, [], []
        fine = STOP_CHECK_SPACING
        for _ in range(200):
            poses.append(world.motion_poses(p, tw, dt, robot, fine,
                                            fine / robot.footprint_radius))
            p = robot.step(p, tw, dt)
            ends.append(p.as_array())
            if tw.v == 0.0 and tw.omega == 0.0:
                break
            tw = self._limited(tw, Twist(0.0, turn if tw.v != 0.0 else 0.0))
        margin = self.parts.safety_margin
        sampled = np.vstack(poses)
        swept = self.local_obs.clearance(sampled, robot)
        clear = motion_bound(sampled, swept, robot, self.local_obs, enough=margin)
        if not clear > margin and escapes(swept, clear):
            clear = math.inf  # inside the margin already, and never closer than now
        if self.movers is not None and len(self.moving):
            # the tracked movers too, each step at its time (recoveries bypass the controller)
            rate = float(getattr(getattr(getattr(self.controller, "config", None),
                                         "motion_prediction", None),
                                 "prediction_inflation_rate", 0.0))
            traj = np.asarray(ends)[None]
            clear = min(clear, float(predicted_clearance(
                self.moving, self.pose.as_array(), traj, robot, dt, len(ends) * dt, rate)[0]))
        return bool(clear > margin)

    # 5. move
    def move(self, cmd: Twist, evaluation: Any, sub: np.ndarray, t0: float) -> None:
        """Step the robot, check the motion against the true world, record the step."""
        dt, w = self.dt, self.parts.world
        if self.scan is not None:  # the scan taken from the pose this step started at
            self.rec.scan(cast_scan(self.scan, self.pose.as_array(), w.points,
                                    w.obstacle_radius, w.grid, w.segments))
        new_pose = self.robot.step(self.pose, cmd, dt)
        world = self.parts.world
        clear_static = float(world.motion_clearance(self.pose, cmd, dt, self.robot))
        clear_moving = world.moving_clearance(self.pose, cmd, dt, self.robot, self.t)
        clear = min(clear_static, clear_moving)
        ms = (time.perf_counter() - t0) * 1e3
        self.pose, self.twist = new_pose, cmd
        best = getattr(evaluation, "best_trajectory", None)
        predicted = best if best is not None else np.asarray([new_pose.as_array()])
        samples = critics = None
        if self.rec.record_samples and evaluation is not None and hasattr(evaluation, "cost"):
            samples = (evaluation.trajectories, evaluation.cost)
            critics = self._critic_record(evaluation)
        self.rec.step(new_pose.as_array(), (cmd.v, cmd.omega), clear, ms, sub,
                      self.mgr.queue(), predicted, samples, critics)
        if clear <= 0.0:
            reason = (f"collision at t={self.t + dt:.1f} s near ({new_pose.x:.2f}, "
                      f"{new_pose.y:.2f}) (footprint clearance {clear:.3f} m)")
            if clear_static > 0.0:
                still = abs(cmd.v) <= STOPPED_SPEED and (
                    self.robot.shape == "circle" or abs(cmd.omega) <= STOPPED_YAW_RATE)
                self.collision_kind = "robot_stopped" if still else "robot_moving"
                reason += ("; a moving obstacle ran into the stopped robot" if still
                           else "; the robot hit a moving obstacle")
            else:
                self.collision_kind = "robot_moving"
            if self.stopping:
                reason += "; DWA had no admissible trajectory and was braking"
            raise _Finished(Outcome.COLLISION, reason)

    def _critic_record(self, evaluation: Any) -> dict | None:
        """The chosen index, critic weights and per-critic scores of an evaluation (for the
        HTML viewer's per-critic breakdown), or None when the evaluation has none."""
        scores = getattr(evaluation, "scores", None)
        if not isinstance(scores, dict):
            return None
        weights = {str(c.name): float(c.weight)
                   for c in getattr(self.controller, "critics", ()) if hasattr(c, "weight")}
        return {"chosen": int(getattr(evaluation, "chosen", -1)), "weights": weights,
                "scores": {str(k): np.asarray(v, dtype=float) for k, v in scores.items()}}

    # 6. progress and recovery
    def check_progress(self, cmd: Twist) -> None:
        """Escalate through the recovery ladder when progress stops or the robot oscillates."""
        if self.override is not None:
            return
        nav, tn = self.nav, self.t + self.dt
        rest = self.mgr.remaining_path()
        to_go = _remaining_length(rest, self.xy) if len(rest) >= 2 else math.inf
        if (nav.recovery and self.path is not None and self._fallback_name() is not None
                and self.detour.update(to_go, abs(self.twist.v) * self.dt, self.path)):
            self._fall_back(tn, f"drove {DETOUR_DRIVE:g} m without coming "
                                f"{nav.stuck_distance:g} m nearer the goal along its path")
            self.detour.reset()
        osc = self.oscillation.update(tn, self.xy, cmd.v, cmd.omega)
        no_progress = self.progress.stuck(self.xy, tn)
        if self.progress.progressed:
            self.ladder.reset()
            self.pinned_early = False
            self.retraced = False
            self.cleared = False
        standing = self.standstill.update(tn, cmd.v, cmd.omega)
        circling = self.circling.update(self.xy, self.pose.yaw, self.mgr.current(), self.goal,
                                        to_go, self.path)
        if circling and nav.recovery and not (no_progress or osc):
            self._fall_back(tn, "looped round without nearing its sub-goal")
            self._break_orbit(tn)
            return
        if self._overshot(tn) and nav.recovery and not (no_progress or osc):
            self._fall_back(tn, "drove past the goal")
            self._face_subgoal(tn, "overshot: drove past the goal and is not turning back")
            return
        if not self._closing(tn) and nav.recovery and not (no_progress or osc):
            self._plan_for_dwa_alone(tn)
            return
        if self._creeping(cmd, tn) and nav.recovery and not (no_progress or osc):
            self._unstick_creeping(tn)
            return
        # not for a controller that tracks the path itself (RPP): it stops to wait on purpose
        only_standing = (standing and nav.recovery and not (no_progress or osc)
                         and not self.controller_follows_path and self._pinned())
        why = (" (standing still)" if only_standing
               else " (oscillation)" if osc else " (no progress)")
        if not (no_progress or osc or only_standing):
            return
        stalled = f"no progress of {nav.stuck_distance:g} m in {nav.stuck_time:g} s"
        if not nav.recovery:
            raise _Finished(Outcome.STUCK, f"{stalled} (recovery disabled)")
        behaviour = self.ladder.next(self)
        if behaviour is None and only_standing:
            return  # every recovery tried: the progress check decides when the run is stuck
        if behaviour is None and self.pinned_early:
            # rungs taken early (pinned) used the ladder up before stuck_time: one more round
            self.pinned_early = False
            self.ladder.reset()
            behaviour = self.ladder.next(self)
        if behaviour is None:
            raise _Finished(Outcome.STUCK, f"{stalled} after every recovery "
                                           f"({', '.join(self.ladder.names_for(self))})"
                            + (" (oscillating)" if osc else ""))
        self.rec.recoveries += 1
        self.rec.event(tn, "recovery", behaviour.name + why)
        self.t = tn  # behaviours act at the end of this step
        self.override = self._clear_first(behaviour.start(self))
        if only_standing:  # an early start (pinned) keeps the reference, as creeping does
            self.pinned_early = True
        else:
            self.progress.reset(self.xy, tn)
        self.oscillation.reset()
        self.standstill.reset()
        self.circling.reset()  # a turn in place is not an orbit
        self.creep.reset()
        self.overshoot_since = None

    def _creeping(self, cmd: Twist, t: float) -> bool:
        """Whether the robot has crept for ``CREEP_TIME`` s up to sim time ``t``: commanded
        no faster than ``CREEP_SPEED`` of max_speed and turning no faster than
        ``CREEP_YAW_RATE`` of max_yaw_rate (the standstill timer at those bounds), with a
        behaviour in the ladder to get it going (:meth:`_unstick`; never with moving obstacles
        about: a robot slowed by them is waiting).

        A DWA objective whose obstacle term over the whole horizon outweighs its speed term
        creeps at a few cm/s towards an obstacle its path passes close by, and stops short;
        the progress checker sees the last of that only after ``stuck_time`` s.
        """
        if self.movers is not None or self._unstick() is None:
            self.creep.reset()
            return False
        return self.creep.update(t, cmd.v, cmd.omega)

    def _closing(self, t: float) -> bool:
        """False when a run without a global path has not come ``stuck_distance`` m closer to
        the goal than its closest yet for ``stuck_time`` s up to sim time ``t`` (it may be
        moving all the while: round an obstacle, or flying off away from the obstacles near
        its way, which the progress checker sees as progress); always True with a global
        path, or with no ``plan_on_sensed`` to call (:meth:`_plan_for_dwa_alone`)."""
        if self.planner is not None or self._dwa_alone_planner() is None:
            return True
        d = math.hypot(self.goal[0] - self.pose.x, self.goal[1] - self.pose.y)
        if self.closest is None or d <= self.closest[0] - self.nav.stuck_distance:
            self.closest = (d, t)
        return t - self.closest[1] < self.nav.stuck_time - 1e-9

    def _fallback_name(self) -> str | None:
        """The objective :meth:`_fall_back` would switch to, or None: the scenario names none,
        the controller is not a DWA, or it already drives with that objective."""
        name = self.sc.local_planner.fallback_objective
        c = self.controller
        if name is None or not isinstance(c, DWAPlanner) or c.config.objective == name:
            return None
        return name

    def _fall_back(self, tn: float, why: str) -> None:
        """The run's DWA objective lost its way (``why``): drive with the scenario's
        ``local_planner.fallback_objective`` (default ``ros``) for the rest of the run.

        A goal-heading objective (``pythonrobotics``, ``fox1997``) scores a gap its path takes
        by its obstacle term, which there outweighs the largest heading cost: it turns away
        and flies off, orbits, or creeps at the gap's mouth, and nothing it does next changes
        that balance. ROS dwa_local_planner's critics score distance to the path and progress
        along it, so the same window follows the path through the gap. The switch is for
        good: handing back would return to the balance that failed.

        A robot that lost its way is mostly far off its path, with that path starting
        behind it: the new objective gets a path planned again from where the robot stops
        if it brakes (:meth:`_replan_once`, as for a blocked path), so that it is not drawn
        back to the old one across the obstacles it flew off round.
        """
        name = self._fallback_name()
        if name is None:
            return
        old = self.controller.config.objective
        self.controller = DWAPlanner(config=replace(self.controller.config, objective=name))
        self.rec.recoveries += 1
        self.rec.event(tn, "recovery", f"fallback_objective {name} (the {old} objective {why})")
        if self.path is not None:
            self.t = tn
            self.replan("fallback", self._braking_point())

    def _dwa_alone_planner(self) -> Any | None:
        return self._ladder_behaviour("plan_on_sensed")

    def _ladder_behaviour(self, name: str) -> Any | None:
        """The ladder's behaviour called ``name`` if it applies to this run now, else None."""
        return next((b for b in self.ladder.behaviours if b.name == name and applies(b, self)),
                    None)

    def _plan_for_dwa_alone(self, tn: float) -> None:
        """DWA alone stopped closing on the goal (:meth:`_closing`; a local method, it can be
        trapped or led off where the way round is long): ``plan_on_sensed`` now, outside the
        ladder. When no path is found the count starts again."""
        self._fall_back(tn, "stopped closing on the goal")
        behaviour = self._dwa_alone_planner()
        self.closest = None
        self.t = tn
        override = behaviour.start(self)
        if self.planner is None:
            return  # no path on the sensed map (recorded as replan_failed)
        self.override = override
        self.rec.recoveries += 1
        self.rec.event(tn, "recovery", f"{behaviour.name} (not closing on the goal: "
                       f"{self.nav.stuck_distance:g} m in {self.nav.stuck_time:g} s)")

    def _unstick(self) -> Any | None:
        """The ladder's behaviour for a creeping robot: ``follow_path`` with a global path,
        ``plan_on_sensed`` without one (None when the scenario's ladder has neither)."""
        return self._ladder_behaviour("follow_path" if self.planner is not None
                                      else "plan_on_sensed")

    def _unstick_creeping(self, tn: float) -> None:
        """The robot crept: start :meth:`_unstick`'s behaviour (outside the ladder's turn);
        the progress checker keeps its reference, so the ladder still escalates when that
        gets nowhere."""
        self._fall_back(tn, "crept")
        self.creep.reset()
        self.t = tn
        behaviour = self._unstick()
        self.rec.recoveries += 1
        self.rec.event(tn, "recovery", f"{behaviour.name} (creeping: no faster than "
                                       f"{CREEP_SPEED * self.robot.limits.max_speed:.3g} m/s for "
                                       f"{CREEP_TIME:g} s)")
        self.override = self._clear_first(behaviour.start(self))

    def _retrace_hemmed(self, kind: str) -> bool:
        """A standing robot whose turn or path-following override stopped at once, and that
        cannot turn in place by :data:`HEMMED_TURN` either way, is hemmed in (a rectangle in
        a wedge, or at a wall at an angle): start the ladder's ``retrace`` now, once until
        the robot makes progress again; whether it started."""
        if kind not in HEMMED_BY or self.retraced or not self.nav.recovery:
            return False
        behaviour = self._ladder_behaviour("retrace")
        if behaviour is None or self._turn_clear(HEMMED_TURN) or self._turn_clear(-HEMMED_TURN):
            return False  # no retrace in the ladder, or it can turn: the ladder's rotate helps
        override = behaviour.start(self)  # None where it could turn round (can_spin)
        if override is None:
            return False
        self.retraced = True
        self.rec.recoveries += 1
        self.rec.event(self.t, "recovery", f"retrace ({kind} could not start: hemmed in)")
        self.override = override
        return True

    def _turn_clear(self, angle: float) -> bool:
        """Whether the footprint stays clear of what the robot knows turning in place by
        ``angle`` rad from its heading (poses every 0.01 rad)."""
        steps = max(2, math.ceil(abs(angle) / 0.01) + 1)
        poses = np.repeat(self.pose.as_array()[None, :], steps, axis=0)
        poses[:, 2] += np.linspace(0.0, angle, steps)
        return self._known_clearance(poses) > self.parts.safety_margin

    def _pinned(self) -> bool:
        """Whether the robot stands within :data:`PINNED_CLEARANCE` of an obstacle it knows."""
        return self._known_clearance() < PINNED_CLEARANCE

    def _known_clearance(self, poses: np.ndarray | None = None,
                         robot: RobotModel | None = None) -> float:
        """The least footprint clearance (m) of ``poses`` (default: the robot's pose) from
        the obstacles the robot knows, for ``robot`` (default: its own footprint)."""
        poses = self.pose.as_array()[None, :] if poses is None else poses
        return float(np.min(self.local_obs.clearance(poses, robot or self.robot)))

    def _break_orbit(self, tn: float) -> None:
        """The robot looped round without nearing its sub-goal: turn to face it (outside the
        ladder, which is for a robot that stopped making progress)."""
        self._face_subgoal(tn, "circling: a full loop without nearing the sub-goal")

    def _face_subgoal(self, tn: float, why: str) -> None:
        """Brake and turn to face the sub-goal (:class:`FaceSubgoal`), recorded with ``why``."""
        self.circling.reset()
        self.overshoot_since = None
        self.t = tn
        self.override = self._clear_first(FaceSubgoal().start(self))
        if self.override is not None:
            self.rec.recoveries += 1
            self.rec.event(tn, "recovery", f"face_subgoal ({why})")

    def _overshot(self, t: float) -> bool:
        """Whether the robot drove past the final goal and has not been turning back to it
        for ``OVERSHOOT_TIME`` s up to sim time ``t``.

        Past the goal: it fell behind (more than 90 degrees off the heading), outside the
        goal tolerance, nearer than the turning diameter 2 v / max_yaw_rate, so no turn at
        that speed brings the robot back to it without looping round
        (:func:`~groundnav.control.dwa.pass_speed`'s turning limit for a goal abeam); the
        robot stays past it while it is behind. Not turning back: at the current yaw rate,
        turning the way it turns, facing the goal again would take longer than a full turn
        at max_yaw_rate. A controller rewarded for speed then drives off and loops round at
        a distance; intermediate sub-goals behind are pruned by the sub-goal manager instead.
        """
        lim, v, w = self.robot.limits, self.twist.v, self.twist.omega
        dx, dy = self.goal[0] - self.pose.x, self.goal[1] - self.pose.y
        d = math.hypot(dx, dy)
        c, s = math.cos(self.pose.yaw), math.sin(self.pose.yaw)
        if not (self.mgr.done and dx * c + dy * s < 0.0 and v > 0.0
                and d > self.nav.goal_tolerance):
            self.past_goal = False
        elif d < 2.0 * v / lim.max_yaw_rate:
            self.past_goal = True
        bearing = math.atan2(c * dy - s * dx, dx * c + dy * s)
        turn = abs(bearing) if bearing * w > 0.0 else 2.0 * math.pi - abs(bearing)
        turning_back = turn < abs(w) * 2.0 * math.pi / lim.max_yaw_rate
        if not self.past_goal or turning_back:
            self.overshoot_since = None
            return False
        if self.overshoot_since is None:
            self.overshoot_since = t
        return t - self.overshoot_since >= OVERSHOOT_TIME - 1e-9

    # ------------------------------------------------------------------ RecoveryContext
    def subgoal(self) -> np.ndarray:
        return self.mgr.current()

    def can_spin(self) -> bool:
        """Whether the disc the footprint sweeps turning in place keeps more than
        :data:`PINNED_CLEARANCE` from every obstacle the robot knows."""
        disc = replace(self.robot, shape="circle", radius=self.robot.footprint_radius)
        return self._known_clearance(robot=disc) > max(PINNED_CLEARANCE,
                                                       self.parts.safety_margin)

    def clearance(self, poses: np.ndarray) -> np.ndarray:
        """The footprint's clearance (M,) m at ``poses`` (M, 3) from what the robot knows."""
        return np.asarray(self.local_obs.clearance(np.asarray(poses, dtype=float).reshape(-1, 3),
                                                   self.robot), dtype=float)

    def driven(self) -> tuple[np.ndarray, np.ndarray]:
        return (np.asarray(self.rec.poses, dtype=float).reshape(-1, 3),
                np.asarray(self.rec.twists, dtype=float).reshape(-1, 2))

    def replan(self, why: str, ahead: tuple[float, float] | None = None) -> bool:
        """A new global path (from ``ahead`` when given, :meth:`_replan_once`) adopted; whether
        there was one (never without a global path)."""
        if self.path is None:
            return False
        new = self._replan(why, ahead)
        if new is None:
            return False
        self._adopt(new, self.k + 1)
        return True

    def replan_with_clearance(self, margin: float, halvings: int = 0) -> bool:
        """Plan from the robot preferring ``margin`` m more inflation than the run's planner
        (:class:`~groundnav.planning.factories.PreferClearance`: the run's own margin plus
        ``margin``, halved up to ``halvings`` times and then the plain radius where it closes
        the way) and adopt the path; whether one was adopted (never with the
        D* Lite replanner or a planner without a grid radius)."""
        if self.path is None or self.replanner is not None:
            return False
        base = self.planner
        if isinstance(base, PreferClearance):
            base, margin = base.planner, base.margin + margin
        if not hasattr(base, "robot_radius"):
            return False
        self.plan_work = 0
        wide = PreferClearance(base, margin, halvings=halvings)
        try:
            path, work = plan_from_robot(wide, self.grid, self.xy, self.sc.goal)
        except PlanningError as exc:
            self.rec.event(self.t, "replan_failed", f"with {margin:g} m clearance: {exc}")
            return False
        self.rec.event(self.t, "replan", f"preferring up to {margin:g} m more clearance: new "
                                         f"path of {path.cost:.2f} m ({work} nodes expanded)")
        self._adopt(path, self.k + 1)
        return True

    @property
    def controller_follows_path(self) -> bool:
        return needs_path(self.controller)

    def remaining_path(self) -> np.ndarray:
        """The rest of the global path from the point of it nearest the robot (the goal
        alone without a path)."""
        if self.path is None:
            return self.goal[None]
        return _path_from(self.path.points, self.xy)

    def skip_subgoal(self) -> bool:
        skipped = self.mgr.skip()
        if skipped:
            self.rec.event(self.t, "skip", "skipped the current sub-goal")
        return skipped

    @property
    def global_planning(self) -> bool:
        return self.planner is not None

    def plan_on_sensed(self) -> bool:
        """No global planner and stuck: A* (:func:`controller_path_planner`) on the known map
        with the sensed obstacles stamped in; when a path exists it becomes the global path,
        followed by sub-goals (``navigation.subgoal_mode``) and replanned when blocked, for the
        rest of the run."""
        if self.planner is not None:
            return False
        p, why = self.parts, "no global planner, stuck"
        try:
            live = LiveMap(p.grid if p.grid is not None else known_map(self.sc)[0],
                           p.inflation_radius)
        except MapError as exc:
            self.rec.event(self.t, "replan_failed", f"{why}: no map to plan on: {exc}")
            return False
        live.add(p.unknown[self.active])
        planner = controller_path_planner(self.sc)
        try:
            path, work = plan_from_robot(planner, live.grid, self.xy, self.sc.goal)
        except PlanningError as exc:
            self.rec.event(self.t, "replan_failed", f"{why}: no path on the sensed map: {exc}")
            return False
        self.map, self.planner, self.path, self.follow = live, planner, path, True
        self.mgr = self._subgoal_manager()
        self.last_replan = self.t
        self.rec.replans += 1
        self.rec.global_path(self.k + 1, path.points)
        mode = self.nav.subgoal_mode
        self.rec.event(self.t, "plan", f"{why}: planned a path of {path.cost:.2f} m on the "
                       f"sensed map (A*, {work} nodes expanded); sub-goals ({mode}) follow it "
                       "from now on")
        return True

    def clear_sensed(self) -> int:
        p = self.parts
        idx = np.flatnonzero(self.active)
        if idx.size == 0:
            return 0
        seen = p.sensor.visible(self.xy, p.unknown[idx], obstacle_radius=p.obstacle_radius,
                                occluders=p.world.points, grid=p.file_grid)
        forget = idx[~seen]
        if forget.size:
            self.active[forget] = False
            if self.map is not None:
                self.map = LiveMap(p.grid, p.inflation_radius)
                self.map.add(p.unknown[self.active])
            if self.replanner is not None:
                self.replanner.reset(p.grid, p.unknown[self.active])
            self.local_obs = self._local_obstacles()
            self.rec.event(self.t, "clear", f"forgot {forget.size} sensed obstacle(s) out of "
                                            "view")
        return int(forget.size)


def _path_blocked(inflated: OccupancyGrid, pts: np.ndarray) -> bool:
    """Whether the remaining path crosses a cell the inflated map now blocks."""
    if len(pts) < 2:
        return False
    x, y = _resample(pts, 0.25 * inflated.resolution)
    inside = inflated.in_bounds(*inflated.world_to_cell(x, y))
    x, y = x[inside], y[inside]
    # the robot's own cell may be in the inflation zone: only judge beyond the first cell
    r, c = inflated.world_to_cell(x, y)
    r0, c0 = inflated.world_to_cell(pts[0, 0], pts[0, 1])
    far = (np.abs(r - r0) > 1) | (np.abs(c - c0) > 1)
    return bool(inflated.occupied[r[far], c[far]].any())


def _path_from(points: np.ndarray, xy: tuple[float, float]) -> np.ndarray:
    """A polyline from the point of it nearest ``xy`` to its end."""
    if len(points) < 2:
        return points
    a, ab = points[:-1], np.diff(points, axis=0)
    p = np.asarray(xy, dtype=float)
    t = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab),
                                                                 1e-18), 0.0, 1.0)
    foot = a + t[:, None] * ab
    k = int(np.argmin(np.hypot(*(foot - p).T)))
    return np.vstack([foot[k], points[k + 1:]])


def _resample(pts: np.ndarray, step: float) -> tuple[np.ndarray, np.ndarray]:
    """Points along a polyline (N >= 2, x-y), both ends included, no more than ``step`` apart."""
    seg = np.hypot(*np.diff(pts, axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    d = np.linspace(0.0, s[-1], max(int(np.ceil(s[-1] / step)) + 1, 2))
    return np.interp(d, s, pts[:, 0]), np.interp(d, s, pts[:, 1])


def _remaining_length(points: np.ndarray, xy: tuple[float, float]) -> float:
    """Length of the rest of a path for a robot at ``xy``: to its nearest point on the path,
    then along the path to the end."""
    a, b = points[:-1], points[1:]
    ab = b - a
    p = np.asarray(xy, dtype=float)
    t = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab),
                                                                 1e-18), 0.0, 1.0)
    foot = a + t[:, None] * ab
    d = np.hypot(*(foot - p).T)
    k = int(np.argmin(d))
    seg = np.hypot(*ab.T)
    return float(d[k] + (1.0 - t[k]) * seg[k] + seg[k + 1 :].sum())


def run(scenario: Scenario, record_samples: bool = False, *,
        global_planner: GlobalPlanner | None = None,
        local_planner: LocalPlanner | None = None) -> Trace:
    """Run a scenario (see :class:`Navigator`)."""
    return Navigator(scenario, global_planner=global_planner, local_planner=local_planner,
                     record_samples=record_samples).run()


def simulate(
    start: Pose | tuple[float, float, float],
    goal: tuple[float, float],
    obstacles: np.ndarray | list,
    config: DWAConfig | None = None,
    *,
    obstacle_radius: float = 0.0,
    goal_tolerance: float | None = None,
    max_time: float = 120.0,
    record_samples: bool = False,
) -> Trace:
    """DWA alone from ``start`` to ``goal`` among point ``obstacles`` (no global planner).

    ``config`` defaults to the classic DWAConfig; ``goal_tolerance`` defaults to the robot's
    footprint radius, as in PythonRobotics' demo. The obstacles are all known to DWA. The
    controller is ``DWAPlanner(config)`` itself (with ``goal_radius`` set to the tolerance when
    the config leaves it at 0); the scenario built around it only describes the world, the
    robot and when the run ends.
    """
    from groundnav.scenarios.scenario import validate_dict

    cfg = config or DWAConfig()
    s = start if isinstance(start, Pose) else Pose(*start)
    pts = np.asarray(obstacles, dtype=float).reshape(-1, 2)
    robot, window = cfg.robot_model, cfg.window
    tol = robot.footprint_radius if goal_tolerance is None else goal_tolerance
    lim = robot.limits
    data = {
        "name": "simulate",
        "map": {"obstacles": pts.tolist(), "obstacle_radius": obstacle_radius},
        "start": [s.x, s.y, s.yaw],
        "goal": list(goal),
        "robot": {
            "shape": robot.shape,
            "radius": robot.radius,
            "length": robot.length,
            "width": robot.width,
            "max_speed": lim.max_speed,
            "min_speed": lim.min_speed,
            "max_yaw_rate_deg": math.degrees(lim.max_yaw_rate),
            "max_accel": lim.max_accel,
            "max_delta_yaw_rate_deg": math.degrees(lim.max_delta_yaw_rate),
        },
        "global_planner": {"type": "none"},
        "local_planner": {"dt": window.dt, "predict_time": window.predict_time},
        "navigation": {"follow_global": False, "goal_tolerance": tol,
                       "subgoal_tolerance": tol, "max_time": max_time},
    }
    scenario = validate_dict(data, source="simulate")
    if window.goal_radius == 0:
        cfg = cfg.replace(goal_radius=tol)
    return run(scenario, record_samples, local_planner=DWAPlanner(cfg))
