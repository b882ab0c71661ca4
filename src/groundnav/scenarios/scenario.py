"""Scenario: a validated description of a navigation task, loaded from YAML.

The schema is pydantic v2 with ``extra="forbid"`` and ``allow_inf_nan=False`` so a typo or a NaN
fails at load time with the key (and, for files, the line) named. Angles in files are degrees
where the key says ``_deg``; everything else is SI.

Every number also has a physical range (stated in its field's description): values far outside
what a ground robot can do (``max_speed: 1e300``) would otherwise be accepted and make a run time
out or overflow deep inside, so they are refused at load time. Files are read by
:func:`groundnav.yamlsafe.load` (size, depth and alias limits); every error is one line.
"""

from __future__ import annotations

import math
import re
from importlib import resources
from pathlib import Path as FsPath
from typing import Annotated, Any, Literal

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from groundnav import yamlsafe
from groundnav.errors import ConfigError, short_repr
from groundnav.limits import (
    MAX_ACCEL,
    MAX_COORD,
    MAX_DISTANCE,
    MAX_GAIN,
    MAX_SIZE,
    MAX_SPEED,
    MAX_TIME,
    MAX_WEIGHT,
    MAX_YAW_ACCEL_DEG,
    MAX_YAW_RATE_DEG,
)
from groundnav.registry import (
    CONTROLLERS,
    DEFAULT_RECOVERIES,
    OBJECTIVES,
    PLANNERS,
    RECOVERIES,
    Registry,
)
from groundnav.robot import SHAPES, KinematicLimits, RobotModel

_STRICT = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True)

#: Most points sampled along map segments and border walls (one per ``map.resolution``).
MAX_SEGMENT_POINTS = 10_000_000

Coord = Annotated[float, Field(ge=-MAX_COORD, le=MAX_COORD)]
XY = tuple[Coord, Coord]


def _at_most(name: str, value: float, limit: float, unit: str) -> float:
    """``value`` or ValueError (pydantic names the field) when it exceeds ``limit``."""
    if value > limit:
        raise ValueError(f"{name} must be <= {limit:g} {unit}, got {value!r}")
    return value


def _one_of(value: str, names: list[str] | tuple[str, ...]) -> str:
    """``value`` if it is one of ``names`` (the registries are the one source of truth)."""
    if value not in names:
        raise ValueError(f"must be one of {sorted(names)}, got {value!r}")
    return value


def _registered(value: str, registry: Registry, *extra: str) -> str:
    if value in extra or value in registry:
        return value
    return _one_of(value, [*registry.names(), *extra])


class MapSpec(BaseModel):
    """The map the global planner knows: a file, or bounds + obstacle points (+ border walls)."""

    model_config = _STRICT

    file: str | None = Field(None, min_length=1, max_length=4096,
                             description="map file (ROS YAML, MovingAI .map, image)")
    bounds: tuple[Coord, Coord, Coord, Coord] | None = Field(
        None, description="[xmin, xmax, ymin, ymax] in m, each within +-1e6 m")
    resolution: float = Field(1.0, ge=1e-4, le=MAX_DISTANCE,
                              description="m/cell, 1e-4 (0.1 mm) .. 1000")
    walls: bool = False
    obstacles: list[XY] = Field(default_factory=list, description="[x, y] points within +-1e6 m")
    segments: list[tuple[Coord, Coord, Coord, Coord]] = Field(
        default_factory=list, description="[x0, y0, x1, y1] walls within +-1e6 m")
    obstacle_radius: float = Field(0.0, ge=0, le=MAX_DISTANCE, description="m, 0 .. 1000")
    unknown_free: bool = False
    ignore_yaw: bool = False

    @model_validator(mode="after")
    def _bounds_ok(self) -> MapSpec:
        from groundnav.grid import MAX_CELLS

        res = self.resolution
        if self.bounds is not None:
            xmin, xmax, ymin, ymax = self.bounds
            if xmax <= xmin or ymax <= ymin:
                raise ValueError(f"bounds must be [xmin, xmax, ymin, ymax] with min < max, "
                                 f"got {list(self.bounds)}")
            cells = ((xmax - xmin) / res + 1) * ((ymax - ymin) / res + 1)
            if cells > MAX_CELLS:
                raise ValueError(
                    f"bounds {list(self.bounds)} at resolution {res:g} m give ~{cells:.3g} cells;"
                    f" at most {MAX_CELLS:,} (grid.MAX_CELLS) are allowed: coarsen the resolution"
                )
            for name, pts in (("obstacles", self.obstacles), ("segments", self.segments)):
                xy = np.asarray(pts, dtype=float).reshape(-1, 2)
                out = ((xy[:, 0] < xmin) | (xy[:, 0] > xmax) | (xy[:, 1] < ymin)
                       | (xy[:, 1] > ymax))
                if out.any():
                    i = int(np.argmax(out))
                    k = i if name == "obstacles" else i // 2
                    raise ValueError(
                        f"{name}[{k}] {list(pts[k])} lies outside bounds {list(self.bounds)}"
                    )
        if self.walls and self.bounds is None and self.file is None:
            raise ValueError("walls: true needs bounds")
        if self.file is not None and "\0" in self.file:
            raise ValueError(f"file must not contain a NUL byte, got {short_repr(self.file)}")
        samples = sum(math.hypot(x1 - x0, y1 - y0) / res for x0, y0, x1, y1 in self.segments)
        if samples > MAX_SEGMENT_POINTS:
            raise ValueError(
                f"segments sampled every resolution ({res:g} m) give ~{samples:.3g} points; at "
                f"most {MAX_SEGMENT_POINTS:,} are allowed: coarsen the resolution"
            )
        return self


