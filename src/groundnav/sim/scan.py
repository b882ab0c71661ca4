"""LaserScan geometry: the range sensor as beams, ray cast against the true obstacles.

The :class:`~groundnav.sim.sensor.RangeSensor` decides *which* obstacles are seen; a robotics
tool wants the scan itself (``sensor_msgs/LaserScan``: beam angles and the range of the first
return along each). :func:`cast_scan` computes it against the true world, vectorised over beams
and obstacles (no Python loop per beam or per obstacle):

- a disc (a point obstacle thickened by ``obstacle_radius``) returns where the ray enters it;
- a point obstacle of radius 0 has no area a ray could hit: it returns, at its distance, on the
  beam whose angular bin (``angle +- increment / 2``) holds its bearing, as a point cloud
  rendered into a scan would;
- an occupied cell of ``grid`` and a wall segment return where the ray meets them (the slab
  method for boxes, a 2x2 solve for segments);

the nearest return along a beam wins (occlusion), and a beam with nothing within ``range_max``
reports ``inf`` (REP 117: no return in range). Angles follow REP 103 (counter-clockwise from
the robot's +x axis); the beams cover the full circle, ``angle_min = -pi`` and
``angle_max = pi - increment``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from groundnav.errors import ConfigError
from groundnav.geometry import require_positive
from groundnav.grid import OccupancyGrid

#: Beams of a scan unless a caller asks otherwise (1 degree apart).
DEFAULT_BEAMS = 360
_BUDGET = 1 << 22  # beam x obstacle pairs per chunk


@dataclass(frozen=True)
class ScanGeometry:
    """The beam layout of a 360-degree scan: ``beams`` rays from ``angle_min`` (rad) every
    ``angle_increment`` (rad), returns up to ``range_max`` (m).

    Examples
    --------
    >>> g = ScanGeometry.full_circle(4, 3.0)
    >>> g.angles().round(4).tolist(), round(g.angle_max, 4)
    ([-3.1416, -1.5708, 0.0, 1.5708], 1.5708)
    """

    beams: int
    angle_min: float
    angle_increment: float
    range_max: float
    range_min: float = 0.0

    @classmethod
    def full_circle(cls, beams: int, range_max: float) -> ScanGeometry:
        """``beams`` rays evenly over the full circle, the first pointing backwards (-pi)."""
        if isinstance(beams, bool) or not isinstance(beams, int | np.integer) or beams < 1:
            raise ConfigError(f"scan beams must be an integer >= 1, got {beams!r}")
        require_positive("scan range_max", range_max)
        return cls(int(beams), -math.pi, 2.0 * math.pi / int(beams), float(range_max))

    @property
    def angle_max(self) -> float:
        """The last beam's angle (rad)."""
        return self.angle_min + (self.beams - 1) * self.angle_increment

    def angles(self) -> np.ndarray:
        """Every beam's angle in the sensor frame (rad), shape (beams,)."""
        return self.angle_min + self.angle_increment * np.arange(self.beams)

    def beam_of(self, bearing: np.ndarray) -> np.ndarray:
        """The beam whose angular bin holds each bearing (rad, sensor frame)."""
        k = np.floor((np.asarray(bearing) - self.angle_min) / self.angle_increment + 0.5)
        return np.mod(k, self.beams).astype(int)


def cast_scan(
    geometry: ScanGeometry,
    pose: tuple[float, float, float] | np.ndarray,
    points: np.ndarray,
    obstacle_radius: float = 0.0,
    grid: OccupancyGrid | None = None,
    segments: np.ndarray | None = None,
) -> np.ndarray:
    """Range (m) of the first return along every beam of a scan taken at ``pose``.

    Parameters
    ----------
    geometry : ScanGeometry
        Beam layout and maximum range.
    pose : (x, y, yaw)
        Sensor pose in the world (m, m, rad); beam angles are relative to ``yaw``.
    points : ndarray, shape (M, 2)
        Point obstacle centres (m), discs of ``obstacle_radius``.
    obstacle_radius : float
        Disc radius (m), 0 for plain points (see the module docstring).
    grid : OccupancyGrid, optional
        Occupied cells (squares) of the true world.
    segments : ndarray, shape (S, 4), optional
        Wall segments ``x0, y0, x1, y1`` (m).

    Returns
    -------
    ndarray of float, shape (beams,)
        The range of each beam's nearest return, ``inf`` where none is within ``range_max``.

    Examples
    --------
    >>> g = ScanGeometry.full_circle(4, 3.0)
    >>> cast_scan(g, (0.0, 0.0, 0.0), np.array([[2.0, 0.0], [0.0, 5.0]]), 0.5).tolist()
    [inf, inf, 1.5, inf]
    >>> cast_scan(g, (0.0, 0.0, math.pi / 2), np.array([[2.0, 0.0]])).tolist()  # a bare point
    [inf, 2.0, inf, inf]
    """
    x, y, yaw = (float(v) for v in np.asarray(pose, dtype=float).reshape(3))
    o = np.array([x, y])
    world_angles = yaw + geometry.angles()
    d = np.column_stack([np.cos(world_angles), np.sin(world_angles)])  # (B, 2)
    rmax = geometry.range_max
    best = np.full(geometry.beams, np.inf)
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    if len(pts):
        rel = pts - o
        dist = np.hypot(rel[:, 0], rel[:, 1])
        rel = rel[dist <= rmax + obstacle_radius]
        if len(rel):
            if obstacle_radius > 0:
                best = np.minimum(best, _discs(d, rel, obstacle_radius))
            else:
                rng = np.hypot(rel[:, 0], rel[:, 1])
                beam = geometry.beam_of(np.arctan2(rel[:, 1], rel[:, 0]) - yaw)
                np.minimum.at(best, beam, rng)
    if grid is not None and grid.occupied.any():
        centres = grid.occupied_points()
        half = 0.5 * grid.resolution
        near = np.hypot(*(centres - o).T) <= rmax + half * math.sqrt(2.0)
        if near.any():
            best = np.minimum(best, _boxes(d, centres[near] - o, half))
    segs = np.zeros((0, 4)) if segments is None else np.asarray(segments, dtype=float)
    if len(segs):
        best = np.minimum(best, _segments(d, segs.reshape(-1, 4) - np.tile(o, 2)))
    best[best > rmax] = np.inf
    return best


