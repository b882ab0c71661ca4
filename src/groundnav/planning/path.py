"""Path: the result of a global planning query."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True, eq=False)
class Path:
    """A planned path.

    ``points`` (N, 2) in metres from the start to the goal: the exact start, the centres of the
    intermediate cells, the exact goal. ``cells`` (N, 2) int (row, col) of each point's cell;
    consecutive cells are grid neighbours. ``cost`` is the grid path length in metres (straight
    step = resolution, diagonal = resolution*sqrt(2)); ``weighted_cost`` is what the planner
    minimised (equal to ``cost`` unless it weighted the steps by a costmap, see
    ``groundnav.planning.planners``; None means equal to ``cost``). Any-angle planners
    (``theta*``, ``lazy-theta*``) and the smoother return only the vertices: ``cells`` are then
    the vertices' cells (not neighbours) and ``cost`` the Euclidean length of ``points``.
    ``expanded`` counts nodes taken off the open list; ``explored`` (E, 2) lists their cells in
    expansion order, for plots, when the planner was asked to record them
    (``record_explored=True``), else it is an empty (0, 2) array (with a start or goal inside
    the inflation zone the nodes are (cell, phase) pairs, so a zone cell may be listed twice).
    ``notes`` says what the planner had to do beyond the plain search (e.g. leaving an
    inflation zone).

    Examples
    --------
    >>> import groundnav as gn
    >>> grid = gn.OccupancyGrid.from_ascii("\\n".join(["....", ".##.", "...."]))
    >>> path = gn.plan(grid, (0.5, 0.5), (3.5, 2.5))  # no corner cutting past the block
    >>> len(path), round(path.cost, 4), path.points[-1].tolist()
    (6, 5.0, [3.5, 2.5])
    >>> sorted(path.as_dict())
    ['cost', 'expanded', 'planner', 'points', 'weight']
    """

    points: np.ndarray
    cells: np.ndarray
    cost: float
    expanded: int
    explored: np.ndarray
    planner: str = "astar"
    weight: float = 1.0
    notes: tuple[str, ...] = field(default_factory=tuple)
    weighted_cost: float | None = None

    def __post_init__(self) -> None:
        if self.weighted_cost is None:
            object.__setattr__(self, "weighted_cost", self.cost)

    def __len__(self) -> int:
        return len(self.points)

    def as_dict(self) -> dict:
        """JSON-ready summary: planner, weight, cost, expanded, points."""
        return {
            "planner": self.planner,
            "weight": float(self.weight),
            "cost": float(self.cost),
            "expanded": int(self.expanded),
            "points": np.asarray(self.points, dtype=float).round(6).tolist(),
        }
