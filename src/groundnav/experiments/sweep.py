"""Parameter sweeps: run a scenario over a grid of overrides, on any executor.

``plan_sweep`` expands ``--param``/``--values`` pairs into a full grid of :class:`RunSpec` (stable
keys ``0000``, ``0001``, ... in row-major order); ``run_sweep`` runs them (the overrides are
applied inside the worker, so an invalid value becomes an error row and the other runs go on) and
writes into ``out_dir``:

- ``results.csv`` / ``results.md``: key, each parameter, outcome, time, path_length,
  min_clearance, steps (+ plan_cost, plan_expanded when a global planner ran), error. Only
  simulated quantities, sorted by key, fixed precision: byte-identical on every executor.
- ``timings.csv``: key, wall-clock seconds (not deterministic, hence a separate file).
- ``traces/<key>.npz``: each run's trace (so ``--resume`` can still draw every run);
- ``grid.png`` (one panel per run, outcome in the title) and ``overlay.png`` (all trajectories);
- ``index.html``: the runs' table, each linking to its interactive viewer ``runs/<i>.html``.

``results.csv`` is rewritten after every finished run, so Ctrl-C keeps everything done so far
(the figures are then left for the resumed sweep) and ``resume=True`` skips the keys already in
it. Every argument (scenario, keys, values, executor options) is checked before ``progress`` is
first called. ``--values`` is parsed by
:mod:`~groundnav.experiments.values`, runs go through :mod:`~groundnav.experiments.execution`
and the files are written by :mod:`~groundnav.experiments.tables`.
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Iterable, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, field
from pathlib import Path as FsPath
from typing import Any

from groundnav.errors import ConfigError
from groundnav.experiments import execution
from groundnav.experiments.execution import ProgressFn, RunResult, Task, drive, execute
from groundnav.experiments.executors import check_executor
from groundnav.experiments.tables import (
    fmt_cell,
    markdown_table,
    param_cell,
    read_csv,
    typed,
    write_csv,
)

BASE_COLUMNS = ("outcome", "time", "path_length", "min_clearance", "steps")
PLAN_COLUMNS = ("plan_cost", "plan_expanded")


# --------------------------------------------------------------------------- planning
@dataclass(frozen=True)
class RunSpec:
    """One run of a sweep: a stable key and the overrides (sorted by parameter name)."""

    key: str
    overrides: dict[str, Any]


def check_param(scenario: Any, param: str) -> None:
    """Raise ConfigError when ``param`` is not a key of ``scenario`` (aliases allowed)."""
    from groundnav.scenarios.scenario import normalise_override, set_dotted

    key, _ = normalise_override(param, 0.0)
    set_dotted(scenario.model_dump(mode="python"), key, None)


def plan_sweep(scenario: Any, params: Sequence[str], values: Sequence[Sequence]) -> list[RunSpec]:
    """The full grid over ``params`` (row-major, last parameter fastest) as RunSpecs."""
    params, values = list(params), [list(v) for v in values]
    if not params:
        raise ConfigError("a sweep needs at least one --param KEY with --values V1,V2,...")
    if len(params) != len(values):
        raise ConfigError(
            f"give one --values per --param: got {len(params)} --param and {len(values)} --values"
        )
    if len(set(params)) != len(params):
        raise ConfigError(f"each --param may be given once, got {params}")
    for p, vals in zip(params, values, strict=True):
        check_param(scenario, p)
        if not vals:
            raise ConfigError(f"--values for {p!r} is empty")
    combos = list(itertools.product(*values))
    width = max(4, len(str(len(combos) - 1)))
    return [
        RunSpec(f"{i:0{width}d}", dict(sorted(zip(params, combo, strict=True))))
        for i, combo in enumerate(combos)
    ]


# --------------------------------------------------------------------------- sweep
@dataclass
class SweepResult:
    """Rows (formatted cells, sorted by key), the columns, the files written, whether the sweep
    finished or was interrupted, and how many runs the full grid has (``total``)."""

    out_dir: FsPath
    params: list[str]
    columns: list[str]
    rows: list[dict[str, str]]
    files: dict[str, FsPath] = field(default_factory=dict)
    skipped: int = 0
    completed: bool = True
    total: int = 0

    def records(self) -> list[dict[str, Any]]:
        """JSON-ready rows."""
        return [{c: typed(r.get(c, "")) if c != "key" else r["key"] for c in self.columns}
                for r in self.rows]


def result_row(res: RunResult, params: Sequence[str]) -> dict[str, str]:
    """The formatted table row of one run."""
    row = {"key": res.key}
    for p in params:
        row[p] = param_cell(res.overrides.get(p))
    if res.error:
        row["outcome"] = "error"
        row["error"] = res.error
        return row
    s = res.summary or {}
    for c in (*BASE_COLUMNS, *PLAN_COLUMNS):
        row[c] = fmt_cell(s.get(c))
    row["error"] = ""
    return row


def sweep_columns(params: Sequence[str], rows: Iterable[dict[str, str]]) -> list[str]:
    rows = list(rows)
    cols = ["key", *params, *BASE_COLUMNS]
    if any(r.get("plan_cost") for r in rows):
        cols += list(PLAN_COLUMNS)
    return cols + ["error"]


def default_out_dir(scenario: str, params: Sequence[str]) -> FsPath:
    """``sweep-<scenario>-<param>[+<param>...]`` with each key as written (e.g.
    ``sweep-dwa-field-local_planner.max_speed``); characters unsafe in a folder name become
    ``_``."""
    name = FsPath(str(scenario)).stem if str(scenario).endswith((".yaml", ".yml")) else scenario
    text = f"sweep-{name}-{'+'.join(params)}"
    return FsPath(re.sub(r"[^A-Za-z0-9._+=-]", "_", text).strip(".") or "sweep")


def run_sweep(
    scenario_name_or_path: Any,
    params: Sequence[str],
    values: Sequence[Sequence],
    out_dir: str | FsPath | None = None,
    workers: int | None = None,
    executor: str | Executor = "local",
    scheduler: str | None = None,
    resume: bool = False,
    progress: ProgressFn | None = None,
    run_fn: str | None = None,
    figures: bool = True,
    specs: Sequence[RunSpec] | None = None,
) -> SweepResult:
    """Run the full grid of ``params`` x ``values`` and write the tables and figures (see the
    module doc). ``scenario_name_or_path`` may also be a Scenario object; ``run_fn`` is a
    ``"module:function"`` path (default
    :data:`~groundnav.experiments.execution.DEFAULT_RUN_FN`, the navigator). ``specs`` replaces
    the grid by explicit runs (each with a value for every one of ``params``)."""
    from groundnav.scenarios import get_scenario

    if isinstance(scenario_name_or_path, (str, FsPath)):
        scenario = get_scenario(scenario_name_or_path)
        label = str(scenario_name_or_path)
    else:
        scenario = scenario_name_or_path
        label = scenario.name
    if specs is None:
        specs = plan_sweep(scenario, params, values)
    check_executor(workers, executor, scheduler)
    params = list(params)
    out = FsPath(out_dir) if out_dir is not None else default_out_dir(label, params)
    out.mkdir(parents=True, exist_ok=True)
    (out / "traces").mkdir(exist_ok=True)
    results_csv, timings_csv = out / "results.csv", out / "timings.csv"

    rows: dict[str, dict[str, str]] = {}
    timings: dict[str, dict[str, str]] = {}
    run_fn = run_fn or execution.DEFAULT_RUN_FN
    expected = {s.key: {p: param_cell(s.overrides[p]) for p in params} for s in specs}
    if resume and results_csv.exists():
        for r in read_csv(results_csv):
            k = r.get("key")
            same = k in expected and all(r.get(p) == v for p, v in expected[k].items())
            if same and r.get("outcome"):
                rows[k] = r
        if timings_csv.exists():
            timings = {r["key"]: r for r in read_csv(timings_csv) if r.get("key") in rows}
    skipped = len(rows)
    todo = [s for s in specs if s.key not in rows]
    total = len(specs)

    def flush() -> None:
        ordered = [rows[k] for k in sorted(rows)]
        cols = sweep_columns(params, ordered)
        write_csv(results_csv, cols, ordered)
        (out / "results.md").write_text(
            f"# Sweep of {label}: {', '.join(params)}\n\n" + markdown_table(cols, ordered)
        )
        write_csv(timings_csv, ["key", "seconds"], [timings[k] for k in sorted(timings)])

    def on_result(key: str, res: RunResult) -> None:
        rows[key] = result_row(res, params)
        timings[key] = {"key": key, "seconds": f"{res.seconds:.3f}"}
        if res.trace is not None and hasattr(res.trace, "save"):
            try:
                res.trace.save(out / "traces" / f"{key}.npz")
            except Exception:  # a fake or partial trace: the table row is what matters
                pass
        flush()
        if progress is not None:
            progress(len(rows), total, rows[key])

    if progress is not None:
        progress(len(rows), total, {})
    tasks = [Task(s.key, execute, (run_fn, scenario, s.key, s.overrides)) for s in todo]
    completed = True
    try:
        completed = drive(tasks, on_result, workers, executor, scheduler)
    finally:
        flush()
    ordered = [rows[k] for k in sorted(rows)]
    result = SweepResult(
        out_dir=out,
        params=params,
        columns=sweep_columns(params, ordered),
        rows=ordered,
        files={"results.csv": results_csv, "results.md": out / "results.md",
               "timings.csv": timings_csv},
        skipped=skipped,
        completed=completed,
        total=total,
    )
    if figures and completed:  # after Ctrl-C stop at once; --resume draws them
        result.files.update(sweep_figures(out, ordered, params))
    return result


def sweep_figures(out: FsPath, rows: Sequence[dict[str, str]], params: Sequence[str]) -> dict:
    """``grid.png`` (one panel per run) and ``overlay.png`` from the saved traces."""
    from groundnav.sim.trace import Trace

    traces, labels = [], []
    for r in rows:
        p = out / "traces" / f"{r['key']}.npz"
        if r.get("outcome") == "error" or not p.exists():
            continue
        try:
            traces.append(Trace.load(p))
        except Exception:
            continue
        labels.append(", ".join(f"{k.split('.')[-1]}={r[k]}" for k in params))
    if not traces:
        return {}
    from groundnav.viz.plot import plot_panels, plot_trajectories, save_figure

    return {
        "grid.png": save_figure(plot_panels(traces, titles=labels), out / "grid.png"),
        "overlay.png": save_figure(plot_trajectories(traces, labels=labels), out / "overlay.png"),
        "index.html": _sweep_viewers(out, traces, labels),
    }


def _sweep_viewers(out: FsPath, traces: Sequence[Any], labels: Sequence[str]) -> FsPath:
    """``runs/<i>.html`` (a viewer per run, from its saved trace) and ``index.html``."""
    from groundnav.viz.html import write_html, write_index

    (out / "runs").mkdir(exist_ok=True)
    rows = []
    for i, (tr, label) in enumerate(zip(traces, labels, strict=True)):
        write_html(tr, out / "runs" / f"{i}.html", title=f"{tr.name}: {label}")
        m = tr.summary()
        rows.append({"href": f"runs/{i}.html", "name": label, "outcome": m.get("outcome"),
                     "time": m.get("time"), "path_length": m.get("path_length"),
                     "min_clearance": m.get("min_clearance")})
    return write_index(out / "index.html", f"sweep: {traces[0].name}", rows)


# --------------------------------------------------------------------------- all DWA params
def _scaled(base: float, factors: Sequence[float]) -> list[float]:
    return sorted({float(f"{base * f:.6g}") for f in factors})


def dwa_parameter_values(scenario: Any) -> dict[str, list]:
    """The one-at-a-time variations of every DWA parameter around ``scenario``'s defaults."""
    r, lp = scenario.robot, scenario.local_planner
    gains = lambda g: _scaled(g, (0.5, 1.0, 2.0)) if g > 0 else [0.0, 0.5, 1.0]  # noqa: E731
    min_speed = sorted({float(f"{v:.6g}") for v in (r.min_speed - 0.5, r.min_speed, 0.0)
                        if v <= r.max_speed})
    return {
        "robot.max_speed": _scaled(r.max_speed, (0.5, 1.0, 2.0)),
        "robot.min_speed": min_speed,
        "robot.max_yaw_rate_deg": _scaled(r.max_yaw_rate_deg, (0.5, 1.0, 2.0)),
        "robot.max_accel": _scaled(r.max_accel, (0.5, 1.0, 2.0)),
        "robot.max_delta_yaw_rate_deg": _scaled(r.max_delta_yaw_rate_deg, (0.5, 1.0, 2.0)),
        "local_planner.v_resolution": _scaled(lp.v_resolution, (0.5, 1.0, 2.0)),
        "local_planner.yaw_rate_resolution_deg": _scaled(lp.yaw_rate_resolution_deg,
                                                         (0.5, 1.0, 2.0)),
        "local_planner.dt": _scaled(lp.dt, (0.5, 1.0, 2.0)),
        "local_planner.predict_time": _scaled(lp.predict_time, (0.5, 1.0, 2.0)),
        "local_planner.to_goal_cost_gain": gains(lp.to_goal_cost_gain),
        "local_planner.speed_cost_gain": gains(lp.speed_cost_gain),
        "local_planner.obstacle_cost_gain": gains(lp.obstacle_cost_gain),
        "robot.radius": _scaled(r.radius, (0.5, 1.0, 1.5)),
    }


