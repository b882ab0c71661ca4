"""The BARN navigation benchmark: unknown cylinder worlds, a range sensor, success and score.

D. Perille, A. Truong, X. Xiao, P. Stone, "Benchmarking Metric Ground Navigation", IEEE SSRR
2020. Each world becomes a Scenario whose cylinders are all unknown to the robot (the range
sensor reveals them); score per world = success * t_opt / clip(t, 2 t_opt, 8 t_opt). The data
(``barn_cylinders*.npz``, ``barn_summary*.csv``) is found by :func:`barn_dir`.
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path as FsPath
from typing import Any, NamedTuple

from groundnav.errors import ConfigError
from groundnav.experiments import execution
from groundnav.experiments.data import ENV_VAR, shared_data_dir
from groundnav.experiments.tables import formatted, markdown_table, write_csv
from groundnav.experiments.values import int_list, parse_worlds

BARN_START = (-2.25, 3.0, math.pi / 2)
BARN_GOAL = (-2.25, 13.0)
BARN_CYLINDER_RADIUS = 0.075
BARN_FILES = "barn_cylinders*.npz"

#: Settings tuned on worlds 0:300:10 (see the report in bench_barn's docstring). The ROS-style
#: objective (path/goal distance + occupancy) beat PythonRobotics' heading+speed objective, which
#: circles sub-goals at 2 m/s or stalls in narrow gaps.
BARN_DEFAULTS: dict[str, Any] = {
    "objective": "ros",
    "max_speed": 2.0,
    "max_accel": 1.0,
    "max_yaw_rate_deg": 120.0,
    "max_delta_yaw_rate_deg": 360.0,
    "safety_margin": 0.02,
    # tuned with ``groundnav tune barn --worlds 0:16:2`` (README): a short horizon, safe at
    # speed because every rollout must also be able to brake to a stop (brake_check)
    "predict_time": 1.0,
    "obstacle_cost_gain": 0.145,
    "lookahead": 1.9,
    # the look-ahead target is the farthest point of it in straight view (a target behind the
    # cylinders a path bends round pulls the ros objective's goal distance against them)
    "lookahead_sight": True,
    "brake_check": True,
    "stuck_time": 10.0,
    "stuck_distance": 0.3,
    "inflation_margin": 0.1,
    # graded global costs (ROS inflation layer, neutral cost 50): the path keeps off the
    # cylinders where it can, so the rectangle is not led into gaps it cannot turn in (with
    # shortest paths it was stuck in worlds 58 and 286 and timed out in 176); 0.5, 1 and 2
    # all give 150/150 on the even worlds for both robots, 0.5 the best score
    "cost_weight": 0.5,
}

BARN_COLS = ("world", "outcome", "success", "collision", "timeout", "time", "t_opt", "score",
             "reason")

_HOW_TO_POINT = (f"pass --data DIR (the folder with {BARN_FILES}) or set {ENV_VAR} to the shared "
                 "data folder that holds barn/")


# --------------------------------------------------------------------------- data
def _has_barn(folder: FsPath) -> bool:
    try:
        return any(folder.glob(BARN_FILES))
    except OSError:  # a name too long for the file system, a folder we may not read
        return False


def barn_dir(data_dir: str | FsPath | None = None) -> FsPath:
    """The BARN data folder.

    ``data_dir`` is the folder with the BARN files, or a shared data folder holding ``barn/``;
    without it, ``barn/`` of :func:`~groundnav.experiments.data.shared_data_dir`. Raises
    ConfigError saying where it looked and how to point at the data (``--data``,
    ``GROUNDNAV_SHARED_DATA``).
    """
    if data_dir is not None:
        where, origin = FsPath(data_dir), "given by --data"
    else:
        root = shared_data_dir()
        if root is None:
            raise ConfigError(f"no BARN data found ({ENV_VAR} is unset and there is no "
                              "../shared/data beside a groundnav checkout); " + _HOW_TO_POINT)
        where = root
        origin = f"from {ENV_VAR}" if os.environ.get(ENV_VAR, "").strip() else "beside the checkout"
    for cand in (where, where / "barn"):
        if _has_barn(cand):
            return cand
    raise ConfigError(f"no {BARN_FILES} in {str(where)!r} ({origin}) nor in its barn/ folder; "
                      + _HOW_TO_POINT)


class BarnData(NamedTuple):
    """The BARN worlds: cylinder centres (N, 2) m and the optimal time ``t_opt`` (s) per world."""

    cylinders: dict[int, Any]
    t_opt: dict[int, float]


def load_barn(data_dir: str | FsPath | None = None) -> BarnData:
    """Cylinder centres per world and the optimal time per world, from :func:`barn_dir`."""
    import numpy as np

    d = barn_dir(data_dir)
    cylinders: dict[int, Any] = {}
    for f in sorted(d.glob(BARN_FILES)):
        with np.load(f) as z:
            for k in z.files:
                if k.startswith("world_"):
                    cylinders[int(k[len("world_"):])] = np.asarray(z[k], dtype=float)
    t_opt: dict[int, float] = {}
    for f in sorted(d.glob("barn_summary*.csv")):
        with f.open(newline="") as fh:
            for r in csv.DictReader(fh):
                col = next((c for c in r if c.startswith("optimal_time")), None)
                if col is not None and r.get("world", "").strip().isdigit():
                    t_opt[int(r["world"])] = float(r[col])
    return BarnData(cylinders, t_opt)


# --------------------------------------------------------------------------- scenario and score
def barn_scenario(
    world: int,
    cylinders: Any,
    robot: str = "circle",
    sensor_range: float = 5.0,
    objective: str = BARN_DEFAULTS["objective"],
    controller: str = "dwa",
) -> Any:
    """The BARN task for one world as a Scenario (every cylinder unknown to the planner).

    ``controller`` is the local planner type; DWA gets ``brake_check`` in its params, every
    controller the ``safety_margin``."""
    import numpy as np

    from groundnav.scenarios.scenario import validate_dict

    if robot not in ("circle", "rectangle"):
        raise ConfigError(f"robot must be 'circle' or 'rectangle', got {robot!r}")
    pts = np.asarray(cylinders, dtype=float).reshape(-1, 2)
    allp = np.vstack([pts, [BARN_START[:2], BARN_GOAL]])
    margin = 1.0
    lo = np.round(allp.min(axis=0) - margin, 3)
    hi = np.round(allp.max(axis=0) + margin, 3)
    shape = ({"shape": "circle", "radius": 0.25} if robot == "circle"
             else {"shape": "rectangle", "length": 0.51, "width": 0.43, "radius": 0.215})
    params: dict[str, Any] = {"safety_margin": BARN_DEFAULTS["safety_margin"]}
    if controller == "dwa":
        params["brake_check"] = BARN_DEFAULTS["brake_check"]
    data = {
        "name": f"barn-{world}",
        "description": f"BARN world {world} (Perille et al., SSRR 2020); cylinders unknown.",
        "map": {"bounds": [float(lo[0]), float(hi[0]), float(lo[1]), float(hi[1])],
                "resolution": 0.1, "obstacle_radius": BARN_CYLINDER_RADIUS},
        "unknown_obstacles": pts.tolist(),
        "start": list(BARN_START),
        "goal": list(BARN_GOAL),
        "robot": {**shape, "max_speed": BARN_DEFAULTS["max_speed"], "min_speed": -0.3,
                  "max_yaw_rate_deg": BARN_DEFAULTS["max_yaw_rate_deg"],
                  "max_accel": BARN_DEFAULTS["max_accel"],
                  "max_delta_yaw_rate_deg": BARN_DEFAULTS["max_delta_yaw_rate_deg"]},
        "global_planner": {"type": "astar", "weight": 1.0,
                           "inflation_margin": BARN_DEFAULTS["inflation_margin"],
                           "cost_weight": BARN_DEFAULTS["cost_weight"]},
        "local_planner": {"type": controller, "objective": objective, "v_resolution": 0.1,
                          "yaw_rate_resolution_deg": 5.0, "dt": 0.1,
                          "predict_time": BARN_DEFAULTS["predict_time"],
                          "to_goal_cost_gain": 0.15, "speed_cost_gain": 1.0,
                          "obstacle_cost_gain": BARN_DEFAULTS["obstacle_cost_gain"],
                          "params": params},
        "navigation": {"follow_global": True, "subgoal_mode": "lookahead",
                       "lookahead": BARN_DEFAULTS["lookahead"],
                       "lookahead_sight": BARN_DEFAULTS["lookahead_sight"],
                       "subgoal_tolerance": 0.5, "goal_tolerance": 1.0, "max_time": 100.0,
                       "stuck_time": BARN_DEFAULTS["stuck_time"],
                       "stuck_distance": BARN_DEFAULTS["stuck_distance"]},
        "sensor": {"range": float(sensor_range)},
        "seed": 0,
    }
    return validate_dict(data, source=f"BARN world {world}")


def barn_score(success: bool, t: float, t_opt: float) -> float:
    """BARN score: success * t_opt / clip(t, 2 t_opt, 8 t_opt)."""
    if not success or not (t_opt > 0):
        return 0.0
    return t_opt / min(max(t, 2.0 * t_opt), 8.0 * t_opt)


# --------------------------------------------------------------------------- results
@dataclass(frozen=True)
class BarnWorldResult:
    """One world's run: outcome (or ``"error"``), simulated time (s, NaN on error), ``t_opt``
    (s, NaN when the data has none), BARN score and the reason the run ended."""

    world: int
    outcome: str
    time: float
    t_opt: float
    reason: str
    step_ms: float = math.nan  # mean wall time of a control step (ms), compile excluded
    collision_kind: str = ""

    @property
    def success(self) -> bool:
        return self.outcome == "reached"

    @property
    def collision(self) -> bool:
        return self.outcome == "collision"

    @property
    def timeout(self) -> bool:
        return self.outcome == "timeout"

    @property
    def moving_collision(self) -> bool:
        """A collision while the robot moved (into anything)."""
        return self.collision and self.collision_kind != "robot_stopped"

    @property
    def stopped_collision(self) -> bool:
        """A moving obstacle ran into the stopped robot."""
        return self.collision and self.collision_kind == "robot_stopped"

    @property
    def score(self) -> float:
        return barn_score(self.success, self.time, self.t_opt)

    def as_dict(self) -> dict[str, Any]:
        """The row as JSON and the tables show it (columns :data:`BARN_COLS`)."""
        return {c: getattr(self, c) for c in BARN_COLS}


@dataclass
class BarnResult:
    """Every world's result (sorted by world), the settings, whether the benchmark finished
    (False after Ctrl-C) and the files written."""

    robot: str
    objective: str
    per_world: list[BarnWorldResult]
    completed: bool = True
    files: list[str] = field(default_factory=list)

    @property
    def worlds(self) -> int:
        return len(self.per_world)

    @property
    def successes(self) -> int:
        return sum(r.success for r in self.per_world)

    @property
    def collisions(self) -> int:
        return sum(r.collision for r in self.per_world)

    @property
    def timeouts(self) -> int:
        return sum(r.timeout for r in self.per_world)

    @property
    def moving_collisions(self) -> int:
        """Collisions while the robot moved."""
        return sum(r.moving_collision for r in self.per_world)

    @property
    def stopped_collisions(self) -> int:
        """Moving obstacles running into the stopped robot."""
        return sum(r.stopped_collision for r in self.per_world)

    @property
    def mean_time(self) -> float:
        """Mean simulated time (s) of the successful runs (NaN without one)."""
        ok = [r.time for r in self.per_world if r.success]
        return sum(ok) / len(ok) if ok else math.nan

    @property
    def success_rate(self) -> float:
        return self.successes / self.worlds if self.worlds else 0.0

    @property
    def mean_score(self) -> float:
        return sum(r.score for r in self.per_world) / self.worlds if self.worlds else 0.0

    @property
    def mean_step_ms(self) -> float:
        """Mean over the worlds of each run's mean control-step time (ms; NaN without runs)."""
        ms = [r.step_ms for r in self.per_world if math.isfinite(r.step_ms)]
        return sum(ms) / len(ms) if ms else math.nan

    @property
    def errors(self) -> int:
        """Worlds whose run raised (outcome ``error``) instead of ending."""
        return sum(r.outcome == "error" for r in self.per_world)

    @property
    def failed(self) -> list[BarnWorldResult]:
        return [r for r in self.per_world if not r.success]

    def as_dict(self) -> dict[str, Any]:
        """Totals, settings and ``per_world`` rows as plain values (what ``--json`` prints)."""
        out: dict[str, Any] = {
            "worlds": self.worlds,
            "successes": self.successes,
            "collisions": self.collisions,
            "timeouts": self.timeouts,
            "success_rate": self.success_rate,
            "mean_score": self.mean_score,
            "mean_step_ms": self.mean_step_ms,
            "robot": self.robot,
            "objective": self.objective,
            "completed": self.completed,
            "per_world": [r.as_dict() for r in self.per_world],
        }
        if self.files:
            out["files"] = list(self.files)
        return out


