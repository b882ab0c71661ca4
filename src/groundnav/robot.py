"""Robot model: kinematic limits, footprint and a pure unicycle step.

Motion model (used by ``step``, ``step_array`` and the DWA rollout alike): the classic
PythonRobotics Euler scheme. Over one step of length ``dt`` the yaw is updated first,
``yaw += omega * dt``, then the position moves along the *new* heading,
``x += v * cos(yaw) * dt``, ``y += v * sin(yaw) * dt``. Geometrically the robot turns in place and
then drives a straight segment; ``groundnav.sim.world.World.motion_clearance`` checks exactly that
motion.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from groundnav.errors import ConfigError
from groundnav.geometry import Pose, Twist, require_finite, require_positive

SHAPES = ("circle", "rectangle")


@dataclass(frozen=True)
class KinematicLimits:
    """Speed and acceleration limits of a unicycle (differential-drive) robot.

    Parameters
    ----------
    max_speed : float
        Fastest forward speed (m/s), > 0.
    min_speed : float
        Slowest speed (m/s); negative lets the robot reverse. At most ``max_speed``.
    max_yaw_rate : float
        Fastest turn (rad/s), > 0.
    max_accel : float
        Linear acceleration and braking limit (m/s^2), > 0.
    max_delta_yaw_rate : float
        Angular acceleration limit (rad/s^2), > 0.

    Raises
    ------
    ConfigError
        Naming the first field that is not finite, not positive, or inconsistent.

    Examples
    --------
    >>> KinematicLimits(max_speed=2.0, min_speed=-0.3).max_speed
    2.0
    >>> KinematicLimits(min_speed=3.0)
    Traceback (most recent call last):
    ...
    groundnav.errors.ConfigError: min_speed must be <= max_speed (1.0), got 3.0
    """

    max_speed: float = 1.0
    min_speed: float = -0.5
    max_yaw_rate: float = math.radians(40.0)
    max_accel: float = 0.2
    max_delta_yaw_rate: float = math.radians(40.0)

    def __post_init__(self) -> None:
        object.__setattr__(self, "max_speed", require_positive("max_speed", self.max_speed))
        object.__setattr__(self, "min_speed", require_finite("min_speed", self.min_speed))
        for name in ("max_yaw_rate", "max_accel", "max_delta_yaw_rate"):
            object.__setattr__(self, name, require_positive(name, getattr(self, name)))
        if self.min_speed > self.max_speed:
            raise ConfigError(
                f"min_speed must be <= max_speed ({self.max_speed!r}), got {self.min_speed!r}"
            )


@dataclass(frozen=True)
class RobotModel:
    """Footprint plus kinematic limits of a unicycle robot.

    Parameters
    ----------
    limits : KinematicLimits
        Speed and acceleration limits.
    shape : {"circle", "rectangle"}
        Footprint shape, centred on the pose.
    radius : float
        Circle radius (m); used when ``shape`` is ``"circle"``.
    length, width : float
        Rectangle size (m), length along the heading; used when ``shape`` is ``"rectangle"``.

    Examples
    --------
    >>> box = RobotModel(shape="rectangle", length=0.6, width=0.4)
    >>> round(box.footprint_radius, 4), box.inscribed_radius
    (0.3606, 0.2)
    >>> box.step(Pose(0.0, 0.0, 0.0), Twist(1.0, 0.0), dt=0.5)
    Pose(x=0.5, y=0.0, yaw=0.0)
    """

    limits: KinematicLimits = field(default_factory=KinematicLimits)
    shape: str = "circle"
    radius: float = 1.0
    length: float = 1.2
    width: float = 0.5

    def __post_init__(self) -> None:
        if not isinstance(self.limits, KinematicLimits):
            raise ConfigError(f"limits must be a KinematicLimits, got {self.limits!r}")
        if self.shape not in SHAPES:
            raise ConfigError(f"robot shape must be one of {SHAPES}, got {self.shape!r}")
        object.__setattr__(self, "radius", require_positive("robot_radius", self.radius))
        object.__setattr__(self, "length", require_positive("robot_length", self.length))
        object.__setattr__(self, "width", require_positive("robot_width", self.width))

    @property
    def footprint_radius(self) -> float:
        """Radius of the smallest centred disc containing the footprint (m)."""
        if self.shape == "circle":
            return self.radius
        return 0.5 * math.hypot(self.length, self.width)

    @property
    def inscribed_radius(self) -> float:
        """Radius of the largest circle inside the footprint (the circle, or half the shorter
        side): the robot certainly collides when an obstacle is closer than this."""
        if self.shape == "circle":
            return self.radius
        return 0.5 * min(self.length, self.width)

    def step(self, pose: Pose, twist: Twist, dt: float) -> Pose:
        """Pose after applying ``twist`` for ``dt`` seconds (Euler, yaw first; see module doc).

        Parameters
        ----------
        pose : Pose
            Start pose (m, m, rad).
        twist : Twist
            Command (m/s, rad/s), held for ``dt``.
        dt : float
            Time step (s), > 0.

        Returns
        -------
        Pose
            The pose after ``dt``; yaw is not wrapped.
        """
        dt = require_positive("dt", dt)
        out = self.step_array(pose.as_array(), np.array([twist.v, twist.omega], float), dt)
        return Pose(float(out[0]), float(out[1]), float(out[2]))

    def step_array(self, poses: np.ndarray, twists: np.ndarray, dt: float) -> np.ndarray:
        """Vectorised ``step``: poses (..., 3) and twists (..., 2) broadcast; returns (..., 3).

        Yaw is not wrapped, so repeated steps stay continuous.

        Parameters
        ----------
        poses : numpy.ndarray
            (..., 3) poses (m, m, rad).
        twists : numpy.ndarray
            (..., 2) commands (m/s, rad/s).
        dt : float
            Time step (s); not checked here (the hot path), :meth:`step` checks it.

        Returns
        -------
        numpy.ndarray
            (..., 3) poses after ``dt``.

        Examples
        --------
        >>> import numpy as np
        >>> RobotModel().step_array(np.zeros((2, 3)), np.array([[1.0, 0.0], [0.0, 1.0]]), 0.5)
        array([[0.5, 0. , 0. ],
               [0. , 0. , 0.5]])
        """
        p = np.asarray(poses, dtype=float)
        u = np.asarray(twists, dtype=float)
        yaw = p[..., 2] + u[..., 1] * dt
        x = p[..., 0] + u[..., 0] * np.cos(yaw) * dt
        y = p[..., 1] + u[..., 0] * np.sin(yaw) * dt
        return np.stack(np.broadcast_arrays(x, y, yaw), axis=-1)