def controller_specs(scenario: Any) -> tuple[list[str], list[RunSpec]]:
    """One run per registered controller, DWA once per objective: the parameters
    (``local_planner.type``, ``local_planner.objective``) and the runs. The objective column of a
    controller other than DWA is the scenario's own (it does not use it)."""
    from groundnav.registry import CONTROLLERS, OBJECTIVES

    params = ["local_planner.objective", "local_planner.type"]
    own = scenario.local_planner.objective
    runs = [{"local_planner.type": "dwa", "local_planner.objective": o}
            for o in OBJECTIVES.names()]
    runs += [{"local_planner.type": c, "local_planner.objective": own}
             for c in CONTROLLERS.names() if c != "dwa"]
    for r in runs:
        scenario.with_overrides(r)  # refuse a broken plug-in before the first run
    return params, [RunSpec(f"{i:04d}", dict(sorted(r.items()))) for i, r in enumerate(runs)]


def all_dwa_sweep(
    scenario: Any,
    out_dir: str | FsPath,
    workers: int | None = None,
    executor: str | Executor = "local",
    scheduler: str | None = None,
    resume: bool = False,
    progress: ProgressFn | None = None,
    run_fn: str | None = None,
    figures: bool = True,
    only: Sequence[str] | None = None,
) -> tuple[FsPath, dict[str, SweepResult]]:
    """Vary each DWA parameter alone (one subfolder each) and write ``index.md`` linking them.

    ``only`` restricts the sweep to some of the parameters (full keys or last components).
    """
    from groundnav.scenarios import get_scenario

    sc = get_scenario(scenario) if isinstance(scenario, (str, FsPath)) else scenario
    check_executor(workers, executor, scheduler)
    out = FsPath(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    plan = dwa_parameter_values(sc)
    if only:
        wanted = set(only)
        unknown = wanted - set(plan) - {k.split(".")[-1] for k in plan}
        if unknown:
            names = ", ".join(k.split(".")[-1] for k in plan)
            raise ConfigError(f"unknown DWA parameter(s) {sorted(unknown)}; valid: {names}")
        plan = {k: v for k, v in plan.items() if k in wanted or k.split(".")[-1] in wanted}
    results: dict[str, SweepResult] = {}
    lines = [f"# DWA parameter sweep of {sc.name}", "",
             "Each parameter varied alone around the scenario's defaults.", ""]
    for key, vals in plan.items():
        name = key.split(".")[-1]
        res = run_sweep(sc, [key], [vals], out / name, workers, executor, scheduler, resume,
                        progress, run_fn, figures)
        results[name] = res
        outcomes = ", ".join(f"{r[key]}: {r['outcome']}" for r in res.rows)
        lines.append(f"- [{name}]({name}/results.md): {outcomes}")
        if not res.completed:
            break
    index = out / "index.md"
    index.write_text("\n".join(lines) + "\n")
    return index, results


def failed_runs(rows: Iterable[dict[str, str]]) -> int:
    """How many rows of a sweep are error rows (runs that raised instead of ending)."""
    return sum(r.get("outcome") == "error" for r in rows)
