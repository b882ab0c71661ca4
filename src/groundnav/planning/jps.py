"""Jump Point Search: optimal 8-connected grid paths with far fewer open-list operations than A*.

D. Harabor and A. Grastien, "Online Graph Pruning for Pathfinding on Grid Maps", AAAI 2011, with
the rules for grids without corner cutting of "Improving Jump Point Search", ICAPS 2014 (see
``_jps.py`` for the rules as implemented). JPS is A* on the grid with symmetric path prefixes
pruned: from each expanded node it scans straight and diagonal rays cell by cell and puts only
*jump points* (cells where an obstacle forces a turn, or the goal) on the open list. Its costs
equal A*'s on the same inflated grid; the path is returned cell by cell, like A*'s.

Complexity: the worst case is A*'s, O(N log N) for N free cells, but the scans are cheap memory
reads and the heap holds only jump points, so on open maps with few obstacle corners (rooms,
cities, games) it is many times faster; on cluttered random grids every obstacle corner is a jump
point and the gain shrinks. Use it for optimal point-to-point queries on uniform-cost 8-connected
grids; use A* for weighted (suboptimal) search, 4-connectivity or graded costs.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from groundnav.errors import ConfigError
from groundnav.grid import OccupancyGrid
from groundnav.planning._jps import JPSResult, jps_search, pad
from groundnav.planning.planners import _GridPlanner


def _jps_padded(grid: OccupancyGrid, robot_radius: float) -> np.ndarray:
    """The padded kernel input of ``grid.inflated(robot_radius)``, kept with that grid."""
    inflated = grid.inflated(robot_radius)
    return inflated.derived("jps.padded", lambda: pad(inflated.occupied))


@dataclass(frozen=True, repr=False)
class JPS(_GridPlanner):
    """Jump Point Search (Harabor & Grastien 2011/2014): optimal, 8-connected, octile costs.

    The same costs, errors and inflation-zone behaviour as ``AStar(weight=1)``: the search runs
    on ``grid.inflated(robot_radius)``; a start or goal inside the inflation zone is searched
    with A* on the zone's phase graph (JPS's pruning assumes every free cell is alike), and
    ``Path.notes`` says so. ``expanded`` counts the jump points taken off the open list.

    Parameters
    ----------
    corner_cutting : bool
        Allow diagonal steps past an occupied orthogonal neighbour (keyword-only; default
        False, the MovingAI rule).
    robot_radius : float
        Inflation radius in m, >= 0 (keyword-only).
    connectivity : int
        Must be 8 (keyword-only): jump points prune diagonal symmetries.

    Raises
    ------
    ConfigError
        If an option is out of range or of the wrong type, or ``connectivity`` is not 8.

    Examples
    --------
    >>> from groundnav.grid import OccupancyGrid
    >>> grid = OccupancyGrid.from_ascii(["....", ".##.", "...."])
    >>> path = JPS().plan_cells(grid, (0, 0), (2, 3))
    >>> path.cost, path.cells.tolist()
    (5.0, [[0, 0], [0, 1], [0, 2], [0, 3], [1, 3], [2, 3]])
    >>> JPS(connectivity=4)
    Traceback (most recent call last):
    ...
    groundnav.errors.ConfigError: connectivity must be 8 for jps (jump points prune diagonal \
symmetries; use astar or dijkstra for 4), got 4
    """

    name = "jps"
    uniform_costs_only = True

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.connectivity != 8:
            raise ConfigError(
                "connectivity must be 8 for jps (jump points prune diagonal symmetries; use "
                f"astar or dijkstra for 4), got {self.connectivity!r}"
            )

    @property
    def weight(self) -> float:
        """Always 1: JPS is optimal (it has no heuristic weight)."""
        return 1.0

    @property
    def heuristic_weight(self) -> float:
        """Weight of the octile heuristic: 1 (also used by the A* zone fallback)."""
        return 1.0

    def search(self, grid: OccupancyGrid, start: int, goal: int) -> JPSResult:
        """The kernel on the inflated grid between unpadded flat cells (both free, distinct)."""
        rows, cols = grid.shape
        return jps_search(_jps_padded(grid, self.robot_radius), rows, cols, start, goal,
                          grid.resolution, self.corner_cutting)

    def _kwargs(self) -> dict[str, Any]:
        return {**super()._kwargs(), "search": self.search}