class RobotSpec(BaseModel):
    """The physical robot: footprint and kinematic limits (DWA's window uses the same limits).

    Ranges: sizes (radius, length, width) up to 100 m; speeds within +-100 m/s; yaw rate up to
    3600 deg/s; linear acceleration up to 1000 m/s^2; yaw acceleration up to 36000 deg/s^2.
    """

    model_config = _STRICT

    shape: str = "circle"
    radius: float = Field(0.5, gt=0)
    length: float = Field(1.2, gt=0, le=MAX_SIZE, description="m, up to 100")
    width: float = Field(0.5, gt=0, le=MAX_SIZE, description="m, up to 100")
    max_speed: float = Field(1.0, gt=0, le=MAX_SPEED, description="m/s, up to 100")
    min_speed: float = Field(-0.5, ge=-MAX_SPEED, le=MAX_SPEED, description="m/s, +-100")
    max_yaw_rate_deg: float = Field(40.0, gt=0, le=MAX_YAW_RATE_DEG,
                                    description="deg/s, up to 3600")
    max_accel: float = Field(0.2, gt=0, le=MAX_ACCEL, description="m/s^2, up to 1000")
    max_delta_yaw_rate_deg: float = Field(40.0, gt=0, le=MAX_YAW_ACCEL_DEG,
                                          description="deg/s^2, up to 36000")

    @field_validator("radius")
    @classmethod
    def _radius_range(cls, v: float) -> float:
        return _at_most("radius", v, MAX_SIZE, "m")

    @field_validator("shape")
    @classmethod
    def _shape(cls, v: str) -> str:
        return _one_of(v, SHAPES)

    @model_validator(mode="after")
    def _speeds(self) -> RobotSpec:
        if self.min_speed > self.max_speed:
            raise ValueError(
                f"min_speed ({self.min_speed}) must be <= max_speed ({self.max_speed})"
            )
        return self

    @property
    def footprint_radius(self) -> float:
        """The circle, or the rectangle's circumscribed circle."""
        if self.shape == "circle":
            return self.radius
        return 0.5 * math.hypot(self.length, self.width)

    @property
    def inscribed_radius(self) -> float:
        """The circle, or half the rectangle's shorter side: the global planner's inflation
        radius (ROS costmap convention: inscribed = lethal; the exact footprint is DWA's job)."""
        if self.shape == "circle":
            return self.radius
        return 0.5 * min(self.length, self.width)

    def model(self) -> RobotModel:
        """The :class:`~groundnav.robot.RobotModel` this spec describes (limits in rad/s)."""
        limits = KinematicLimits(self.max_speed, self.min_speed,
                                 math.radians(self.max_yaw_rate_deg), self.max_accel,
                                 math.radians(self.max_delta_yaw_rate_deg))
        return RobotModel(limits, self.shape, self.radius, self.length, self.width)


class GlobalPlannerSpec(BaseModel):
    """Grid planner settings (``type: none`` drives DWA straight to the goal).

    ``inflation_margin`` (m) is extra clearance the planner prefers beyond the footprint: paths
    are planned on the grid inflated by footprint + margin, falling back to the footprint alone
    when that leaves no path (a gap narrower than the margin is still usable). The default
    0.15 m keeps paths off the obstacles they pass where there is room, as a ROS costmap's
    inflation does: a path planned at the footprint alone grazes them, and a local planner
    that follows it closely drives into contact; the classic scenarios (two-walls, dwa-field,
    subgoal-12x12) set 0, planning at the footprint as the classic exercises do. ``weight`` is at
    most 100, ``inflation_margin`` at most 100 m. ``smooth`` shortcuts and smooths the planned
    path keeping the planning radius plus ``inflation_margin`` from the obstacle cells
    (:mod:`groundnav.planning.smoothing`); off by default.

    Graded costs (``groundnav.planning.planners``): with ``cost_weight > 0`` a step of length L
    between cells u and v costs ``L (1 + cost_weight (c_u + c_v) / (2 neutral_cost))``, ``c``
    the ROS inflation-layer cost (0..252) of a costmap of the known map with inscribed radius
    = the planning radius, decaying with ``cost_scaling_factor`` (1/m) out to
    ``inflation_radius`` (m, at least the planning radius: inscribed radius + obstacle radius).
    ``cost_weight: 0`` (the default) plans shortest paths; the path's reported cost is its
    length either way. Nav2 / ROS defaults: neutral cost 50, inflation radius 0.55 m, cost
    scaling factor 3.0 (1/m).
    """

    model_config = _STRICT

    type: str = "astar"
    weight: float = Field(1.0, ge=0)
    connectivity: Literal[4, 8] = 8
    corner_cutting: bool = False
    inflation_margin: float = Field(0.15, ge=0, le=MAX_SIZE, description="m, up to 100")
    cost_weight: float = Field(0.0, ge=0, le=MAX_GAIN, description="0 .. 1e6")
    neutral_cost: float = Field(50.0, gt=0, le=MAX_GAIN, description="> 0, up to 1e6")
    inflation_radius: float = Field(0.55, ge=0, le=MAX_SIZE, description="m, up to 100")
    cost_scaling_factor: float = Field(3.0, gt=0, le=MAX_GAIN, description="1/m, > 0, up to 1e6")
    smooth: bool = False

    @field_validator("weight")
    @classmethod
    def _weight_range(cls, v: float) -> float:
        return _at_most("weight", v, MAX_WEIGHT, "(A* heuristic weight)")

    @field_validator("type")
    @classmethod
    def _type(cls, v: str) -> str:
        return _registered(v, PLANNERS, "none")


