"""``groundnav tune``: Optuna search over scenario parameters, on a scenario or BARN worlds."""

from __future__ import annotations

import json
from pathlib import Path as FsPath
from typing import Annotated

import typer

from groundnav.cli.common import (
    ExecutorOpt,
    JsonOpt,
    Scheduler,
    Workers,
    check_input_path,
    check_output_path,
    check_scenario_arg,
    clean_errors,
    interrupted,
    print_table,
    progress_bar,
)
from groundnav.errors import ConfigError


def _check_optuna() -> None:
    import importlib.util

    if importlib.util.find_spec("optuna") is None:
        raise ConfigError("groundnav tune needs the optional extra 'tune': "
                          "pip install 'groundnav[tune]' (optuna)")


@clean_errors
def tune(
    target: Annotated[str, typer.Argument(help="Built-in scenario, a YAML file, or 'barn'.")],
    param: Annotated[
        list[str] | None,
        typer.Option("--param", help="KEY:LOW:HIGH[:log][:int] to tune (repeatable).",
                     show_default=False),
    ] = None,
    trials: Annotated[int, typer.Option(help="Finished trials wanted in all (resumes).")] = 20,
    objective: Annotated[str, typer.Option(help="score, time or success.")] = "score",
    storage: Annotated[
        FsPath | None,
        typer.Option(help="Study file: .db (SQLite) or any other name (Optuna journal); "
                     "default OUT/study.log.", show_default=False),
    ] = None,
    study_name: Annotated[str | None, typer.Option(help="Study name in the storage.")] = None,
    worlds: Annotated[str, typer.Option(help="BARN worlds START:STOP[:STEP].")] = "0:16:2",
    data: Annotated[FsPath | None, typer.Option(help="BARN data folder.",
                                                show_default=False)] = None,
    robot: Annotated[str, typer.Option(help="BARN robot: circle or rectangle.")] = "circle",
    seed: Annotated[int, typer.Option(help="Sampler seed.")] = 0,
    workers: Workers = None,
    executor: ExecutorOpt = "local",
    scheduler: Scheduler = None,
    out: Annotated[FsPath | None, typer.Option(help="Output folder (default tune-<target>/).",
                                               show_default=False)] = None,
    as_json: JsonOpt = False,
) -> None:
    """Tune scenario parameters with Optuna (TPE); write the trials, the best --set line, the
    best scenario YAML and the history and importance figures.

    Exits 0 when the study reached --trials, 2 on bad input (before any run), 130 on Ctrl-C
    (the study file keeps what is done; run the same command again to resume).
    """
    _check_optuna()
    from groundnav.experiments.tune import (
        barn_target,
        check_tune_args,
        importances,
        parse_param,
        scenario_target,
        write_outputs,
    )
    from groundnav.experiments.tune import tune as run_tune

    ranges = [parse_param(p) for p in (param or [])]
    if target == "barn":
        if robot not in ("circle", "rectangle"):
            raise ConfigError(f"--robot must be circle or rectangle, got {robot!r}")
        check_input_path("--data", data)
        tgt = barn_target(worlds, data, robot)
    else:
        from groundnav.scenarios import get_scenario

        check_scenario_arg(target)
        tgt = scenario_target(get_scenario(target))
    folder = check_output_path("--out", out or FsPath(f"tune-{tgt.name}"), "folder")
    store = storage or folder / "study.log"
    if storage is not None:
        check_output_path("--storage", storage, "folder")
    check_tune_args(ranges, trials, objective, tgt)  # before the progress bar is drawn
    folder.mkdir(parents=True, exist_ok=True)
    with progress_bar(f"tune {tgt.name}", not as_json) as cb:
        res = run_tune(tgt, ranges, trials, objective, store, study_name, workers, executor,
                       scheduler, seed, cb)
    res.files = write_outputs(res, folder, tgt, importances(res.study_name, store))
    if as_json:
        typer.echo(json.dumps({"study": res.study_name, "storage": str(store),
                               "best_value": res.best_value, "best_params": res.best_params,
                               "set": res.set_line(), "new_trials": res.new_trials,
                               "trials": len(res.trials), "files": res.files}))
    else:
        done = [r for r in res.trials if r["state"] == "complete"]
        best = sorted(done, key=lambda r: r["value"], reverse=res.direction == "maximize")[:10]
        cols = ["number", "value", *[p.key for p in ranges], "reached"]
        print_table(cols, [{c: (f"{r[c]:.4g}" if isinstance(r.get(c), float) else r.get(c))
                            for c in cols} for r in best], title="best trials")
        typer.echo(f"best {objective} {res.best_value}: {res.set_line()}")
        typer.echo(f"study {res.study_name!r} in {store} ({len(res.trials)} trials, "
                   f"{res.new_trials} new); wrote {folder}/trials.csv")
    if not res.completed:
        interrupted(res.new_trials, -1, folder)
