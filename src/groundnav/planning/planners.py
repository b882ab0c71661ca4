"""Grid planners as small frozen config classes: Dijkstra and (weighted) A*.

Both run the kernels in ``_search.py``; they differ only in the heuristic weight. This module
also holds the shared query logic used by the ``plan`` / ``plan_cells`` facade: validation,
start/goal checks on the raw grid, the search on the inflated grid (or, when the start or goal is
inside the inflation zone, on the phase product graph of ``_search._zone_first``) and the
conversion of the kernel output to a :class:`Path`.

Graded costs (``cost_weight > 0``): the planners read a :class:`~groundnav.costmap.Costmap` of
the raw grid with inscribed radius ``robot_radius`` and give every cell the traversal cost
``neutral_cost + cost_weight * c`` (``c`` its costmap cost, 0..252; 252 for unknown cells the
grid marks free, as a map loaded with ``unknown_free`` does, and for the inflation-zone cells a
start or goal inside that zone crosses), the NavFn / ROS ``global_planner`` form
(``neutral_cost`` 50, ``cost_factor`` 3 there).
Dividing by ``neutral_cost`` keeps it in metres: a step of length L between cells u and v costs

    L * (1 + cost_weight * (c_u + c_v) / (2 * neutral_cost))

(the trapezoid rule along the step; ``neutral_cost = 252`` gives ``L (1 + cost_weight c/252)``).
Every multiplier is at least 1, so the octile heuristic (times the resolution) stays admissible
and consistent and A* stays optimal for this combined cost. ``Path.cost`` stays the geometric
length; ``Path.weighted_cost`` is the minimised combined cost. The padded penalty array (8 bytes
per cell) is kept with the grid (``OccupancyGrid.derived``), so repeated queries reuse it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from groundnav.costmap import MAX_NON_LETHAL, Costmap
from groundnav.errors import ConfigError, GoalOccupied, NoPathFound, OutOfBounds, StartOccupied
from groundnav.geometry import require_positive
from groundnav.grid import OccupancyGrid
from groundnav.planning._search import (
    APPROACH,
    ESCAPE,
    FREE,
    half_penalties,
    pad_blocked,
    search_padded,
    search_zone,
)
from groundnav.planning.path import Path

CONNECTIVITIES = (4, 8)


# ----------------------------------------------------------------- validation
def check_weight(weight: Any) -> float:
    """``weight`` as a float, or ConfigError unless it is a finite number >= 0."""
    try:
        w = float(weight)
    except (TypeError, ValueError):
        raise ConfigError(f"weight must be a finite number >= 0, got {weight!r}") from None
    if isinstance(weight, bool) or not math.isfinite(w) or w < 0:
        raise ConfigError(f"weight must be a finite number >= 0, got {weight!r}")
    return w


def check_connectivity(connectivity: Any) -> int:
    """``connectivity`` as an int, or ConfigError unless it is 4 or 8."""
    if isinstance(connectivity, bool) or connectivity not in CONNECTIVITIES:
        raise ConfigError(f"connectivity must be one of 4, 8, got {connectivity!r}")
    return int(connectivity)


def check_corner_cutting(corner_cutting: Any) -> bool:
    """``corner_cutting`` as a bool, or ConfigError unless it is True/False."""
    if not isinstance(corner_cutting, bool | np.bool_):
        raise ConfigError(f"corner_cutting must be True or False, got {corner_cutting!r}")
    return bool(corner_cutting)


def check_radius(robot_radius: Any) -> float:
    """``robot_radius`` as a float, or ConfigError unless it is finite and >= 0."""
    return require_positive("robot_radius", robot_radius, allow_zero=True)


def check_flag(name: str, value: Any) -> bool:
    """``value`` as a bool, or ConfigError unless it is True/False."""
    if not isinstance(value, bool | np.bool_):
        raise ConfigError(f"{name} must be True or False, got {value!r}")
    return bool(value)


#: Largest accepted ``cost_weight`` (a multiplier of 1 + 1e6 already ignores length).
MAX_COST_WEIGHT = 1e6


def check_cost_model(cost_weight: Any, neutral_cost: Any, inflation_radius: Any,
                     cost_scaling_factor: Any, robot_radius: float) -> tuple[float, ...]:
    """The graded-cost options as floats, or ConfigError naming the first bad one."""
    w = require_positive("cost_weight", cost_weight, allow_zero=True)
    if w > MAX_COST_WEIGHT:
        raise ConfigError(f"cost_weight must be at most {MAX_COST_WEIGHT:g}, got {w:g}")
    neutral = require_positive("neutral_cost", neutral_cost)
    infl = require_positive("inflation_radius", inflation_radius, allow_zero=True)
    k = require_positive("cost_scaling_factor", cost_scaling_factor)
    if w > 0 and infl < robot_radius:
        raise ConfigError(
            f"inflation_radius must be >= robot_radius ({robot_radius:g} m) when cost_weight > 0, "
            f"got {infl:g}"
        )
    return w, neutral, infl, k


def _world_point(name: str, point: Any) -> tuple[float, float]:
    try:
        x, y = (float(v) for v in point)
    except (TypeError, ValueError):
        raise ConfigError(f"{name} must be an (x, y) pair of numbers, got {point!r}") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise ConfigError(f"{name} must be finite, got ({x:g}, {y:g})")
    return x, y


def _cell_arg(name: str, cell: Any) -> tuple[int, int]:
    try:
        r, c = cell
        if isinstance(r, float | np.floating) or isinstance(c, float | np.floating):
            raise TypeError
        return int(r), int(c)
    except (TypeError, ValueError):
        raise ConfigError(f"{name} must be a (row, col) pair of ints, got {cell!r}") from None


# ----------------------------------------------------------------- per-grid arrays
# The grid memoises its distance field and inflated grids; the padded kernel inputs derived
# from them are kept with the grid too (OccupancyGrid.derived), so repeated queries on one grid
# skip the O(cells) inflation and padding.
def _padded(grid: OccupancyGrid, robot_radius: float) -> np.ndarray:
    inflated = grid.inflated(robot_radius)
    return inflated.derived("search.padded", lambda: pad_blocked(inflated.occupied))


# ----------------------------------------------------------------- the query
def _fmt(p: tuple[float, float]) -> str:
    return f"({p[0]:g}, {p[1]:g})"


def cell_penalty(grid: OccupancyGrid, robot_radius: float, cost_weight: float,
                 neutral_cost: float, inflation_radius: float,
                 cost_scaling_factor: float) -> np.ndarray:
    """Per-cell penalty ``cost_weight * min(c, 252) / neutral_cost`` (rows x cols) from the
    costmap of ``grid`` (inscribed radius ``robot_radius``); see the module docstring."""
    cm = Costmap(grid, robot_radius, inflation_radius, cost_scaling_factor)
    c = np.minimum(cm.costs, MAX_NON_LETHAL).astype(np.float64)
    return cost_weight * c / neutral_cost


def _half_penalty(grid: OccupancyGrid, robot_radius: float, model: tuple[float, ...]) -> np.ndarray:
    """Padded half penalties of :func:`cell_penalty`, kept with the grid."""
    return grid.derived(
        ("search.penalty", robot_radius, *model),
        lambda: half_penalties(cell_penalty(grid, robot_radius, *model)),
    )


def path_length(cells: np.ndarray, resolution: float) -> float:
    """Geometric length (m) of a cell path: resolution per straight step, sqrt(2) x per
    diagonal."""
    d = np.abs(np.diff(np.asarray(cells, dtype=np.int64), axis=0))
    diagonal = int(np.count_nonzero((d[:, 0] > 0) & (d[:, 1] > 0)))
    return resolution * ((len(d) - diagonal) + math.sqrt(2.0) * diagonal)


def _zone_arrays(grid: OccupancyGrid, robot_radius: float) -> tuple[np.ndarray, ...]:
    """Padded raw grid, inflation zone and clearance (flat) for :func:`search_zone`."""

    def make() -> tuple[np.ndarray, ...]:
        rows, cols = grid.shape
        clear = np.zeros((rows + 2, cols + 2))
        clear[1:-1, 1:-1] = np.minimum(grid.distance_field(), 1e300)
        zone = grid.inflated(robot_radius).occupied & ~grid.occupied
        flat = clear.reshape(-1)
        flat.setflags(write=False)
        return pad_blocked(grid.occupied), pad_blocked(zone), flat

    return grid.derived(("search.zone", robot_radius), make)


def _steps(k: int) -> str:
    return f"{k} step{'' if k == 1 else 's'}"


def _zone_notes(phases: np.ndarray, goal_inside: bool) -> dict[str, str]:
    """How the path leaves the start's zone and reaches the goal's, from its phases."""
    nxt = phases[1:]
    up = _steps(int(np.count_nonzero((phases[:-1] == ESCAPE) & (nxt != APPROACH))))
    down = _steps(int(np.count_nonzero(nxt == APPROACH)))
    leaves = f"the path leaves it along {up} of increasing clearance"
    if goal_inside and not (phases == FREE).any():
        leaves = f"the path climbs {up} of increasing clearance, then descends to the goal"
    return {"start": leaves, "goal": f"the path reaches it along {down} of decreasing clearance"}


def _counted(exc: NoPathFound, expanded: int) -> NoPathFound:
    """``exc`` with ``exc.expanded``: the nodes the failed search expanded (for reports)."""
    exc.expanded = int(expanded)
    return exc


def run_query(
    grid: OccupancyGrid,
    start_cell: tuple[int, int],
    goal_cell: tuple[int, int],
    start_xy: tuple[float, float],
    goal_xy: tuple[float, float],
    *,
    planner: str,
    weight: float,
    robot_radius: float,
    connectivity: int,
    corner_cutting: bool,
    what: str = "point",
    search: Callable[[OccupancyGrid, int, int], Any] | None = None,
    record_explored: bool = False,
    cost_weight: float = 0.0,
    neutral_cost: float = 50.0,
    inflation_radius: float = 0.55,
    cost_scaling_factor: float = 3.0,
) -> Path:
    """Shared implementation of ``plan`` and ``plan_cells`` (inputs already validated).

    ``search(grid, s, t)`` (unpadded flat indices), when given, replaces the
    best-first kernel on the inflated grid (JPS uses it); its result needs ``found``, ``cost``,
    ``path``, ``order``, ``expanded`` and ``phases`` like the kernel's. A start or goal inside
    the inflation zone is still searched by the zone kernel (A* at ``weight``), and a note says so.
    """
    rows, cols = grid.shape
    labels = {"start": (start_cell, start_xy), "goal": (goal_cell, goal_xy)}

    def describe(name: str) -> str:
        cell, xy = labels[name]
        return f"cell {cell}" if what == "cell" else f"{_fmt(xy)} (cell {cell})"

    for name, (cell, xy) in labels.items():
        if not (0 <= cell[0] < rows and 0 <= cell[1] < cols):
            if what == "cell":
                raise OutOfBounds(
                    f"{name} cell {cell} is outside the map of {rows} x {cols} cells "
                    f"(rows 0..{rows - 1}, cols 0..{cols - 1})"
                )
            xmin, xmax, ymin, ymax = grid.extent
            raise OutOfBounds(
                f"{name} {_fmt(xy)} is outside the map x [{xmin:g}, {xmax:g}], "
                f"y [{ymin:g}, {ymax:g}]"
            )
    if grid.occupied[start_cell]:
        raise StartOccupied(f"start {describe('start')} is inside an obstacle")
    if grid.occupied[goal_cell]:
        raise GoalOccupied(f"goal {describe('goal')} is inside an obstacle")

    s = start_cell[0] * cols + start_cell[1]
    t = goal_cell[0] * cols + goal_cell[1]
    blocked = grid.inflated(robot_radius).occupied
    inside = {name: s != t and bool(blocked[labels[name][0]]) for name in labels}
    model = (connectivity, corner_cutting, grid.resolution)
    hp = None
    if cost_weight > 0:
        costs = (cost_weight, neutral_cost, inflation_radius, cost_scaling_factor)
        hp = _half_penalty(grid, robot_radius, costs)
    opts = {"half_penalty": hp, "record": record_explored}
    zone = _zone_arrays(grid, robot_radius) if any(inside.values()) else None
    if zone is None and search is not None:
        res = search(grid, s, t)
    elif zone is None:
        res = search_padded(_padded(grid, robot_radius), rows, cols, s, t, weight, *model, **opts)
    else:
        res = search_zone(*zone, rows, cols, s, t, weight, *model, approach=inside["goal"],
                          **opts)

    def in_zone(name: str) -> str:
        clearance = float(grid.distance_field()[labels[name][0]])
        return (
            f"{name} {describe(name)} is inside the inflation radius (clearance "
            f"{clearance:.2f} m <= robot_radius {robot_radius:g} m)"
        )

    if not res.found:
        if zone is not None:
            # the rule is symmetric: the goal can be approached iff it could leave its zone
            for name, cell, why in (
                ("start", s, "cannot leave it without getting closer to obstacles"),
                ("goal", t, "cannot be reached without moving sideways or away from obstacles"),
            ):
                if inside[name] and not search_zone(
                    *zone, rows, cols, cell, -1, 0.0, *model, approach=False, record=False
                ).found:
                    raise _counted(NoPathFound(f"{in_zone(name)} and {why}"), res.expanded)
        raise _counted(NoPathFound(
            f"no path from start {describe('start')} to goal {describe('goal')}: they are not "
            f"connected under robot_radius={robot_radius:g} m, connectivity={connectivity}, "
            f"corner_cutting={corner_cutting} ({res.expanded} cells explored)"
        ), res.expanded)
    notes: list[str] = []
    if res.phases is not None:
        endings = _zone_notes(res.phases, inside["goal"])
        notes = [f"{in_zone(name)}; {endings[name]}" for name in labels if inside[name]]
        if search is not None:
            notes.append(f"{planner} does not prune the inflation zone's phase graph (its steps "
                         f"depend on clearance, not on free cells alone): this query was "
                         f"searched with A* (weight {weight:g}) on it")
    cells = np.empty((len(res.path), 2), dtype=np.int64)
    np.divmod(res.path, cols, out=(cells[:, 0], cells[:, 1]))
    if len(cells) == 1 and start_xy != goal_xy:
        cells = np.repeat(cells, 2, axis=0)
    ox, oy = grid.origin
    points = (cells[:, ::-1] + 0.5) * grid.resolution + (ox, oy)
    points[0] = start_xy
    points[-1] = goal_xy
    order = res.order if record_explored else res.order[:0]  # a plug-in search may keep it
    explored = np.empty((len(order), 2), dtype=np.int64)
    np.divmod(order, cols, out=(explored[:, 0], explored[:, 1]))
    for a in (points, cells, explored):
        a.setflags(write=False)
    length = res.cost if hp is None else path_length(cells, grid.resolution)
    return Path(
        points=points,
        cells=cells,
        cost=length,
        expanded=res.expanded,
        explored=explored,
        planner=planner,
        weight=float(weight),
        notes=tuple(notes),
        weighted_cost=res.cost,
    )


# ----------------------------------------------------------------- planner classes
#: Options whose defaults the planners' repr leaves out (they appear only when changed).
_QUIET = {"record_explored": False, "cost_weight": 0.0, "neutral_cost": 50.0,
          "inflation_radius": 0.55, "cost_scaling_factor": 3.0}


@dataclass(frozen=True, kw_only=True, repr=False)
class _GridPlanner:
    """Options shared by the grid planners (keyword-only).

    ``record_explored`` keeps the expanded cells in ``Path.explored`` (for plots; 16 bytes per
    expansion), else it is an empty (0, 2) array. ``cost_weight``, ``neutral_cost``,
    ``inflation_radius`` (m, >= ``robot_radius`` when ``cost_weight > 0``; Nav2's 0.55) and
    ``cost_scaling_factor`` (1/m; Nav2's 3.0) set the graded cost of the module docstring;
    ``cost_weight = 0`` (the default) is plain shortest-path planning.
    """

    connectivity: int = 8
    corner_cutting: bool = False
    robot_radius: float = 0.0
    record_explored: bool = False
    cost_weight: float = 0.0
    neutral_cost: float = 50.0
    inflation_radius: float = 0.55
    cost_scaling_factor: float = 3.0
    name = "grid"
    #: Planners whose search assumes every step costs its length refuse ``cost_weight > 0``.
    uniform_costs_only = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "connectivity", check_connectivity(self.connectivity))
        object.__setattr__(self, "corner_cutting", check_corner_cutting(self.corner_cutting))
        object.__setattr__(self, "robot_radius", check_radius(self.robot_radius))
        object.__setattr__(self, "record_explored",
                           check_flag("record_explored", self.record_explored))
        names = ("cost_weight", "neutral_cost", "inflation_radius", "cost_scaling_factor")
        values = check_cost_model(*(getattr(self, n) for n in names), self.robot_radius)
        for n, v in zip(names, values, strict=True):
            object.__setattr__(self, n, v)
        if self.uniform_costs_only and self.cost_weight > 0:
            raise ConfigError(f"cost_weight must be 0 for {self.name} (it plans uniform step "
                              f"costs; use astar, dijkstra or dstar-lite for graded costs), got "
                              f"{self.cost_weight!r}")

    def __repr__(self) -> str:
        shown = [f.name for f in fields(self)
                 if f.name not in _QUIET or getattr(self, f.name) != _QUIET[f.name]]
        order = sorted(shown, key=lambda n: n in _QUIET)  # the usual options first
        args = ", ".join(f"{n}={getattr(self, n)!r}" for n in order)
        return f"{type(self).__name__}({args})"

    @property
    def heuristic_weight(self) -> float:
        """Weight of the heuristic in the search (0: no heuristic)."""
        return 0.0

    def plan(self, grid: OccupancyGrid, start: Any, goal: Any) -> Path:
        """Path from world point ``start`` (x, y) to ``goal`` (x, y), in metres.

        Parameters
        ----------
        grid : OccupancyGrid
            The raw map; the search runs on ``grid.inflated(self.robot_radius)``.
        start, goal : pair of float
            World points (x, y) in m.

        Returns
        -------
        Path
            From the exact start through cell centres to the exact goal.

        Raises
        ------
        ConfigError
            If an end point is not a pair of finite numbers.
        OutOfBounds
            If the start or goal is outside the map.
        StartOccupied, GoalOccupied
            If the start or goal is in an occupied cell of the raw grid.
        NoPathFound
            If the goal cannot be reached under the planner's options (or an end point inside
            the inflation zone cannot leave or be approached by it).

        Examples
        --------
        >>> from groundnav.grid import OccupancyGrid
        >>> grid = OccupancyGrid.from_ascii(["....", ".##.", "...."])
        >>> path = AStar().plan(grid, (0.5, 0.5), (3.5, 2.5))
        >>> path.cost, path.cells.tolist()
        (5.0, [[0, 0], [0, 1], [0, 2], [0, 3], [1, 3], [2, 3]])
        >>> AStar().plan(grid, (1.5, 1.5), (0.5, 0.5))
        Traceback (most recent call last):
        ...
        groundnav.errors.StartOccupied: start (1.5, 1.5) (cell (1, 1)) is inside an obstacle
        """
        sxy = _world_point("start", start)
        gxy = _world_point("goal", goal)
        s, g = grid.world_to_cell(*sxy), grid.world_to_cell(*gxy)
        return run_query(grid, s, g, sxy, gxy, **self._kwargs())

    def plan_cells(self, grid: OccupancyGrid, start_cell: Any, goal_cell: Any) -> Path:
        """Path between grid cells (row, col); the path's end points are the cell centres.

        Parameters
        ----------
        grid : OccupancyGrid
            The raw map; the search runs on ``grid.inflated(self.robot_radius)``.
        start_cell, goal_cell : pair of int
            Cells (row, col).

        Returns
        -------
        Path

        Raises
        ------
        ConfigError
            If an end point is not a pair of ints.
        OutOfBounds
            If the start or goal is outside the map.
        StartOccupied, GoalOccupied
            If the start or goal is in an occupied cell of the raw grid.
        NoPathFound
            If the goal cannot be reached under the planner's options (or an end point inside
            the inflation zone cannot leave or be approached by it).

        Examples
        --------
        >>> from groundnav.grid import OccupancyGrid
        >>> grid = OccupancyGrid.from_ascii(["....", ".##.", "...."])
        >>> Dijkstra(connectivity=4).plan_cells(grid, (0, 0), (2, 3)).cost
        5.0
        >>> Dijkstra().plan_cells(grid, (0, 0), (5, 5))
        Traceback (most recent call last):
        ...
        groundnav.errors.OutOfBounds: goal cell (5, 5) is outside the map of 3 x 4 cells \