class LocalPlannerSpec(BaseModel):
    """Controller settings. ``params`` passes further settings of the controller ``type``
    names, validated by it (DWAConfig fields for ``dwa``, MPPIConfig fields for ``mppi``,
    RPPConfig fields for ``rpp``).

    Ranges: ``v_resolution`` 1e-6 .. 100 m/s; ``yaw_rate_resolution_deg`` 1e-6 .. 3600 deg/s;
    ``dt`` 1e-4 .. 10 s; ``predict_time`` up to 60 s; gains 0 .. 1e6; numbers in ``params``
    0 or of magnitude 1e-9 .. 1e6, so that DWAConfig's own checks (each field's range, the
    sample budget) never see an overflowing value.

    ``stop_check`` (DWA, default true): a motion is admissible only if the robot can still
    stop clear after it (:class:`~groundnav.control.config.WindowSettings`), so running out of
    admissible motions ends in a standstill, not a collision. The classic scenarios
    (two-walls, dwa-field, subgoal-12x12) set it false: PythonRobotics' and Fox et al.'s DWA
    check only the horizon, and those runs reproduce them.

    ``fallback_objective`` (DWA, default ``ros``): once the run's objective stops closing on
    the goal (it orbits, drives past the goal, creeps, or drives 9 m without gaining on the
    path; see :mod:`groundnav.navigation.navigator`), the navigator drives with
    this objective for the rest of the run. A goal-heading objective can lose a gap its path
    takes to its obstacle term and fly off round it; the ``ros`` critics follow the path. The
    classic scenarios set it null, so their runs stay the paper's and PythonRobotics' DWA.
    """

    model_config = _STRICT

    type: str = "dwa"
    objective: str = "pythonrobotics"
    v_resolution: float = Field(0.01, gt=0)
    yaw_rate_resolution_deg: float = Field(0.1, ge=1e-6, le=3600.0,
                                           description="deg/s, 1e-6 .. 3600")
    dt: float = Field(0.1, ge=1e-4, le=10.0, description="s, 1e-4 .. 10")
    predict_time: float = Field(3.0, gt=0, le=60.0, description="s, up to 60")
    to_goal_cost_gain: float = Field(0.15, ge=0, le=MAX_GAIN, description="0 .. 1e6")
    speed_cost_gain: float = Field(1.0, ge=0, le=MAX_GAIN, description="0 .. 1e6")
    obstacle_cost_gain: float = Field(1.0, ge=0, le=MAX_GAIN, description="0 .. 1e6")
    stop_check: bool = Field(True, description=(
        "DWA: admit a motion only if the robot can still stop after it (the classic "
        "scenarios set false, as PythonRobotics and Fox et al. do not)"))
    fallback_objective: str | None = Field("ros", description=(
        "DWA: the objective the navigator drives with for the rest of the run once this "
        "one stops closing on the goal; null keeps the objective (the classic scenarios)"))
    params: dict[str, float | int | str | bool] = Field(default_factory=dict)

    @field_validator("type")
    @classmethod
    def _type(cls, v: str) -> str:
        return _registered(v, CONTROLLERS)

    @field_validator("objective")
    @classmethod
    def _objective(cls, v: str) -> str:
        return _registered(v, OBJECTIVES)

    @field_validator("fallback_objective")
    @classmethod
    def _fallback_objective(cls, v: str | None) -> str | None:
        return None if v is None else _registered(v, OBJECTIVES)

    @field_validator("v_resolution")
    @classmethod
    def _v_resolution_range(cls, v: float) -> float:
        if v < 1e-6:
            raise ValueError(f"v_resolution must be >= 1e-06 m/s, got {v!r}")
        return _at_most("v_resolution", v, MAX_SPEED, "m/s")

    @field_validator("params")
    @classmethod
    def _params_range(cls, params: dict[str, Any]) -> dict[str, Any]:
        for key, v in params.items():
            if isinstance(v, bool) or not isinstance(v, (int, float)) or v == 0:
                continue
            if not 1e-9 <= abs(v) <= MAX_GAIN:
                raise ValueError(
                    f"params.{short_repr(key, 40)[1:-1]} must be 0 or of magnitude "
                    f"1e-09 .. {MAX_GAIN:g}, got {v!r}"
                )
        return params

    @model_validator(mode="after")
    def _horizon(self) -> LocalPlannerSpec:
        if self.predict_time < self.dt:
            raise ValueError(f"predict_time ({self.predict_time}) must be >= dt ({self.dt})")
        return self


