"""D* Lite: incremental shortest paths for a robot whose map changes as it drives.

S. Koenig and M. Likhachev, "D* Lite", AAAI 2002 (the optimised version, their Figure 4). The
search runs backwards from the goal and keeps its ``g`` / ``rhs`` values between queries: after
cells change, only the vertices whose cost-to-goal changed and that matter for the current start
are expanded again; moving the start only adds ``h(old start, new start)`` to the key modifier
``km``. Each answer is an optimal path on the current grid, of the same cost as a fresh A*. Graded
costmap costs (``penalty``, the grid planners' ``cost_weight > 0``) weight every step by the
costs of its two cells as A* does (``groundnav.planning.planners``); every step still costs at
least its length, so the octile heuristic stays admissible and consistent, and a changed cost
is repaired like a changed cell (:meth:`DStarLite.update_penalty`).

Complexity: the first query is a backward A* from the goal; a later one expands the vertices
whose cost-to-goal changed in the region the heuristic still points to, each at most twice
(raised, then lowered), plus the new ground the higher cost now requires; in the worst case (a
change that reroutes everything) a full search plus the heap's log factor. Equal keys are
broken towards the start (``_dstar._key``), so a search follows one of many equally short
paths instead of sweeping them all. Memory: two floats, a heap slot and a position per cell,
for the lifetime of the object.

When to use it: one goal kept while the map changes a little between queries and a fresh search
would be expensive (cluttered or maze-like maps: ``benchmarks/bench_replanning.py`` measures
0.08x the nodes of a fresh A* there). Not when obstacles appear next to the robot on an
otherwise open route (BARN): whenever the cost rises near the start, a backward search must
widen its corridor along the whole route, while a forward A* pays the detour only where it is.
There D* Lite expands 1.6x a fresh A*'s nodes on the same replan queries (2.2x with BARN's
graded costs, cost_weight 0.5: a sensed cell changes the costs of a disc around it), and a
scipy oracle in the benchmark shows that at the first replans alone any goal-rooted search must
expand 0.4x of all of A*'s. Use A* for one-off queries.

:class:`DStarLite` is the incremental object (on an already inflated grid, cells in, Path out);
:class:`DStarLitePlanner` is the same search as a one-shot registered global planner
(``global_planner.type: dstar-lite``).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from groundnav.errors import ConfigError, GoalOccupied, NoPathFound, OutOfBounds, StartOccupied
from groundnav.grid import OccupancyGrid
from groundnav.planning import _dstar as k
from groundnav.planning.path import Path
from groundnav.planning.planners import (
    _cell_arg,
    _GridPlanner,
    _world_point,
    cell_penalty,
    check_connectivity,
    check_corner_cutting,
    run_query,
)

NAME = "dstar-lite"


class DStarLite:
    """One D* Lite search towards ``goal_cell`` on a grid whose blocked cells may change.

    Parameters
    ----------
    grid : OccupancyGrid
        The grid searched as is (pass the inflated grid): occupied cells are blocked. Copied;
        later changes arrive through :meth:`update`.
    goal_cell : pair of int
        (row, col) of the goal.
    connectivity : int
        4 or 8.
    corner_cutting : bool
        Allow diagonal steps past a blocked orthogonal neighbour.
    goal_xy : pair of float, optional
        World point the paths end at (default: the goal cell's centre).
    penalty : (rows, cols) float array, optional
        Graded costs: the per-cell penalty p >= 0 of the grid planners
        (:func:`~groundnav.planning.planners.cell_penalty`, ``cost_weight * c / neutral_cost``),
        so a step of length L between u and v costs ``L (1 + (p_u + p_v) / 2)`` and every
        answer equals a fresh A* with the same costs; ``Path.cost`` is then the path's length
        and ``Path.weighted_cost`` the minimised cost. Later changes arrive through
        :meth:`update_penalty`. Default: plain lengths.

    Raises
    ------
    ConfigError
        If an option, the goal cell or the penalty is malformed.
    OutOfBounds
        If the goal cell is outside the grid.

    Examples
    --------
    >>> grid = OccupancyGrid.from_ascii(["....", "....", "...."])
    >>> search = DStarLite(grid, (2, 3))
    >>> round(search.plan((0, 0)).cost, 4)  # 1 + 2 sqrt(2)
    3.8284
    >>> search.update([(1, 1), (1, 2)], True)
    >>> round(search.plan((0, 0)).cost, 4), search.expanded > 0
    (5.0, True)
    """

    def __init__(self, grid: OccupancyGrid, goal_cell: Any, *, connectivity: int = 8,
                 corner_cutting: bool = False, goal_xy: Any = None,
                 penalty: Any = None) -> None:
        self.connectivity = check_connectivity(connectivity)
        self.corner_cutting = check_corner_cutting(corner_cutting)
        self.grid = grid
        rows, cols = grid.shape
        self.goal_cell = self._in_bounds("goal", _cell_arg("goal_cell", goal_cell))
        self.goal_xy = (grid.cell_to_world(*self.goal_cell) if goal_xy is None
                        else _world_point("goal", goal_xy))
        p = None if penalty is None else self._check_penalty("penalty", penalty, grid.shape)
        self._w = cols + 2
        blocked = np.ones((rows + 2, cols + 2), dtype=np.bool_)
        blocked[1:-1, 1:-1] = grid.occupied
        self._blocked = blocked.reshape(-1)
        n = self._blocked.size
        self._g = np.empty(n)
        self._rhs = np.empty(n)
        self._hk1 = np.empty(n)
        self._hk2 = np.empty(n)
        self._hn = np.empty(n, dtype=np.int64)
        self._pos = np.full(n, -1, dtype=np.int64)
        self._meta = np.zeros(1, dtype=np.int64)
        self._order = np.empty(n, dtype=np.int64)
        self._out = np.empty(n, dtype=np.int64)
        self._moves = k.moves(self._w, grid.resolution)
        self._hp = np.zeros(0)  # padded half penalties; empty: plain lengths
        if p is not None:
            self._hp = np.zeros(n)
            self._hp.reshape(rows + 2, cols + 2)[1:-1, 1:-1] = 0.5 * p
        self._goal = self._flat(self.goal_cell)
        self._last: int | None = None  # the start of the previous query (None: not searched)
        self._km = 0.0
        #: Vertices expanded by the last :meth:`plan` call, and by all of them.
        self.expanded = 0
        self.total_expanded = 0
        #: Of the last call: heap pops (expansions plus stale keys re-queued after the start
        #: moved), expansions that raised a vertex's g to inf (its old value became too low)
        #: and expansions that gave a vertex of g = inf a finite g (new ground, or a raised
        #: vertex lowered again); the rest lowered a finite g.
        self.pops = 0
        self.raised = 0
        self.reached = 0

    # ------------------------------------------------------------------ helpers
    def _in_bounds(self, name: str, cell: tuple[int, int]) -> tuple[int, int]:
        rows, cols = self.grid.shape
        if not (0 <= cell[0] < rows and 0 <= cell[1] < cols):
            raise OutOfBounds(f"{name} cell {cell} is outside the map of {rows} x {cols} cells "
                              f"(rows 0..{rows - 1}, cols 0..{cols - 1})")
        return cell

    @staticmethod
    def _check_penalty(name: str, values: Any, shape: tuple[int, ...]) -> np.ndarray:
        """``values`` as a float array of ``shape``, or ConfigError unless finite and >= 0."""
        try:
            p = np.asarray(values, dtype=float)
        except (TypeError, ValueError):
            raise ConfigError(f"{name} must be numbers >= 0, got {values!r}") from None
        if p.ndim == 0:
            p = np.full(shape, float(p))
        if p.shape != shape:
            raise ConfigError(f"{name} must have shape {shape}, got {p.shape}")
        if not (np.isfinite(p).all() and (p >= 0).all()):
            bad = p[~(np.isfinite(p) & (p >= 0))][0]
            raise ConfigError(f"{name} must be finite and >= 0 in every cell, got {bad:g}")
        return p

    @property
    def graded(self) -> bool:
        """Whether the steps carry penalties (a ``penalty`` was given)."""
        return self._hp.size > 0

    def _flat(self, cell: tuple[int, int]) -> int:
        return (cell[0] + 1) * self._w + cell[1] + 1

    def _args(self) -> tuple[Any, ...]:
        off, off_r, off_c, cost = self._moves
        return (self.grid.resolution, self.connectivity == 8, self.connectivity, off, off_r,
                off_c, cost, self.corner_cutting)

    def blocked(self, cell: Any) -> bool:
        """Whether ``cell`` (row, col) is blocked in the search's current grid."""
        r, c = _cell_arg("cell", cell)
        return bool(self._blocked[self._flat(self._in_bounds("cell", (r, c)))])

    # ------------------------------------------------------------------ the interface
    def update(self, changed_cells: Any, new_occupied: Any) -> None:
        """Set the cells ``changed_cells`` ((K, 2) int rows and columns) to ``new_occupied``
        (one bool, or K bools) and repair the search around them (no search runs yet).

        Raises
        ------
        ConfigError
            If the cells are not (K, 2) integers or ``new_occupied`` does not match them.
        OutOfBounds
            If a cell is outside the grid.
        """
        flat = self._cells("changed_cells", changed_cells)
        if flat.size == 0:
            return
        occ = np.broadcast_to(np.asarray(new_occupied), (len(flat),))
        if occ.dtype != np.bool_:
            raise ConfigError(f"new_occupied must be a bool or {len(flat)} bools, got dtype "
                              f"{occ.dtype}")
        differs = self._blocked[flat] != occ
        flat, occ = flat[differs], occ[differs]
        if flat.size == 0:
            return
        self._blocked[flat] = occ
        self._repair(flat)

    def update_penalty(self, changed_cells: Any, new_penalty: Any) -> None:
        """Set the penalty of the cells ``changed_cells`` ((K, 2) int rows and columns) to
        ``new_penalty`` (one value, or K values >= 0; see ``penalty``) and repair the search
        around them (no search runs yet): every edge incident to such a cell changes cost.

        Raises
        ------
        ConfigError
            If the search has no penalties, the cells are not (K, 2) integers or the values do
            not match them.
        OutOfBounds
            If a cell is outside the grid.
        """
        if not self.graded:
            raise ConfigError("update_penalty needs a search built with a penalty (graded "
                              "costs); this one plans plain lengths")
        flat = self._cells("changed_cells", changed_cells)
        if flat.size == 0:
            return
        half = 0.5 * self._check_penalty("new_penalty", new_penalty, (len(flat),))
        differs = self._hp[flat] != half
        flat = flat[differs]
        self._hp[flat] = half[differs]
        self._repair(flat)

    def _cells(self, name: str, changed_cells: Any) -> np.ndarray:
        """Padded flat indices of (K, 2) cells, checked."""
        cells = np.asarray(changed_cells)
        if cells.size == 0:
            return np.zeros(0, dtype=np.int64)
        if cells.ndim != 2 or cells.shape[1] != 2 or not np.issubdtype(cells.dtype, np.integer):
            raise ConfigError(f"{name} must be (K, 2) integer (row, col) pairs, got an "
                              f"array of shape {cells.shape} and dtype {cells.dtype}")
        rows, cols = self.grid.shape
        bad = (cells[:, 0] < 0) | (cells[:, 0] >= rows) | (cells[:, 1] < 0) | (cells[:, 1] >= cols)
        if bad.any():
            self._in_bounds("changed", tuple(int(v) for v in cells[np.argmax(bad)]))
        return (cells[:, 0].astype(np.int64) + 1) * self._w + cells[:, 1] + 1

    def _repair(self, flat: np.ndarray) -> None:
        """UpdateVertex around the changed padded cells ``flat`` (once a search has run)."""
        if self._last is None or flat.size == 0:
            return
        res, octile, nk, off, off_r, off_c, cost, corner = self._args()
        k.cells_changed(flat, self._blocked, self._g, self._rhs, self._hk1, self._hk2, self._hn,
                        self._pos, self._meta, self._goal, self._last, self._km, self._w, res,
                        octile, nk, off, off_r, off_c, cost, corner, self._hp)

    def plan(self, start_cell: Any, *, start_xy: Any = None) -> Path:
        """The optimal path from ``start_cell`` (row, col) to the goal on the current grid.

        ``start_xy`` (a world point in the start cell) replaces the first point of the path
        (default: the cell's centre). ``Path.expanded`` counts the vertices this call expanded.

        Raises
        ------
        OutOfBounds
            If the start cell is outside the grid.
        StartOccupied, GoalOccupied
            If the start or goal cell is blocked.
        NoPathFound
            If they are not connected.
        """
        s_cell = self._in_bounds("start", _cell_arg("start_cell", start_cell))
        s = self._flat(s_cell)
        if self._blocked[s]:
            raise StartOccupied(f"start cell {s_cell} is blocked in the searched grid")
        if self._blocked[self._goal]:
            raise GoalOccupied(f"goal cell {self.goal_cell} is blocked in the searched grid")
        res, octile, nk, off, off_r, off_c, cost, corner = self._args()
        h_args = (self._g, self._rhs, self._hk1, self._hk2, self._hn, self._pos, self._meta)
        if self._last is None:
            k.initialize(*h_args, self._goal, s, self._w, res, octile)
        elif s != self._last:
            r0, c0 = divmod(self._last, self._w)
            r1, c1 = divmod(s, self._w)
            dr, dc = abs(r0 - r1), abs(c0 - c1)
            self._km += res * (dr + dc if not octile else
                               max(dr, dc) + (math.sqrt(2.0) - 1.0) * min(dr, dc))
        self._last = s
        expanded, pops, raised, reached = k.compute_shortest_path(
            self._blocked, *h_args, self._goal, s, self._km, self._w, res, octile, nk, off,
            off_r, off_c, cost, corner, self._hp, self._order)
        self.expanded, self.pops = int(expanded), int(pops)
        self.raised, self.reached = int(raised), int(reached)
        self.total_expanded += self.expanded
        if not math.isfinite(self._rhs[s]):
            exc = NoPathFound(f"no path from start cell {s_cell} to goal cell "
                              f"{self.goal_cell}: they are not connected ({self.expanded} cells "
                              "explored)")
            exc.expanded = self.expanded
            raise exc
        n, length, weighted = k.extract_path(self._blocked, self._g, s, self._goal, nk, off,
                                             off_r, off_c, cost, corner, self._hp, self._out)
        if n < 0:  # the theorem says this cannot happen; fail loudly rather than loop
            raise NoPathFound(f"D* Lite lost its path from start cell {s_cell} (g {self._g[s]})")
        sxy = self.grid.cell_to_world(*s_cell) if start_xy is None else start_xy
        return self._path(self._out[:n], float(length), float(weighted), sxy)

    def _path(self, flat: np.ndarray, cost: float, weighted: float, start_xy: Any) -> Path:
        g, w = self.grid, self._w
        rows, cols = np.divmod(flat, w)
        cells = np.column_stack([rows - 1, cols - 1]).astype(np.int64)
        sxy = tuple(float(v) for v in start_xy)
        if len(cells) == 1 and sxy != tuple(self.goal_xy):
            cells = np.repeat(cells, 2, axis=0)
        points = (cells[:, ::-1] + 0.5) * g.resolution + np.asarray(g.origin, dtype=float)
        points[0] = sxy
        points[-1] = self.goal_xy
        ne = min(self.expanded, len(self._order))
        er, ec = np.divmod(self._order[:ne], w)
        explored = np.column_stack([er - 1, ec - 1]).astype(np.int64)
        for a in (points, cells, explored):
            a.setflags(write=False)
        return Path(points=points, cells=cells, cost=cost, expanded=self.expanded,
                    explored=explored, planner=NAME, weight=1.0, weighted_cost=weighted)


@dataclass(frozen=True, repr=False)
class DStarLitePlanner(_GridPlanner):
    """D* Lite as a one-shot global planner: ``plan(grid, start, goal) -> Path``.

    Same options, checks, errors and costs as :class:`~groundnav.planning.AStar`, graded costs
    (``cost_weight > 0``) included; the search runs on ``grid.inflated(robot_radius)``. A start
    or goal inside the inflation zone (free on the raw grid, blocked once inflated) is left to
    the A* phase search of ``run_query`` (D* Lite searches the inflated grid only), whose
    ``Path.notes`` say how the path leaves or reaches the zone (``expanded`` then counts A*'s
    nodes). For replanning keep a
    :class:`DStarLite` instead (``navigation.replanner: dstar-lite``).

    Examples
    --------
    >>> grid = OccupancyGrid.from_ascii(["....", ".##.", "...."])
    >>> path = DStarLitePlanner().plan(grid, (0.5, 0.5), (3.5, 2.5))
    >>> path.cost, path.planner
    (5.0, 'dstar-lite')
    """

    name = NAME

    @property
    def heuristic_weight(self) -> float:
        """1: D* Lite is optimal (its heuristic is never weighted)."""
        return 1.0

    def plan(self, grid: OccupancyGrid, start: Any, goal: Any) -> Path:
        """Path from world point ``start`` (x, y) to ``goal`` (x, y), in m (see AStar.plan)."""
        sxy = _world_point("start", start)
        gxy = _world_point("goal", goal)
        return self._query(grid, grid.world_to_cell(*sxy), grid.world_to_cell(*gxy), sxy, gxy,
                           "point")

    def plan_cells(self, grid: OccupancyGrid, start_cell: Any, goal_cell: Any) -> Path:
        """Path between cells (row, col), ending at their centres (see AStar.plan_cells)."""
        s = _cell_arg("start_cell", start_cell)
        g = _cell_arg("goal_cell", goal_cell)
        sxy, gxy = (grid.cell_to_world(*c) if grid.in_bounds(*c) else (math.nan, math.nan)
                    for c in (s, g))
        return self._query(grid, s, g, sxy, gxy, "cell")

    def _query(self, grid: OccupancyGrid, s: tuple[int, int], g: tuple[int, int],
               sxy: tuple[float, float], gxy: tuple[float, float], what: str) -> Path:
        inflated = grid.inflated(self.robot_radius)
        plain = (s != g and grid.in_bounds(*s) and grid.in_bounds(*g)
                 and not inflated.occupied[s] and not inflated.occupied[g])
        if not plain:  # errors, a trivial query or an end in the inflation zone
            return run_query(grid, s, g, sxy, gxy, what=what, **self._kwargs())
        penalty = None
        if self.cost_weight > 0:
            penalty = cell_penalty(grid, self.robot_radius, self.cost_weight, self.neutral_cost,
                                   self.inflation_radius, self.cost_scaling_factor)
        search = DStarLite(inflated, g, connectivity=self.connectivity,
                           corner_cutting=self.corner_cutting, goal_xy=gxy, penalty=penalty)
        try:
            path = search.plan(s, start_xy=sxy)
        except NoPathFound:
            def where(name: str, cell: tuple[int, int], xy: tuple[float, float]) -> str:
                return f"cell {cell}" if what == "cell" else f"({xy[0]:g}, {xy[1]:g}) (cell {cell})"

            exc = NoPathFound(
                f"no path from start {where('start', s, sxy)} to goal {where('goal', g, gxy)}: "
                f"they are not connected under robot_radius={self.robot_radius:g} m, "
                f"connectivity={self.connectivity}, corner_cutting={self.corner_cutting} "
                f"({search.expanded} cells explored)")
            exc.expanded = search.expanded
            raise exc from None
        if not self.record_explored:  # as the other grid planners: only when asked
            path = dataclasses.replace(path, explored=np.zeros((0, 2), dtype=np.int64))
        return path

