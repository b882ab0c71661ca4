"""Small frozen geometric types in SI units (metres, radians; yaw counter-clockwise from +x)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from groundnav.errors import ConfigError, short_repr


def wrap_angle(angle: float | np.ndarray) -> float | np.ndarray:
    """Wrap an angle (or array of angles) in rad to [-pi, pi).

    Examples
    --------
    >>> import math
    >>> wrap_angle(1.5 * math.pi), wrap_angle(math.pi)
    (-1.5707963267948966, -3.141592653589793)
    """
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def require_finite(name: str, value: float) -> float:
    """Return ``value`` as float or raise ConfigError naming ``name`` when it is NaN/inf.

    Parameters
    ----------
    name : str
        The field name the message shows.
    value : float
        Anything ``float()`` accepts.

    Returns
    -------
    float

    Raises
    ------
    ConfigError
        If ``value`` is not a number or not finite.

    Examples
    --------
    >>> require_finite("robot.radius", float("nan"))
    Traceback (most recent call last):
    ...
    groundnav.errors.ConfigError: robot.radius must be finite, got nan
    """
    try:
        v = float(value)
    except (TypeError, ValueError, OverflowError):  # OverflowError: an int beyond 1.8e308
        raise ConfigError(f"{name} must be a finite number, got {short_repr(value)}") from None
    if not math.isfinite(v):
        raise ConfigError(f"{name} must be finite, got {short_repr(value)}")
    return v


def require_positive(name: str, value: float, allow_zero: bool = False) -> float:
    """Return ``value`` as float or raise ConfigError unless it is finite and > 0 (>= 0).

    Parameters
    ----------
    name : str
        The field name the message shows.
    value : float
        The value to check.
    allow_zero : bool
        Accept 0 too.

    Returns
    -------
    float

    Raises
    ------
    ConfigError
        If ``value`` is not finite, negative, or 0 without ``allow_zero``.

    Examples
    --------
    >>> require_positive("robot_radius", 0, allow_zero=True)
    0.0
    >>> require_positive("dt", 0)
    Traceback (most recent call last):
    ...
    groundnav.errors.ConfigError: dt must be > 0, got 0
    """
    v = require_finite(name, value)
    if v < 0 or (v == 0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise ConfigError(f"{name} must be {bound}, got {short_repr(value)}")
    return v


@dataclass(frozen=True)
class Pose:
    """Planar pose: position in metres, yaw in radians counter-clockwise from +x.

    Raises
    ------
    ConfigError
        If a field is not finite.

    Examples
    --------
    >>> p = Pose(1.0, 2.0, 0.5)
    >>> p.xy, p.distance_to(4.0, 6.0), p.as_array().tolist()
    ((1.0, 2.0), 5.0, [1.0, 2.0, 0.5])
    """

    x: float
    y: float
    yaw: float = 0.0

    def __post_init__(self) -> None:
        for name in ("x", "y", "yaw"):
            require_finite(f"pose.{name}", getattr(self, name))

    @property
    def xy(self) -> tuple[float, float]:
        """Position (x, y) in m."""
        return (self.x, self.y)

    def distance_to(self, x: float, y: float) -> float:
        """Euclidean distance in m from the position to (x, y)."""
        return math.hypot(x - self.x, y - self.y)

    def as_array(self) -> np.ndarray:
        """[x, y, yaw] as a float array (m, m, rad)."""
        return np.array([self.x, self.y, self.yaw], dtype=float)


@dataclass(frozen=True)
class Twist:
    """Velocity command of a unicycle: forward speed v (m/s) and yaw rate omega (rad/s)."""

    v: float = 0.0
    omega: float = 0.0


def polyline_length(points: np.ndarray) -> float:
    """Length in metres of an (N, 2) polyline (0 for fewer than two points).

    Examples
    --------
    >>> polyline_length([[0.0, 0.0], [3.0, 4.0], [3.0, 5.0]])
    6.0
    """
    pts = np.asarray(points, dtype=float)
    if len(pts) < 2:
        return 0.0
    return float(np.hypot(*np.diff(pts, axis=0).T).sum())


def point_to_polyline_distance(points: np.ndarray, polyline: np.ndarray) -> np.ndarray:
    """Distance from each of (M, 2) ``points`` to the (N, 2) ``polyline`` (segments), in metres.

    A one-point polyline is a point.

    Examples
    --------
    >>> point_to_polyline_distance([[1.0, 1.0], [5.0, 0.0]], [[0.0, 0.0], [4.0, 0.0]])
    array([1., 1.])
    """
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    line = np.asarray(polyline, dtype=float).reshape(-1, 2)
    if len(line) == 1:
        return np.hypot(*(p - line[0]).T)
    a = line[:-1]
    ab = line[1:] - a
    denom = np.einsum("ij,ij->i", ab, ab)
    denom = np.where(denom == 0.0, 1.0, denom)
    ap = p[:, None, :] - a[None, :, :]
    t = np.clip(np.einsum("mij,ij->mi", ap, ab) / denom, 0.0, 1.0)
    closest = a[None] + t[..., None] * ab[None]
    return np.hypot(*(p[:, None, :] - closest).transpose(2, 0, 1)).min(axis=1)
