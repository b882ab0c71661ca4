"""Planning problems as the CLI and the demo pose them, and timed comparisons of planners.

A :class:`PlanProblem` is a grid, two end points and an inflation radius (plus the planner the
problem's source asks for); :func:`scenario_problem` makes one from a scenario.
:func:`compare_planners` runs several (planner, weight) specs on the same problem and times each
query after warming up the compiled kernel, so the times are query times, not compile times. What
every planner shares (the distance field and the inflated grid, which the grid memoises) is built
once before the first timed query (with the padded search array, through a start-to-start
query) and timed on its own (``prep_ms``), so it is not charged to whichever planner is listed
first.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from groundnav.grid import OccupancyGrid
from groundnav.planning import plan
from groundnav.planning.path import Path

if TYPE_CHECKING:
    from groundnav.scenarios.scenario import Scenario


@dataclass(frozen=True)
class PlanProblem:
    """What to plan: the grid (not yet inflated), start and goal (m), the inflation radius (m),
    the planner and heuristic weight its source names and its further planner options."""

    grid: OccupancyGrid
    start: tuple[float, float]
    goal: tuple[float, float]
    robot_radius: float
    planner: str = "astar"
    weight: float = 1.0
    #: Further grid-planner options (the graded-cost settings of a scenario that uses them).
    options: dict[str, float] = field(default_factory=dict)


@dataclass
class PlanResult:
    """The grid searched (raw and inflated), one Path per planner, the query times and the time
    the shared preparation took (distance field and inflation, ms)."""

    grid: OccupancyGrid
    inflated: OccupancyGrid
    paths: list[Path]
    labels: list[str]
    times_ms: list[float]
    robot_radius: float
    prep_ms: float = 0.0

    def rows(self) -> list[dict]:
        """One summary row per planner (for tables and JSON): ``cost`` is what the search
        minimises (between cell centres), ``length`` the polyline length of the points."""
        return [
            {
                "planner": lab,
                "weight": p.weight,
                "cost": round(float(p.cost), 6),
                "length": round(polyline_length(p), 6),
                "expanded": int(p.expanded),
                "time_ms": round(t, 3),
            }
            for lab, p, t in zip(self.labels, self.paths, self.times_ms, strict=True)
        ]


def scenario_problem(scenario: Scenario) -> PlanProblem:
    """The global planning problem of a scenario: its known map, start and goal, the robot's
    inscribed radius plus the obstacle radius, its global planner (A* when it has none) and its
    graded-cost settings when ``global_planner.cost_weight > 0``.

    The weight is the scenario's ``global_planner.weight`` as written (callers choosing Dijkstra
    use 0)."""
    from groundnav.navigation.build import known_map

    grid, _, _ = known_map(scenario)
    radius = scenario.robot.inscribed_radius + scenario.map.obstacle_radius
    gp = scenario.global_planner
    planner = gp.type if gp.type != "none" else "astar"
    options = {}
    if gp.cost_weight > 0:
        names = ("cost_weight", "neutral_cost", "inflation_radius", "cost_scaling_factor")
        options = {n: float(getattr(gp, n)) for n in names}
    return PlanProblem(grid, tuple(scenario.start[:2]), tuple(scenario.goal), radius, planner,
                       gp.weight, options)


def polyline_length(path: Path) -> float:
    """The length (m) of the path's printed points, start and goal included.

    It differs from ``path.cost`` when the start or goal is not on a cell centre: the cost is
    the grid cost between the centres of the start and goal cells.
    """
    import numpy as np

    pts = np.asarray(path.points, dtype=float).reshape(-1, 2)
    return float(np.hypot(*np.diff(pts, axis=0).T).sum()) if len(pts) > 1 else 0.0


_warm = False


def warm_up() -> None:
    """Load (or compile) the search and distance-field kernels once, so timed queries and the
    timed preparation measure the work, not the first call's compile or cache load."""
    global _warm
    if not _warm:
        tiny = OccupancyGrid.from_ascii("....\n.#..\n....")
        for planner in ("astar", "jps"):
            plan(tiny, (0.5, 0.5), (3.5, 2.5), planner=planner, robot_radius=0.5)
        plan(tiny, (0.5, 0.5), (3.2, 2.5), planner="theta*")  # the any-angle kernels
        _warm = True


def label(planner: str, weight: float) -> str:
    """``astar w=W`` for A*, the planner's own name for the others (they take no weight)."""
    return f"astar w={weight:g}" if planner == "astar" else planner


def compare_planners(
    problem: PlanProblem,
    specs: Sequence[tuple[str, float]],
    connectivity: int = 8,
    corner_cutting: bool = False,
    record_explored: bool = False,
) -> PlanResult:
    """Run every (planner, weight) spec on ``problem``, timing each query (ms) after building
    the shared distance field and inflated grid once (``PlanResult.prep_ms``);
    ``record_explored`` keeps each path's explored cells (for plots and animations)."""
    warm_up()
    t0 = time.perf_counter()
    problem.grid.distance_field()
    inflated = problem.grid.inflated(problem.robot_radius)
    # A start-to-start query builds what the grid keeps for the search (the padded blocked
    # array of each kind of planner, the costmap penalties) and returns at once; it raises what
    # the real queries would raise.
    for name in sorted({planner for planner, _ in specs} | {"astar"}):
        plan(problem.grid, problem.start, problem.start, planner=name,
             robot_radius=problem.robot_radius, connectivity=connectivity,
             corner_cutting=corner_cutting, **problem.options)
    prep_ms = (time.perf_counter() - t0) * 1e3
    paths, labels, times = [], [], []
    for planner, weight in specs:
        t0 = time.perf_counter()
        path = plan(problem.grid, problem.start, problem.goal, planner=planner, weight=weight,
                    robot_radius=problem.robot_radius, connectivity=connectivity,
                    corner_cutting=corner_cutting, record_explored=record_explored,
                    **problem.options)
        times.append((time.perf_counter() - t0) * 1e3)
        paths.append(path)
        labels.append(label(planner, weight))
    return PlanResult(problem.grid, inflated, paths, labels, times, problem.robot_radius,
                      prep_ms)
