"""Planning requests as the CLI and the demo make them: a map (scenario or file) plus overrides.

``plan_request`` answers ``groundnav plan``; ``compare_planners`` runs several planner specs on
the same inflated grid and times each query (after warming up the compiled kernel, so the times
are query times, not compile times).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path as FsPath

import numpy as np

from groundnav.errors import ConfigError
from groundnav.grid import OccupancyGrid
from groundnav.planning import plan
from groundnav.planning.path import Path


@dataclass
class PlanRequest:
    """What to plan on and how; ``None`` means "take it from the scenario"."""

    scenario: str | None = None
    map_file: FsPath | None = None
    start: tuple[float, float] | None = None
    goal: tuple[float, float] | None = None
    resolution: float | None = None
    robot_radius: float | None = None
    obstacles: list[tuple[float, float]] = field(default_factory=list)
    planner: str = ""
    weight: float | None = None
    connectivity: int = 8
    corner_cutting: bool = False
    unknown_free: bool = False


@dataclass
class PlanResult:
    """The grid searched (raw and inflated), one Path per planner and the query times."""

    grid: OccupancyGrid
    inflated: OccupancyGrid
    paths: list[Path]
    labels: list[str]
    times_ms: list[float]
    robot_radius: float

    def rows(self) -> list[dict]:
        """One summary row per planner (for tables and JSON)."""
        return [
            {
                "planner": lab,
                "weight": p.weight,
                "cost": round(float(p.cost), 6),
                "expanded": int(p.expanded),
                "time_ms": round(t, 3),
            }
            for lab, p, t in zip(self.labels, self.paths, self.times_ms, strict=True)
        ]


@dataclass
class _Problem:
    grid: OccupancyGrid
    start: tuple[float, float]
    goal: tuple[float, float]
    robot_radius: float
    planner: str
    weight: float


def _problem(req: PlanRequest) -> _Problem:
    """Resolve a request into a grid, end points, inflation radius and default planner."""
    extra = np.asarray(req.obstacles, dtype=float).reshape(-1, 2)
    if req.map_file is not None:
        from groundnav import maps

        if req.start is None or req.goal is None:
            raise ConfigError("--map needs --start X Y and --goal X Y (in metres)")
        grid = maps.load(req.map_file, resolution=req.resolution, unknown_free=req.unknown_free)
        if len(extra):
            r, c = grid.world_to_cell(extra[:, 0], extra[:, 1])
            bad = ~grid.in_bounds(r, c)
            if bad.any():
                x, y = extra[int(np.argmax(bad))]
                xmin, xmax, ymin, ymax = grid.extent
                raise ConfigError(
                    f"--obstacle ({x:g}, {y:g}) is outside the map x [{xmin:g}, {xmax:g}], "
                    f"y [{ymin:g}, {ymax:g}]"
                )
            grid = grid.with_occupied(extra[:, 0], extra[:, 1])
        radius = 0.0 if req.robot_radius is None else req.robot_radius
        return _Problem(grid, req.start, req.goal, radius, req.planner or "astar",
                        1.0 if req.weight is None else req.weight)

    from groundnav.navigation.build import known_map
    from groundnav.scenarios import get_scenario

    sc = get_scenario(req.scenario or "two-walls")
    over: dict = {}
    if req.resolution is not None:
        over["map.resolution"] = req.resolution
    if req.start is not None:
        over["start"] = [req.start[0], req.start[1], sc.start[2]]
    if req.goal is not None:
        over["goal"] = list(req.goal)
    if len(extra):
        over["map.obstacles"] = [list(o) for o in sc.map.obstacles] + extra.tolist()
    if req.unknown_free:
        over["map.unknown_free"] = True
    if over:
        sc = sc.with_overrides(over)
    grid, _, _ = known_map(sc)
    radius = (req.robot_radius if req.robot_radius is not None
              else sc.robot.inscribed_radius + sc.map.obstacle_radius)
    gp = sc.global_planner
    planner = req.planner or (gp.type if gp.type != "none" else "astar")
    weight = req.weight if req.weight is not None else (0.0 if planner == "dijkstra" else gp.weight)
    return _Problem(grid, tuple(sc.start[:2]), tuple(sc.goal), radius, planner, weight)


def _check_planner(planner: str, weight: float) -> None:
    if planner not in ("dijkstra", "astar"):
        raise ConfigError(f"--planner must be dijkstra or astar, got {planner!r}")
    if planner == "dijkstra" and weight != 0:
        raise ConfigError(
            f"dijkstra has no heuristic weight (it is weight 0), got --weight {weight:g}; "
            "use --planner astar --weight W"
        )


_warm = False


def warm_up() -> None:
    """Load (or compile) the search kernel once so timed queries measure the search only."""
    global _warm
    if not _warm:
        tiny = OccupancyGrid.from_ascii("...\n...\n...")
        plan(tiny, (0.5, 0.5), (2.5, 2.5))
        _warm = True


def _timed(prob: _Problem, planner: str, weight: float, req: PlanRequest) -> tuple[Path, float]:
    t0 = time.perf_counter()
    path = plan(prob.grid, prob.start, prob.goal, planner=planner, weight=weight,
                robot_radius=prob.robot_radius, connectivity=req.connectivity,
                corner_cutting=req.corner_cutting)
    return path, (time.perf_counter() - t0) * 1e3


def label(planner: str, weight: float) -> str:
    """``dijkstra`` or ``astar w=W``."""
    return "dijkstra" if planner == "dijkstra" else f"astar w={weight:g}"


def plan_request(req: PlanRequest) -> PlanResult:
    """One planning query as ``groundnav plan`` describes it."""
    prob = _problem(req)
    _check_planner(prob.planner, prob.weight)
    warm_up()
    path, ms = _timed(prob, prob.planner, prob.weight, req)
    return PlanResult(prob.grid, prob.grid.inflated(prob.robot_radius), [path],
                      [label(prob.planner, prob.weight)], [ms], prob.robot_radius)


def compare_planners(req: PlanRequest, specs: list[tuple[str, float]]) -> PlanResult:
    """Run every (planner, weight) spec on the same problem."""
    prob = _problem(req)
    warm_up()
    paths, labels, times = [], [], []
    for planner, weight in specs:
        _check_planner(planner, weight)
        p, ms = _timed(prob, planner, weight, req)
        paths.append(p)
        labels.append(label(planner, weight))
        times.append(ms)
    return PlanResult(prob.grid, prob.grid.inflated(prob.robot_radius), paths, labels, times,
                      prob.robot_radius)
