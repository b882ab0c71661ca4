"""Scenario -> global planner: the factories behind the ``PLANNERS`` registry.

A factory takes a validated :class:`~groundnav.scenarios.scenario.Scenario` and returns an
object with ``plan(grid, start, goal) -> Path``. The built-in ones configure the grid planners
from ``global_planner`` and inflate by the robot's inscribed radius plus the obstacles' radius
(the ROS costmap convention for "lethal"; controllers check the exact footprint). A positive
``global_planner.inflation_margin`` wraps the planner in :class:`PreferClearance`, and so does a
map file: its obstacles are whole cells, which the inflation (between cell centres) undercuts by
up to a cell diagonal, so the planner prefers one cell diagonal more (the margin the
controllers' conservative cell clearance needs to accept the path). ``global_planner.smooth``
wraps the result in :class:`~groundnav.planning.smoothing.Smoothed` (clearance: the planning
radius plus the margin).

``global_planner.cost_weight > 0`` adds graded costmap costs (``neutral_cost``,
``inflation_radius``, ``cost_scaling_factor``; see ``groundnav.planning.planners``): the
costmap's inscribed radius is the planner's inflation radius, so under :class:`PreferClearance`
the margin attempt moves the inscribed radius and the inflation radius out by the margin together.
The factories' planners do not record the explored cells (nobody plots them during navigation).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

from groundnav.errors import ConfigError, GoalOccupied, NoPathFound, StartOccupied
from groundnav.grid import OccupancyGrid
from groundnav.planning.anyangle import LazyThetaStar, ThetaStar
from groundnav.planning.dstar_lite import DStarLitePlanner
from groundnav.planning.jps import JPS
from groundnav.planning.path import Path
from groundnav.planning.planners import AStar, Dijkstra, GridPlanner
from groundnav.planning.smoothing import Smoothed
from groundnav.scenarios.scenario import Scenario


def planning_radius(scenario: Scenario) -> float:
    """Radius (m) the global map is inflated by: inscribed footprint radius + obstacle radius.

    Examples
    --------
    >>> from groundnav.scenarios.scenario import get_scenario
    >>> planning_radius(get_scenario("subgoal-12x12"))
    0.5
    """
    return scenario.robot.inscribed_radius + float(scenario.map.obstacle_radius)


@dataclass(frozen=True)
class PreferClearance:
    """Plan with ``margin`` m of extra inflation, falling back to ``planner`` alone when the
    margin closes every route (or swallows the start or goal): a gap narrower than the margin
    stays usable, wide ones are passed with room to spare.

    Parameters
    ----------
    planner : AStar, Dijkstra, JPS, DStarLitePlanner, ThetaStar or LazyThetaStar
        The grid planner at the robot's own radius.
    margin : float
        Extra inflation (m) preferred beyond ``planner.robot_radius``; >= 0.
    cell_diagonals : float
        Further preferred inflation in diagonals of the planned grid's cells (sqrt(2) x
        resolution each), for maps whose obstacles are cells.
    halvings : int
        How many times to halve the extra inflation and try again before the plain planner:
        a gap too narrow for the whole margin is then passed with as much of it as fits
        (to within a quarter of it with 2), not hugging an obstacle.
    """

    planner: GridPlanner | ThetaStar
    margin: float
    cell_diagonals: float = 0.0
    halvings: int = 0

    @property
    def name(self) -> str:
        """The wrapped planner's name (``"astar"``, ``"dijkstra"``, ``"jps"``, ...)."""
        return self.planner.name

    def plan(self, grid: OccupancyGrid, start: Any, goal: Any) -> Path:
        """The margin path if one exists, else the plain one (see the class docstring).

        Parameters
        ----------
        grid : OccupancyGrid
            The raw map.
        start, goal : pair of float
            World points (x, y) in m.

        Returns
        -------
        Path

        Raises
        ------
        ConfigError, OutOfBounds, StartOccupied, GoalOccupied, NoPathFound
            From the plain planner, when even it fails.

        Examples
        --------
        >>> from groundnav.grid import OccupancyGrid
        >>> grid = OccupancyGrid.from_ascii(["#####", "#...#", "#...#", "#...#", "#####"])
        >>> wide = PreferClearance(AStar(), margin=0.6)
        >>> wide.plan(grid, (1.5, 1.5), (3.5, 3.5)).cells.tolist()
        [[1, 1], [2, 2], [3, 3]]
        """
        return self.plan_counted(grid, start, goal)[0]

    def plan_counted(self, grid: OccupancyGrid, start: Any, goal: Any) -> tuple[Path, int]:
        """:meth:`plan` and the nodes the failed margin searches expanded first (0 if none);
        a NoPathFound raised carries every search's nodes in ``expanded``."""
        full = self.radii(grid.resolution)[0] - self.planner.robot_radius
        failed = 0
        for k in range(self.halvings + 1):
            extra = full / 2.0**k
            moved = {"robot_radius": self.planner.robot_radius + extra}
            if hasattr(self.planner, "inflation_radius"):  # graded costs move out with it
                moved["inflation_radius"] = self.planner.inflation_radius + extra
            try:
                return replace(self.planner, **moved).plan(grid, start, goal), failed
            except (NoPathFound, StartOccupied, GoalOccupied) as exc:
                failed += int(getattr(exc, "expanded", 0))
        try:
            return self.planner.plan(grid, start, goal), failed
        except NoPathFound as exc:
            exc.expanded = failed + int(getattr(exc, "expanded", 0))
            raise

    def radii(self, resolution: float) -> tuple[float, float]:
        """(preferred, fallback) inflation radii in m on a grid of ``resolution`` m."""
        extra = self.margin + self.cell_diagonals * math.sqrt(2.0) * resolution
        return self.planner.robot_radius + extra, self.planner.robot_radius


