"""Navigator: the loop that runs a scenario from start to one Outcome.

Each control step (``local_planner.dt`` seconds):

1. the range sensor reveals unknown obstacles (line of sight against the true world); sensed ones
   go to the local planner at once and are stamped into the global map;
2. the global planner replans when the remaining path now crosses an inflated obstacle (and,
   optionally, every ``replan_period`` s, switching only when the new route is shorter by
   ``replan_margin``: hysteresis against flip-flopping between two routes);
3. the sub-goal manager advances (stride / lookahead / final goal only) and skips a sub-goal
   that became occupied;
4. DWA picks a command towards the current sub-goal (or a recovery behaviour overrides it);
5. the robot moves (unicycle model) and the true world checks the swept motion for collision;
6. the run ends when the goal is within ``goal_tolerance`` (reached), on collision, at
   ``max_time`` (timeout), when the recovery ladder is exhausted (stuck) or when no global path
   exists (no_path).

The loop is deterministic: no randomness, no wall-clock in control flow (only step timings are
measured, for the report).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from groundnav.control.dwa import DWAConfig, DWAPlanner, arrive_speed, dwa_config
from groundnav.control.obstacles import GridObstacles, PointObstacles
from groundnav.errors import GoalOccupied, NoPathFound, PlanningError, StartOccupied
from groundnav.geometry import Pose, Twist, point_to_polyline_distance
from groundnav.grid import OccupancyGrid
from groundnav.navigation.recovery import OscillationDetector, ProgressChecker, RecoveryLadder
from groundnav.navigation.subgoals import SubgoalManager
from groundnav.planning import plan
from groundnav.planning.path import Path
from groundnav.robot import RobotModel
from groundnav.scenarios.scenario import Scenario
from groundnav.sim.sensor import RangeSensor
from groundnav.sim.trace import Event, Metrics, Outcome, Trace
from groundnav.sim.world import World

#: Seconds a "rotate" recovery turns in place, and a "back_up" recovery reverses.
ROTATE_TIME = 3.0
BACK_UP_TIME = 1.5


def _bounds(scenario: Scenario, pts: np.ndarray, margin: float) -> tuple[float, ...]:
    """Map bounds: the scenario's, or the extent of everything in it plus ``margin``."""
    if scenario.map.bounds is not None:
        return tuple(scenario.map.bounds)
    s, g = scenario.start, scenario.goal
    allp = np.vstack([pts.reshape(-1, 2), scenario.unknown_points(), [s[:2], g]])
    lo, hi = allp.min(axis=0) - margin, allp.max(axis=0) + margin
    return (float(lo[0]), float(hi[0]), float(lo[1]), float(hi[1]))


def known_map(scenario: Scenario) -> tuple[OccupancyGrid, np.ndarray, OccupancyGrid | None]:
    """What the global planner knows: (grid, known obstacle points, grid loaded from a file).

    A scenario with ``map.file`` gets that file's grid (and no point obstacles); otherwise the
    grid is rasterised from the known points (obstacles, walls, segments) at ``map.resolution``
    within ``map.bounds`` (default: everything in the scenario plus a margin).
    """
    path = scenario.map_path()
    if path is not None:
        from groundnav import maps

        # a ROS YAML carries its own resolution; images and .map files take map.resolution
        res = None if path.suffix.lower() in (".yaml", ".yml") else scenario.map.resolution
        grid = maps.load(path, resolution=res, unknown_free=scenario.map.unknown_free)
        return grid, np.zeros((0, 2)), grid
    known = scenario.known_points()
    margin = 2.0 * scenario.robot.footprint_radius + 2.0 * scenario.map.resolution
    b = _bounds(scenario, known, margin)
    grid = OccupancyGrid.from_points(known[:, 0], known[:, 1], scenario.map.resolution, bounds=b)
    return grid, known, None


@dataclass
class _Override:
    """A recovery behaviour in progress: drive ``twist`` until ``until`` (sim time)."""

    kind: str
    twist: Twist
    until: float


