"""Scenario -> the parts of a navigation stack, through the registries.

:func:`build` turns a validated :class:`~groundnav.scenarios.scenario.Scenario` into
:class:`Parts`: the robot model, what the global planner knows (a grid, and the known obstacle
points), the true world, the range sensor, the global planner (``global_planner.type``, or
none), the local planner (``local_planner.type``) and the recovery behaviours
(``navigation.recovery_behaviours``). Parts passed in explicitly replace the scenario's, so any
object satisfying :class:`~groundnav.planning.GlobalPlanner` or
:class:`~groundnav.control.LocalPlanner` can drive a scenario.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from groundnav.control import LocalPlanner, make_controller
from groundnav.grid import OccupancyGrid
from groundnav.navigation.recovery import default_behaviours
from groundnav.planning import GlobalPlanner, make_planner
from groundnav.planning.factories import PreferClearance, planning_radius
from groundnav.planning.planners import AStar, Dijkstra
from groundnav.robot import RobotModel
from groundnav.scenarios.scenario import Scenario
from groundnav.sim.movers import Movers
from groundnav.sim.sensor import RangeSensor
from groundnav.sim.world import World


@dataclass(frozen=True)
class Parts:
    """Everything one run is made of (see :func:`build`).

    Attributes
    ----------
    robot : RobotModel
        Footprint and kinematic limits (m, m/s, rad/s, m/s^2, rad/s^2).
    grid : OccupancyGrid or None
        The global map the run starts with (sensed obstacles are stamped into a copy); None
        when nothing needs one (no global planner and no map file), so a local-planner-only
        run over a huge area allocates no grid.
    known : ndarray, shape (N, 2)
        Obstacle points known to the planners (m); empty for file maps.
    file_grid : OccupancyGrid or None
        The map loaded from ``map.file`` (also part of the true world), if any.
    unknown : ndarray, shape (M, 2)
        Obstacle points only the true world holds; the sensor reveals them.
    obstacle_radius : float
        Radius (m) of every point obstacle.
    world : World
        The true world, the simulator's independent collision check.
    sensor : RangeSensor
        What reveals unknown obstacles.
    global_planner : GlobalPlanner or None
        None: the local planner drives straight for the goal.
    local_planner : LocalPlanner
        The controller.
    behaviours : tuple
        The recovery ladder, in escalation order.
    inflation_radius : float
        Radius (m) the global map is inflated by when the navigator checks the path is blocked.
    dt : float
        Control and simulation period (s).
    safety_margin : float
        Clearance (m) recovery manoeuvres keep from known obstacles.
    path_for_controller : bool
        True when the scenario names no global planner but the controller declares
        ``needs_path``: ``global_planner`` is then :func:`controller_path_planner`'s, the
        navigator hands its path to the controller only (sub-goals stay the final goal).
    movers : Movers or None
        The moving discs (``moving_obstacles``), also in ``world``; None when there are none.
    speed_limit : float or None
        The top speed (m/s, either way) :func:`sensor_speed_limit` set for the robot, the
        controller and the recoveries; None when the robot's own limits were kept.
    """

    robot: RobotModel
    grid: OccupancyGrid | None
    known: np.ndarray
    file_grid: OccupancyGrid | None
    unknown: np.ndarray
    obstacle_radius: float
    world: World
    sensor: RangeSensor
    global_planner: GlobalPlanner | None
    local_planner: LocalPlanner
    behaviours: tuple[Any, ...]
    inflation_radius: float
    dt: float
    safety_margin: float
    path_for_controller: bool = False
    movers: Movers | None = None
    speed_limit: float | None = None


def map_bounds(scenario: Scenario, pts: np.ndarray, margin: float) -> tuple[float, ...]:
    """Map bounds: the scenario's, or the extent of everything in it plus ``margin`` (m).

    Parameters
    ----------
    scenario : Scenario
        Supplies ``map.bounds``, the start, goal and unknown obstacles.
    pts : numpy.ndarray
        (N, 2) known obstacle points in m.
    margin : float
        Extra room in m on every side when the bounds are derived.

    Returns
    -------
    tuple of float
        (xmin, xmax, ymin, ymax) in m.

    Examples
    --------
    >>> from groundnav.scenarios.scenario import validate_dict
    >>> sc = validate_dict({"start": [0, 0], "goal": [3, 1]})
    >>> map_bounds(sc, np.zeros((0, 2)), 1.0)
    (-1.0, 4.0, -1.0, 2.0)
    """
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

    Raises
    ------
    MapError
        If ``map.file`` cannot be loaded or the rasterised grid would be too large.

    Examples
    --------
    >>> from groundnav.scenarios.scenario import get_scenario
    >>> grid, known, file_grid = known_map(get_scenario("subgoal-12x12"))
    >>> grid, known.shape, file_grid
    (OccupancyGrid(13x13 cells, resolution=1 m, origin=(-0.5, -0.5), occupied=49), (53, 2), None)
    """
    path = scenario.map_path()
    if path is not None:
        from groundnav import maps

        # a ROS YAML carries its own resolution; images and .map files take map.resolution
        res = None if path.suffix.lower() in (".yaml", ".yml") else scenario.map.resolution
        grid = maps.load(path, resolution=res, unknown_free=scenario.map.unknown_free,
                         ignore_yaw=scenario.map.ignore_yaw)
        return grid, np.zeros((0, 2)), grid
    known = scenario.known_points()
    margin = 2.0 * scenario.robot.footprint_radius + 2.0 * scenario.map.resolution
    b = map_bounds(scenario, known, margin)
    grid = OccupancyGrid.from_points(known[:, 0], known[:, 1], scenario.map.resolution, bounds=b)
    return grid, known, None


