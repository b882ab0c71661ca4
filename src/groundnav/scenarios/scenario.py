"""Scenario: a validated description of a navigation task, loaded from YAML.

The schema is pydantic v2 with ``extra="forbid"`` and ``allow_inf_nan=False`` so a typo or a NaN
fails at load time with the key (and, for files, the line) named. Angles in files are degrees
where the key says ``_deg``; everything else is SI.
"""

from __future__ import annotations

import math
from importlib import resources
from pathlib import Path as FsPath
from typing import Any, Literal

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from groundnav.errors import ConfigError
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

XY = tuple[float, float]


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

    file: str | None = None
    bounds: tuple[float, float, float, float] | None = None
    resolution: float = Field(1.0, gt=0)
    walls: bool = False
    obstacles: list[XY] = Field(default_factory=list)
    segments: list[tuple[float, float, float, float]] = Field(default_factory=list)
    obstacle_radius: float = Field(0.0, ge=0)
    unknown_free: bool = False

    @model_validator(mode="after")
    def _bounds_ok(self) -> MapSpec:
        if self.bounds is not None:
            xmin, xmax, ymin, ymax = self.bounds
            if xmax <= xmin or ymax <= ymin:
                raise ValueError(f"bounds must be [xmin, xmax, ymin, ymax] with min < max, "
                                 f"got {list(self.bounds)}")
        if self.walls and self.bounds is None and self.file is None:
            raise ValueError("walls: true needs bounds")
        return self


class RobotSpec(BaseModel):
    """The physical robot: footprint and kinematic limits (DWA's window uses the same limits)."""

    model_config = _STRICT

    shape: str = "circle"
    radius: float = Field(0.5, gt=0)
    length: float = Field(1.2, gt=0)
    width: float = Field(0.5, gt=0)
    max_speed: float = Field(1.0, gt=0)
    min_speed: float = -0.5
    max_yaw_rate_deg: float = Field(40.0, gt=0)
    max_accel: float = Field(0.2, gt=0)
    max_delta_yaw_rate_deg: float = Field(40.0, gt=0)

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
    when that leaves no path (a gap narrower than the margin is still usable).
    """

    model_config = _STRICT

    type: str = "astar"
    weight: float = Field(1.0, ge=0)
    connectivity: Literal[4, 8] = 8
    corner_cutting: bool = False
    inflation_margin: float = Field(0.0, ge=0)

    @field_validator("type")
    @classmethod
    def _type(cls, v: str) -> str:
        return _registered(v, PLANNERS, "none")


class LocalPlannerSpec(BaseModel):
    """DWA settings. ``params`` passes further DWAConfig fields (validated by DWAConfig)."""

    model_config = _STRICT

    type: str = "dwa"
    objective: str = "pythonrobotics"
    v_resolution: float = Field(0.01, gt=0)
    yaw_rate_resolution_deg: float = Field(0.1, gt=0)
    dt: float = Field(0.1, gt=0)
    predict_time: float = Field(3.0, gt=0)
    to_goal_cost_gain: float = Field(0.15, ge=0)
    speed_cost_gain: float = Field(1.0, ge=0)
    obstacle_cost_gain: float = Field(1.0, ge=0)
    params: dict[str, float | int | str | bool] = Field(default_factory=dict)

    @field_validator("type")
    @classmethod
    def _type(cls, v: str) -> str:
        return _registered(v, CONTROLLERS)

    @field_validator("objective")
    @classmethod
    def _objective(cls, v: str) -> str:
        return _registered(v, OBJECTIVES)

    @model_validator(mode="after")
    def _horizon(self) -> LocalPlannerSpec:
        if self.predict_time < self.dt:
            raise ValueError(f"predict_time ({self.predict_time}) must be >= dt ({self.dt})")
        return self


class NavigationSpec(BaseModel):
    """How the global path is followed, when the run ends and how getting stuck is handled."""

    model_config = _STRICT

    follow_global: bool = True
    subgoal_mode: Literal["stride", "lookahead"] = "stride"
    waypoint_stride: int = Field(1, ge=1)
    lookahead: float = Field(1.5, gt=0)
    subgoal_tolerance: float = Field(0.5, gt=0)
    goal_tolerance: float = Field(0.5, gt=0)
    max_time: float = Field(120.0, gt=0)
    replan_on_block: bool = True
    replan_period: float | None = Field(None, gt=0)
    replan_margin: float = Field(0.1, ge=0, lt=1)
    stuck_distance: float = Field(0.5, gt=0)
    stuck_time: float = Field(10.0, gt=0)
    recovery: bool = True
    recovery_behaviours: tuple[str, ...] = DEFAULT_RECOVERIES

    @field_validator("recovery_behaviours")
    @classmethod
    def _behaviours(cls, v: tuple[str, ...]) -> tuple[str, ...]:
        for name in v:
            _registered(name, RECOVERIES)
        return v


class SensorSpec(BaseModel):
    """Range sensor that reveals unknown obstacles within range and line of sight."""

    model_config = _STRICT

    range: float = Field(3.0, gt=0)


class Scenario(BaseModel):
    """A complete navigation task; see the README for every key."""

    model_config = _STRICT

    name: str = "scenario"
    description: str = ""
    map: MapSpec = Field(default_factory=MapSpec)
    unknown_obstacles: list[XY] = Field(default_factory=list)
    start: tuple[float, float, float] | tuple[float, float]
    goal: XY
    robot: RobotSpec = Field(default_factory=RobotSpec)
    global_planner: GlobalPlannerSpec = Field(default_factory=GlobalPlannerSpec)
    local_planner: LocalPlannerSpec = Field(default_factory=LocalPlannerSpec)
    navigation: NavigationSpec = Field(default_factory=NavigationSpec)
    sensor: SensorSpec = Field(default_factory=SensorSpec)
    seed: int = 0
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

    # ------------------------------------------------------------------ helpers
    def map_path(self) -> FsPath | None:
        """The map file resolved against the scenario file's folder."""
        if self.map.file is None:
            return None
        p = FsPath(self.map.file).expanduser()
        if not p.is_absolute() and self.base_dir:
            p = FsPath(self.base_dir) / p
        return p

    def known_points(self) -> np.ndarray:
        """Known obstacle points (M, 2): the listed obstacles plus border walls when asked."""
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
        return np.asarray(self.unknown_obstacles, dtype=float).reshape(-1, 2)

    def with_overrides(self, overrides: dict[str, Any]) -> Scenario:
        """A new validated scenario with dotted keys (``local_planner.max_speed``) replaced."""
        data = self.model_dump(mode="python")
        for key, value in overrides.items():
            set_dotted(data, resolve_alias(key), value)
        return validate_dict(data, base_dir=self.base_dir, source="overrides")


