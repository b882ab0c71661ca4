"""``groundnav sweep``: a scenario over a grid of parameter values (or every DWA parameter)."""

from __future__ import annotations

import json
from pathlib import Path as FsPath
from typing import Annotated, Any

import typer

from groundnav.cli.common import (
    ExecutorOpt,
    JsonOpt,
    Scheduler,
    Workers,
    check_output_path,
    check_scenario_arg,
    clean_errors,
    error_line,
    interrupted,
    print_table,
    progress_bar,
)
from groundnav.errors import ConfigError


@clean_errors
def sweep(
    scenario: Annotated[str, typer.Argument(help="Built-in scenario name or a YAML file.")],
    param: Annotated[
        list[str] | None,
        typer.Option("--param", help="Scenario key to vary, e.g. local_planner.max_speed "
                     "(repeatable; the grid of all combinations runs).", show_default=False),
    ] = None,
    values: Annotated[
        list[str] | None,
        typer.Option("--values", help="Values for the matching --param: 0.5,1,2 or "
                     "START:STOP:COUNT (repeatable).", show_default=False),
    ] = None,
    all_dwa: Annotated[
        bool, typer.Option("--all-dwa", help="Vary every DWA parameter one at a time.")
    ] = False,
    all_controllers: Annotated[
        bool, typer.Option("--all-controllers",
                           help="One run per controller (DWA with each objective, mppi, rpp, "
                                "plug-ins).")
    ] = False,
    out: Annotated[
        FsPath | None,
        typer.Option(help="Output folder (default sweep-<scenario>-<param>/).",
                     show_default=False),
    ] = None,
    workers: Workers = None,
    executor: ExecutorOpt = "local",
    scheduler: Scheduler = None,
    resume: Annotated[
        bool, typer.Option("--resume", help="Skip runs already in results.csv.")
    ] = False,
    as_json: JsonOpt = False,
) -> None:
    """Run a scenario over a grid of parameter values; write tables and figures.

    Exits 0 when every run ended, 1 when some runs failed (error rows, after writing
    everything), 2 on bad input (before any run) and 130 on Ctrl-C (what is done is kept).
    """
    from groundnav.experiments.executors import check_executor
    from groundnav.experiments.sweep import (
        all_dwa_sweep,
        default_out_dir,
        failed_runs,
        plan_sweep,
        run_sweep,
    )
    from groundnav.experiments.values import parse_values
    from groundnav.scenarios import get_scenario

    check_scenario_arg(scenario)
    params, raw = list(param or []), list(values or [])
    if all_controllers:
        if params or raw or all_dwa:
            raise ConfigError("--all-controllers chooses the runs itself; drop --param/--values"
                              "/--all-dwa")
        from groundnav.experiments.sweep import controller_specs

        sc = get_scenario(scenario)
        keys, specs = controller_specs(sc)
        check_executor(workers, executor, scheduler)
        folder = check_output_path("--out", out or FsPath(f"sweep-{sc.name}-controllers"),
                                   "folder")
        with progress_bar(f"sweep {sc.name} (all controllers)", not as_json) as cb:
            res = run_sweep(sc, keys, [], folder, workers, executor, scheduler, resume, cb,
                            specs=specs)
        _report(res, as_json)
        return
    if all_dwa:
        if params or raw:
            raise ConfigError("--all-dwa chooses the parameters itself; drop --param/--values")
        sc = get_scenario(scenario)
        check_executor(workers, executor, scheduler)
        folder = check_output_path("--out", out or FsPath(f"sweep-{sc.name}-all-dwa"), "folder")
        with progress_bar(f"sweep {sc.name} (all DWA parameters)", not as_json) as cb:
            index, results = all_dwa_sweep(sc, folder, workers, executor, scheduler, resume, cb)
        if as_json:
            typer.echo(json.dumps({"index": str(index),
                                   "sweeps": {k: r.records() for k, r in results.items()}}))
        else:
            for name, res in results.items():
                print_table(res.columns, res.rows, title=name)
            typer.echo(f"wrote {index}")
        if results and not all(r.completed for r in results.values()):
            interrupted(sum(len(r.rows) for r in results.values()), -1, folder)
        rows = [row for r in results.values() for row in r.rows]
        _exit_on_failures(failed_runs(rows), len(rows), folder)
        return
    if not params:
        raise ConfigError("give --param KEY --values V1,V2,... (or --all-dwa)")
    if len(params) != len(raw):
        raise ConfigError(
            f"give one --values per --param: got {len(params)} --param and {len(raw)} "
            "--values"
        )
    parsed = [parse_values(v) for v in raw]
    plan_sweep(get_scenario(scenario), params, parsed)
    check_executor(workers, executor, scheduler)
    folder = check_output_path("--out", out or default_out_dir(scenario, params), "folder")
    with progress_bar(f"sweep {scenario}", not as_json) as cb:
        res = run_sweep(scenario, params, parsed, folder, workers, executor, scheduler, resume,
                        cb)
    _report(res, as_json)


def _report(res: Any, as_json: bool) -> None:
    """Print a finished sweep's table (or JSON) and exit 130 / 1 when interrupted / failing."""
    from groundnav.experiments.sweep import failed_runs

    if as_json:
        typer.echo(json.dumps({"out_dir": str(res.out_dir), "completed": res.completed,
                               "rows": res.records()}))
    else:
        print_table(res.columns, res.rows)
        skipped = f" ({res.skipped} resumed)" if res.skipped else ""
        typer.echo(f"wrote {res.out_dir}/results.csv{skipped}")
    if not res.completed:
        interrupted(len(res.rows), res.total, res.out_dir)
    _exit_on_failures(failed_runs(res.rows), len(res.rows), res.out_dir)


def _exit_on_failures(failed: int, total: int, out: FsPath) -> None:
    """Exit 1 with one line on stderr when some runs of a finished sweep failed."""
    if failed:
        error_line(f"{failed} of {total} runs failed (outcome 'error'; see the error column "
                   f"of {out}/results.csv)")
        raise typer.Exit(1)
