"""``groundnav bench``: the MovingAI grid benchmark and the (dynamic) BARN navigation
benchmarks."""

from __future__ import annotations

import json
import math
from pathlib import Path as FsPath
from typing import TYPE_CHECKING, Annotated

import typer

from groundnav.cli.common import (
    ExecutorOpt,
    JsonOpt,
    Scheduler,
    Workers,
    check_input_path,
    check_output_path,
    clean_errors,
    error_line,
    interrupted,
    parse_planner_spec,
    parse_set,
    print_table,
    progress_bar,
)
from groundnav.errors import ConfigError
from groundnav.registry import CONTROLLERS, OBJECTIVES

if TYPE_CHECKING:
    from groundnav.experiments.barn import BarnResult
from groundnav.robot import SHAPES

app = typer.Typer(help="Benchmarks on public data (MovingAI grids, BARN and dynamic BARN "
                  "worlds).",
                  no_args_is_help=True)

#: Default output folders (git-ignored in a checkout).
MOVINGAI_OUT = FsPath("bench-movingai")
BARN_OUT = FsPath("bench-barn")
DYNBARN_OUT = FsPath("bench-dynbarn")

#: Options ``bench barn`` and ``bench dynbarn`` share.
WorldsOpt = Annotated[str, typer.Option(help="START:STOP[:STEP] (stop exclusive).")]
BarnDataOpt = Annotated[
    FsPath | None, typer.Option(help="Folder with barn_cylinders*.npz and barn_summary*.csv "
                                "(default: barn/ in $GROUNDNAV_SHARED_DATA, else in the "
                                "checkout's ../shared/data).", show_default=False)
]
RobotOpt = Annotated[str, typer.Option(help="circle or rectangle (Jackal footprint).")]
SensorRangeOpt = Annotated[float, typer.Option(help="Sensor range (m).")]
ObjectiveOpt = Annotated[str, typer.Option(help="DWA objective: pythonrobotics, ros or fox1997.")]
ControllerOpt = Annotated[
    str, typer.Option(help="Local planner (a registered controller: dwa, mppi, rpp, ...); the "
                      "same as --set local_planner.type=NAME.")
]


def barn_options(robot: str, objective: str, controller: str,
                 sets: list[str] | None) -> tuple[dict, str]:
    """Check the shared BARN options; the overrides (``--set``, then the controller) and the
    label of what drives (the DWA objective, or the controller's name)."""
    if robot not in SHAPES:
        raise ConfigError(f"--robot must be one of {list(SHAPES)}, got {robot!r}")
    if objective not in OBJECTIVES:
        raise ConfigError(f"--objective must be one of {OBJECTIVES.names()}, got {objective!r}")
    if controller not in CONTROLLERS:
        raise ConfigError(f"--controller must be one of {CONTROLLERS.names()}, "
                          f"got {controller!r}")
    over = dict(parse_set(x) for x in (sets or []))
    if controller != "dwa":
        over.setdefault("local_planner.type", controller)
    label = str(over.get("local_planner.type", "dwa"))
    return over, objective if label == "dwa" else label



@app.command("movingai")
@clean_errors
def movingai(
    paths: Annotated[
        list[FsPath],
        typer.Argument(help=".map files (with a .scen beside), .scen files or folders."),
    ],
    planner: Annotated[
        list[str] | None,
        typer.Option("--planner", help="dijkstra, astar, astar:W, jps, dstar-lite, theta* or "
                     "lazy-theta* (repeatable; default astar and dijkstra).", show_default=False),
    ] = None,
    sample: Annotated[
        int | None, typer.Option(help="Evenly spaced queries per map (default all).")
    ] = None,
    out: Annotated[FsPath, typer.Option(help="Output folder.")] = MOVINGAI_OUT,
    as_json: JsonOpt = False,
) -> None:
    """Plan MovingAI benchmark queries; compare costs with the published optimal lengths."""
    from groundnav.experiments.movingai import DEFAULT_PLANNERS, bench_movingai

    if sample is not None and sample < 1:
        raise ConfigError(f"--sample must be an integer >= 1, got {sample}")
    for p in paths:
        check_input_path("PATHS", p)
    specs = [parse_planner_spec(p) for p in planner] if planner else list(DEFAULT_PLANNERS)
    check_output_path("--out", out, "folder")
    with progress_bar("bench movingai", not as_json) as cb:
        res = bench_movingai(paths, specs, sample, out, cb)
    if as_json:
        typer.echo(json.dumps({"maps": res["maps"], "total": res["total"],
                               "files": res.get("files", {})}, default=str))
        return
    cols = ["map", "planner", "queries", "failed", "mean_ratio", "max_ratio",
            "mean_expanded", "total_ms"]
    rows = [{c: (f"{v:.4f}" if isinstance(v, float) else v) for c, v in r.items()}
            for r in res["maps"] + res["total"]]
    print_table(cols, rows)
    typer.echo(f"wrote {out}/movingai.csv")