class NavigationSpec(BaseModel):
    """How the global path is followed, when the run ends and how getting stuck is handled.

    Ranges: distances (lookahead, tolerances, stuck_distance) up to 1000 m; times (max_time,
    replan_period, stuck_time) up to one day, 86400 s; waypoint_stride up to 1,000,000.
    ``replanner``: ``full`` plans every replan from scratch; ``dstar-lite`` keeps one D* Lite
    search alive for the run and repairs it with the cells the sensor changed (with
    ``global_planner.cost_weight > 0`` it also repairs the graded costs around them).
    ``lookahead_sight``: in lookahead mode, the target is the farthest path point within the
    lookahead that the robot sees in a straight line through the inflated map.
    ``get_clear``: a robot pinned against an obstacle first moves clear before a recovery
    drives it (``GetClear``; with ``recovery`` on).
    ``sensor_speed_limit``: the robot drives no faster, either way, than lets it stop for an
    obstacle its sensor first sees at ``sensor.range``
    (:func:`~groundnav.navigation.build.sensor_speed_limit`); the classic scenarios keep
    their robots' own limits.
    """

    model_config = _STRICT

    follow_global: bool = True
    subgoal_mode: Literal["stride", "lookahead"] = "stride"
    waypoint_stride: int = Field(1, ge=1, le=1_000_000, description="path points, 1 .. 1e6")
    lookahead: float = Field(1.5, gt=0, le=MAX_DISTANCE, description="m, up to 1000")
    lookahead_sight: bool = False
    subgoal_tolerance: float = Field(0.5, gt=0, le=MAX_DISTANCE, description="m, up to 1000")
    goal_tolerance: float = Field(0.5, gt=0, le=MAX_DISTANCE, description="m, up to 1000")
    max_time: float = Field(120.0, gt=0, le=MAX_TIME, description="s, up to 86400 (a day)")
    replan_on_block: bool = True
    replan_period: float | None = Field(None, gt=0, le=MAX_TIME, description="s, up to 86400")
    replan_margin: float = Field(0.1, ge=0, lt=1)
    replanner: Literal["full", "dstar-lite"] = "full"
    stuck_distance: float = Field(0.5, gt=0, le=MAX_DISTANCE, description="m, up to 1000")
    stuck_time: float = Field(10.0, gt=0, le=MAX_TIME, description="s, up to 86400")
    recovery: bool = True
    recovery_behaviours: tuple[str, ...] = DEFAULT_RECOVERIES
    get_clear: bool = True
    sensor_speed_limit: bool = True

    @field_validator("recovery_behaviours")
    @classmethod
    def _behaviours(cls, v: tuple[str, ...]) -> tuple[str, ...]:
        for name in v:
            _registered(name, RECOVERIES)
        return v


class SensorSpec(BaseModel):
    """Range sensor that reveals unknown obstacles within range and line of sight."""

    model_config = _STRICT

    range: float = Field(3.0, gt=0, le=MAX_DISTANCE, description="m, up to 1000")


class MovingObstacleSpec(BaseModel):
    """A moving disc: ``start`` + ``velocity`` (a straight line for ever), or ``waypoints`` +
    ``speed`` (a closed loop through the waypoints, back to the first; two waypoints make a
    back-and-forth crossing), starting ``phase`` seconds into its motion.

    Ranges: ``radius`` up to 100 m; ``velocity`` components and ``speed`` up to 100 m/s;
    ``phase`` up to 86400 s.
    """

    model_config = _STRICT

    radius: float = Field(gt=0, le=MAX_SIZE, description="m, up to 100")
    start: XY | None = None
    velocity: tuple[Annotated[float, Field(ge=-MAX_SPEED, le=MAX_SPEED)],
                    Annotated[float, Field(ge=-MAX_SPEED, le=MAX_SPEED)]] | None = Field(
        None, description="m/s, each component within +-100")
    waypoints: list[XY] | None = Field(None, min_length=2, max_length=10_000)
    speed: float | None = Field(None, gt=0, le=MAX_SPEED, description="m/s, up to 100")
    phase: float = Field(0.0, ge=0, le=MAX_TIME, description="s, 0 .. 86400")

    @model_validator(mode="after")
    def _one_motion(self) -> MovingObstacleSpec:
        line = self.start is not None or self.velocity is not None
        loop = self.waypoints is not None or self.speed is not None
        if line == loop:
            raise ValueError("give either start and velocity, or waypoints and speed, got "
                             + ("both" if line else "neither"))
        if line and (self.start is None or self.velocity is None):
            raise ValueError("a straight mover needs both start [x, y] and velocity [vx, vy]")
        if loop and (self.waypoints is None or self.speed is None):
            raise ValueError("a looping mover needs both waypoints (>= 2) and speed (m/s)")
        if loop:
            w = np.asarray(self.waypoints, dtype=float)
            closed = np.vstack([w, w[:1]])
            if float(np.hypot(*np.diff(closed, axis=0).T).sum()) <= 0.0:
                raise ValueError(f"waypoints must not all be the same point, got "
                                 f"{short_repr(self.waypoints)}")
        return self


class TrackingSpec(BaseModel):
    """How the robot perceives moving obstacles: the tracker's settings, or ground truth.

    ``oracle: true`` hands the controller the true positions and velocities (for comparison);
    otherwise the range sensor's detections (centre noise ``noise`` m, seeded by ``seed``) go
    through :class:`~groundnav.navigation.tracking.Tracker`. Ranges: ``noise`` 0 .. 10 m,
    ``gate`` up to 1000 m, ``max_coast`` up to 86400 s, ``accel_noise`` up to 1000 m/s^2.
    """

    model_config = _STRICT

    oracle: bool = False
    noise: float = Field(0.0, ge=0, le=10.0, description="m, 0 .. 10")
    gate: float = Field(0.75, gt=0, le=MAX_DISTANCE, description="m, up to 1000")
    max_coast: float = Field(1.5, gt=0, le=MAX_TIME, description="s, up to 86400")
    accel_noise: float = Field(1.0, gt=0, le=MAX_ACCEL, description="m/s^2, up to 1000")


