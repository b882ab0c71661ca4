"""Any-angle grid planners: Theta* and Lazy Theta* (``"theta*"``, ``"lazy-theta*"``).

Grid A* paths turn only in 45-degree steps; these planners let a path vertex connect to any cell
centre it can see, so the path is a short polyline of turning points.

- Theta* (Nash, Daniel, Koenig & Felner 2007, AAAI): A* on the 8-connected grid in which a
  neighbour is relaxed through the expanded node's parent whenever that parent sees it. One
  line-of-sight test per relaxed neighbour, each O(segment length) cells.
- Lazy Theta* (Nash, Koenig & Tovey 2010, AAAI): the same paths in spirit, but the line of sight
  is assumed when relaxing and checked once per expanded node, so far fewer tests.

Neither is guaranteed to find the Euclidean shortest path (their vertices are cell centres and
their parents are taken greedily), but both are never longer than the octile A* path in practice
and usually within a few per cent of the true any-angle optimum (tests/test_anyangle.py measures
both against a visibility-graph oracle).

Line of sight is exact on the inflated grid (``grid.inflated(robot_radius)``): a segment is
allowed only when no blocked cell's closed square touches it (``_anyangle_kernel.line_of_sight``).

The start and goal are checked as in :mod:`groundnav.planning.planners` (same errors and
messages, by delegating the failing case to :class:`AStar`). A start (goal) inside the inflation
zone leaves (reaches) it along A*'s escape (approach) steps, and the any-angle search runs from
the first to the last free cell of that A* path. The exact start (goal) point replaces its cell's
centre when it sees the next (previous) vertex; otherwise the centre stays as a vertex.

The returned :class:`Path` holds the vertices: ``points`` are the start, the turning points and
the goal (m); ``cells`` are the vertices' cells, not grid neighbours; ``cost`` is the Euclidean
length of ``points`` (m); ``expanded`` / ``explored`` count and list the expanded cells.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from groundnav.errors import NoPathFound
from groundnav.grid import OccupancyGrid
from groundnav.planning._anyangle_kernel import line_of_sight, theta_star, workspace
from groundnav.planning.path import Path
from groundnav.planning.planners import AStar, _cell_arg, _world_point, check_radius


def _flat_cells(flat: np.ndarray, cols: int) -> np.ndarray:
    out = np.empty((len(flat), 2), dtype=np.int64)
    np.divmod(flat, cols, out=(out[:, 0], out[:, 1]))
    return out


def _length(points: np.ndarray) -> float:
    return float(np.hypot(*np.diff(points, axis=0).T).sum()) if len(points) > 1 else 0.0


@dataclass(frozen=True, kw_only=True)
class ThetaStar:
    """Theta*: any-angle A* on the 8-connected grid inflated by ``robot_radius`` (m).

    Parameters
    ----------
    robot_radius : float
        Inflation radius in m, >= 0 (keyword-only).

    Raises
    ------
    ConfigError
        If ``robot_radius`` is negative or not a finite number.

    Examples
    --------
    >>> from groundnav.grid import OccupancyGrid
    >>> grid = OccupancyGrid.from_ascii(["......", "......", "......"])
    >>> path = ThetaStar().plan_cells(grid, (0, 0), (2, 5))
    >>> path.cells.tolist(), round(path.cost, 4)  # one straight segment, sqrt(5^2 + 2^2)
    ([[0, 0], [2, 5]], 5.3852)
    """

    robot_radius: float = 0.0
    name = "theta*"
    lazy = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "robot_radius", check_radius(self.robot_radius))

    @property
    def weight(self) -> float:
        """1: the Euclidean heuristic at full weight."""
        return 1.0

    def plan(self, grid: OccupancyGrid, start: Any, goal: Any) -> Path:
        """Any-angle path from world point ``start`` (x, y) to ``goal`` (x, y), in metres.

        Raises
        ------
        ConfigError
            If an end point is not a pair of finite numbers.
        OutOfBounds, StartOccupied, GoalOccupied, NoPathFound
            As :meth:`AStar.plan <groundnav.planning.planners.AStar.plan>`.
        """
        sxy = _world_point("start", start)
        gxy = _world_point("goal", goal)
        s, g = grid.world_to_cell(*sxy), grid.world_to_cell(*gxy)
        return self._query(grid, s, g, sxy, gxy,
                           lambda: self._astar().plan(grid, sxy, gxy))

    def plan_cells(self, grid: OccupancyGrid, start_cell: Any, goal_cell: Any) -> Path:
        """Any-angle path between the centres of grid cells (row, col).

        Raises
        ------
        ConfigError
            If an end point is not a pair of ints.
        OutOfBounds, StartOccupied, GoalOccupied, NoPathFound
            As :meth:`AStar.plan_cells <groundnav.planning.planners.AStar.plan_cells>`.
        """
        s = _cell_arg("start_cell", start_cell)
        g = _cell_arg("goal_cell", goal_cell)
        return self._query(grid, s, g, grid.cell_to_world(*s), grid.cell_to_world(*g),
                           lambda: self._astar().plan_cells(grid, s, g))

    # ------------------------------------------------------------- internals
    def _astar(self) -> AStar:
        return AStar(robot_radius=self.robot_radius)

    def _query(self, grid: OccupancyGrid, s: tuple[int, int], t: tuple[int, int],
               sxy: tuple[float, float], gxy: tuple[float, float], astar: Any) -> Path:
        """The query once the end points are parsed; ``astar()`` runs A* on the same query
        (used for its errors and for the inflation-zone escape and approach)."""
        if not (grid.in_bounds(*s) and grid.in_bounds(*t)) or grid.occupied[s] or \
                grid.occupied[t]:
            astar()  # raises the same OutOfBounds / StartOccupied / GoalOccupied as A*
        rows, cols = grid.shape
        blocked = grid.inflated(self.robot_radius).occupied
        if s == t:
            pts = np.array([sxy, gxy], dtype=float)
            return self._path(grid, pts, np.array([s, s]), 0, np.empty((0, 2)), ())
        if blocked[s] or blocked[t]:
            return self._through_zone(grid, blocked, astar(), sxy, gxy)
        found, verts, expanded, order = theta_star(
            blocked.view(np.uint8), s[0] * cols + s[1], t[0] * cols + t[1], self.lazy,
            *workspace(rows * cols).arrays())
        if not found:
            astar()  # raises NoPathFound with A*'s message (same 8-connected graph)
            raise NoPathFound(f"{self.name} found no path from {sxy} to {gxy}")
        cells = _flat_cells(verts, cols)
        pts, cells = self._attach_ends(grid, blocked, cells, sxy, gxy, True, True)
        return self._path(grid, pts, cells, expanded, _flat_cells(order, cols), ())

    def _through_zone(self, grid: OccupancyGrid, blocked: np.ndarray, base: Path,
                      sxy: tuple[float, float], gxy: tuple[float, float]) -> Path:
        """Keep A*'s steps inside the inflation zone, search any-angle between them."""
        cells = np.asarray(base.cells)
        free = np.flatnonzero(~blocked[cells[:, 0], cells[:, 1]])
        if len(free) == 0:
            return self._path(grid, np.asarray(base.points, dtype=float), cells, base.expanded,
                              np.asarray(base.explored), base.notes)
        i, j = int(free[0]), int(free[-1])
        cols = grid.cols
        a, b = cells[i], cells[j]
        found, verts, expanded, order = theta_star(
            blocked.view(np.uint8), int(a[0] * cols + a[1]), int(b[0] * cols + b[1]), self.lazy,
            *workspace(blocked.size).arrays())
        if not found:  # pragma: no cover - A* connected them on the same graph
            raise NoPathFound(f"{self.name} found no path between free cells {a} and {b}")
        mid = _flat_cells(verts, cols)
        joined = np.vstack([cells[:i], mid, cells[j + 1:]])
        pts, joined = self._attach_ends(grid, blocked, joined, sxy, gxy, i == 0,
                                        j == len(cells) - 1)
        explored = np.vstack([np.asarray(base.explored).reshape(-1, 2), _flat_cells(order, cols)])
        return self._path(grid, pts, joined, base.expanded + expanded, explored, base.notes)

    @staticmethod
    def _attach_ends(grid: OccupancyGrid, blocked: np.ndarray, cells: np.ndarray,
                     sxy: tuple[float, float], gxy: tuple[float, float], start_free: bool,
                     goal_free: bool) -> tuple[np.ndarray, np.ndarray]:
        """Vertex points with the exact start and goal: each replaces its cell's centre when
        it sees the neighbouring vertex (or lies inside the zone, as for A*), else is added."""
        ox, oy = grid.origin
        res = grid.resolution
        pts = (cells[:, ::-1] + 0.5) * res + (ox, oy)
        view = blocked.view(np.uint8)

        def sees(p: tuple[float, float], q: np.ndarray) -> bool:
            return bool(line_of_sight(view, (p[0] - ox) / res, (p[1] - oy) / res,
                                      (q[0] - ox) / res, (q[1] - oy) / res))

        pts_list, cell_list = list(pts), list(cells)
        for end, xy, free in ((0, sxy, start_free), (-1, gxy, goal_free)):
            other = pts_list[1] if end == 0 else pts_list[-2]
            if tuple(pts_list[end]) == xy:
                continue
            if not free or sees(xy, other):
                pts_list[end] = np.asarray(xy, dtype=float)
            elif end == 0:
                pts_list.insert(0, np.asarray(xy, dtype=float))
                cell_list.insert(0, cell_list[0])
            else:
                pts_list.append(np.asarray(xy, dtype=float))
                cell_list.append(cell_list[-1])
        return np.array(pts_list, dtype=float), np.array(cell_list, dtype=np.int64)

    def _path(self, grid: OccupancyGrid, pts: np.ndarray, cells: np.ndarray, expanded: int,
              explored: np.ndarray, notes: tuple[str, ...]) -> Path:
        cells = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
        explored = np.asarray(explored, dtype=np.int64).reshape(-1, 2)
        for a in (pts, cells, explored):
            a.setflags(write=False)
        return Path(points=pts, cells=cells, cost=_length(pts), expanded=int(expanded),
                    explored=explored, planner=self.name, weight=self.weight, notes=notes)


@dataclass(frozen=True, kw_only=True)
class LazyThetaStar(ThetaStar):
    """Lazy Theta*: Theta* with line of sight checked once per expanded node.

    Parameters
    ----------
    robot_radius : float
        Inflation radius in m, >= 0 (keyword-only).

    Examples
    --------
    >>> from groundnav.grid import OccupancyGrid
    >>> grid = OccupancyGrid.from_ascii(["......", "..##..", "......"])
    >>> path = LazyThetaStar().plan_cells(grid, (1, 0), (1, 5))
    >>> path.planner, len(path.points), round(path.cost, 4)  # sqrt(5) + 2 + sqrt(2)
    ('lazy-theta*', 4, 5.6503)
    """

    name = "lazy-theta*"
    lazy = True