def _safety_margin(local_planner: Any) -> float:
    """The clearance the controller keeps (its config's ``safety_margin``), else 0."""
    config = getattr(local_planner, "config", None)
    return max(float(getattr(config, "safety_margin", 0.0)), 0.0)


def needs_path(local_planner: Any) -> bool:
    """Whether a controller declares (class attribute ``needs_path = True``) that it follows a
    path and cannot drive without one (Regulated Pure Pursuit; DWA does not)."""
    return getattr(local_planner, "needs_path", False) is True


def controller_path_planner(scenario: Scenario) -> PreferClearance:
    """The planner of the path a path-following controller gets when the scenario names no
    global planner: A* on the known map (the sensed obstacles are stamped in during the run),
    inflated by :func:`~groundnav.planning.factories.planning_radius` and preferring one cell
    diagonal more (point obstacles lie anywhere in their cell), plus
    ``global_planner.inflation_margin``.

    Examples
    --------
    >>> from groundnav.scenarios.scenario import get_scenario
    >>> controller_path_planner(get_scenario("dwa-field")).planner
    AStar(connectivity=8, corner_cutting=False, robot_radius=1.0, weight=1.0)
    """
    gp = scenario.global_planner
    base = AStar(robot_radius=planning_radius(scenario), connectivity=gp.connectivity,
                 corner_cutting=gp.corner_cutting)
    return PreferClearance(base, gp.inflation_margin, cell_diagonals=1.0)


