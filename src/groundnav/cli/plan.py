"""``groundnav plan``: a global path on a scenario's map or a map file, or several compared."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path as FsPath
from typing import TYPE_CHECKING, Annotated

import typer

from groundnav.cli.common import (
    FIXED_WEIGHT,
    check_finite,
    check_input_path,
    check_outputs,
    check_planner,
    check_positive,
    clean_errors,
    fmt_number,
    is_planner_spec,
    note,
    parse_planner_spec,
    parse_xy,
    print_table,
)
from groundnav.errors import ConfigError

if TYPE_CHECKING:
    from groundnav.experiments.planning import PlanProblem, PlanResult


def split_positionals(args: list[str]) -> tuple[str | None, list[str]]:
    """Separate the scenario (at most one) from planner specs among the positional arguments."""
    scenario, specs = None, []
    for a in args:
        parts = [p for p in a.split(",") if p]
        if parts and all(is_planner_spec(p) for p in parts):
            specs += parts
        elif scenario is None:
            scenario = a
        else:
            raise ConfigError(
                f"unexpected argument {a!r}: give one scenario and, with --compare, planner "
                "specs (dijkstra, astar, astar:W, jps, dstar-lite, theta*, lazy-theta*)"
            )
    return scenario, specs


def _map_file_problem(map_file: FsPath, start: tuple[float, float] | None,
                      goal: tuple[float, float] | None, resolution: float | None,
                      obstacles: list[tuple[float, float]], unknown_free: bool,
                      ignore_yaw: bool = False) -> PlanProblem:
    """The problem on a map file: ``--start``/``--goal`` required, ``--obstacle`` inside it."""
    import numpy as np

    from groundnav import maps
    from groundnav.experiments.planning import PlanProblem

    if start is None or goal is None:
        raise ConfigError("--map needs --start X Y and --goal X Y (in metres)")
    grid = maps.load(map_file, resolution=resolution, unknown_free=unknown_free,
                     ignore_yaw=ignore_yaw)
    extra = np.asarray(obstacles, dtype=float).reshape(-1, 2)
    if len(extra):
        xmin, xmax, ymin, ymax = grid.extent
        # compared in metres, before any conversion to cells (1e308 would overflow a cell index)
        bad = ~((extra[:, 0] >= xmin) & (extra[:, 0] < xmax)
                & (extra[:, 1] >= ymin) & (extra[:, 1] < ymax))
        if bad.any():
            x, y = extra[int(np.argmax(bad))]
            raise ConfigError(
                f"--obstacle ({x:g}, {y:g}) is outside the map x [{xmin:g}, {xmax:g}], "
                f"y [{ymin:g}, {ymax:g}]"
            )
        grid = grid.with_occupied(extra[:, 0], extra[:, 1])
    return PlanProblem(grid, start, goal, 0.0, "astar", 1.0)


def _scenario_problem(name: str | None, start: tuple[float, float] | None,
                      goal: tuple[float, float] | None, resolution: float | None,
                      obstacles: list[tuple[float, float]], unknown_free: bool) -> PlanProblem:
    """The problem of a scenario (default two-walls) with the command line's changes."""
    from groundnav.experiments.planning import scenario_problem
    from groundnav.scenarios import get_scenario

    sc = get_scenario(name or "two-walls")
    over: dict = {}
    if resolution is not None:
        over["map.resolution"] = resolution
    if start is not None:
        over["start"] = [start[0], start[1], sc.start[2]]
    if goal is not None:
        over["goal"] = list(goal)
    if obstacles:
        over["map.obstacles"] = [list(o) for o in sc.map.obstacles] + [list(o) for o in obstacles]
    if unknown_free:
        over["map.unknown_free"] = True
    return scenario_problem(sc.with_overrides(over) if over else sc)