def _chunks(n_beams: int, n_obstacles: int) -> list[slice]:
    """Slices of the obstacles so that a chunk's (beams, obstacles) arrays stay bounded."""
    step = max(1, _BUDGET // max(n_beams, 1))
    return [slice(s, s + step) for s in range(0, n_obstacles, step)]


def _discs(d: np.ndarray, rel: np.ndarray, radius: float) -> np.ndarray:
    """Nearest entry distance of each ray (unit directions ``d``) into discs at ``rel``."""
    out = np.full(len(d), np.inf)
    for s in _chunks(len(d), len(rel)):
        q = rel[s]
        t = d @ q.T                                              # (B, M) along the ray
        perp2 = np.einsum("ij,ij->i", q, q)[None, :] - t**2
        half = np.sqrt(np.maximum(radius**2 - perp2, 0.0))
        enter = np.where(perp2 <= radius**2, t - half, np.inf)
        inside = np.einsum("ij,ij->i", q, q) <= radius**2         # the sensor in a disc
        enter = np.where(inside[None, :], 0.0, enter)
        enter = np.where((enter >= 0.0) | inside[None, :], enter, np.inf)
        out = np.minimum(out, enter.min(axis=1))
    return out


def _boxes(d: np.ndarray, rel: np.ndarray, half: float) -> np.ndarray:
    """Nearest entry distance of each ray into axis-aligned squares (centres ``rel``)."""
    out = np.full(len(d), np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / d                                            # inf along an axis
    for s in _chunks(len(d), len(rel)):
        c = rel[s]
        lo = [(c[None, :, i] - half) * inv[:, None, i] for i in (0, 1)]
        hi = [(c[None, :, i] + half) * inv[:, None, i] for i in (0, 1)]
        near = [np.minimum(a, b) for a, b in zip(lo, hi, strict=True)]
        far = [np.maximum(a, b) for a, b in zip(lo, hi, strict=True)]
        for i in (0, 1):  # a ray parallel to a slab: inside it for all t, or never
            par = d[:, i] == 0.0
            if par.any():
                within = np.abs(c[:, i]) <= half
                near[i][par] = np.where(within, -np.inf, np.inf)[None, :]
                far[i][par] = np.where(within, np.inf, -np.inf)[None, :]
        t0 = np.maximum(near[0], near[1])
        t1 = np.minimum(far[0], far[1])
        hit = (t0 <= t1) & (t1 >= 0.0)
        out = np.minimum(out, np.where(hit, np.maximum(t0, 0.0), np.inf).min(axis=1))
    return out


def _segments(d: np.ndarray, rel: np.ndarray) -> np.ndarray:
    """Nearest intersection distance of each ray with segments (rows relative to the sensor)."""
    a, e = rel[:, :2], rel[:, 2:] - rel[:, :2]                    # segment a + u e, u in [0, 1]
    # solve t d = a + u e  ->  t (d x e) = a x e,  u (d x e) = a x d
    den = d[:, None, 0] * e[None, :, 1] - d[:, None, 1] * e[None, :, 0]
    axe = a[:, 0] * e[:, 1] - a[:, 1] * e[:, 0]
    axd = a[None, :, 0] * d[:, None, 1] - a[None, :, 1] * d[:, None, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = axe[None, :] / den
        u = axd / den
    ok = (den != 0.0) & (t >= 0.0) & (u >= 0.0) & (u <= 1.0)
    return np.where(ok, t, np.inf).min(axis=1) if rel.size else np.full(len(d), np.inf)
