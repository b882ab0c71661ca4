"""Graded costmap in the style of ROS's inflation layer (costmap_2d / Nav2).

Each cell gets a cost in 0..255 from its distance ``d`` to the nearest occupied cell centre:

- ``LETHAL`` (254) on an occupied cell;
- ``INSCRIBED`` (253) when ``0 < d <= inscribed_radius`` (the robot's centre there collides);
- ``floor(252 * exp(-k * (d - inscribed_radius)))`` when ``inscribed_radius < d <=
  inflation_radius`` (``k`` = ``cost_scaling_factor``, 1/m), so the cost falls from 252 just outside
  the inscribed radius towards 0;
- ``FREE`` (0) beyond the inflation radius;
- ``UNKNOWN`` (255) on cells the map marks unknown (kept apart, as ROS's NO_INFORMATION).

This is the formula of costmap_2d's ``InflationLayer::computeCost`` (ROS wiki, costmap_2d
"Inflation"); the distance is the exact Euclidean distance between cell centres
(``OccupancyGrid.distance_field``). Global planners and local controllers read the same costmap.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from groundnav.errors import ConfigError
from groundnav.geometry import require_finite, require_positive
from groundnav.grid import OccupancyGrid

__all__ = ["FREE", "INSCRIBED", "LETHAL", "MAX_NON_LETHAL", "UNKNOWN", "Costmap"]

FREE = 0
MAX_NON_LETHAL = 252
INSCRIBED = 253
LETHAL = 254
UNKNOWN = 255


def inflation_cost(
    distance: np.ndarray,
    inscribed_radius: float,
    inflation_radius: float,
    cost_scaling_factor: float,
) -> np.ndarray:
    """Costs (uint8) of cells at ``distance`` m from the nearest obstacle centre (formula above).

    Examples
    --------
    >>> inflation_cost(np.array([0.0, 0.2, 0.3, 0.5, 2.0]), 0.3, 1.0, 3.0).tolist()
    [254, 253, 253, 138, 0]
    """
    d = np.asarray(distance, dtype=float)
    graded = np.floor(MAX_NON_LETHAL * np.exp(-cost_scaling_factor * (d - inscribed_radius)))
    out = np.where(d <= inflation_radius, graded, FREE)
    out = np.where(d <= inscribed_radius, INSCRIBED, out)
    out = np.where(d <= 0.0, LETHAL, out)
    return out.astype(np.uint8)


@dataclass(frozen=True, eq=False)
class Costmap:
    """A graded cost per cell of ``grid`` (see the module docstring), read-only.

    Parameters
    ----------
    grid : OccupancyGrid
        The occupancy grid (occupied cells are lethal; ``grid.unknown`` cells get ``UNKNOWN``).
    inscribed_radius : float
        Radius (m) of the largest circle inside the footprint, >= 0.
    inflation_radius : float
        Distance (m) beyond which cells are free; at least ``inscribed_radius``. Nav2 default 0.55.
    cost_scaling_factor : float
        Decay ``k`` (1/m) of the exponential, > 0. Nav2's default is 3.0 (costmap_2d's 10.0).

    Examples
    --------
    >>> g = OccupancyGrid.from_ascii(["....", "...#"], resolution=0.5)
    >>> cm = Costmap(g, inscribed_radius=0.3, inflation_radius=1.0, cost_scaling_factor=3.0)
    >>> cm.costs.tolist()  # row 0 is the bottom row "...#"
    [[0, 30, 138, 254], [0, 0, 74, 138]]
    >>> int(cm.cost_at(1.75, 0.25)), round(float(cm.distance_at(0.25, 0.75)), 4)
    (254, 1.5811)
    """

    grid: OccupancyGrid
    inscribed_radius: float
    inflation_radius: float = 0.55
    cost_scaling_factor: float = 3.0
    costs: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        r = require_positive("inscribed_radius", self.inscribed_radius, allow_zero=True)
        infl = require_finite("inflation_radius", self.inflation_radius)
        if infl < r:
            raise ConfigError(
                f"inflation_radius must be >= inscribed_radius ({r:g} m), got {infl:g}"
            )
        k = require_positive("cost_scaling_factor", self.cost_scaling_factor)
        object.__setattr__(self, "inscribed_radius", r)
        object.__setattr__(self, "inflation_radius", infl)
        object.__setattr__(self, "cost_scaling_factor", k)
        costs = inflation_cost(self.grid.distance_field(), r, infl, k)
        if self.grid.unknown is not None:
            costs[self.grid.unknown] = UNKNOWN
        costs.setflags(write=False)
        object.__setattr__(self, "costs", costs)

    @property
    def distance(self) -> np.ndarray:
        """Distance (m) from each cell centre to the nearest occupied cell centre."""
        return self.grid.distance_field()

    def cost_at(self, x: float | np.ndarray, y: float | np.ndarray) -> np.ndarray:
        """Cost of the cells holding world points (x, y); ``LETHAL`` off the map."""
        return self._lookup(self.costs, LETHAL, x, y)

    def distance_at(self, x: float | np.ndarray, y: float | np.ndarray) -> np.ndarray:
        """Obstacle distance (m) of the cells holding world points (x, y); 0 off the map."""
        return self._lookup(self.distance, 0.0, x, y)

    def _lookup(self, table: np.ndarray, outside, x, y) -> np.ndarray:
        g = self.grid
        xs, ys = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        col = np.floor((xs - g.origin[0]) / g.resolution)
        row = np.floor((ys - g.origin[1]) / g.resolution)
        ok = (row >= 0) & (row < g.rows) & (col >= 0) & (col < g.cols)
        r = np.where(ok, row, 0).astype(np.intp)
        c = np.where(ok, col, 0).astype(np.intp)
        return np.where(ok, table[r, c], outside)

    def normalised(self) -> np.ndarray:
        """Cost / 252 as float (0 free .. 1 just outside the inscribed radius); ``inf`` where the
        cell is lethal, inscribed or unknown: the planners' per-cell penalty."""
        out = self.costs.astype(float) / MAX_NON_LETHAL
        out[self.costs >= INSCRIBED] = np.inf
        return out