def _options(scenario: Scenario) -> dict[str, Any]:
    """The grid-planner options ``global_planner`` sets besides the weight and the radius."""
    gp = scenario.global_planner
    return {
        "connectivity": gp.connectivity,
        "corner_cutting": gp.corner_cutting,
        "cost_weight": gp.cost_weight,
        "neutral_cost": gp.neutral_cost,
        "inflation_radius": gp.inflation_radius,
        "cost_scaling_factor": gp.cost_scaling_factor,
    }


def _wrap(planner: GridPlanner | ThetaStar, scenario: Scenario) -> Any:
    """The planner with the scenario's preferred margin and, with ``smooth``, the smoother."""
    margin = scenario.global_planner.inflation_margin
    cells = 1.0 if scenario.map.file is not None else 0.0
    wrapped = PreferClearance(planner, margin, cells) if margin > 0 or cells > 0 else planner
    if scenario.global_planner.smooth:
        return Smoothed(wrapped, clearance=planning_radius(scenario) + margin)
    return wrapped


def astar(scenario: Scenario) -> AStar | PreferClearance | Smoothed:
    """(Weighted) A* with ``global_planner.weight``, ``connectivity`` and ``corner_cutting``.

    Parameters
    ----------
    scenario : Scenario
        Validated scenario; the planner inflates by :func:`planning_radius` (m).

    Returns
    -------
    AStar, PreferClearance or Smoothed
        Wrapped when the scenario asks for an inflation margin or uses a map file, and in
        :class:`Smoothed` with ``global_planner.smooth``.

    Examples
    --------
    >>> from groundnav.scenarios.scenario import get_scenario
    >>> astar(get_scenario("subgoal-12x12"))
    AStar(connectivity=8, corner_cutting=False, robot_radius=0.5, weight=1.0)
    """
    gp = scenario.global_planner
    base = AStar(weight=gp.weight, robot_radius=planning_radius(scenario), **_options(scenario))
    return _wrap(base, scenario)