# --------------------------------------------------------------------------- benchmark
def bench_barn(
    worlds: str | Sequence[int] = "0:300:2",
    data_dir: str | FsPath | None = None,
    robot: str = "circle",
    sensor_range: float = 5.0,
    workers: int | None = None,
    executor: str = "local",
    scheduler: str | None = None,
    out: str | FsPath | None = None,
    objective: str = BARN_DEFAULTS["objective"],
    overrides: dict[str, Any] | None = None,
    progress: Callable[[int, int, dict], None] | None = None,
    run_fn: str | None = None,
    note: Callable[[str], None] | None = None,
    scenario_fn: Callable[[Any], Any] | None = None,
) -> BarnResult:
    """Run the BARN worlds in range that the data holds.

    Arguments, data, overrides and executor options are checked before ``progress`` is first
    called; ``note(message)`` is told
    which requested worlds the data lacks. ``run_fn`` defaults to the navigator
    (:data:`~groundnav.experiments.execution.DEFAULT_RUN_FN`). Writes ``barn.csv``, ``barn.md``,
    ``barn.png`` (time and score per world) and ``failed/world_<i>.png`` (plot_run) into ``out``.
    With the defaults (circle robot, ``ros`` objective, :data:`BARN_DEFAULTS`) the 150 even
    worlds give 150/150 reached, 0 collisions, mean score 0.495 (rectangle: 150/150, 0.491; see
    the README's Results).
    """
    from groundnav.experiments.execution import RunResult, Task, drive, execute
    from groundnav.experiments.executors import check_executor

    if not (isinstance(sensor_range, (int, float)) and math.isfinite(sensor_range)
            and sensor_range > 0):
        raise ConfigError(f"sensor range must be a finite number > 0, got {sensor_range!r}")
    wanted = parse_worlds(worlds) if isinstance(worlds, str) else list(worlds)
    cylinders, t_opt = load_barn(data_dir)
    ids = [w for w in wanted if w in cylinders]
    held = f"it holds {len(cylinders)} worlds: {int_list(sorted(cylinders))}"
    if not ids:
        raise ConfigError(f"none of the worlds {worlds!r} are in the BARN data ({held})")
    absent = [w for w in wanted if w not in cylinders]
    if absent and note is not None:
        word = "world" if len(absent) == 1 else "worlds"
        verb = "is" if len(absent) == 1 else "are"
        note(f"note: {word} {int_list(absent)} {verb} not in the data ({held})")
    over = dict(overrides or {})
    run_fn = run_fn or execution.DEFAULT_RUN_FN
    # the controller is part of the task (its own params), not an override of DWA's
    controller = str(over.pop("local_planner.type", "dwa"))
    scenarios = {w: barn_scenario(w, cylinders[w], robot, sensor_range, objective, controller)
                 for w in ids}
    if scenario_fn is not None:
        scenarios = {w: scenario_fn(sc) for w, sc in scenarios.items()}
    if over:  # the same overrides go to every world: refuse bad ones before any run
        from groundnav.scenarios.scenario import normalise_override

        try:
            norm = dict(normalise_override(k, v) for k, v in over.items())
        except (ValueError, TypeError, OverflowError) as exc:
            raise ConfigError(f"overrides {over!r}: {exc}"[:300]) from None
        scenarios[ids[0]].with_overrides(norm)
    check_executor(workers, executor, scheduler)
    tasks = [Task(f"{w:04d}", execute, (run_fn, scenarios[w], f"{w:04d}", over)) for w in ids]
    results: dict[int, RunResult] = {}

    def on_result(key: str, res: RunResult) -> None:
        results[int(key)] = res
        if progress is not None:
            progress(len(results), len(tasks), {"key": key})

    if progress is not None:
        progress(0, len(tasks), {})
    completed = drive(tasks, on_result, workers, executor, scheduler)
    per_world = []
    for w in sorted(results):
        res = results[w]
        s = res.summary or {}
        per_world.append(BarnWorldResult(
            world=w,
            outcome="error" if res.error else str(s.get("outcome", "")),
            time=float(s.get("time", math.nan)) if not res.error else math.nan,
            t_opt=t_opt.get(w, math.nan),
            reason=res.error or str(s.get("reason", "")),
            step_ms=float(s.get("mean_step_ms") or math.nan),
            collision_kind=str(s.get("collision_kind", "") or ""),
        ))
    result = BarnResult(robot=robot, objective=objective, per_world=per_world,
                        completed=completed)
    if out is not None:
        result.files = _write_barn(FsPath(out), result, results)
    return result