class Scenario(BaseModel):
    """A complete navigation task; see the README for every key.

    Build one with :func:`load_scenario`, :func:`get_scenario` or :func:`validate_dict`;
    positions are metres in the map frame, ``start`` is (x, y, yaw (rad)) (yaw 0 when given as
    (x, y)).

    Raises
    ------
    pydantic.ValidationError
        When constructed directly with invalid fields (the loaders turn it into one
        ConfigError line).

    Examples
    --------
    >>> sc = get_scenario("subgoal-12x12")
    >>> sc.start, sc.goal, sc.robot.radius
    ((1.0, 1.0, 0.0), (8.0, 8.0), 0.5)
    """

    model_config = _STRICT

    name: str = Field("scenario", max_length=200)
    description: str = Field("", max_length=10_000)
    map: MapSpec = Field(default_factory=MapSpec)
    unknown_obstacles: list[XY] = Field(default_factory=list)
    moving_obstacles: list[MovingObstacleSpec] = Field(default_factory=list, max_length=10_000)
    start: tuple[Coord, Coord, float] | tuple[Coord, Coord]
    goal: XY
    robot: RobotSpec = Field(default_factory=RobotSpec)
    global_planner: GlobalPlannerSpec = Field(default_factory=GlobalPlannerSpec)
    local_planner: LocalPlannerSpec = Field(default_factory=LocalPlannerSpec)
    navigation: NavigationSpec = Field(default_factory=NavigationSpec)
    sensor: SensorSpec = Field(default_factory=SensorSpec)
    tracking: TrackingSpec = Field(default_factory=TrackingSpec)
    seed: int = Field(0, ge=0, le=2**63 - 1, description="0 .. 2**63 - 1")
    base_dir: str | None = Field(None, exclude=True)

    @field_validator("start")
    @classmethod
    def _start3(cls, v: tuple[float, ...]) -> tuple[float, float, float]:
        return (v[0], v[1], v[2] if len(v) == 3 else 0.0)

    @model_validator(mode="after")
    def _goal_not_start(self) -> Scenario:
        if math.hypot(self.goal[0] - self.start[0], self.goal[1] - self.start[1]) < 1e-9:
            raise ValueError(f"goal {list(self.goal)} equals the start; give a different goal")
        return self

    @model_validator(mode="after")
    def _inflation_covers_robot(self) -> Scenario:
        gp = self.global_planner
        radius = self.robot.inscribed_radius + float(self.map.obstacle_radius)
        if gp.cost_weight > 0 and gp.inflation_radius < radius:
            raise ValueError(
                f"global_planner.inflation_radius must be >= the planning radius {radius:g} m "
                f"(robot inscribed radius + map.obstacle_radius) when cost_weight > 0, got "
                f"{gp.inflation_radius:g}"
            )
        return self

    @model_validator(mode="after")
    def _sensor_leaves_room_to_stop(self) -> Scenario:
        # navigation.sensor_speed_limit: what the sensor first reveals lies beyond the footprint
        reach = self.robot.footprint_radius + float(self.map.obstacle_radius)
        if self.navigation.sensor_speed_limit and self.sensor.range <= reach:
            raise ValueError(
                f"sensor.range must exceed footprint radius + map.obstacle_radius ({reach:g} m), "
                f"got {self.sensor.range:g}; or set navigation.sensor_speed_limit false"
            )
        return self

    @model_validator(mode="after")
    def _dstar_plans_lengths(self) -> Scenario:
        # D* Lite repeats the graded costs of the grid planners that have them; another
        # planner's plan would be replanned on costs it does not use
        gp = self.global_planner
        graded = ("astar", "dijkstra", "dstar-lite")
        if self.navigation.replanner == "dstar-lite" and gp.cost_weight > 0 and (
                gp.type not in graded):
            raise ValueError(
                f"navigation.replanner 'dstar-lite' with cost_weight {gp.cost_weight:g} needs "
                f"global_planner.type astar, dijkstra or dstar-lite, got {gp.type!r}"
            )
        return self

    # ------------------------------------------------------------------ helpers
    def map_path(self) -> FsPath | None:
        """The map file resolved against the scenario file's folder (None: no map file).

        Examples
        --------
        >>> print(get_scenario("subgoal-12x12").map_path())
        None
        """
        if self.map.file is None:
            return None
        p = FsPath(self.map.file)
        try:
            p = p.expanduser()
        except RuntimeError:  # "~someone" with no such user: leave it for the loader to refuse
            pass
        if not p.is_absolute() and self.base_dir:
            p = FsPath(self.base_dir) / p
        return p

    def known_points(self) -> np.ndarray:
        """Known obstacle points (M, 2) in m: the listed obstacles and sampled segments, plus
        border walls when asked (sampled every ``map.resolution`` m).

        Examples
        --------
        >>> get_scenario("subgoal-12x12").known_points().shape
        (53, 2)
        """
        pts = [np.asarray(self.map.obstacles, dtype=float).reshape(-1, 2)]
        step = self.map.resolution  # lattice-aligned walls land exactly on cell centres
        if self.map.walls and self.map.bounds is not None:
            xmin, xmax, ymin, ymax = self.map.bounds
            border = [(xmin, ymin, xmax, ymin), (xmax, ymin, xmax, ymax),
                      (xmax, ymax, xmin, ymax), (xmin, ymax, xmin, ymin)]
            pts += [segment_points(s, step) for s in border]
        pts += [segment_points(s, step) for s in self.map.segments]
        return np.vstack(pts)

    def unknown_points(self) -> np.ndarray:
        """Obstacle points (M, 2) in m missing from the map, for the sensor to reveal."""
        return np.asarray(self.unknown_obstacles, dtype=float).reshape(-1, 2)

    def with_overrides(self, overrides: dict[str, Any]) -> Scenario:
        """A new validated scenario with dotted keys (``local_planner.max_speed``) replaced.

        Parameters
        ----------
        overrides : dict
            Dotted key (aliases allowed, see ``ALIASES``) -> new value in the key's units.

        Returns
        -------
        Scenario
            This scenario is unchanged.

        Raises
        ------
        ConfigError
            If a key does not exist or the result is invalid.

        Examples
        --------
        >>> sc = get_scenario("subgoal-12x12")
        >>> sc.with_overrides({"local_planner.max_speed": 0.5}).robot.max_speed
        0.5
        >>> sc.with_overrides({"robot.max_speed": -1.0})
        Traceback (most recent call last):
        ...
        groundnav.errors.ConfigError: overrides: invalid scenario: robot.max_speed: Input should \
be greater than 0 [m/s, up to 100] (got -1.0)
        """
        data = self.model_dump(mode="python")
        for key, value in overrides.items():
            set_dotted(data, resolve_alias(key), value)
        return validate_dict(data, base_dir=self.base_dir, source="overrides")