def dijkstra(scenario: Scenario) -> Dijkstra | PreferClearance | Smoothed:
    """Dijkstra with ``global_planner.connectivity`` and ``corner_cutting``.

    Parameters
    ----------
    scenario : Scenario
        Validated scenario; the planner inflates by :func:`planning_radius` (m).

    Returns
    -------
    Dijkstra, PreferClearance or Smoothed
        Wrapped as for :func:`astar`.
    """
    base = Dijkstra(robot_radius=planning_radius(scenario), **_options(scenario))
    return _wrap(base, scenario)


def _optimal(cls: type[GridPlanner], scenario: Scenario) -> GridPlanner:
    """A weightless grid planner from ``global_planner``; its refusals name the section."""
    try:
        return cls(robot_radius=planning_radius(scenario), **_options(scenario))
    except ConfigError as exc:
        raise ConfigError(f"global_planner.{exc}") from None


def dstar_lite(scenario: Scenario) -> DStarLitePlanner | PreferClearance:
    """D* Lite (one-shot) with ``global_planner.connectivity`` and ``corner_cutting``.

    Parameters
    ----------
    scenario : Scenario
        Validated scenario; the planner inflates by :func:`planning_radius` (m).

    Returns
    -------
    DStarLitePlanner or PreferClearance
        Wrapped when the scenario asks for an inflation margin or uses a map file.

    Examples
    --------
    >>> from groundnav.scenarios.scenario import get_scenario
    >>> dstar_lite(get_scenario("subgoal-12x12"))
    DStarLitePlanner(connectivity=8, corner_cutting=False, robot_radius=0.5)
    """
    return _wrap(_optimal(DStarLitePlanner, scenario), scenario)


def jps(scenario: Scenario) -> JPS | PreferClearance:
    """Jump Point Search with ``global_planner.corner_cutting`` (``weight`` does not apply).

    Parameters
    ----------
    scenario : Scenario
        Validated scenario; the planner inflates by :func:`planning_radius` (m).

    Returns
    -------
    JPS or PreferClearance
        Wrapped when the scenario asks for an inflation margin or uses a map file.

    Raises
    ------
    ConfigError
        If ``global_planner.connectivity`` is 4 (JPS is 8-connected).

    Examples
    --------
    >>> from groundnav.scenarios.scenario import get_scenario
    >>> jps(get_scenario("subgoal-12x12"))
    JPS(connectivity=8, corner_cutting=False, robot_radius=0.5)
    """
    return _wrap(_optimal(JPS, scenario), scenario)


def _no_costs(scenario: Scenario, name: str) -> None:
    """Refuse graded costs (``cost_weight > 0``) for an any-angle planner."""
    if scenario.global_planner.cost_weight > 0:
        raise ConfigError(f"global_planner.cost_weight must be 0 for {name} (it plans Euclidean "
                          "lengths; use astar, dijkstra or dstar-lite for graded costs), got "
                          f"{scenario.global_planner.cost_weight!r}")


def theta_star(scenario: Scenario) -> ThetaStar | PreferClearance | Smoothed:
    """Theta* (any-angle) on the grid inflated by :func:`planning_radius`.

    ``connectivity`` and ``corner_cutting`` do not apply: it searches the 8-connected grid and
    its line of sight never cuts a corner.

    Examples
    --------
    >>> from groundnav.scenarios.scenario import get_scenario
    >>> theta_star(get_scenario("subgoal-12x12"))
    ThetaStar(robot_radius=0.5)
    """
    _no_costs(scenario, "theta*")
    return _wrap(ThetaStar(robot_radius=planning_radius(scenario)), scenario)


def lazy_theta_star(scenario: Scenario) -> LazyThetaStar | PreferClearance | Smoothed:
    """Lazy Theta* (any-angle, one line-of-sight test per expansion); see :func:`theta_star`.

    Examples
    --------
    >>> from groundnav.scenarios.scenario import get_scenario
    >>> lazy_theta_star(get_scenario("subgoal-12x12"))
    LazyThetaStar(robot_radius=0.5)
    """
    _no_costs(scenario, "lazy-theta*")
    return _wrap(LazyThetaStar(robot_radius=planning_radius(scenario)), scenario)