@app.command("barn")
@clean_errors
def barn(
    worlds: WorldsOpt = "0:300:2",
    data: BarnDataOpt = None,
    robot: RobotOpt = "circle",
    sensor_range: SensorRangeOpt = 5.0,
    objective: ObjectiveOpt = "ros",
    controller: ControllerOpt = "dwa",
    set_: Annotated[
        list[str] | None,
        typer.Option("--set", help="Override a BARN scenario key: KEY=VALUE (repeatable).",
                     show_default=False),
    ] = None,
    workers: Workers = None,
    executor: ExecutorOpt = "local",
    scheduler: Scheduler = None,
    out: Annotated[FsPath, typer.Option(help="Output folder.")] = BARN_OUT,
    as_json: JsonOpt = False,
) -> None:
    """Run the BARN worlds (unknown cylinders, range sensor) and report success and score.

    Exits 1 when some worlds' runs failed (outcome ``error``), after writing everything."""
    from groundnav.experiments.barn import bench_barn

    over, label = barn_options(robot, objective, controller, set_)
    check_input_path("--data", data)
    check_output_path("--out", out, "folder")
    with progress_bar("bench barn", not as_json) as cb:
        res = bench_barn(worlds, data, robot, sensor_range, workers, executor, scheduler,
                         out, objective, over, cb,
                         note=lambda msg: typer.echo(msg, err=True))
    if as_json:
        typer.echo(json.dumps(res.as_dict(), default=str))
    else:
        _print_barn(res, robot, label, out)
    if not res.completed:
        interrupted(res.worlds, -1, out)
    if res.errors:
        error_line(f"{res.errors} of {res.worlds} worlds failed (outcome 'error'; see the "
                   f"reason column of {out}/barn.csv)")
        raise typer.Exit(1)


def _print_barn(res: BarnResult, robot: str, objective: str, out: FsPath) -> None:
    typer.echo(
        f"BARN ({robot}, {objective}): {res.successes}/{res.worlds} reached "
        f"({100 * res.success_rate:.1f} %), {res.collisions} collisions, "
        f"{res.timeouts} timeouts, mean score {res.mean_score:.4f}"
    )
    if res.failed:
        cols = ["world", "outcome", "time", "reason"]
        print_table(cols, [{**r.as_dict(), "time": f"{r.time:.1f}"}
                           for r in res.failed], title="failed")
    typer.echo(f"wrote {out}/barn.csv")


OracleOpt = Annotated[
    bool, typer.Option("--oracle-tracks", help="Give the controller the moving cylinders' true "
                       "states instead of the tracker's (tracking.oracle).")
]


@app.command("dynbarn")
@clean_errors
def dynbarn(
    worlds: WorldsOpt = "0:300:2",
    data: BarnDataOpt = None,
    robot: RobotOpt = "circle",
    seed: Annotated[int, typer.Option(help="Seed of the moving cylinders (per world).")] = 0,
    sensor_range: SensorRangeOpt = 5.0,
    objective: ObjectiveOpt = "ros",
    set_: Annotated[
        list[str] | None,
        typer.Option("--set", help="Override a scenario key: KEY=VALUE (repeatable), e.g. "
                     "local_planner.params.prediction=false.", show_default=False),
    ] = None,
    controller: ControllerOpt = "dwa",
    oracle_tracks: OracleOpt = False,
    workers: Workers = None,
    executor: ExecutorOpt = "local",
    scheduler: Scheduler = None,
    out: Annotated[FsPath, typer.Option(help="Output folder.")] = DYNBARN_OUT,
    as_json: JsonOpt = False,
) -> None:
    """Run dynamic BARN: the BARN worlds plus 2-5 moving cylinders each (seeded per world).

    Reports success, collisions while the robot moved and while it stood still, timeouts,
    mean time and score; exits 1 when some worlds' runs failed (outcome ``error``)."""
    from groundnav.experiments.dynbarn import bench_dynbarn

    if seed < 0:
        raise ConfigError(f"--seed must be an integer >= 0, got {seed}")
    over, label = barn_options(robot, objective, controller, set_)
    if oracle_tracks:
        over["tracking.oracle"] = True
    check_input_path("--data", data)
    check_output_path("--out", out, "folder")
    with progress_bar("bench dynbarn", not as_json) as cb:
        res = bench_dynbarn(worlds, data, robot, seed, sensor_range, workers, executor,
                            scheduler, out, objective, over, cb,
                            note=lambda msg: typer.echo(msg, err=True))
    if as_json:
        data = res.as_dict()
        data["per_world"] = [{**r.as_dict(), "collision_kind": r.collision_kind}
                             for r in res.per_world]
        typer.echo(json.dumps({**data, "moving_collisions": res.moving_collisions,
                               "stopped_collisions": res.stopped_collisions,
                               "mean_time": res.mean_time if math.isfinite(res.mean_time) else None,
                               "seed": seed}, default=str))
    else:
        typer.echo(
            f"dynamic BARN ({robot}, {label}, seed {seed}): {res.successes}/{res.worlds} "
            f"reached ({100 * res.success_rate:.1f} %), {res.moving_collisions} collisions "
            f"while moving, {res.stopped_collisions} while stopped, {res.timeouts} timeouts, "
            f"mean time {res.mean_time:.1f} s, mean score {res.mean_score:.4f}"
        )
        if res.failed:
            cols = ["world", "outcome", "collision_kind", "time", "reason"]
            print_table(cols, [{**r.as_dict(), "collision_kind": r.collision_kind,
                                "time": f"{r.time:.1f}"} for r in res.failed], title="failed")
        typer.echo(f"wrote {out}/barn.csv")
    if not res.completed:
        interrupted(res.worlds, -1, out)
    if res.errors:
        error_line(f"{res.errors} of {res.worlds} worlds failed (outcome 'error'; see the "
                   f"reason column of {out}/barn.csv)")
        raise typer.Exit(1)
