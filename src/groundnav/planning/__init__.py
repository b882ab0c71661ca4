"""Global grid planners: the ``GlobalPlanner`` protocol, the planner registry and ``plan``.

``plan`` takes world points (x, y) in metres; ``plan_cells`` takes grid cells (row, col). Both
share one implementation (``planners.run_query``): the start and goal are checked against the
raw grid, the search runs on ``grid.inflated(robot_radius)``, and a start (goal) that is free
but inside the inflation zone leaves (reaches) it by the cheapest way whose steps inside the zone
each go strictly farther from (closer to) obstacles; ``Path.notes`` records it.

Scenarios name their planner through the registry: ``make_planner(name, scenario)`` builds a
registered one (``"astar"``, ``"dijkstra"``, ``"jps"``, ``"dstar-lite"``, the any-angle
``"theta*"`` and ``"lazy-theta*"`` (:mod:`groundnav.planning.anyangle`), anything added with
:func:`register_planner` or an installed ``groundnav.planners`` entry point).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol, runtime_checkable

from groundnav.errors import ConfigError
from groundnav.grid import OccupancyGrid
from groundnav.planning.anyangle import LazyThetaStar, ThetaStar
from groundnav.planning.dstar_lite import DStarLite, DStarLitePlanner
from groundnav.planning.jps import JPS
from groundnav.planning.path import Path
from groundnav.planning.planners import AStar, Dijkstra, GridPlanner
from groundnav.registry import PLANNERS

__all__ = [
    "ANY_ANGLE_PLANNERS",
    "GRID_PLANNERS",
    "JPS",
    "PLANNERS",
    "AStar",
    "DStarLite",
    "DStarLitePlanner",
    "Dijkstra",
    "GlobalPlanner",
    "LazyThetaStar",
    "Path",
    "ThetaStar",
    "grid_planner",
    "make_planner",
    "plan",
    "plan_cells",
    "register_planner",
]


@runtime_checkable
class GlobalPlanner(Protocol):
    """Anything that plans a path on an occupancy grid between two world points.

    ``plan`` returns a :class:`Path` from ``start`` (x, y) to ``goal`` (x, y) in metres, or
    raises a :class:`~groundnav.errors.PlanningError` subclass (``StartOccupied``,
    ``GoalOccupied``, ``OutOfBounds``, ``NoPathFound``) naming the point and why.
    """

    def plan(self, grid: OccupancyGrid, start: Any, goal: Any) -> Path:
        """Path on ``grid`` from world point ``start`` (x, y) to ``goal`` (x, y), in m."""
        ...


#: The (optimal, grid-path) planners ``plan(..., planner=NAME)`` configures from keyword options.
GRID_PLANNERS: dict[str, type[GridPlanner]] = {
    "astar": AStar, "dijkstra": Dijkstra, "dstar-lite": DStarLitePlanner, "jps": JPS,
}
#: The any-angle planners ``plan(..., planner=NAME)`` also knows (robot_radius their only option).
ANY_ANGLE_PLANNERS: dict[str, type[ThetaStar]] = {"lazy-theta*": LazyThetaStar,
                                                  "theta*": ThetaStar}


def register_planner(name: str, factory: Callable[..., GlobalPlanner], *,
                     replace: bool = False) -> None:
    """Make ``global_planner.type: NAME`` build ``factory(scenario)``.

    Parameters
    ----------
    name : str
        The name scenarios use.
    factory : callable
        ``factory(scenario) -> GlobalPlanner``.
    replace : bool
        Allow replacing an existing name.

    Examples
    --------
    >>> from groundnav.planning import AStar, register_planner, make_planner
    >>> register_planner("astar-4", lambda sc: AStar(connectivity=4))
    >>> import groundnav as gn
    >>> make_planner("astar-4", gn.get_scenario("subgoal-12x12")).connectivity
    4
    >>> PLANNERS.unregister("astar-4")
    """
    PLANNERS.register(name, factory, replace=replace)


def make_planner(name: str, scenario: Any) -> GlobalPlanner:
    """The registered planner ``name`` configured from ``scenario``.

    Parameters
    ----------
    name : str
        A registered planner name (``"astar"``, ``"dijkstra"``, ``"jps"``, ...).
    scenario : Scenario
        The validated scenario whose ``global_planner`` and robot configure it.

    Returns
    -------
    GlobalPlanner

    Raises
    ------
    ConfigError
        If ``name`` is not registered.

    Examples
    --------
    >>> import groundnav as gn
    >>> make_planner("dijkstra", gn.get_scenario("subgoal-12x12"))
    Dijkstra(connectivity=8, corner_cutting=False, robot_radius=0.5)
    """
    return PLANNERS.make(name, scenario)


def grid_planner(
    planner: str = "astar",
    weight: float = 1.0,
    robot_radius: float = 0.0,
    connectivity: int = 8,
    corner_cutting: bool = False,
    *,
    record_explored: bool = False,
    cost_weight: float = 0.0,
    neutral_cost: float = 50.0,
    inflation_radius: float = 0.55,
    cost_scaling_factor: float = 3.0,
) -> GridPlanner | ThetaStar:
    """Grid planner instance from keyword options; ``weight`` is used by ``"astar"`` only
    (``"dijkstra"``, ``"jps"`` and ``"dstar-lite"`` are optimal; graded costs,
    ``cost_weight > 0``, need ``"astar"`` or ``"dijkstra"``; the any-angle planners search the
    8-connected grid without corner cutting only).

    Parameters
    ----------
    planner : str
        ``"astar"``, ``"dijkstra"``, ``"dstar-lite"``, ``"jps"``, ``"theta*"`` or
        ``"lazy-theta*"`` (the keys of ``GRID_PLANNERS`` and ``ANY_ANGLE_PLANNERS``).
    weight : float
        A* heuristic weight, finite and >= 0.
    robot_radius : float
        Inflation radius in m, >= 0.
    connectivity : int
        4 or 8.
    corner_cutting : bool
        Allow diagonal steps past an occupied orthogonal neighbour.
    record_explored : bool
        Keep the expanded cells in ``Path.explored`` (for plots); off: an empty (0, 2) array.
    cost_weight, neutral_cost, inflation_radius, cost_scaling_factor
        Graded costmap costs (``groundnav.planning.planners``); ``cost_weight=0`` turns them
        off.

    Returns
    -------
    AStar, Dijkstra, DStarLitePlanner, JPS, ThetaStar or LazyThetaStar

    Raises
    ------
    ConfigError
        If ``planner`` is unknown or an option is invalid (for an any-angle planner:
        ``connectivity`` other than 8 or ``corner_cutting``).

    Examples
    --------
    >>> grid_planner("dijkstra", weight=3.0, robot_radius=0.2)
    Dijkstra(connectivity=8, corner_cutting=False, robot_radius=0.2)
    >>> grid_planner("rrt")
    Traceback (most recent call last):
    ...
    groundnav.errors.ConfigError: planner must be one of ['astar', 'dijkstra', 'dstar-lite', \
'jps', 'lazy-theta*', 'theta*'], got 'rrt'
    """
    known = GRID_PLANNERS | ANY_ANGLE_PLANNERS
    cls = known.get(planner) if isinstance(planner, str) else None
    if cls is None:
        raise ConfigError(f"planner must be one of {sorted(known)}, got {planner!r}")
    if issubclass(cls, ThetaStar):
        if connectivity != 8 or corner_cutting:
            raise ConfigError(
                f"{planner} searches the 8-connected grid without corner cutting, got "
                f"connectivity={connectivity!r}, corner_cutting={corner_cutting!r}"
            )
        if cost_weight > 0:
            raise ConfigError(f"cost_weight must be 0 for {planner} (it plans Euclidean "
                              f"lengths; use astar, dijkstra or dstar-lite for graded costs), got "
                              f"{cost_weight!r}")
        return cls(robot_radius=robot_radius)
    kwargs: dict[str, Any] = {
        "robot_radius": robot_radius,
        "connectivity": connectivity,
        "corner_cutting": corner_cutting,
        "record_explored": record_explored,
        "cost_weight": cost_weight,
        "neutral_cost": neutral_cost,
        "inflation_radius": inflation_radius,
        "cost_scaling_factor": cost_scaling_factor,
    }
    if cls is AStar:
        kwargs["weight"] = weight
    return cls(**kwargs)


def plan(
    grid: OccupancyGrid,
    start: Any,
    goal: Any,
    planner: str = "astar",
    weight: float = 1.0,
    robot_radius: float = 0.0,
    connectivity: int = 8,
    corner_cutting: bool = False,
    **options: Any,
) -> Path:
    """Plan from world point ``start`` (x, y) to ``goal`` (x, y) in metres.

    Raises ``OutOfBounds``, ``StartOccupied``/``GoalOccupied`` (raw grid), ``NoPathFound``, or
    ``ConfigError`` for bad options. ``planner="dijkstra"`` means weight 0; ``planner="jps"``
    is Jump Point Search (optimal, 8-connected only, fewer expansions than A*).

    Parameters
    ----------
    grid : OccupancyGrid
        The raw map; the search runs on ``grid.inflated(robot_radius)``.
    start, goal : pair of float
        World points (x, y) in m.
    planner, weight, robot_radius, connectivity, corner_cutting
        As in :func:`grid_planner` (``robot_radius`` in m).
    **options
        The keyword-only options of :func:`grid_planner` (``record_explored``, the cost model).

    Returns
    -------
    Path
        From the exact start through cell centres to the exact goal; ``cost`` in m.

    Raises
    ------
    ConfigError
        If an option or end point is invalid.
    OutOfBounds
        If the start or goal is outside the map.
    StartOccupied, GoalOccupied
        If the start or goal is in an occupied cell of the raw grid.
    NoPathFound
        If the start and goal are not connected under the options.

    Examples
    --------
    >>> from groundnav.grid import OccupancyGrid
    >>> grid = OccupancyGrid.from_ascii([".#.", ".#.", ".#."])
    >>> plan(grid, (0.5, 0.5), (0.5, 2.5)).cost
    2.0
    >>> plan(grid, (0.5, 0.5), (2.5, 0.5))
    Traceback (most recent call last):
    ...
    groundnav.errors.NoPathFound: no path from start (0.5, 0.5) (cell (0, 0)) to goal \