def segment_points(segment: tuple[float, float, float, float], step: float) -> np.ndarray:
    """Points from (x0, y0) to (x1, y1) inclusive, no further apart than ``step``.

    Parameters
    ----------
    segment : tuple of float
        (x0, y0, x1, y1) in m.
    step : float
        Largest spacing in m, > 0.

    Returns
    -------
    numpy.ndarray
        (N, 2) evenly spaced points, N >= 2.

    Examples
    --------
    >>> segment_points((0.0, 0.0, 1.0, 0.0), 0.5)
    array([[0. , 0. ],
           [0.5, 0. ],
           [1. , 0. ]])
    """
    x0, y0, x1, y1 = segment
    n = max(int(math.ceil(math.hypot(x1 - x0, y1 - y0) / step)), 1)
    t = np.linspace(0.0, 1.0, n + 1)
    return np.column_stack([x0 + t * (x1 - x0), y0 + t * (y1 - y0)])


# DWA's window limits and footprint are the robot's: let users address them where they think of
# them (PythonRobotics' Config puts them beside the DWA gains).
ALIASES = {
    "local_planner.max_speed": "robot.max_speed",
    "local_planner.min_speed": "robot.min_speed",
    "local_planner.max_yaw_rate_deg": "robot.max_yaw_rate_deg",
    "local_planner.max_accel": "robot.max_accel",
    "local_planner.max_delta_yaw_rate_deg": "robot.max_delta_yaw_rate_deg",
    "local_planner.robot_radius": "robot.radius",
    "local_planner.robot_width": "robot.width",
    "local_planner.robot_length": "robot.length",
    "local_planner.robot_type": "robot.shape",
    "robot.robot_radius": "robot.radius",
}
_RAD_ALIASES = {
    "local_planner.max_yaw_rate": "robot.max_yaw_rate_deg",
    "local_planner.max_delta_yaw_rate": "robot.max_delta_yaw_rate_deg",
    "robot.max_yaw_rate": "robot.max_yaw_rate_deg",
    "robot.max_delta_yaw_rate": "robot.max_delta_yaw_rate_deg",
    "local_planner.yaw_rate_resolution": "local_planner.yaw_rate_resolution_deg",
}


def resolve_alias(key: str) -> str:
    """Map a user-facing dotted key to its place in the schema.

    Examples
    --------
    >>> resolve_alias("local_planner.robot_radius"), resolve_alias("robot.radius")
    ('robot.radius', 'robot.radius')
    """
    return ALIASES.get(key, key)


def normalise_override(key: str, value: Any) -> tuple[str, Any]:
    """Resolve aliases; radian-valued keys without ``_deg`` are converted to the ``_deg`` field.

    Parameters
    ----------
    key : str
        Dotted key as the user wrote it.
    value : object
        Its value (rad for the radian aliases such as ``robot.max_yaw_rate``).

    Returns
    -------
    tuple
        (schema key, value in the schema's units).

    Raises
    ------
    ConfigError
        If a radian alias gets something other than a finite number.

    Examples
    --------
    >>> normalise_override("robot.max_yaw_rate", 3.141592653589793)
    ('robot.max_yaw_rate_deg', 180.0)
    """
    if key in _RAD_ALIASES:
        target = _RAD_ALIASES[key]
        if value is None:
            return target, None
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(
                f"{key} must be a number in radian units (it sets {target} in degrees), "
                f"got {short_repr(value)}"
            )
        deg = math.degrees(value)
        if not math.isfinite(deg):
            raise ConfigError(
                f"{key} must be a finite number in radian units whose value in degrees "
                f"({target}) is finite too, got {short_repr(value)}"
            )
        return target, deg
    return resolve_alias(key), value


