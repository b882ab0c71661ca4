"""The robot-radius zone around obstacle cells, as a distance field a plot can contour.

A grid's inflated cells are the cells whose *centre* lies within the radius of an occupied cell's
centre (:meth:`groundnav.grid.OccupancyGrid.inflated`). When the radius is small against the
resolution (1 m on 2 m cells) no cell qualifies and the inflation is invisible, though the robot
still cannot bring its centre within the radius of an obstacle. This module measures the distance
from points to the nearest occupied cell's *square* on a raster finer than the grid, so a plot can
draw the true radius as an outline at any resolution. No matplotlib here: it returns arrays.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import ndimage

from groundnav.grid import OccupancyGrid

MAX_SAMPLES = 4_000_000
MAX_FACTOR = 16


def supersampling(grid: OccupancyGrid, radius: float, cells: int) -> int:
    """Raster refinement factor: about four samples per radius (at least one per cell), at most
    :data:`MAX_FACTOR`, and no more than :data:`MAX_SAMPLES` samples over ``cells`` grid cells."""
    want = math.ceil(4.0 * grid.resolution / radius) if radius > 0 else 1
    budget = math.isqrt(max(MAX_SAMPLES // max(cells, 1), 1))
    return int(max(1, min(want, MAX_FACTOR, budget)))


def obstacle_distance(
    grid: OccupancyGrid,
    radius: float,
    window: tuple[float, float, float, float] | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """Sample x (W,), y (H,) and distance (H, W) in m to the nearest occupied cell square.

    The raster covers ``window`` (xmin, xmax, ymin, ymax; default the whole grid) plus the radius,
    so obstacles just outside the window still count. Samples are sub-cell centres ``h`` apart
    (see :func:`supersampling`); the distance is the exact Euclidean distance between sub-cell
    centres (``scipy.ndimage.distance_transform_edt``) minus ``h/2``, which is exact along the axes
    and at most ``0.21 h`` too large near a corner. None when nothing is occupied.
    """
    if not grid.occupied.any():
        return None
    res = grid.resolution
    ox, oy = grid.origin
    xmin, xmax, ymin, ymax = grid.extent if window is None else window
    margin = math.ceil(radius / res) + 1
    c0 = max(0, math.floor((xmin - ox) / res) - margin)
    c1 = min(grid.cols, math.ceil((xmax - ox) / res) + margin)
    r0 = max(0, math.floor((ymin - oy) / res) - margin)
    r1 = min(grid.rows, math.ceil((ymax - oy) / res) + margin)
    occ = grid.occupied[r0:r1, c0:c1]
    if occ.size == 0 or not occ.any():
        return None
    k = supersampling(grid, radius, occ.size)
    h = res / k
    fine = np.repeat(np.repeat(occ, k, axis=0), k, axis=1)
    dist = np.maximum(ndimage.distance_transform_edt(~fine, sampling=h) - h / 2, 0.0)
    xs = ox + c0 * res + (np.arange(fine.shape[1]) + 0.5) * h
    ys = oy + r0 * res + (np.arange(fine.shape[0]) + 0.5) * h
    return xs, ys, dist


__all__ = ["MAX_FACTOR", "MAX_SAMPLES", "obstacle_distance", "supersampling"]