def segment_points(segment: tuple[float, float, float, float], step: float) -> np.ndarray:
    """Points from (x0, y0) to (x1, y1) inclusive, no further apart than ``step``."""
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
    """Map a user-facing dotted key to its place in the schema."""
    return ALIASES.get(key, key)


def normalise_override(key: str, value: Any) -> tuple[str, Any]:
    """Resolve aliases; radian-valued keys without ``_deg`` are converted to the ``_deg`` field."""
    if key in _RAD_ALIASES:
        return _RAD_ALIASES[key], None if value is None else math.degrees(float(value))
    return resolve_alias(key), value


def set_dotted(data: dict, key: str, value: Any) -> None:
    """Set ``data[a][b][c] = value`` for key ``a.b.c``, refusing keys that do not exist."""
    parts = key.split(".")
    node = data
    for i, part in enumerate(parts[:-1]):
        if not isinstance(node, dict) or part not in node or not isinstance(node[part], dict):
            raise ConfigError(f"unknown key {'.'.join(parts[: i + 1])!r} in {key!r}")
        node = node[part]
    last = parts[-1]
    if not isinstance(node, dict):
        raise ConfigError(f"cannot set {key!r}: {'.'.join(parts[:-1])} is not a section")
    if last not in node and not (parts[0] == "local_planner" and len(parts) == 3
                                 and parts[1] == "params"):
        section = ".".join(parts[:-1]) or "scenario"
        valid = ", ".join(sorted(node)) if node else "(none)"
        raise ConfigError(f"unknown key {key!r}; valid keys in {section}: {valid}")
    node[last] = value


def parse_value(text: str) -> Any:
    """Parse a command-line value with YAML rules (numbers, true/false, lists)."""
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ConfigError(f"cannot parse value {text!r}: {exc}") from None


def parse_assignment(text: str) -> tuple[str, Any]:
    """``key=value`` -> (schema key, parsed value)."""
    if "=" not in text:
        raise ConfigError(f"--set expects KEY=VALUE, got {text!r}")
    key, raw = text.split("=", 1)
    return normalise_override(key.strip(), parse_value(raw))


def validate_dict(
    data: dict, *, base_dir: str | None = None, source: str = "scenario", lines: Any = None
) -> Scenario:
    """Validate a plain dict into a Scenario, turning pydantic errors into one ConfigError."""
    if not isinstance(data, dict):
        raise ConfigError(f"{source}: a scenario must be a mapping, got {type(data).__name__}")
    try:
        sc = Scenario.model_validate({**data, "base_dir": base_dir})
    except ValidationError as exc:
        msgs = []
        for err in exc.errors():
            loc = ".".join(str(p) for p in err["loc"]) or "scenario"
            where = ""
            if lines is not None:
                line = _line_of(lines, err["loc"])
                if line is not None:
                    where = f" (line {line})"
            value = err.get("input")
            shown = "" if isinstance(value, dict) else f" (got {value!r})"
            msgs.append(f"{loc}{where}: {err['msg']}{shown}")
        raise ConfigError(f"{source}: invalid scenario:\n  " + "\n  ".join(msgs)) from None
    return sc


def _line_of(node: Any, loc: tuple) -> int | None:
    """1-based line of the YAML node at ``loc`` (deepest existing node)."""
    line = node.start_mark.line + 1 if node is not None else None
    for part in loc:
        if isinstance(node, yaml.MappingNode):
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
    """Load and validate a scenario YAML file."""
    p = FsPath(path)
    try:
        text = p.read_text()
    except OSError as exc:
        raise ConfigError(f"cannot read scenario file {str(p)!r}: {exc.strerror}") from None
    try:
        data = yaml.safe_load(text)
        root = yaml.compose(text)
    except yaml.YAMLError as exc:
        raise ConfigError(f"{p}: not valid YAML: {exc}") from None
    return validate_dict(data, base_dir=str(p.parent), source=str(p), lines=root)


def builtin_names() -> list[str]:
    """Names of the scenarios shipped with groundnav."""
    folder = resources.files("groundnav.scenarios")
    return sorted(f.name[:-5] for f in folder.iterdir() if f.name.endswith(".yaml"))


def get_scenario(name_or_path: str | FsPath) -> Scenario:
    """A built-in scenario by name, or a scenario file by path."""
    name = str(name_or_path)
    if name in builtin_names():
        res = resources.files("groundnav.scenarios") / f"{name}.yaml"
        with resources.as_file(res) as p:
            return load_scenario(p)
    p = FsPath(name)
    if p.suffix in (".yaml", ".yml") or p.exists():
        return load_scenario(p)
    raise ConfigError(
        f"unknown scenario {name!r}; built-in scenarios: {', '.join(builtin_names())}, "
        "or give a path to a .yaml file"
    )
