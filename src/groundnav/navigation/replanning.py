"""Incremental replanning (``navigation.replanner: dstar-lite``): one D* Lite search per run.

Full replanning searches the whole route again whenever the sensor blocks the path. With
``dstar-lite`` the navigator keeps a :class:`~groundnav.planning.dstar_lite.DStarLite` towards
the goal alive for the run, tells it which inflated cells the sensor changed (kept incrementally
by a :class:`~groundnav.navigation.mapping.LiveMap` at the search's own radius) and asks it
again from wherever the robot now is; the answer has the cost of a fresh search on the current
map.

Graded costs (``global_planner.cost_weight > 0``): each search carries the planner's per-cell
penalty (:func:`~groundnav.planning.planners.cell_penalty`), kept by a :class:`CostLayer`.
A new obstacle cell lowers the obstacle distance, and so raises the cost, only of the cells
within the inflation radius of it: the layer recomputes those cells alone (a disc of offsets
around each new cell, as the LiveMap's inflation does) and tells the search the cells whose
penalty changed, so every edge whose cost changed is repaired and each answer equals a fresh
A* with the same costs.

The configured planner keeps its meaning: a planner wrapped in
:class:`~groundnav.planning.factories.PreferClearance` gets two searches, at the preferred
(wider) radius and at the plain one, tried in that order as the wrapper does. D* Lite searches
the inflated grid only, so a start or goal inside the inflation zone (a robot driving close to
an obstacle) is handed to the configured planner's full search, whose escape rules apply; the
expansions of every attempt are counted.

Every replan records an event of kind :data:`EXPANDED_EVENT` (with either replanner): the
nodes all its searches expanded, failed ones included (:func:`plan_counted`);
:func:`replan_expansions` reads them back for reports.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np

from groundnav.costmap import MAX_NON_LETHAL, UNKNOWN, inflation_cost
from groundnav.errors import ConfigError, GoalOccupied, NoPathFound, PlanningError, StartOccupied
from groundnav.grid import OccupancyGrid
from groundnav.navigation.mapping import LiveMap, disc_offsets
from groundnav.planning.dstar_lite import DStarLite
from groundnav.planning.factories import PreferClearance
from groundnav.planning.path import Path
from groundnav.planning.planners import cell_penalty

#: Trace event kind recording the nodes one replan expanded: "N nodes expanded (...)".
EXPANDED_EVENT = "replan_expanded"


def replan_expansions(trace: Any) -> list[int]:
    """Nodes expanded by each replan of a run (initial plan excluded), from its events.

    Examples
    --------
    >>> from groundnav.sim.trace import Event
    >>> class T: events = [Event(1.0, EXPANDED_EVENT, "12 nodes expanded (full, blocked)")]
    >>> replan_expansions(T())
    [12]
    """
    return [int(e.message.split()[0]) for e in trace.events if e.kind == EXPANDED_EVENT]


def plan_counted(planner: Any, grid: OccupancyGrid, start: Any, goal: Any) -> tuple[Path, int]:
    """``planner.plan(grid, start, goal)`` and every node the query expanded, failed margin
    searches included (:meth:`PreferClearance.plan_counted`). A PlanningError raised carries
    the count in ``expanded`` (0 when the planner does not say)."""
    counted = getattr(planner, "plan_counted", None)
    try:
        if counted is not None:
            path, failed = counted(grid, start, goal)
        else:
            path, failed = planner.plan(grid, start, goal), 0
    except PlanningError as exc:
        exc.expanded = int(getattr(exc, "expanded", 0) or 0)
        raise
    return path, failed + int(getattr(path, "expanded", 0) or 0)


def plan_from_robot(planner: Any, grid: OccupancyGrid, start: Any, goal: Any
                    ) -> tuple[Path, int]:
    """:func:`plan_counted` for a robot at ``start``. A robot whose centre lies in a cell an
    obstacle point marks occupied (the point up to a cell diagonal away: the robot stands
    clear of it, the grid does not) is planned for from the nearest free neighbouring cell
    instead (:func:`plan_beside`)."""
    try:
        return plan_counted(planner, grid, start, goal)
    except StartOccupied as exc:
        return plan_beside(planner, grid, start, goal, exc)


#: Free neighbouring cells (nearest first) a start in an occupied cell is planned from.
BESIDE_TRIES = 3


def plan_beside(planner: Any, grid: OccupancyGrid, start: Any, goal: Any,
                exc: StartOccupied) -> tuple[Path, int]:
    """The path from the nearest of the 8 neighbouring cells that is free (up to
    :data:`BESIDE_TRIES` of them) with the true start put first; ``exc`` again when none
    gives a path."""
    sx, sy = float(start[0]), float(start[1])
    r0, c0 = (int(v) for v in grid.world_to_cell(sx, sy))
    cells = [(r0 + dr, c0 + dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if dr or dc]
    cells = [(r, c) for r, c in cells if grid.in_bounds(r, c) and not grid.occupied[r, c]]
    centres = [tuple(float(v) for v in grid.cell_to_world(r, c)) for r, c in cells]
    order = sorted(range(len(cells)), key=lambda i: math.hypot(centres[i][0] - sx,
                                                              centres[i][1] - sy))
    work = int(getattr(exc, "expanded", 0) or 0)
    for i in order[:BESIDE_TRIES]:
        try:
            path, n = plan_counted(planner, grid, centres[i], goal)
        except PlanningError as failed:
            work += int(getattr(failed, "expanded", 0) or 0)
            continue
        step = math.hypot(centres[i][0] - sx, centres[i][1] - sy)
        note = (f"start ({sx:g}, {sy:g}) is in an occupied cell ({r0}, {c0}); the path leaves "
                f"it for the free cell {cells[i]} beside it")
        return replace(path, points=np.vstack([[sx, sy], path.points]),
                       cells=np.vstack([[r0, c0], path.cells]), cost=path.cost + step,
                       weighted_cost=(path.weighted_cost or path.cost) + step,
                       notes=(*path.notes, note)), work + n
    exc.expanded = work
    raise exc


def require_grid_planner(planner: Any) -> None:
    """ConfigError unless ``planner`` is a grid planner D* Lite can stand in for."""
    base = planner.planner if isinstance(planner, PreferClearance) else planner
    if not all(hasattr(base, a) for a in ("robot_radius", "connectivity", "corner_cutting")):
        what = "global_planner.type none" if planner is None else type(planner).__name__
        raise ConfigError(
            "navigation.replanner 'dstar-lite' needs a grid global planner (astar, dijkstra, "
            f"dstar-lite), got {what}; use navigation.replanner: full")


def _search_options(planner: Any, resolution: float) -> tuple[tuple[float, ...], int, bool]:
    """Inflation radii (preferred first), connectivity and corner cutting of ``planner``."""
    require_grid_planner(planner)
    base = planner.planner if isinstance(planner, PreferClearance) else planner
    radius = float(base.robot_radius)
    connectivity, corner = int(base.connectivity), bool(base.corner_cutting)
    if isinstance(planner, PreferClearance):
        return planner.radii(resolution), connectivity, corner
    return (radius,), connectivity, corner


def _cost_model(planner: Any) -> tuple[float, float, float, float] | None:
    """(cost_weight, neutral_cost, inflation_radius, cost_scaling_factor) of the grid planner
    under ``planner``, or None when it plans plain lengths."""
    base = planner.planner if isinstance(planner, PreferClearance) else planner
    weight = float(getattr(base, "cost_weight", 0.0) or 0.0)
    if weight <= 0:
        return None
    return (weight, float(base.neutral_cost), float(base.inflation_radius),
            float(base.cost_scaling_factor))


class CostLayer:
    """The grid planners' per-cell penalty of a raw grid, kept in step as cells are occupied.

    The penalty is ``cost_weight * min(c, 252) / neutral_cost`` with ``c`` the costmap cost
    (:class:`~groundnav.costmap.Costmap`, inscribed radius ``inscribed``): what
    :func:`~groundnav.planning.planners.cell_penalty` gives on the grid with the same cells
    occupied. An occupied cell only lowers distances, and a cost is non-zero only within the
    inflation radius, so :meth:`add` re-evaluates the cells within that radius of the new
    ones: their distance becomes the smaller of the kept one and the distance to the new
    cell, computed with the distance transform's own float operations
    (``scipy.ndimage.distance_transform_edt``: ``sqrt((dr h)^2 + (dc h)^2)``), so the costs
    equal a fresh costmap's. Beyond the inflation radius the kept distances may stay too
    large; their cost is 0 either way.

    Examples
    --------
    >>> import numpy as np
    >>> layer = CostLayer(OccupancyGrid(np.zeros((1, 6), dtype=bool)), 0.0, 2.0, 1.0, 1.0, 252.0)
    >>> cells, values = layer.add(np.array([[0, 0]]))
    >>> cells[:, 1].tolist(), np.round(values * 252).tolist()  # 254 capped, 252 e^-d
    ([0, 1, 2], [252.0, 92.0, 34.0])
    """

    def __init__(self, grid: OccupancyGrid, inscribed: float, inflation: float,
                 scaling: float, cost_weight: float, neutral_cost: float) -> None:
        self.shape = grid.shape
        self.inscribed, self.inflation, self.scaling = inscribed, inflation, scaling
        self.cost_weight, self.neutral_cost = cost_weight, neutral_cost
        self.unknown = grid.unknown
        self.penalty = cell_penalty(grid, inscribed, cost_weight, neutral_cost, inflation,
                                    scaling)
        self.distance = np.array(grid.distance_field(), dtype=float)  # a writable copy
        self._disc = disc_offsets(inflation, grid.resolution)
        off = self._disc.astype(np.float64) * grid.resolution
        self._reach = np.sqrt(off[:, 0] * off[:, 0] + off[:, 1] * off[:, 1])

    def add(self, cells: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Occupy ``cells`` ((K, 2) int row, col); returns the cells whose penalty changed
        ((M, 2) int) and their new penalties ((M,) float)."""
        cells = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
        rows, cols = self.shape
        rr = (cells[:, None, 0] + self._disc[None, :, 0]).ravel()
        cc = (cells[:, None, 1] + self._disc[None, :, 1]).ravel()
        reach = np.broadcast_to(self._reach, (len(cells), len(self._reach))).ravel()
        inside = (rr >= 0) & (rr < rows) & (cc >= 0) & (cc < cols)
        flat = rr[inside] * cols + cc[inside]
        dist = self.distance.reshape(-1)
        np.minimum.at(dist, flat, reach[inside])
        touched = np.unique(flat)
        costs = inflation_cost(dist[touched], self.inscribed, self.inflation, self.scaling)
        if self.unknown is not None:
            costs[self.unknown.reshape(-1)[touched]] = UNKNOWN
        c = np.minimum(costs, MAX_NON_LETHAL).astype(np.float64)
        value = self.cost_weight * c / self.neutral_cost
        penalty = self.penalty.reshape(-1)
        differs = penalty[touched] != value
        touched, value = touched[differs], value[differs]
        penalty[touched] = value
        return np.column_stack(np.divmod(touched, cols)), value


