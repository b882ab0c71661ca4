"""Global grid planners: the ``GlobalPlanner`` protocol, the planner registry and ``plan``.

``plan`` takes world points (x, y) in metres; ``plan_cells`` takes grid cells (row, col). Both
share one implementation (``planners.run_query``): the start and goal are checked against the
raw grid, the search runs on ``grid.inflated(robot_radius)``, and a start (goal) that is free
but inside the inflation zone leaves (reaches) it by the cheapest way whose steps inside the zone
each go strictly farther from (closer to) obstacles; ``Path.notes`` records it.

Scenarios name their planner through the registry: ``make_planner(name, scenario)`` builds a
registered one (``"astar"``, ``"dijkstra"``, anything added with :func:`register_planner` or an
installed ``groundnav.planners`` entry point).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol, runtime_checkable

from groundnav.errors import ConfigError
from groundnav.grid import OccupancyGrid
from groundnav.planning.path import Path
from groundnav.planning.planners import AStar, Dijkstra
from groundnav.registry import PLANNERS

__all__ = [
    "GRID_PLANNERS",
    "PLANNERS",
    "AStar",
    "Dijkstra",
    "GlobalPlanner",
    "Path",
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

    def plan(self, grid: OccupancyGrid, start: Any, goal: Any) -> Path: ...


#: The grid planners ``plan(..., planner=NAME)`` configures from keyword options.
GRID_PLANNERS: dict[str, type[AStar] | type[Dijkstra]] = {"astar": AStar, "dijkstra": Dijkstra}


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
    """The registered planner ``name`` configured from ``scenario`` (ConfigError if unknown)."""
    return PLANNERS.make(name, scenario)


def grid_planner(
    planner: str = "astar",
    weight: float = 1.0,
    robot_radius: float = 0.0,
    connectivity: int = 8,
    corner_cutting: bool = False,
) -> AStar | Dijkstra:
    """Grid planner instance from keyword options; ``weight`` is ignored by ``"dijkstra"``."""
    cls = GRID_PLANNERS.get(planner) if isinstance(planner, str) else None
    if cls is None:
        raise ConfigError(f"planner must be one of {sorted(GRID_PLANNERS)}, got {planner!r}")
    kwargs: dict[str, Any] = {
        "robot_radius": robot_radius,
        "connectivity": connectivity,
        "corner_cutting": corner_cutting,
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
) -> Path:
    """Plan from world point ``start`` (x, y) to ``goal`` (x, y) in metres.

    Raises ``OutOfBounds``, ``StartOccupied``/``GoalOccupied`` (raw grid), ``NoPathFound``, or
    ``ConfigError`` for bad options. ``planner="dijkstra"`` means weight 0.
    """
    p = grid_planner(planner, weight, robot_radius, connectivity, corner_cutting)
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
) -> Path:
    """Like :func:`plan` but between grid cells (row, col); end points are cell centres."""
    p = grid_planner(planner, weight, robot_radius, connectivity, corner_cutting)
    return p.plan_cells(grid, start_cell, goal_cell)