def set_dotted(data: dict, key: str, value: Any) -> None:
    """Set ``data[a][b][c] = value`` for key ``a.b.c``, refusing keys that do not exist.

    ``local_planner.params.NAME`` may be new (DWAConfig validates it later).

    Raises
    ------
    ConfigError
        If ``key`` is empty or names a key that does not exist (the valid ones are listed).

    Examples
    --------
    >>> data = {"robot": {"max_speed": 1.0}}
    >>> set_dotted(data, "robot.max_speed", 0.5); data
    {'robot': {'max_speed': 0.5}}
    >>> set_dotted(data, "robot.max_sped", 0.5)
    Traceback (most recent call last):
    ...
    groundnav.errors.ConfigError: unknown key 'robot.max_sped'; valid keys in robot: max_speed
    """
    if not isinstance(key, str) or not key:
        raise ConfigError(f"an override key must be a dotted name like robot.max_speed, "
                          f"got {short_repr(key)}")
    parts = key.split(".")
    node = data
    for i, part in enumerate(parts[:-1]):
        if not isinstance(node, dict) or part not in node or not isinstance(node[part], dict):
            raise ConfigError(
                f"unknown key {short_repr('.'.join(parts[: i + 1]))} in {short_repr(key)}"
            )
        node = node[part]
    last = parts[-1]
    if last not in node and not (parts[0] == "local_planner" and len(parts) == 3
                                 and parts[1] == "params"):
        section = ".".join(parts[:-1]) or "scenario"
        valid = ", ".join(sorted(node)) if node else "(none)"
        raise ConfigError(f"unknown key {short_repr(key)}; valid keys in {section}: {valid}")
    node[last] = value


#: A decimal number as people type it; YAML 1.1 reads "1e308" or "5e-2" (no dot) as strings.
_NUMBER = re.compile(r"[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?")


def parse_value(text: str) -> Any:
    """Parse a command-line value with YAML rules (numbers, true/false, lists), within the
    limits of :func:`groundnav.yamlsafe.load`; ``1e-3`` is a number, as in YAML 1.2.

    Raises
    ------
    ConfigError
        If the text is not valid YAML or exceeds the yamlsafe limits.

    Examples
    --------
    >>> parse_value("1e-3"), parse_value("true"), parse_value("[1, 2]")
    (0.001, True, [1, 2])
    """
    value = yamlsafe.load(text, f"value {short_repr(text, 60)}", error=ConfigError).data
    if isinstance(value, str) and len(value) <= 100 and _NUMBER.fullmatch(value.strip()):
        return float(value)
    return value


def parse_assignment(text: str) -> tuple[str, Any]:
    """``key=value`` -> (schema key, parsed value), as for ``--set``.

    Parameters
    ----------
    text : str
        ``KEY=VALUE``; the value is parsed by :func:`parse_value`, the key by
        :func:`normalise_override` (aliases, radian keys converted to degrees).

    Returns
    -------
    tuple
        (schema key, value).

    Raises
    ------
    ConfigError
        If there is no ``=`` or no key, or the value cannot be parsed.

    Examples
    --------
    >>> parse_assignment("robot.max_speed=0.8")
    ('robot.max_speed', 0.8)
    >>> parse_assignment("map.bounds=[0, 5, 0, 5]")
    ('map.bounds', [0, 5, 0, 5])
    >>> parse_assignment("robot.max_speed")
    Traceback (most recent call last):
    ...
    groundnav.errors.ConfigError: --set expects KEY=VALUE, got 'robot.max_speed'
    """
    if "=" not in text:
        raise ConfigError(f"--set expects KEY=VALUE, got {short_repr(text)}")
    key, raw = text.split("=", 1)
    key = key.strip()
    if not key:
        raise ConfigError(f"--set expects KEY=VALUE with a key like robot.max_speed, "
                          f"got {short_repr(text)}")
    return normalise_override(key, parse_value(raw))


def validate_dict(
    data: dict, *, base_dir: str | None = None, source: str = "scenario", lines: Any = None
) -> Scenario:
    """Validate a plain dict into a Scenario, turning pydantic errors into one ConfigError.

    Parameters
    ----------
    data : dict
        The scenario as plain data (as loaded from YAML).
    base_dir : str or None
        Folder relative map files are resolved against.
    source : str
        What the message names as the origin (a file name, ``"overrides"``).
    lines : yaml.Node or None
        The YAML node tree, to name the line of the bad key.

    Returns
    -------
    Scenario

    Raises
    ------
    ConfigError
        Naming the first invalid key, its line when known, the rule and the value.

    Examples
    --------
    >>> validate_dict({"start": [0, 0], "goal": [2, 1]}).start
    (0.0, 0.0, 0.0)
    >>> validate_dict({"start": [0, 0], "goal": [0, 0]})
    Traceback (most recent call last):
    ...
    groundnav.errors.ConfigError: scenario: invalid scenario: scenario: goal [0.0, 0.0] equals \
the start; give a different goal
    """
    if not isinstance(data, dict):
        raise ConfigError(f"{source}: a scenario must be a mapping, got {type(data).__name__}")
    try:
        sc = Scenario.model_validate({**data, "base_dir": base_dir})
    except ValidationError as exc:
        errors = exc.errors(include_url=False)
        err = errors[0]
        loc = ".".join(_loc_part(p) for p in err["loc"]) or "scenario"
        where = ""
        if lines is not None:
            line = _line_of(lines, err["loc"])
            if line is not None:
                where = f" (line {line})"
        value = err.get("input")
        more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
        msg = short_repr(err["msg"].removeprefix("Value error, "), 160)[1:-1]
        # our own validators already say what they got; pydantic's messages do not
        said = err["type"] == "value_error" and ", got " in msg
        shown = "" if isinstance(value, dict) or said else f" (got {short_repr(value)})"
        unit = _description(err["loc"])
        valid = f" [{unit}]" if unit and err["type"] in _RANGE_ERRORS else ""
        raise ConfigError(
            f"{source}: invalid scenario: {loc}{where}: {msg}{valid}{shown}{more}"
        ) from None
    return sc