(2.5, 0.5) (cell (0, 2)): they are not connected under robot_radius=0 m, connectivity=8, \
corner_cutting=False (3 cells explored)
    """
    p = grid_planner(planner, weight, robot_radius, connectivity, corner_cutting, **options)
    return p.plan(grid, start, goal)


def plan_cells(
    grid: OccupancyGrid,
    start_cell: Any,
    goal_cell: Any,
    planner: str = "astar",
    weight: float = 1.0,
    robot_radius: float = 0.0,
    connectivity: int = 8,
    corner_cutting: bool = False,
    **options: Any,
) -> Path:
    """Like :func:`plan` but between grid cells (row, col); end points are cell centres.

    Parameters
    ----------
    grid : OccupancyGrid
        The raw map.
    start_cell, goal_cell : pair of int
        Cells (row, col).
    planner, weight, robot_radius, connectivity, corner_cutting, **options
        As in :func:`grid_planner`.

    Returns
    -------
    Path

    Raises
    ------
    ConfigError, OutOfBounds, StartOccupied, GoalOccupied, NoPathFound
        As for :func:`plan`, with cells in the messages.

    Examples
    --------
    >>> from groundnav.grid import OccupancyGrid
    >>> grid = OccupancyGrid.from_ascii(["....", ".##.", "...."])
    >>> path = plan_cells(grid, (0, 0), (2, 3), planner="dijkstra")
    >>> path.cost, path.planner, path.points[0].tolist()
    (5.0, 'dijkstra', [0.5, 0.5])
    """
    p = grid_planner(planner, weight, robot_radius, connectivity, corner_cutting, **options)
    return p.plan_cells(grid, start_cell, goal_cell)