(rows 0..2, cols 0..3)
        """
        s = _cell_arg("start_cell", start_cell)
        g = _cell_arg("goal_cell", goal_cell)
        sxy, gxy = (
            grid.cell_to_world(*c) if grid.in_bounds(*c) else (math.nan, math.nan) for c in (s, g)
        )
        return run_query(grid, s, g, sxy, gxy, what="cell", **self._kwargs())

    def _kwargs(self) -> dict[str, Any]:
        return {
            "planner": self.name,
            "weight": self.heuristic_weight,
            "robot_radius": self.robot_radius,
            "connectivity": self.connectivity,
            "corner_cutting": self.corner_cutting,
            "record_explored": self.record_explored,
            "cost_weight": self.cost_weight,
            "neutral_cost": self.neutral_cost,
            "inflation_radius": self.inflation_radius,
            "cost_scaling_factor": self.cost_scaling_factor,
        }


#: Any of the grid planners built on :class:`_GridPlanner` (for annotations).
GridPlanner = _GridPlanner


@dataclass(frozen=True, repr=False)
class AStar(_GridPlanner):
    """A* with octile (8-connected) or Manhattan (4-connected) heuristic times ``weight``.

    ``weight=1`` is optimal; ``weight=w>1`` returns a path of cost at most w times optimal and
    usually expands fewer cells; ``weight=0`` is Dijkstra. ``robot_radius`` inflates the grid.

    Parameters
    ----------
    weight : float
        Heuristic weight (dimensionless), finite and >= 0.
    connectivity : int
        4 or 8 neighbours per cell (keyword-only).
    corner_cutting : bool
        Allow diagonal steps past an occupied orthogonal neighbour (keyword-only).
    robot_radius : float
        Inflation radius in m, >= 0 (keyword-only).
    record_explored : bool
        Keep the expanded cells in ``Path.explored`` (keyword-only; default off).
    cost_weight, neutral_cost, inflation_radius, cost_scaling_factor : float
        Graded costmap costs, see the module docstring (keyword-only; ``cost_weight=0``, the
        default, is plain shortest-path planning).

    Raises
    ------
    ConfigError
        If an option is out of range or of the wrong type.

    Examples
    --------
    >>> AStar(weight=2)
    AStar(connectivity=8, corner_cutting=False, robot_radius=0.0, weight=2.0)
    >>> AStar(connectivity=6)
    Traceback (most recent call last):
    ...
    groundnav.errors.ConfigError: connectivity must be one of 4, 8, got 6
    """

    weight: float = 1.0
    name = "astar"

    def __post_init__(self) -> None:
        object.__setattr__(self, "weight", check_weight(self.weight))
        super().__post_init__()

    @property
    def heuristic_weight(self) -> float:
        """Weight of the heuristic in the search: ``weight``."""
        return self.weight


@dataclass(frozen=True, repr=False)
class Dijkstra(_GridPlanner):
    """Dijkstra's algorithm: the same kernel with the heuristic off (weight 0).

    Parameters
    ----------
    connectivity : int
        4 or 8 neighbours per cell (keyword-only).
    corner_cutting : bool
        Allow diagonal steps past an occupied orthogonal neighbour (keyword-only).
    robot_radius : float
        Inflation radius in m, >= 0 (keyword-only).
    record_explored, cost_weight, neutral_cost, inflation_radius, cost_scaling_factor
        As for :class:`AStar` (keyword-only).

    Raises
    ------
    ConfigError
        If an option is out of range or of the wrong type.

    Examples
    --------
    >>> Dijkstra(robot_radius=0.2)
    Dijkstra(connectivity=8, corner_cutting=False, robot_radius=0.2)
    >>> Dijkstra().weight
    0.0
    """

    name = "dijkstra"

    @property
    def weight(self) -> float:
        """Always 0: Dijkstra is best-first search on g alone."""
        return 0.0