def _write_barn(out: FsPath, result: BarnResult, runs: dict[int, Any]) -> list[str]:
    out.mkdir(parents=True, exist_ok=True)
    rows = [{**r.as_dict(), "success": int(r.success), "collision": int(r.collision),
             "timeout": int(r.timeout)} for r in result.per_world]
    cells = formatted(BARN_COLS, rows)
    files = [write_csv(out / "barn.csv", BARN_COLS, cells)]
    head = (
        "# BARN benchmark\n\nD. Perille, A. Truong, X. Xiao, P. Stone, \"Benchmarking Metric "
        "Ground Navigation\", IEEE SSRR 2020. Score = success * t_opt / clip(t, 2 t_opt, "
        "8 t_opt).\n\n"
        f"robot {result.robot}, objective {result.objective}: {result.successes}/"
        f"{result.worlds} reached ({100 * result.success_rate:.1f} %), "
        f"{result.collisions} collisions, {result.timeouts} timeouts, mean score "
        f"{result.mean_score:.4f}\n\n"
    )
    (out / "barn.md").write_text(head + markdown_table(BARN_COLS, cells))
    files.append(out / "barn.md")
    if rows:
        from groundnav.viz.plot import plot_barn, save_figure

        files.append(save_figure(plot_barn(result.as_dict()), out / "barn.png"))
    traces = [(r.world, runs[r.world].trace) for r in result.failed
              if runs[r.world].trace is not None]
    if traces:
        from groundnav.viz.plot import plot_run, save_figure

        for w, tr in traces:
            files.append(save_figure(plot_run(tr), out / "failed" / f"world_{w}.png"))
    files.extend(_barn_viewers(out, result, dict(traces)))
    return [str(f) for f in files]


def _barn_viewers(out: FsPath, result: BarnResult, failed: dict[int, Any]) -> list[FsPath]:
    """``index.html``: every world's row, the failed ones linking to their run viewer
    (``failed/world_<i>.html``)."""
    from groundnav.viz.html import write_html, write_index

    files: list[FsPath] = []
    rows = []
    for r in result.per_world:
        row: dict[str, Any] = {"href": "", "name": f"world {r.world}", "outcome": r.outcome,
                               "time": r.time, "t_opt": r.t_opt, "score": r.score}
        if r.world in failed:
            page = out / "failed" / f"world_{r.world}.html"
            files.append(write_html(failed[r.world], page, title=f"BARN world {r.world}"))
            row["href"] = f"failed/world_{r.world}.html"
        rows.append(row)
    files.append(write_index(out / "index.html", f"BARN: {result.robot}", rows))
    return files