@dataclass
class Navigator:
    """Runs one scenario: ``Navigator(scenario).run() -> Trace``.

    ``record_samples`` keeps every step's sampled trajectories and costs in the trace (for the
    animation's cost-coloured fan); it costs memory, so it is off by default.
    """

    scenario: Scenario
    record_samples: bool = False
    events: list[Event] = field(default_factory=list, init=False)

    def __post_init__(self) -> None:
        sc = self.scenario
        self.config = dwa_config(sc)
        self._initial_plan: Path | None = None
        self.robot: RobotModel = self.config.robot()
        self.dwa = DWAPlanner(self.config)
        self.sensor = RangeSensor(sc.sensor.range)
        self.footprint = self.robot.footprint_radius
        # the global map is inflated by the inscribed radius (ROS costmap convention): a
        # rectangle fits gaps lengthwise that its circumscribed circle would close; DWA and the
        # world check the exact footprint
        self.plan_radius = self.robot.inscribed_radius + float(sc.map.obstacle_radius)
        self.obstacle_radius = float(sc.map.obstacle_radius)
        self.unknown = sc.unknown_points()
        self.grid, self.known, self.file_grid = known_map(sc)
        self.world = World(
            np.vstack([self.known, self.unknown]), self.obstacle_radius, grid=self.file_grid
        )

    # ------------------------------------------------------------------ planning
    def _plan(self, grid: OccupancyGrid, xy: tuple[float, float]) -> Path:
        """Plan with the preferred clearance (footprint + inflation_margin), falling back to the
        footprint alone when the margin closes every route."""
        gp = self.scenario.global_planner
        radius = self.plan_radius
        kwargs = dict(
            planner="dijkstra" if gp.type == "dijkstra" else "astar",
            weight=gp.weight,
            connectivity=gp.connectivity,
            corner_cutting=gp.corner_cutting,
        )
        if gp.inflation_margin > 0:
            try:
                return plan(grid, xy, self.scenario.goal, robot_radius=radius + gp.inflation_margin,
                            **kwargs)
            except (NoPathFound, StartOccupied, GoalOccupied):
                pass
        return plan(grid, xy, self.scenario.goal, robot_radius=radius, **kwargs)

    def _path_blocked(self, inflated: OccupancyGrid, pts: np.ndarray) -> bool:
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

    # ------------------------------------------------------------------ run
    def run(self) -> Trace:
        """Run the scenario to its outcome and return everything recorded."""
        sc, nav = self.scenario, self.scenario.navigation
        dt = self.config.dt
        pose = Pose(*sc.start)
        twist = Twist(0.0, 0.0)
        goal = np.asarray(sc.goal, dtype=float)
        rect = (self.config.robot_length, self.config.robot_width)
        trace = Trace(
            name=sc.name,
            outcome=Outcome.TIMEOUT,
            reason="",
            dt=dt,
            start=tuple(sc.start),
            goal=tuple(sc.goal),
            goal_tolerance=nav.goal_tolerance,
            robot_radius=self.footprint,
            robot_rect=rect if self.robot.shape == "rectangle" else None,
            known_obstacles=self.known,
            unknown_obstacles=self.unknown,
            obstacle_radius=self.obstacle_radius,
            sensor_range=sc.sensor.range,
            # point maps without a global planner are drawn as points, as in the classic demo
            grid=None if (sc.global_planner.type == "none" and self.file_grid is None)
            else self.grid,
        )
        events: list[Event] = []
        sensed = np.full(len(self.unknown), -1, dtype=int)
        counters = {"replans": 0, "recoveries": 0}

        c0 = float(self.world.clearance(pose.as_array()[None], self.robot)[0])
        if c0 <= 0.0:
            return self._finish(
                trace, Outcome.COLLISION,
                f"the start pose ({pose.x:g}, {pose.y:g}) is inside an obstacle "
                f"(footprint clearance {c0:.3f} m)",
                [pose], [twist], [c0], [], events, sensed, counters, None,
            )
        grid = self.grid
        inflate_r = self.plan_radius
        inflated = grid.inflated(inflate_r)
        use_global = sc.global_planner.type != "none"
        path: Path | None = None
        if use_global:
            try:
                path = self._plan(grid, (pose.x, pose.y))
            except NoPathFound as exc:
                return self._finish(trace, Outcome.NO_PATH, str(exc), [pose], [twist], [], [],
                                    events, sensed, counters, None)
            self._initial_plan = path
            trace.global_paths.append((0, path.points.copy()))
            for note in path.notes:
                events.append(Event(0.0, "plan", note))
        follow = nav.follow_global and use_global
        mode = nav.subgoal_mode if follow else "final"
        mgr = SubgoalManager(
            goal=tuple(goal),
            mode=mode,
            stride=nav.waypoint_stride,
            tolerance=nav.subgoal_tolerance,
            lookahead=nav.lookahead,
            path=path.points if (follow and path is not None) else None,
        )
        ref_path = path.points if path is not None else np.vstack([[sc.start[:2]], [goal]])

        progress = ProgressChecker(nav.stuck_distance, nav.stuck_time)
        oscillation = OscillationDetector()
        ladder = RecoveryLadder()
        override: _Override | None = None
        last_replan = 0.0
        stopping = False  # DWA found nothing admissible at the previous step

        poses, twists, clearances, step_ms = [pose], [twist], [c0], []
        local_obs = self._local_obstacles(sensed)
        blocked_cell = self._blocked_fn(inflated)
        max_steps = int(math.ceil(nav.max_time / dt - 1e-9))
        outcome, reason = Outcome.TIMEOUT, f"goal not reached within max_time={nav.max_time:g} s"
        for k in range(max_steps):
            t = k * dt
            t0 = time.perf_counter()
            xy = (pose.x, pose.y)
            # 1. sense
            newly = self._sense(xy, sensed, k)
            if newly.size:
                events.append(Event(t, "sensed", f"{newly.size} unknown obstacle(s) sensed"))
                local_obs = self._local_obstacles(sensed)
                pts = self.unknown[newly]
                grid = grid.with_occupied(*self._in_map(grid, pts).T)
                inflated = grid.inflated(inflate_r)
                blocked_cell = self._blocked_fn(inflated)
            # 2. replan
            if use_global and path is not None:
                why = None
                if newly.size and nav.replan_on_block and self._path_blocked(
                    inflated, np.vstack([[xy], mgr.remaining_path()])
                ):
                    why = "blocked"
                elif nav.replan_period and t - last_replan >= nav.replan_period:
                    why = "periodic"
                if why:
                    ahead = self._braking_point(inflated, xy, pose.yaw, twist.v)
                    new = self._replan(grid, xy, why, path, mgr, t, events, ahead)
                    last_replan = t
                    if new is not None:
                        path = new
                        counters["replans"] += 1
                        trace.global_paths.append((k, path.points.copy()))
                        if follow:
                            mgr.set_path(path.points)
            # 3. sub-goals
            mgr.update(xy, blocked=blocked_cell)
            self._skip_unturnable(mgr, pose, twist, goal)
            sub = mgr.current()
            if float(np.hypot(*(goal - xy))) <= nav.goal_tolerance:
                outcome, reason = Outcome.REACHED, "goal reached"
                break
            # 4. command
            evaluation = None
            if override is not None and t >= override.until:
                override = None
            if override is not None:
                cmd = self._limited(twist, override.twist)
                if not self._can_stop_safely(pose, cmd, local_obs):
                    flipped = Twist(-override.twist.v, -override.twist.omega)
                    alt = self._limited(twist, flipped)
                    if override.kind == "rotate" and self._can_stop_safely(pose, alt, local_obs):
                        override.twist, cmd = flipped, alt
                    else:
                        events.append(Event(t, "recovery", f"{override.kind} stopped: it would "
                                                           "hit a known obstacle"))
                        override = None
                        cmd = self._limited(twist, Twist(0.0, 0.0))
            else:
                final = bool(np.allclose(sub, goal))
                cmd, evaluation = self.dwa.command(
                    pose, twist, tuple(sub), local_obs, path=mgr.remaining_path(),
                    stop_at_goal=final,
                )
                if evaluation.stopped and not stopping:
                    events.append(Event(t, "dwa_stop", evaluation.reason))
                stopping = evaluation.stopped
            # 5. move and check
            new_pose = self.robot.step(pose, cmd, dt)
            clear = float(self.world.motion_clearance(pose, cmd, dt, self.robot))
            step_ms.append((time.perf_counter() - t0) * 1e3)
            pose, twist = new_pose, cmd
            poses.append(pose)
            twists.append(cmd)
            clearances.append(clear)
            trace.subgoals = np.vstack([trace.subgoals, sub[None]])
            trace.subgoal_queue.append(mgr.queue().copy())
            trace.predicted.append(
                evaluation.trajectories[evaluation.chosen] if evaluation is not None
                else np.asarray([pose.as_array()])
            )
            if self.record_samples:
                trace.samples.append(
                    (evaluation.trajectories, evaluation.cost) if evaluation is not None else None
                )
            if clear <= 0.0:
                outcome = Outcome.COLLISION
                reason = (f"collision at t={t + dt:.1f} s near ({pose.x:.2f}, {pose.y:.2f}) "
                          f"(footprint clearance {clear:.3f} m)")
                if stopping:
                    reason += "; DWA had no admissible trajectory and was braking"
                break
            # 6. progress and recovery
            tn = t + dt
            if override is None:
                osc = oscillation.update(tn, (pose.x, pose.y), cmd.v, cmd.omega)
                no_progress = progress.stuck((pose.x, pose.y), tn)
                if progress.progressed:
                    ladder.reset()
                if no_progress or osc:
                    if not nav.recovery:
                        outcome = Outcome.STUCK
                        reason = (f"no progress of {nav.stuck_distance:g} m in "
                                  f"{nav.stuck_time:g} s (recovery disabled)")
                        break
                    behaviour = ladder.next()
                    if behaviour is None:
                        outcome = Outcome.STUCK
                        reason = (f"no progress of {nav.stuck_distance:g} m in "
                                  f"{nav.stuck_time:g} s after every recovery "
                                  f"({', '.join(ladder.behaviours)})"
                                  + (" (oscillating)" if osc else ""))
                        break
                    counters["recoveries"] += 1
                    events.append(Event(tn, "recovery", behaviour + (" (oscillation)" if osc
                                                                       else " (no progress)")))
                    override = self._recover(behaviour, grid, pose, path, mgr, tn, events,
                                             counters, trace, k, follow)
                    if isinstance(override, Path):
                        path = override
                        override = None
                    progress.reset((pose.x, pose.y), tn)
                    oscillation.reset()
        else:
            if float(np.hypot(*(goal - (pose.x, pose.y)))) <= nav.goal_tolerance:
                outcome, reason = Outcome.REACHED, "goal reached"
        trace.events = events
        return self._finish(trace, outcome, reason, poses, twists, clearances, step_ms, events,
                            sensed, counters, ref_path, mgr)

    # ------------------------------------------------------------------ helpers
    def _in_map(self, grid: OccupancyGrid, pts: np.ndarray) -> np.ndarray:
        """The points that fall inside the grid."""
        r, c = grid.world_to_cell(pts[:, 0], pts[:, 1])
        return pts[grid.in_bounds(r, c)]

    def _blocked_fn(self, inflated: OccupancyGrid) -> Callable[[float, float], bool]:
        """Whether a world point lies in a blocked cell of ``inflated`` (for skipping
        sub-goals)."""

        def blocked(x: float, y: float) -> bool:
            r, c = inflated.world_to_cell(x, y)
            return bool(inflated.in_bounds(r, c) and inflated.occupied[r, c])

        return blocked

    def _sense(self, xy: tuple[float, float], sensed: np.ndarray, k: int) -> np.ndarray:
        """Indices of unknown obstacles seen for the first time at step ``k``."""
        todo = np.flatnonzero(sensed < 0)
        if todo.size == 0:
            return todo
        seen = self.sensor.visible(
            xy,
            self.unknown[todo],
            obstacle_radius=self.obstacle_radius,
            occluders=self.world.points,
            grid=self.file_grid,
        )
        new = todo[seen]
        sensed[new] = k
        return new

    def _local_obstacles(self, sensed: np.ndarray) -> PointObstacles | GridObstacles:
        """What DWA knows: the known map plus every unknown obstacle sensed so far."""
        seen = self.unknown[sensed >= 0]
        if self.file_grid is not None:
            g = self.file_grid
            if len(seen):
                g = g.with_occupied(*self._in_map(g, seen).T)
            return GridObstacles(g)
        return PointObstacles(np.vstack([self.known, seen]), radius=self.obstacle_radius)

    def _replan(
        self,
        grid: OccupancyGrid,
        xy: tuple[float, float],
        why: str,
        old: Path,
        mgr: SubgoalManager,
        t: float,
        events: list[Event],
        ahead: tuple[float, float] | None = None,
    ) -> Path | None:
        """A new global path from ``xy``, or None to keep the old one.

        A moving robot cannot stop where it is: the search starts from ``ahead``, the point it
        reaches while braking straight ahead (:meth:`_braking_point`), and the path is prefixed
        with the robot's position. Among near-equal routes this picks the one
        that continues the robot's motion instead of one that turns it around.
        When the old path is blocked the new one is taken whatever its cost; a periodic replan
        switches only when the new route is shorter than the rest of the old one by
        ``replan_margin`` (a fraction), so two near-equal routes do not alternate.
        """
        new = None
        if ahead is not None:
            try:
                tail = self._plan(grid, ahead)
                prefix = np.asarray([xy], dtype=float)
                r, c = grid.world_to_cell(xy[0], xy[1])
                new = replace(
                    tail,
                    points=np.vstack([prefix, tail.points]),
                    cells=np.vstack([[[int(r), int(c)]], tail.cells]),
                    cost=tail.cost + math.hypot(ahead[0] - xy[0], ahead[1] - xy[1]),
                )
            except PlanningError:
                new = None
        if new is None:
            try:
                new = self._plan(grid, xy)
            except PlanningError as exc:
                events.append(Event(t, "replan_failed", f"{why}: {exc}"))
                return None
        if why == "periodic":
            old_cost = _remaining_length(old.points, xy)
            margin = self.scenario.navigation.replan_margin
            if new.cost >= (1.0 - margin) * old_cost - grid.resolution:
                return None
        events.append(Event(t, "replan", f"{why}: new path of {new.cost:.2f} m"))
        return new

    def _skip_unturnable(self, mgr: SubgoalManager, pose: Pose, twist: Twist,
                         goal: np.ndarray) -> None:
        """Pass intermediate sub-goals the robot cannot turn into at its current speed.

        A sub-goal inside the robot's turning circle (arrive_speed's turning limit below the
        current speed) would make DWA orbit it; the robot aims at the next one instead. The
        final goal is never skipped (DWA slows down for it).
        """
        state = pose.as_array()
        c = self.config
        for _ in range(3):
            sub = mgr.current()
            if mgr.done or np.allclose(sub, goal) or twist.v <= 0.1 * c.max_speed:
                return
            if arrive_speed(state, sub, c.max_speed, 1e9, c.max_yaw_rate) >= abs(twist.v):
                return
            mgr.skip_passed()

    def _braking_point(
        self, inflated: OccupancyGrid, xy: tuple[float, float], yaw: float, v: float
    ) -> tuple[float, float] | None:
        """Where the robot stops if it brakes now, when that is at least half a cell away and
        the straight stretch there is free in the inflated map; else None."""
        if v <= 0:
            return None
        d = min(v**2 / (2.0 * self.config.max_accel), 3.0)
        if d < 0.5 * inflated.resolution:
            return None
        ahead = (xy[0] + d * math.cos(yaw), xy[1] + d * math.sin(yaw))
        xs, ys = _resample(np.array([xy, ahead], dtype=float), 0.25 * inflated.resolution)
        r, c = inflated.world_to_cell(xs[1:], ys[1:])
        if not np.all(inflated.in_bounds(r, c)) or inflated.occupied[r, c].any():
            return None
        return ahead

    def _can_stop_safely(
        self, pose: Pose, cmd: Twist, obstacles: PointObstacles | GridObstacles
    ) -> bool:
        """Whether driving ``cmd`` for one step and then braking to a stop within the
        acceleration limits keeps the footprint clear of the obstacles the robot knows.

        Recovery behaviours (rotate, back up) bypass DWA, so they get this check instead: a
        rectangle turning in place sweeps its corners, a robot backing up cannot see behind.
        """
        c = self.config
        margin = max(float(getattr(c, "safety_margin", 0.0)), 0.0)
        p, tw, poses = pose, cmd, []
        for _ in range(200):
            poses.append(self.world.motion_poses(p, tw, c.dt, self.robot))
            p = self.robot.step(p, tw, c.dt)
            if tw.v == 0.0 and tw.omega == 0.0:
                break
            tw = self._limited(tw, Twist(0.0, 0.0))
        clear = obstacles.clearance(np.vstack(poses), self.robot)
        return bool(clear.min() > margin)

    def _limited(self, twist: Twist, target: Twist) -> Twist:
        """Move ``twist`` towards ``target`` within one step of the acceleration limits."""
        c = self.config
        dv = c.max_accel * c.dt
        dw = c.max_delta_yaw_rate * c.dt
        v = float(np.clip(target.v, twist.v - dv, twist.v + dv))
        w = float(np.clip(target.omega, twist.omega - dw, twist.omega + dw))
        return Twist(v, w)

    def _recover(
        self,
        behaviour: str,
        grid: OccupancyGrid,
        pose: Pose,
        path: Path | None,
        mgr: SubgoalManager,
        t: float,
        events: list[Event],
        counters: dict[str, int],
        trace: Trace,
        k: int,
        follow: bool,
    ) -> _Override | Path | None:
        """Start a recovery behaviour: an override twist, a new Path (replan), or None."""
        c = self.config
        if behaviour == "replan" and path is not None:
            new = self._replan(grid, (pose.x, pose.y), "recovery", path, mgr, t, events)
            if new is not None:
                counters["replans"] += 1
                trace.global_paths.append((k + 1, new.points.copy()))
                if follow:
                    mgr.set_path(new.points)
                return new
            return None
        if behaviour == "rotate":
            sub = mgr.current()
            bearing = math.atan2(sub[1] - pose.y, sub[0] - pose.x) - pose.yaw
            sign = 1.0 if math.sin(bearing) >= 0 else -1.0
            return _Override("rotate", Twist(0.0, sign * c.max_yaw_rate), t + ROTATE_TIME)
        if behaviour == "back_up" and c.min_speed < 0:
            return _Override("back_up", Twist(max(c.min_speed, -0.3), 0.0), t + BACK_UP_TIME)
        if behaviour == "skip_subgoal":
            if mgr.skip():
                events.append(Event(t, "skip", "skipped the current sub-goal"))
        return None

    def _finish(
        self,
        trace: Trace,
        outcome: Outcome,
        reason: str,
        poses: list[Pose],
        twists: list[Twist],
        clearances: list[float],
        step_ms: list[float],
        events: list[Event],
        sensed: np.ndarray,
        counters: dict[str, int],
        ref_path: np.ndarray | None,
        mgr: SubgoalManager | None = None,
    ) -> Trace:
        """Fill the trace's arrays and metrics at the end of a run."""
        plan0 = self._initial_plan
        poses_a = np.array([p.as_array() for p in poses], dtype=float)
        twists_a = np.array([(tw.v, tw.omega) for tw in twists], dtype=float)
        n = len(poses_a)
        trace.times = np.arange(n) * trace.dt
        trace.poses = poses_a
        trace.twists = twists_a
        trace.clearances = np.asarray(clearances, dtype=float)
        trace.step_ms = np.asarray(step_ms, dtype=float)
        trace.unknown_sensed_step = sensed
        trace.events = events
        trace.outcome = outcome
        trace.reason = reason
        xy = poses_a[:, :2]
        length = float(np.hypot(*np.diff(xy, axis=0).T).sum()) if n > 1 else 0.0
        dev = 0.0
        if ref_path is not None and len(ref_path) >= 2:
            dev = float(point_to_polyline_distance(xy, ref_path).max())
        trace.metrics = Metrics(
            outcome=outcome.value,
            time=round(float((n - 1) * trace.dt), 6),
            steps=n - 1,
            path_length=round(length, 6),
            min_clearance=round(float(trace.clearances.min()), 6) if len(clearances) else 0.0,
            collisions=int(outcome == Outcome.COLLISION),
            mean_step_ms=round(float(np.mean(step_ms)), 4) if step_ms else 0.0,
            replans=counters["replans"],
            recoveries=counters["recoveries"],
            subgoals_reached=int(mgr.reached + mgr.passed) if mgr is not None else 0,
            sensed_unknown=int((sensed >= 0).sum()),
            max_path_deviation=round(dev, 6),
            plan_cost=None if plan0 is None else round(float(plan0.cost), 6),
            plan_expanded=None if plan0 is None else int(plan0.expanded),
            reason=reason,
        )
        return trace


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