@clean_errors
def plan(
    args: Annotated[
        list[str] | None,
        typer.Argument(
            metavar="[SCENARIO] [PLANNERS]...",
            help="Built-in scenario name or YAML file (default two-walls); with --compare, "
            "planner specs such as dijkstra astar:1 astar:3 jps theta* lazy-theta*.",
            show_default=False,
        ),
    ] = None,
    map_file: Annotated[
        FsPath | None,
        typer.Option("--map", help="ROS map_server YAML, MovingAI .map, or PNG/PGM image."),
    ] = None,
    start: Annotated[tuple[float, float] | None, typer.Option(help="Start X Y (m).")] = None,
    goal: Annotated[tuple[float, float] | None, typer.Option(help="Goal X Y (m).")] = None,
    resolution: Annotated[float | None, typer.Option(help="Grid resolution (m/cell).")] = None,
    robot_radius: Annotated[float | None, typer.Option(help="Inflation radius (m).")] = None,
    obstacle: Annotated[
        list[str] | None,
        typer.Option(metavar="X Y", help="Extra obstacle point (repeatable).",
                     show_default=False),
    ] = None,
    planner: Annotated[
        str, typer.Option(help="dijkstra, astar, jps, dstar-lite, theta* or lazy-theta* "
                          "(any-angle).")
    ] = "",
    weight: Annotated[
        float | None, typer.Option(help="A* heuristic weight (0 = Dijkstra).")
    ] = None,
    connectivity: Annotated[int, typer.Option(help="4 or 8.")] = 8,
    corner_cutting: Annotated[
        bool, typer.Option(help="Allow diagonal moves past corners.")
    ] = False,
    compare: Annotated[
        bool, typer.Option("--compare", help="Compare the planner specs given as arguments.")
    ] = False,
    unknown_free: Annotated[
        bool, typer.Option("--unknown-free", help="Treat unknown map cells as free.")
    ] = False,
    ignore_yaw: Annotated[
        bool, typer.Option("--ignore-yaw",
                           help="Load a ROS map with a nonzero origin yaw as if it were 0.")
    ] = False,
    plot: Annotated[FsPath | None, typer.Option(help="Write a figure (PNG/PDF/SVG).")] = None,
    animate: Annotated[
        FsPath | None, typer.Option(help="Write a search animation (GIF/MP4).")
    ] = None,
    print_path: Annotated[
        bool, typer.Option("--print-path", help="Print the path's x y points, one per line.")
    ] = False,
    as_json: Annotated[bool, typer.Option("--json", help="Print the result as JSON.")] = False,
) -> None:
    """Plan a global path on a grid (Dijkstra, A*, weighted A*, Jump Point Search, D* Lite,
    any-angle Theta* and Lazy Theta*)."""
    check_outputs(plot, animate)
    check_input_path("--map", map_file)
    scenario_name, specs = split_positionals(list(args or []))
    check_input_path("SCENARIO", scenario_name)
    if specs and not compare:
        raise ConfigError(
            f"planner specs {specs} given without --compare; use --planner/--weight for one "
            "planner or add --compare"
        )
    check_positive("--resolution", resolution)
    if robot_radius is not None and not (math.isfinite(robot_radius) and robot_radius >= 0):
        raise ConfigError(f"--robot-radius must be a finite number >= 0, got {robot_radius!r}")
    if weight is not None and not (math.isfinite(weight) and weight >= 0):
        raise ConfigError(f"--weight must be a finite number >= 0, got {weight!r}")
    check_finite("--start", start)
    check_finite("--goal", goal)
    obstacles = [parse_xy("--obstacle", o) for o in (obstacle or [])]
    if compare and not specs:
        raise ConfigError("--compare needs planner specs, e.g. --compare dijkstra astar:1 astar:3")
    parsed = [parse_planner_spec(s) for s in specs]

    if map_file is not None:
        problem = _map_file_problem(map_file, start, goal, resolution, obstacles, unknown_free,
                                    ignore_yaw)
    else:
        problem = _scenario_problem(scenario_name, start, goal, resolution, obstacles,
                                    unknown_free)
    if robot_radius is not None:
        problem = dataclasses.replace(problem, robot_radius=robot_radius)
    if not compare:
        name = planner or problem.planner
        w = weight if weight is not None else FIXED_WEIGHT.get(name, problem.weight)
        check_planner(name, w)
        parsed = [(name, w)]

    from groundnav.experiments.planning import compare_planners

    # the figures and animations show the explored cells: record them only for those
    result = compare_planners(problem, parsed, connectivity, corner_cutting,
                              record_explored=bool(plot or animate))
    if compare:
        _print_comparison(result, as_json)
    else:
        _print_plan(result, as_json, print_path)
    quiet = as_json or (print_path and not compare)
    if plot:
        from groundnav.viz.plot import plot_compare, plot_search, save_figure

        fig = (plot_compare(result.grid, result.paths, labels=result.labels,
                            inflated=result.robot_radius, table=result.rows()) if compare
               else plot_search(result.grid, result.paths[0], inflated=result.robot_radius))
        save_figure(fig, plot)
        note(f"wrote {plot}", quiet)
    if animate:
        from groundnav.viz.animate import animate_search

        animate_search(result.grid, result.paths[0], animate, inflated=result.robot_radius)
        note(f"wrote {animate}", quiet)


def _print_comparison(result: PlanResult, as_json: bool) -> None:
    rows = result.rows()
    if as_json:
        typer.echo(json.dumps({
            "prep_ms": round(result.prep_ms, 3),
            "planners": [r | {"points": p.as_dict()["points"]}
                         for r, p in zip(rows, result.paths, strict=True)],
        }))
        return
    cols = ["planner", "weight", "cost", "length", "expanded", "time_ms"]
    print_table(cols, [{c: fmt_number(r.get(c)) for c in cols} for r in rows])
    typer.echo(f"shared preparation (distance field, inflation, search grid; built once before "
               f"the timed queries): {result.prep_ms:.2f} ms")


def _print_plan(result: PlanResult, as_json: bool, print_path: bool) -> None:
    path = result.paths[0]
    if as_json or print_path:
        for line in path.notes:  # stdout carries the data: notes go to stderr
            typer.echo(f"note: {line}", err=True)
    length = result.rows()[0]["length"]
    if as_json:
        d = path.as_dict()
        typer.echo(json.dumps({k: d[k] for k in ("planner", "weight", "cost")}
                              | {"length": length, "expanded": d["expanded"],
                                 "points": d["points"]}))
    elif print_path:
        for x, y in path.points:
            typer.echo(f"{x:.6g} {y:.6g}")
    else:
        graded = (f", weighted cost {path.weighted_cost:.4f} (what the costmap-weighted search "
                  "minimised)" if path.weighted_cost != path.cost else "")
        typer.echo(
            f"{path.planner} (weight {path.weight:g}): cost {path.cost:.4f} m (grid, between "
            f"cell centres){graded}, length {length:.4f} m (the points), "
            f"{path.expanded} cells expanded, {len(path.points)} points, "
            f"{result.times_ms[0]:.2f} ms"
        )
        for line in path.notes:
            typer.echo(f"note: {line}")
