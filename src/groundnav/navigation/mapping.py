"""The navigator's map during a run: the global grid with the sensed obstacles stamped in, and
its inflation, updated only around what changed.

Inflating by ``radius`` marks every cell whose centre lies within ``radius`` of an occupied
cell's centre (:meth:`~groundnav.grid.OccupancyGrid.inflated`). Adding occupied cells can only
add inflated cells, and only within ``radius`` of the new ones, so the update ORs a precomputed
disc of cell offsets around each new cell: O(new cells x disc) instead of a distance transform
of the whole map at every sensing event. The result is memoised on the new grid, so a planner
inflating it by the same radius reuses it. Forgetting obstacles is rare (a recovery behaviour)
and rebuilds the map.
"""

from __future__ import annotations

import math

import numpy as np

from groundnav.grid import OccupancyGrid

#: Relative tolerance of the inflation radius, as in OccupancyGrid.inflated.
_EPS = 1e-9


def disc_offsets(radius: float, resolution: float) -> np.ndarray:
    """(D, 2) integer (row, col) offsets of the cells whose centres are within ``radius`` m of
    a cell's centre on a grid of ``resolution`` m (the cell itself included).

    Examples
    --------
    >>> disc_offsets(1.0, 1.0).tolist()
    [[-1, 0], [0, -1], [0, 0], [0, 1], [1, 0]]
    """
    reach = radius + _EPS * max(1.0, radius)
    n = int(math.floor(reach / resolution))
    d = np.arange(-n, n + 1)
    di, dj = np.meshgrid(d, d, indexing="ij")
    inside = np.hypot(di * resolution, dj * resolution) <= reach
    return np.column_stack([di[inside], dj[inside]])


class LiveMap:
    """A global grid and its inflation by ``radius`` m, kept in step as obstacles are added.

    Parameters
    ----------
    grid : OccupancyGrid
        The map at the start of the run.
    radius : float
        Inflation radius (m), >= 0.

    Examples
    --------
    >>> import numpy as np
    >>> live = LiveMap(OccupancyGrid(np.zeros((5, 5), dtype=bool)), radius=1.0)
    >>> live.add(np.array([[2.5, 2.5]]))
    1
    >>> int(live.inflated.occupied.sum()), bool(live.grid.occupied[2, 2])
    (5, True)
    >>> live.changed.tolist()
    [[1, 2], [2, 1], [2, 2], [2, 3], [3, 2]]
    """

    def __init__(self, grid: OccupancyGrid, radius: float) -> None:
        self.radius = float(radius)
        self.grid = grid
        self.inflated = grid.inflated(self.radius)
        self._disc = disc_offsets(self.radius, grid.resolution)
        #: (K, 2) int (row, col) of the inflated cells the last :meth:`add` turned occupied
        #: (what an incremental planner such as D* Lite must be told).
        self.changed = np.zeros((0, 2), dtype=np.int64)

    def add(self, points: np.ndarray) -> int:
        """Mark the cells holding ``points`` ((N, 2) m) occupied and inflate around them.

        Points outside the map are ignored. Returns how many cells became occupied;
        :attr:`changed` lists the inflated cells that did.
        """
        self.changed = np.zeros((0, 2), dtype=np.int64)
        g = self.grid
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        r, c = g.world_to_cell(pts[:, 0], pts[:, 1])
        ok = g.in_bounds(r, c)
        cells = np.unique(np.column_stack([r[ok], c[ok]]).astype(np.int64), axis=0)
        if cells.size:
            cells = cells[~g.occupied[cells[:, 0], cells[:, 1]]]
        if not cells.size:
            return 0
        occ = g.occupied.copy()
        occ[cells[:, 0], cells[:, 1]] = True
        infl = self.inflated.occupied.copy()
        rr = (cells[:, None, 0] + self._disc[None, :, 0]).ravel()
        cc = (cells[:, None, 1] + self._disc[None, :, 1]).ravel()
        inside = (rr >= 0) & (rr < g.rows) & (cc >= 0) & (cc < g.cols)
        rr, cc = rr[inside], cc[inside]
        fresh = ~infl[rr, cc]
        self.changed = np.unique(np.column_stack([rr[fresh], cc[fresh]]), axis=0)
        infl[rr, cc] = True
        self.grid = OccupancyGrid(occ, g.resolution, g.origin, g.unknown)
        self.inflated = OccupancyGrid(infl, g.resolution, g.origin, g.unknown)
        if self.radius > 0:  # planners asking the new grid for this inflation get it for free
            self.grid.derived(("inflated", self.radius), lambda: self.inflated)
        return len(cells)
