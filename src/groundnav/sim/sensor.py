"""RangeSensor: reveals unknown obstacles within range and line of sight of the robot."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from groundnav.geometry import require_positive
from groundnav.grid import OccupancyGrid


@dataclass(frozen=True)
class RangeSensor:
    """An ideal 360-degree range sensor.

    An obstacle point is seen when it is within ``range`` metres of the sensor and the straight
    ray to it is not blocked by another obstacle disc (radius ``obstacle_radius``) or an occupied
    cell of the true ``grid``. Discs of radius 0 (plain points) occlude nothing.

    Parameters
    ----------
    range : float
        Sensing range (m), > 0.

    Raises
    ------
    ConfigError
        If ``range`` is not a finite number > 0.

    Examples
    --------
    >>> import numpy as np
    >>> sensor = RangeSensor(3.0)
    >>> pts = np.array([[1.0, 0.0], [2.0, 0.0], [5.0, 0.0]])
    >>> sensor.visible((0.0, 0.0), pts).tolist()  # points occlude nothing
    [True, True, False]
    >>> sensor.visible((0.0, 0.0), pts, obstacle_radius=0.3).tolist()  # the first hides the second
    [True, False, False]
    """

    range: float

    def __post_init__(self) -> None:
        require_positive("sensor.range", self.range)

    def visible(
        self,
        origin: tuple[float, float],
        points: np.ndarray,
        *,
        obstacle_radius: float = 0.0,
        occluders: np.ndarray | None = None,
        grid: OccupancyGrid | None = None,
    ) -> np.ndarray:
        """Which of ``points`` the sensor sees from ``origin``.

        Parameters
        ----------
        origin : (float, float)
            Sensor position (m).
        points : ndarray, shape (M, 2)
            Candidate obstacle centres (m).
        obstacle_radius : float
            Radius (m) of every obstacle disc, targets and occluders alike.
        occluders : ndarray, shape (O, 2), optional
            Discs that may block the view (default: ``points`` themselves).
        grid : OccupancyGrid, optional
            Occupied cells that block the view too (a map file's walls).

        Returns
        -------
        ndarray of bool, shape (M,)
            True where the point is in range and in line of sight.

        Examples
        --------
        >>> from groundnav.grid import OccupancyGrid
        >>> wall = OccupancyGrid.from_ascii([".#.."])  # one occupied cell at x in [1, 2]
        >>> pts = np.array([[3.5, 0.5], [0.5, 0.5]])
        >>> RangeSensor(5.0).visible((0.5, 0.5), pts, grid=wall).tolist()
        [False, True]
        """
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        o = np.asarray(origin, dtype=float)
        rel = pts - o
        dist = np.hypot(rel[:, 0], rel[:, 1])
        seen = dist <= self.range + obstacle_radius
        idx = np.flatnonzero(seen)
        if idx.size == 0:
            return seen
        occ = pts if occluders is None else np.asarray(occluders, dtype=float).reshape(-1, 2)
        if obstacle_radius > 0 and len(occ):
            near = occ[np.hypot(*(occ - o).T) <= self.range + 2 * obstacle_radius]
            if len(near):
                seg = rel[idx]                                     # (C, 2)
                seg_len2 = np.maximum(np.einsum("ij,ij->i", seg, seg), 1e-18)
                q = near - o                                       # (O, 2)
                t = (q @ seg.T) / seg_len2                         # (O, C)
                # An occluder blocks the ray when it lies strictly between sensor and target
                # (its centre projects inside the segment, short of the target's own disc).
                foot = t[..., None] * seg[None]                     # (O, C, 2)
                d = np.hypot(*(q[:, None, :] - foot).transpose(2, 0, 1))
                seg_len = np.sqrt(seg_len2)
                before = (t > 0) & (t * seg_len < seg_len - 2 * obstacle_radius + 1e-9)
                blocked = ((d < obstacle_radius) & before).any(axis=0)
                seen[idx[blocked]] = False
                idx = np.flatnonzero(seen)
        if grid is not None and idx.size:
            step = grid.resolution / 3.0
            n = int(np.ceil(dist[idx].max() / step)) + 1
            t = np.linspace(0.0, 1.0, n)[None, :, None]
            ray = o + t * rel[idx][:, None, :]                     # (C, n, 2)
            hit = grid.is_occupied_at(ray[..., 0].ravel(), ray[..., 1].ravel()).reshape(len(idx), n)
            own_r, own_c = grid.world_to_cell(pts[idx, 0], pts[idx, 1])
            ray_r, ray_c = grid.world_to_cell(ray[..., 0], ray[..., 1])
            own = (ray_r == own_r[:, None]) & (ray_c == own_c[:, None])
            seen[idx[(hit & ~own).any(axis=1)]] = False
        return seen

    def visible_discs(
        self,
        origin: tuple[float, float],
        centres: np.ndarray,
        radii: np.ndarray,
        *,
        occluders: np.ndarray | None = None,
        occluder_radius: float = 0.0,
        grid: OccupancyGrid | None = None,
    ) -> np.ndarray:
        """Which discs of different radii (the moving obstacles) the sensor sees.

        A disc is seen when its near edge is within range and the ray to its centre passes
        clear of every other disc in front of it (the other ``centres`` with their ``radii``,
        and ``occluders`` of radius ``occluder_radius``: the static obstacles) and of the
        occupied cells of ``grid``. Like :meth:`visible`, a ray is blocked by a disc whose
        centre lies within its radius of the ray, in front of the target's own disc.

        Examples
        --------
        >>> s = RangeSensor(5.0)
        >>> c = np.array([[1.0, 0.0], [3.0, 0.0], [3.0, 2.0]])
        >>> s.visible_discs((0.0, 0.0), c, np.array([0.3, 0.2, 0.2])).tolist()
        [True, False, True]
        """
        pts = np.asarray(centres, dtype=float).reshape(-1, 2)
        rad = np.asarray(radii, dtype=float).reshape(len(pts))
        o = np.asarray(origin, dtype=float)
        rel = pts - o
        dist = np.hypot(rel[:, 0], rel[:, 1])
        seen = dist - rad <= self.range
        if not seen.any():
            return seen
        static = np.zeros((0, 2)) if occluders is None else np.asarray(occluders, float)
        occ = np.vstack([pts, static.reshape(-1, 2)])
        occ_r = np.concatenate([rad, np.full(len(occ) - len(pts), float(occluder_radius))])
        keep = (occ_r > 0) & (np.hypot(*(occ - o).T) - occ_r <= self.range)
        occ, occ_r = occ[keep], occ_r[keep]
        idx = np.flatnonzero(seen)
        if len(occ):
            seg = rel[idx]
            seg_len2 = np.maximum(np.einsum("ij,ij->i", seg, seg), 1e-18)
            q = occ - o
            t = (q @ seg.T) / seg_len2                                  # (O, C)
            foot = t[..., None] * seg[None]
            d = np.hypot(*(q[:, None, :] - foot).transpose(2, 0, 1))
            seg_len = np.sqrt(seg_len2)
            before = (t > 0) & (t * seg_len < seg_len - rad[idx][None] - occ_r[:, None] + 1e-9)
            blocked = ((d < occ_r[:, None]) & before).any(axis=0)
            seen[idx[blocked]] = False
            idx = np.flatnonzero(seen)
        if grid is not None and idx.size:
            step = grid.resolution / 3.0
            n = int(np.ceil(dist[idx].max() / step)) + 1
            tt = np.linspace(0.0, 1.0, n)[None, :, None]
            ray = o + tt * rel[idx][:, None, :]
            hit = grid.is_occupied_at(ray[..., 0].ravel(), ray[..., 1].ravel()).reshape(len(idx), n)
            own = np.hypot(*(ray - pts[idx][:, None, :]).transpose(2, 0, 1)) <= rad[idx][:, None]
            seen[idx[(hit & ~own).any(axis=1)]] = False
        return seen