def run(scenario: Scenario, record_samples: bool = False) -> Trace:
    """Run a scenario (see :class:`Navigator`)."""
    return Navigator(scenario, record_samples=record_samples).run()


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
    footprint radius, as in PythonRobotics' demo. The obstacles are all known to DWA.
    """
    cfg = config or DWAConfig()
    s = start if isinstance(start, Pose) else Pose(*start)
    pts = np.asarray(obstacles, dtype=float).reshape(-1, 2)
    named = {
        "max_speed", "min_speed", "max_yaw_rate", "max_accel", "max_delta_yaw_rate",
        "v_resolution", "yaw_rate_resolution", "dt", "predict_time", "to_goal_cost_gain",
        "speed_cost_gain", "obstacle_cost_gain", "robot_type", "robot_radius", "robot_length",
        "robot_width", "objective", "goal_radius",
    }
    defaults = DWAConfig()
    params = {
        k: getattr(cfg, k)
        for k in DWAConfig.__dataclass_fields__
        if k not in named and getattr(cfg, k) != getattr(defaults, k)
    }
    tol = cfg.robot().footprint_radius if goal_tolerance is None else goal_tolerance
    data = {
        "name": "simulate",
        "map": {"obstacles": pts.tolist(), "obstacle_radius": obstacle_radius},
        "start": [s.x, s.y, s.yaw],
        "goal": list(goal),
        "robot": {
            "shape": cfg.robot_type,
            "radius": cfg.robot_radius,
            "length": cfg.robot_length,
            "width": cfg.robot_width,
            "max_speed": cfg.max_speed,
            "min_speed": cfg.min_speed,
            "max_yaw_rate_deg": math.degrees(cfg.max_yaw_rate),
            "max_accel": cfg.max_accel,
            "max_delta_yaw_rate_deg": math.degrees(cfg.max_delta_yaw_rate),
        },
        "global_planner": {"type": "none"},
        "local_planner": {
            "objective": cfg.objective,
            "v_resolution": cfg.v_resolution,
            "yaw_rate_resolution_deg": math.degrees(cfg.yaw_rate_resolution),
            "dt": cfg.dt,
            "predict_time": cfg.predict_time,
            "to_goal_cost_gain": cfg.to_goal_cost_gain,
            "speed_cost_gain": cfg.speed_cost_gain,
            "obstacle_cost_gain": cfg.obstacle_cost_gain,
            "params": params,
        },
        "navigation": {"follow_global": False, "goal_tolerance": tol,
                       "subgoal_tolerance": tol, "max_time": max_time},
    }
    from groundnav.scenarios.scenario import validate_dict

    return run(validate_dict(data, source="simulate"), record_samples=record_samples)
