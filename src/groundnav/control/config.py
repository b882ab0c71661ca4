"""DWA configuration in three parts: the robot, the window/sampling settings, the objective gains.

:class:`DWAConfig` holds a :class:`~groundnav.robot.RobotModel` (footprint and
:class:`~groundnav.robot.KinematicLimits`), a :class:`WindowSettings` and one gains dataclass per
built-in objective (:class:`PythonRoboticsGains`, :class:`FoxGains`, :class:`RosGains`), plus
the name of the objective (a preset registered in :data:`groundnav.registry.OBJECTIVES`).

The classic flat keywords (``DWAConfig(max_speed=1.0, objective="fox1997", robot_radius=0.5)``,
the names scenario files use in ``local_planner.params``) go through the same constructor: each
flat name belongs to exactly one part (:data:`FLAT_NAMES` lists them) and reads back as a
read-only attribute (``config.max_speed``).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from groundnav.errors import ConfigError
from groundnav.geometry import require_finite, require_positive
from groundnav.limits import (
    MAX_ACCEL,
    MAX_DISTANCE,
    MAX_GAIN,
    MAX_SPEED,
    MAX_YAW_ACCEL_DEG,
    MAX_YAW_RATE_DEG,
)
from groundnav.registry import OBJECTIVES
from groundnav.robot import SHAPES, KinematicLimits, RobotModel

MAX_SAMPLES = 1_000_000
#: Largest (samples x steps) rollout per control step: beyond it one step takes seconds.
MAX_ROLLOUT_POSES = 5_000_000

#: Physical ranges (groundnav.limits, shared with the scenario schema): speeds within +-100 m/s,
#: yaw rates up to 3600 deg/s, accelerations up to 1000 m/s^2 and 36000 deg/s^2, distances up
#: to 1000 m, gains up to 1e6, coordinates within +-1e6 m. Checked before any arithmetic, so
#: nothing overflows.
MAX_YAW_RATE = math.radians(MAX_YAW_RATE_DEG)
MAX_YAW_ACCEL = math.radians(MAX_YAW_ACCEL_DEG)
_M, _RAD = (MAX_DISTANCE, " m"), (MAX_YAW_RATE, " rad/s")
#: Upper bound (of the magnitude) and unit of the numeric fields of the parts below and of the
#: kinematic limits; a name not listed is a gain, bounded by :data:`MAX_GAIN`.
UPPER: dict[str, tuple[float, str]] = {
    "max_speed": (MAX_SPEED, " m/s"), "min_speed": (MAX_SPEED, " m/s"),
    "max_yaw_rate": _RAD, "max_accel": (MAX_ACCEL, " m/s^2"),
    "max_delta_yaw_rate": (MAX_YAW_ACCEL, " rad/s^2"),
    "v_resolution": (MAX_SPEED, " m/s"), "yaw_rate_resolution": _RAD, "dt": (10.0, " s"),
    "predict_time": (60.0, " s"), "obstacle_range": _M, "safety_margin": _M, "goal_radius": _M,
    "stuck_speed": (MAX_SPEED, " m/s"), "distance_cap": _M,
    "brake_decel": (MAX_ACCEL, " m/s^2"), "brake_yaw_decel": (MAX_YAW_ACCEL, " rad/s^2"),
    "forward_point_distance": _M, "oscillation_reset_dist": _M,
    "oscillation_reset_angle": (2.0 * math.pi, " rad"),
    "cost_scaling_factor": (MAX_GAIN, " 1/m"), "inflation_clearance": _M,
    "prediction_horizon": (60.0, " s"), "prediction_inflation_rate": (MAX_SPEED, " m/s"),
    "min_vel_x": (MAX_SPEED, " m/s"),
}


def _at_most(name: str, value: float) -> float:
    """``value`` unless its magnitude exceeds ``UPPER[name]`` (ConfigError naming the range)."""
    bound, unit = UPPER.get(name, (MAX_GAIN, ""))
    if value > bound:
        raise ConfigError(f"{name} must be <= {bound:g}{unit}, got {value!r}")
    if value < -bound:
        raise ConfigError(f"{name} must be >= {-bound:g}{unit}, got {value!r}")
    return value


def _count(x: float) -> str:
    """A (possibly astronomical) float count for a message: digits up to 1e15, else 3 figures."""
    return f"{x:,.0f}" if x < 1e15 else f"{x:.3g}"


def _validate(obj: Any, positive: tuple[str, ...], non_negative: tuple[str, ...] = (),
              optional_positive: tuple[str, ...] = ()) -> None:
    """Check and float-convert the named fields of a frozen dataclass (ConfigError names one):
    finite, positive (or non-negative) and within :data:`UPPER` (gains: :data:`MAX_GAIN`)."""
    for name in (*positive, *non_negative, *optional_positive):
        value = getattr(obj, name)
        if value is None and name in optional_positive:
            continue
        v = _at_most(name, require_positive(name, value, allow_zero=name in non_negative))
        object.__setattr__(obj, name, v)


@dataclass(frozen=True)
class WindowSettings:
    """How the dynamic window is sampled and rolled out, and what counts as safe or arrived.

    Parameters
    ----------
    v_resolution : float
        Speed step between samples (m/s).
    yaw_rate_resolution : float
        Yaw-rate step between samples (rad/s).
    dt : float
        Control period and rollout step (s).
    predict_time : float
        Rollout horizon (s), at least ``dt``.
    obstacle_range : float
        Obstacles farther than this from a pose are ignored (m).
    safety_margin : float
        Trajectories whose footprint clearance drops to this or below are inadmissible (m).
    goal_radius : float
        A trajectory passing within this of the goal counts as arriving (m); 0 switches it off.
    brake_check : bool
        Also require that the robot can still stop: each rollout is extended by braking along
        its arc at ``max_accel`` / ``max_delta_yaw_rate`` until it stands, and that tail must
        keep clear too (Fox et al.'s admissible velocities, for any objective). Makes a short
        ``predict_time`` safe at speed; off by default (the classic DWA checks the horizon).
    stop_check : bool
        Also require that the robot can stop from where the sample's first step leaves it:
        that step followed by braking at ``max_accel`` / ``max_delta_yaw_rate`` until it stands
        must keep clear. Then the strongest deceleration, which the planner commands when
        nothing is admissible, continues a stop already checked, so running out of admissible
        trajectories ends in a standstill rather than a collision (the robot never enters a
        state from which every motion collides). Off by default (the classic DWA).

    Raises
    ------
    ConfigError
        Naming the field when a value is NaN, infinite, negative (or zero where it must be
        positive), or when ``predict_time < dt``.

    Examples
    --------
    >>> WindowSettings(dt=0.2, predict_time=2.0).dt
    0.2
    >>> WindowSettings(dt=0.5, predict_time=0.1)
    Traceback (most recent call last):
    ...
    groundnav.errors.ConfigError: predict_time must be >= dt (0.5), got 0.1
    """

    v_resolution: float = 0.01
    yaw_rate_resolution: float = math.radians(0.1)
    dt: float = 0.1
    predict_time: float = 3.0
    obstacle_range: float = 5.0
    safety_margin: float = 0.0
    goal_radius: float = 0.0
    brake_check: bool = False
    stop_check: bool = False

    def __post_init__(self) -> None:
        for name in ("brake_check", "stop_check"):
            if not isinstance(getattr(self, name), bool):
                raise ConfigError(f"{name} must be true or false, got {getattr(self, name)!r}")
        _validate(self, ("v_resolution", "yaw_rate_resolution", "dt", "predict_time",
                         "obstacle_range"), ("safety_margin", "goal_radius"))
        if self.predict_time < self.dt:
            raise ConfigError(
                f"predict_time must be >= dt ({self.dt!r}), got {self.predict_time!r}"
            )


@dataclass(frozen=True)
class PythonRoboticsGains:
    """Gains of the ``"pythonrobotics"`` objective (A. Sakai et al., PythonRobotics
    ``dynamic_window_approach.py``; same defaults).

    Parameters
    ----------
    to_goal_cost_gain : float
        Weight of the final heading error (cost per rad).
    speed_cost_gain : float
        Weight of ``max_speed - v`` (cost per m/s).
    obstacle_cost_gain : float
        Weight of ``1 / (clearance + footprint radius)`` (cost per 1/m).
    stuck_speed : float
        Below this speed (m/s), best and current, the robot turns in place (the stuck fix).
    """

    to_goal_cost_gain: float = 0.15
    speed_cost_gain: float = 1.0
    obstacle_cost_gain: float = 1.0
    stuck_speed: float = 0.001

    def __post_init__(self) -> None:
        _validate(self, ("stuck_speed",),
                  ("to_goal_cost_gain", "speed_cost_gain", "obstacle_cost_gain"))


@dataclass(frozen=True)
class FoxGains:
    """Gains of the ``"fox1997"`` objective (D. Fox, W. Burgard, S. Thrun, IEEE RAM 4(1), 1997).

    Parameters
    ----------
    heading_gain : float
        Weight alpha of the heading term (dimensionless: the term is normalised to [0, 1]).
    distance_gain : float
        Weight beta of the clearance term (dimensionless).
    velocity_gain : float
        Weight gamma of the velocity term (dimensionless).
    distance_cap : float
        The paper's "large constant": clearance and free distance are capped here (m).
    brake_decel : float or None
        Braking deceleration vb of the admissibility test (m/s^2); None: ``max_accel``.
    brake_yaw_decel : float or None
        Yaw braking deceleration omega_b (rad/s^2); None: ``max_delta_yaw_rate``.
    """

    heading_gain: float = 0.15
    distance_gain: float = 0.2
    velocity_gain: float = 1.0
    distance_cap: float = 3.0
    brake_decel: float | None = None
    brake_yaw_decel: float | None = None

    def __post_init__(self) -> None:
        _validate(self, ("distance_cap",), ("heading_gain", "distance_gain", "velocity_gain"),
                  ("brake_decel", "brake_yaw_decel"))


@dataclass(frozen=True)
class RosGains:
    """Gains of the ``"ros"`` objective (ROS ``dwa_local_planner`` / ``base_local_planner``
    parameter names and defaults, wiki.ros.org/dwa_local_planner).

    Parameters
    ----------
    path_distance_bias : float
        Weight of the endpoint's distance to the path, and of the alignment term (cost per m).
    goal_distance_bias : float
        Weight of the endpoint's distance to the goal, and of the goal-front term (cost per m).
    occdist_scale : float
        Weight of the maximum obstacle cost along the trajectory (per costmap cost unit, 0-252).
    forward_point_distance : float
        Distance of the alignment point ahead of the endpoint (m).
    oscillation_reset_dist : float
        Travel that clears the oscillation flags (m).
    oscillation_reset_angle : float
        Rotation that clears the oscillation flags (rad).
    cost_scaling_factor : float
        Exponential decay k of the inflation cost ``252 exp(-k c)`` (1/m).
    inflation_clearance : float
        Clearance beyond which the obstacle cost is 0 (m).
    min_vel_x : float or None
        Least speed the planner commands (m/s; dwa_local_planner's ``min_vel_x``, default 0:
        no backward motion) while a sample at or above it keeps clear; below it only when
        none does (:class:`~groundnav.control.critics.MinVelocityCritic`). The robot's
        ``min_speed`` still bounds the window. None (the default): 0 for a circle, which
        turns in place to any heading without sweeping anything new, so it never needs to
        back to turn round; no bound for a rectangle, which may have to back out of a place
        it cannot turn in.
    """

    path_distance_bias: float = 32.0
    goal_distance_bias: float = 24.0
    occdist_scale: float = 0.01
    forward_point_distance: float = 0.325
    oscillation_reset_dist: float = 0.05
    oscillation_reset_angle: float = 0.2
    cost_scaling_factor: float = 10.0
    inflation_clearance: float = 0.55
    min_vel_x: float | None = None

    def __post_init__(self) -> None:
        if self.min_vel_x is not None:
            object.__setattr__(self, "min_vel_x", _at_most(
                "min_vel_x", require_finite("min_vel_x", self.min_vel_x)))
        _validate(self, ("cost_scaling_factor",),
                  ("path_distance_bias", "goal_distance_bias", "occdist_scale",
                   "forward_point_distance", "oscillation_reset_dist", "oscillation_reset_angle",
                   "inflation_clearance"))


@dataclass(frozen=True)
class PredictionSettings:
    """How moving obstacles (:class:`~groundnav.control.obstacles.MovingObstacles`) are
    predicted along the rollouts; shared by every controller that reads them.

    Parameters
    ----------
    prediction : bool
        Check each rollout step against the obstacles' constant-velocity positions at that
        step's time; False: against where they are now, held still (a static snapshot).
    prediction_horizon : float
        Predict this far ahead (s); later rollout steps are not checked against moving
        obstacles.
    prediction_inflation_rate : float
        Each disc's radius grows by this much per second of prediction (m/s).

    Examples
    --------
    >>> p = PredictionSettings(prediction_horizon=2.0)
    >>> p.prediction, p.prediction_horizon
    (True, 2.0)
    """

    prediction: bool = True
    prediction_horizon: float = 3.0
    prediction_inflation_rate: float = 0.1

    def __post_init__(self) -> None:
        if not isinstance(self.prediction, bool):
            raise ConfigError(f"prediction must be true or false, got {self.prediction!r}")
        _validate(self, ("prediction_horizon",), ("prediction_inflation_rate",))


def prediction_settings(config: Any) -> PredictionSettings:
    """The validated :class:`PredictionSettings` of a controller configuration that carries
    the three ``prediction*`` fields flat (MPPIConfig, RPPConfig): one definition of their
    ranges for every controller."""
    flag = config.prediction
    if not isinstance(flag, bool) and hasattr(flag, "item"):
        flag = flag.item()  # a NumPy scalar: numpy.bool_ becomes bool, anything else stays wrong
    return PredictionSettings(prediction=flag, prediction_horizon=config.prediction_horizon,
                              prediction_inflation_rate=config.prediction_inflation_rate)


#: Flat robot names -> RobotModel attributes.
_ROBOT_NAMES = {"robot_type": "shape", "robot_radius": "radius", "robot_length": "length",
                "robot_width": "width"}
_LIMIT_NAMES = tuple(f.name for f in dataclasses.fields(KinematicLimits))
#: The dataclass parts and their classes (besides the robot model).
_PARTS: dict[str, type] = {"window": WindowSettings, "pythonrobotics": PythonRoboticsGains,
                           "fox1997": FoxGains, "ros": RosGains,
                           "motion_prediction": PredictionSettings}
#: Flat name -> the part that holds it ("limits" and "robot" for the RobotModel).
_OWNER: dict[str, str] = {
    **{n: "limits" for n in _LIMIT_NAMES},
    **{n: "robot" for n in _ROBOT_NAMES},
    **{f.name: part for part, cls in _PARTS.items() for f in dataclasses.fields(cls)},
    "objective": "objective",
}
#: Every flat keyword DWAConfig accepts (and reads back), in the classic order.
FLAT_NAMES: tuple[str, ...] = tuple(_OWNER)


def _flat_value(config: DWAConfig, name: str) -> Any:
    owner = _OWNER[name]
    if owner == "limits":
        return getattr(config.robot_model.limits, name)
    if owner == "robot":
        return getattr(config.robot_model, _ROBOT_NAMES[name])
    if owner == "objective":
        return config.objective
    return getattr(getattr(config, owner), name)


@dataclass(frozen=True, init=False)
class DWAConfig:
    """Everything a :class:`~groundnav.control.dwa.DWAPlanner` needs, in three parts.

    One constructor takes either the parts, the classic flat keywords, or both (flat keywords
    then override fields of the given parts). Flat names and their parts (:data:`FLAT_NAMES`):

    - robot model: ``max_speed`` (m/s), ``min_speed`` (m/s), ``max_yaw_rate`` (rad/s),
      ``max_accel`` (m/s^2), ``max_delta_yaw_rate`` (rad/s^2) -> ``robot_model.limits``;
      ``robot_type`` ("circle" or "rectangle"), ``robot_radius``, ``robot_length``,
      ``robot_width`` (m) -> ``robot_model.shape/radius/length/width``;
    - :class:`WindowSettings`: ``v_resolution``, ``yaw_rate_resolution``, ``dt``,
      ``predict_time``, ``obstacle_range``, ``safety_margin``, ``goal_radius``;
    - :class:`PythonRoboticsGains`, :class:`FoxGains`, :class:`RosGains`: their fields;
    - :class:`PredictionSettings` (part ``motion_prediction``): ``prediction``,
      ``prediction_horizon``, ``prediction_inflation_rate`` (moving obstacles).

    Every flat name reads back as a read-only attribute (``config.max_speed`` is
    ``config.robot_model.limits.max_speed``).

    Parameters
    ----------
    robot_model : RobotModel, optional
        Footprint and kinematic limits (default: ``RobotModel()``, a 1 m disc with the classic
        PythonRobotics limits).
    window : WindowSettings, optional
        Sampling, horizon and safety settings.
    objective : str
        A name registered in :data:`groundnav.registry.OBJECTIVES` (``"pythonrobotics"``,
        ``"fox1997"``, ``"ros"`` or one added with
        :func:`groundnav.control.register_objective`).
    pythonrobotics, fox1997, ros : PythonRoboticsGains, FoxGains, RosGains, optional
        Gains of the built-in objectives.
    motion_prediction : PredictionSettings, optional
        How moving obstacles are predicted.
    **flat
        Classic flat keywords (see above).

    Raises
    ------
    ConfigError
        One line naming the field: an unknown keyword, a wrong part type, a bad value, an
        unregistered objective, resolutions coarser than the window, or too many samples.

    Examples
    --------
    >>> cfg = DWAConfig(max_speed=0.8, objective="fox1997", robot_radius=0.3, heading_gain=0.4)
    >>> cfg.robot_model.limits.max_speed, cfg.robot_model.radius, cfg.fox1997.heading_gain
    (0.8, 0.3, 0.4)
    >>> cfg.max_speed, cfg.dt
    (0.8, 0.1)
    >>> cfg.replace(dt=0.2).window.dt
    0.2
    >>> DWAConfig(dt=-1.0)
    Traceback (most recent call last):
    ...
    groundnav.errors.ConfigError: dt must be > 0, got -1.0
    """

    robot_model: RobotModel
    window: WindowSettings
    objective: str
    pythonrobotics: PythonRoboticsGains
    fox1997: FoxGains
    ros: RosGains
    motion_prediction: PredictionSettings

    def __init__(
        self,
        robot_model: RobotModel | None = None,
        window: WindowSettings | None = None,
        objective: str = "pythonrobotics",
        pythonrobotics: PythonRoboticsGains | None = None,
        fox1997: FoxGains | None = None,
        ros: RosGains | None = None,
        motion_prediction: PredictionSettings | None = None,
        **flat: Any,
    ) -> None:
        unknown = sorted(set(flat) - set(FLAT_NAMES))
        if unknown:
            raise ConfigError(f"unknown DWAConfig field(s) {unknown}; valid: {sorted(FLAT_NAMES)}")
        given = {"window": window, "pythonrobotics": pythonrobotics, "fox1997": fox1997,
                 "ros": ros, "motion_prediction": motion_prediction}
        for part, cls in _PARTS.items():
            value = given[part]
            if value is not None and not isinstance(value, cls):
                raise ConfigError(f"{part} must be a {cls.__name__}, got {type(value).__name__}")
            changes = {n: v for n, v in flat.items() if _OWNER[n] == part}
            base = cls() if value is None else value
            object.__setattr__(self, part, dataclasses.replace(base, **changes) if changes
                               else base)
        object.__setattr__(self, "robot_model", _robot(robot_model, flat))
        object.__setattr__(self, "objective", objective)
        self._check()

    def _check(self) -> None:
        if not isinstance(self.objective, str) or self.objective not in OBJECTIVES:
            raise ConfigError(
                f"objective must be one of {OBJECTIVES.names()}, got {self.objective!r}"
            )
        lim, w = self.robot_model.limits, self.window
        for name in _LIMIT_NAMES:  # before any arithmetic on them
            _at_most(name, getattr(lim, name))
        v_span = 2.0 * lim.max_accel * w.dt
        w_span = 2.0 * lim.max_delta_yaw_rate * w.dt
        if w.v_resolution > v_span:
            raise ConfigError(
                f"v_resolution must be <= 2*max_accel*dt = {v_span:g} so the dynamic window "
                f"holds a sample per step, got {w.v_resolution!r}"
            )
        if w.yaw_rate_resolution > w_span:
            raise ConfigError(
                f"yaw_rate_resolution must be <= 2*max_delta_yaw_rate*dt = {w_span:g} so the "
                f"dynamic window holds a sample per step, got {w.yaw_rate_resolution!r}"
            )
        # the widest window: the acceleration reach, but never beyond the limits themselves
        n_v = min(v_span, lim.max_speed - lim.min_speed) / w.v_resolution + 2
        n_w = min(w_span, 2.0 * lim.max_yaw_rate) / w.yaw_rate_resolution + 2
        k = n_v * n_w  # floats: every factor is bounded above, so no overflow
        if k > MAX_SAMPLES:
            raise ConfigError(
                f"v_resolution={w.v_resolution!r} and yaw_rate_resolution="
                f"{w.yaw_rate_resolution!r} give ~{_count(k)} samples; at most "
                f"{MAX_SAMPLES:,} are allowed"
            )
        steps = math.ceil(w.predict_time / w.dt - 1e-9)
        if k * steps > MAX_ROLLOUT_POSES:
            raise ConfigError(
                f"predict_time={w.predict_time!r} s at dt={w.dt!r} s ({steps:,} steps) "
                f"with ~{_count(k)} samples rolls out ~{_count(k * steps)} poses per control step; "
                f"at most {MAX_ROLLOUT_POSES:,} are allowed (shorten predict_time or coarsen "
                "the resolutions)"
            )

    def __getattr__(self, name: str) -> Any:
        # only called when normal lookup fails: the read-only flat view
        if name in _OWNER:
            return _flat_value(self, name)
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    @classmethod
    def from_dict(cls, values: Mapping[str, Any]) -> DWAConfig:
        """Config from a mapping of flat names (ConfigError naming unknown keys).

        Examples
        --------
        >>> DWAConfig.from_dict({"objective": "ros", "occdist_scale": 0.02}).ros.occdist_scale
        0.02
        """
        return cls(**dict(values))

    def flat(self) -> dict[str, Any]:
        """Every flat name and its value: ``DWAConfig(**cfg.flat()) == cfg``."""
        return {name: _flat_value(self, name) for name in FLAT_NAMES}

    def replace(self, **changes: Any) -> DWAConfig:
        """Copy with some flat names or parts changed (validated again)."""
        return dataclasses.replace(self, **changes)

    def limits(self) -> KinematicLimits:
        """The kinematic limits (``robot_model.limits``)."""
        return self.robot_model.limits

    def robot(self) -> RobotModel:
        """The robot model (``robot_model``)."""
        return self.robot_model


def _robot(model: RobotModel | None, flat: Mapping[str, Any]) -> RobotModel:
    """``model`` (default RobotModel()) with the flat robot and limit names applied."""
    if model is not None and not isinstance(model, RobotModel):
        raise ConfigError(f"robot_model must be a RobotModel, got {type(model).__name__}")
    base = RobotModel() if model is None else model
    limits = {n: v for n, v in flat.items() if _OWNER[n] == "limits"}
    shape = {_ROBOT_NAMES[n]: v for n, v in flat.items() if _OWNER[n] == "robot"}
    if "shape" in shape and shape["shape"] not in SHAPES:
        raise ConfigError(f"robot_type must be one of {SHAPES}, got {shape['shape']!r}")
    if not limits and not shape:
        return base
    return dataclasses.replace(base, limits=dataclasses.replace(base.limits, **limits), **shape)