def sensor_speed_limit(scenario: Scenario) -> float | None:
    """The top speed (m/s, forwards and backwards) at which the robot can stop for any obstacle
    its sensor reveals, or None when ``navigation.sensor_speed_limit`` is off or the robot's
    own ``max_speed`` and ``min_speed`` are within it.

    An obstacle point is first sensed at up to ``sensor.range`` from the robot's centre, and,
    sensed once per step, up to one step's travel ``v dt`` nearer; its surface is
    ``map.obstacle_radius`` nearer still and the footprint reaches ``footprint_radius`` out.
    That leaves ``d = range - obstacle_radius - footprint_radius`` for one step at ``v`` and
    braking at ``robot.max_accel`` in steps of ``dt`` (at most ``v^2 / 2a - v dt / 2 +
    a dt^2 / 8``), so ``v^2 / 2a + v dt / 2 <= d - a dt^2 / 8``. Faster than that, the robot
    drives into what it cannot see yet (the assured-clear-distance rule of driving);
    obstacles hidden behind others, and moving ones, are not covered. The scenario's
    validation refuses ``d <= 0`` when the limit is on.
    """
    if not scenario.navigation.sensor_speed_limit:
        return None
    robot = scenario.robot
    room = float(scenario.sensor.range) - float(scenario.map.obstacle_radius) - (
        robot.footprint_radius)
    a, dt = float(robot.max_accel), float(scenario.local_planner.dt)
    room -= a * dt * dt / 8.0
    limit = math.sqrt((0.5 * a * dt) ** 2 + 2.0 * a * room) - 0.5 * a * dt
    if robot.max_speed <= limit and -robot.min_speed <= limit:
        return None
    return limit


def build(
    scenario: Scenario,
    *,
    global_planner: GlobalPlanner | None = None,
    local_planner: LocalPlanner | None = None,
) -> Parts:
    """The parts ``scenario`` describes, with ``global_planner`` / ``local_planner`` (when
    given) in place of the registered ones its ``type`` fields name.

    Parameters
    ----------
    scenario : Scenario
        The validated scenario.
    global_planner : GlobalPlanner or None
        Replaces ``global_planner.type`` when given.
    local_planner : LocalPlanner or None
        Replaces ``local_planner.type`` when given.

    Returns
    -------
    Parts

    Raises
    ------
    ConfigError
        When a named part is not registered or its settings are invalid.
    MapError
        When ``map.file`` cannot be loaded.

    Examples
    --------
    >>> from groundnav.scenarios.scenario import get_scenario
    >>> parts = build(get_scenario("subgoal-12x12"))
    >>> parts.global_planner, parts.dt, parts.inflation_radius
    (Dijkstra(connectivity=8, corner_cutting=False, robot_radius=0.5), 0.1, 0.5)
    """
    limit = sensor_speed_limit(scenario)
    if limit is not None:
        top = min(scenario.robot.max_speed, limit)
        scenario = scenario.with_overrides({
            "robot.max_speed": top,
            "robot.min_speed": min(max(scenario.robot.min_speed, -limit), top)})
    lp = local_planner if local_planner is not None else make_controller(
        scenario.local_planner.type, scenario)
    gp = global_planner
    if gp is None and scenario.global_planner.type != "none":
        gp = make_planner(scenario.global_planner.type, scenario)
    for_controller = gp is None and needs_path(lp)
    if for_controller:
        gp = controller_path_planner(scenario)
    elif needs_path(lp) and global_planner is None and isinstance(gp, (AStar, Dijkstra)):
        # a path follower drives along the path itself: prefer a cell diagonal of room for
        # obstacles anywhere in their cells, as for map files (planning.factories)
        gp = PreferClearance(gp, 0.0, cell_diagonals=1.0)
    behaviours = default_behaviours(scenario.navigation.recovery_behaviours, scenario)
    if gp is not None or scenario.map_path() is not None:
        grid, known, file_grid = known_map(scenario)
    else:
        grid, known, file_grid = None, scenario.known_points(), None
    unknown = scenario.unknown_points()
    radius = float(scenario.map.obstacle_radius)
    movers = Movers.from_scenario(scenario) if scenario.moving_obstacles else None
    world = World(np.vstack([known, unknown]), radius, grid=file_grid, movers=movers)
    return Parts(
        robot=scenario.robot.model(),
        grid=grid,
        known=known,
        file_grid=file_grid,
        unknown=unknown,
        obstacle_radius=radius,
        world=world,
        sensor=RangeSensor(scenario.sensor.range),
        global_planner=gp,
        local_planner=lp,
        behaviours=behaviours,
        inflation_radius=planning_radius(scenario),
        dt=scenario.local_planner.dt,
        safety_margin=_safety_margin(lp),
        path_for_controller=for_controller,
        movers=movers,
        speed_limit=limit,
    )