#: pydantic error types whose message gives a bound without its unit.
_RANGE_ERRORS = frozenset({"greater_than", "greater_than_equal", "less_than", "less_than_equal"})


def _description(loc: tuple) -> str | None:
    """The description (unit and range) of the schema field at ``loc``, if it has one."""
    model: Any = Scenario
    for part in loc:
        fields = getattr(model, "model_fields", None)
        if not isinstance(part, str) or fields is None or part not in fields:
            return None
        info = fields[part]
        model = info.annotation
        if not (isinstance(model, type) and issubclass(model, BaseModel)):
            return info.description
    return None


def _loc_part(part: Any) -> str:
    """One step of an error location: a plain key or index as is, anything odd quoted."""
    text = str(part)
    if isinstance(part, int) or (text.isidentifier() and len(text) <= 40):
        return text
    return short_repr(part, 40)


def _line_of(node: Any, loc: tuple) -> int | None:
    """1-based line of the YAML node at ``loc`` (deepest existing node)."""
    line = node.start_mark.line + 1 if node is not None else None
    for part in loc:
        if isinstance(node, yaml.MappingNode) and isinstance(part, str):
            nxt = next((v for k, v in node.value if k.value == str(part)), None)
            if nxt is None:
                key = next((k for k, _ in node.value if k.value == str(part)), None)
                return key.start_mark.line + 1 if key is not None else line
            node = nxt
        elif isinstance(node, yaml.SequenceNode) and isinstance(part, int):
            if part >= len(node.value):
                return line
            node = node.value[part]
        else:
            return line
        line = node.start_mark.line + 1
    return line


def load_scenario(path: str | FsPath) -> Scenario:
    """Load and validate a scenario YAML file (UTF-8, within the :mod:`groundnav.yamlsafe`
    limits).

    Parameters
    ----------
    path : str or pathlib.Path
        The scenario file; its folder becomes the scenario's ``base_dir``.

    Returns
    -------
    Scenario

    Raises
    ------
    ConfigError
        If the file cannot be read, is not safe YAML, or is invalid (with the line named).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> with tempfile.TemporaryDirectory() as d:
    ...     p = pathlib.Path(d) / "tiny.yaml"
    ...     _ = p.write_text("name: tiny\\nstart: [0, 0]\\ngoal: [2, 1]\\n")
    ...     sc = load_scenario(p)
    >>> sc.name, sc.goal
    ('tiny', (2.0, 1.0))
    """
    p = FsPath(path)
    where = short_repr(str(p), 100)
    try:
        raw = p.read_bytes()
    except OSError as exc:
        why = exc.strerror or type(exc).__name__
        raise ConfigError(f"cannot read scenario file {where}: {why}") from None
    doc = yamlsafe.load(raw, where, error=ConfigError)
    return validate_dict(doc.data, base_dir=str(p.parent), source=where, lines=doc.node)


def builtin_names() -> list[str]:
    """Names of the scenarios shipped with groundnav, sorted.

    Examples
    --------
    >>> "subgoal-12x12" in builtin_names()
    True
    """
    folder = resources.files("groundnav.scenarios")
    return sorted(f.name[:-5] for f in folder.iterdir() if f.name.endswith(".yaml"))


def get_scenario(name_or_path: str | FsPath) -> Scenario:
    """A built-in scenario by name, or a scenario file by path.

    Parameters
    ----------
    name_or_path : str or pathlib.Path
        A name from :func:`builtin_names`, or a path to a ``.yaml`` file.

    Returns
    -------
    Scenario

    Raises
    ------
    ConfigError
        If the name is unknown and no such file exists, or the file is invalid.

    Examples
    --------
    >>> get_scenario("subgoal-12x12").name
    'subgoal-12x12'
    >>> get_scenario("nope")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    groundnav.errors.ConfigError: unknown scenario 'nope'; built-in scenarios: ...
    """
    name = str(name_or_path)
    if name in builtin_names():
        res = resources.files("groundnav.scenarios") / f"{name}.yaml"
        with resources.as_file(res) as p:
            return load_scenario(p)
    p = FsPath(name)
    try:
        exists = p.exists()
    except OSError:  # e.g. a name over 255 bytes: load_scenario names the path and the reason
        exists = True
    if p.suffix in (".yaml", ".yml") or exists:
        return load_scenario(p)
    raise ConfigError(
        f"unknown scenario {short_repr(name)}; built-in scenarios: "
        f"{', '.join(builtin_names())}, or give a path to a .yaml file"
    )