class IncrementalReplanner:
    """D* Lite searches towards ``goal`` kept in step with the sensed obstacles.

    Parameters
    ----------
    planner : GlobalPlanner
        The configured grid planner (its radius, connectivity and corner rule are used; its
        full search handles ends inside the inflation zone).
    grid : OccupancyGrid
        The map at the start of the run.
    goal : pair of float
        Goal (x, y) in m.

    Raises
    ------
    ConfigError
        If ``planner`` is not a grid planner.

    Examples
    --------
    >>> import groundnav as gn
    >>> from groundnav.navigation.build import build
    >>> sc = gn.get_scenario("subgoal-12x12")
    >>> parts = build(sc)
    >>> rep = IncrementalReplanner(parts.global_planner, parts.grid, sc.goal)
    >>> first = rep.plan(parts.grid, (1.0, 1.0))
    >>> rep.add(parts.unknown)
    >>> again = rep.plan(rep.grid, (1.0, 1.0))
    >>> again.cost >= first.cost, rep.last_expanded < first.expanded
    (True, True)
    """

    def __init__(self, planner: Any, grid: OccupancyGrid, goal: Any) -> None:
        self.planner = planner
        self.goal = (float(goal[0]), float(goal[1]))
        self.radii, self.connectivity, self.corner_cutting = _search_options(
            planner, grid.resolution)
        self.maps = [LiveMap(grid, r) for r in self.radii]
        #: Per search, the graded-cost layer (empty when the planner plans plain lengths).
        self.costs = [self._layer(grid, r) for r in self.radii] if _cost_model(planner) else []
        self.searches: list[DStarLite] = []
        gr, gc = grid.world_to_cell(*self.goal)
        if grid.in_bounds(gr, gc):  # else every query goes to the planner, which reports it
            self.searches = [
                DStarLite(m.inflated, (int(gr), int(gc)), connectivity=self.connectivity,
                          corner_cutting=self.corner_cutting, goal_xy=self.goal,
                          penalty=self.costs[i].penalty if self.costs else None)
                for i, m in enumerate(self.maps)
            ]
        #: Nodes expanded by the last :meth:`plan`, and how many plans the full search made.
        self.last_expanded = 0
        self.fallbacks = 0

    def _layer(self, grid: OccupancyGrid, radius: float) -> CostLayer:
        """The cost layer of the search at inflation ``radius``: as :class:`PreferClearance`
        does, a wider radius moves the costmap's inflation radius out by as much."""
        weight, neutral, inflation, scaling = _cost_model(self.planner)
        base = self.planner.planner if isinstance(self.planner, PreferClearance) else self.planner
        return CostLayer(grid, radius, inflation + (radius - base.robot_radius), scaling,
                         weight, neutral)

    @property
    def grid(self) -> OccupancyGrid:
        """The raw map with every added obstacle stamped in."""
        return self.maps[0].grid

    def add(self, points: np.ndarray) -> None:
        """Stamp obstacle ``points`` ((N, 2) m) into the maps and tell the searches."""
        g = self.grid
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        r, c = g.world_to_cell(pts[:, 0], pts[:, 1])
        ok = g.in_bounds(r, c)
        new = np.unique(np.column_stack([r[ok], c[ok]]).astype(np.int64), axis=0)
        new = new[~g.occupied[new[:, 0], new[:, 1]]]  # the raw cells this call occupies
        for i, live in enumerate(self.maps):
            live.add(points)
            search = self.searches[i] if self.searches else None
            if search is not None and live.changed.size:
                search.update(live.changed, True)
            if self.costs and new.size:
                cells, values = self.costs[i].add(new)
                if search is not None:
                    search.update_penalty(cells, values)

    def reset(self, grid: OccupancyGrid, points: np.ndarray) -> None:
        """Rebuild the maps from ``grid`` plus ``points`` (obstacles were forgotten) and tell
        the searches which inflated cells and penalties changed, in either direction (a
        comparison of the whole maps: forgetting is rare)."""
        for i, r in enumerate(self.radii):
            old = self.maps[i].inflated.occupied
            live = LiveMap(grid, r)
            live.add(points)
            self.maps[i] = live
            if self.searches:
                new = live.inflated.occupied
                cells = np.argwhere(old != new)
                self.searches[i].update(cells, new[cells[:, 0], cells[:, 1]])
            if self.costs:
                before = self.costs[i].penalty
                self.costs[i] = self._layer(live.grid, r)
                after = self.costs[i].penalty
                cells = np.argwhere(before != after)
                if self.searches:
                    self.searches[i].update_penalty(cells, after[cells[:, 0], cells[:, 1]])

    def plan(self, grid: OccupancyGrid, xy: tuple[float, float]) -> Path:
        """A path from world point ``xy`` to the goal (see the module docstring).

        ``grid`` is the navigator's raw map (the same obstacles as :attr:`grid`), for the
        full-search fallback.

        Raises
        ------
        PlanningError
            As the configured planner would.
        """
        self.last_expanded = 0
        r, c = self.grid.world_to_cell(*xy)
        for search in self.searches if self.grid.in_bounds(r, c) else ():
            if search.blocked((int(r), int(c))) or search.blocked(search.goal_cell):
                break  # an end inside this level's inflation zone: the full search's rules
            try:
                path = search.plan((int(r), int(c)), start_xy=xy)
            except NoPathFound:
                self.last_expanded += search.expanded
                continue
            except (StartOccupied, GoalOccupied):  # pragma: no cover - checked just above
                break
            self.last_expanded += path.expanded
            return path
        else:
            if self.searches and self.grid.in_bounds(r, c):
                exc = NoPathFound(
                    f"no path from ({xy[0]:g}, {xy[1]:g}) to the goal ({self.goal[0]:g}, "
                    f"{self.goal[1]:g}) on the current map (D* Lite, {self.last_expanded} "
                    "nodes expanded)")
                exc.expanded = self.last_expanded
                raise exc
        self.fallbacks += 1
        try:
            path, work = plan_counted(self.planner, grid, xy, self.goal)
        except PlanningError as exc:
            self.last_expanded += exc.expanded
            raise
        self.last_expanded += work
        return path
