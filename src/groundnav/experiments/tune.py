"""Parameter tuning with Optuna's ask/tell loop over the sweep executors (local processes or Dask).

A *target* is the set of runs one trial makes: one scenario, or a list of BARN worlds. Each trial
asks Optuna for values of the ``--param KEY:LOW:HIGH[:log|:int]`` ranges, runs every scenario of
the target with those overrides on the executor (trials of a batch run side by side), and tells
Optuna the objective:

- ``score``: the mean BARN score, ``success * t_opt / clip(t, 2 t_opt, 8 t_opt)`` (maximised);
  for a scenario ``t_opt`` is the initial plan's length (or the straight start-goal distance)
  over the *untuned* scenario's ``robot.max_speed``, so a faster robot can raise its score;
- ``time``: the mean simulated time, a run that does not reach the goal counting as its
  ``navigation.max_time`` (minimised);
- ``success``: the fraction of runs that reach the goal (maximised).

The study lives in ``--storage``: an SQLite file (``.db``/``.sqlite``) or an Optuna journal file
(any other suffix), so an interrupted or finished study resumes: ``trials`` is the number of
finished trials wanted in all. Needs the optional extra ``tune`` (optuna).
"""

from __future__ import annotations

import math
import re
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path as FsPath
from typing import Any

from groundnav.errors import ConfigError
from groundnav.experiments import execution

__all__ = ["OBJECTIVES", "ParamRange", "TuneResult", "TuneTarget", "barn_target",
           "parse_param", "scenario_target", "tune"]

#: objective -> Optuna direction.
OBJECTIVES = {"score": "maximize", "time": "minimize", "success": "maximize"}
_KEY = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)+$")
MAX_TRIALS = 100_000


@dataclass(frozen=True)
class ParamRange:
    """One tuned scenario key: ``low`` .. ``high``, sampled on a log scale or as integers."""

    key: str
    low: float
    high: float
    log: bool = False
    integer: bool = False

    def distribution(self) -> Any:
        """The Optuna distribution of this range."""
        import optuna

        if self.integer:
            return optuna.distributions.IntDistribution(int(self.low), int(self.high),
                                                        log=self.log)
        return optuna.distributions.FloatDistribution(self.low, self.high, log=self.log)


def parse_param(spec: str) -> ParamRange:
    """``KEY:LOW:HIGH[:log][:int]`` -> :class:`ParamRange` (ConfigError naming the spec).

    Examples
    --------
    >>> parse_param("local_planner.predict_time:0.5:3")
    ParamRange(key='local_planner.predict_time', low=0.5, high=3.0, log=False, integer=False)
    >>> parse_param("local_planner.obstacle_cost_gain:0.1:10:log").log
    True
    """
    parts = str(spec).split(":")
    if len(parts) < 3:
        raise ConfigError(f"--param {spec!r}: expected KEY:LOW:HIGH[:log][:int]")
    key, lo, hi, *flags = parts
    if not _KEY.match(key):
        raise ConfigError(f"--param {spec!r}: {key!r} is not a scenario key like "
                          "local_planner.max_speed")
    bad = [f for f in flags if f not in ("log", "int")]
    if bad:
        raise ConfigError(f"--param {spec!r}: unknown flag {bad[0]!r} (valid: log, int)")
    try:
        low, high = float(lo), float(hi)
    except ValueError:
        raise ConfigError(f"--param {spec!r}: LOW and HIGH must be numbers") from None
    if not (math.isfinite(low) and math.isfinite(high) and low < high):
        raise ConfigError(f"--param {spec!r}: need finite LOW < HIGH, got {lo} and {hi}")
    if "log" in flags and low <= 0:
        raise ConfigError(f"--param {spec!r}: a log range needs LOW > 0, got {lo}")
    integer = "int" in flags
    if integer and (low != int(low) or high != int(high)):
        raise ConfigError(f"--param {spec!r}: an int range needs integer LOW and HIGH")
    return ParamRange(key, low, high, "log" in flags, integer)


@dataclass
class TuneTarget:
    """What one trial runs: scenarios by key, each with its ``t_opt`` (s) for the score."""

    name: str
    scenarios: dict[str, Any]
    t_opt: dict[str, float]
    base_yaml: Any = None


def _plan_t_opt(scenario: Any) -> float:
    """Initial plan length (or the straight distance) over the scenario's max speed, in s."""
    from groundnav.errors import GroundnavError
    from groundnav.navigation.build import build

    start, goal = (scenario.start[0], scenario.start[1]), tuple(scenario.goal)
    dist = math.dist(start, goal)
    parts = build(scenario)
    if parts.global_planner is not None and parts.grid is not None:
        try:
            dist = max(dist, float(parts.global_planner.plan(parts.grid, start, goal).cost))
        except GroundnavError:  # no path at the start: the straight distance is the reference
            pass
    return dist / float(scenario.robot.max_speed)


def scenario_target(scenario: Any) -> TuneTarget:
    """A target of one scenario (its ``t_opt`` from the untuned scenario)."""
    return TuneTarget(scenario.name, {"run": scenario}, {"run": _plan_t_opt(scenario)},
                      scenario)


def barn_target(worlds: str | Sequence[int], data_dir: str | FsPath | None = None,
                robot: str = "circle", sensor_range: float = 5.0) -> TuneTarget:
    """A target of BARN worlds (``t_opt`` from the BARN data)."""
    from groundnav.experiments.barn import barn_scenario, load_barn, parse_worlds

    wanted = parse_worlds(worlds) if isinstance(worlds, str) else list(worlds)
    cylinders, t_opt = load_barn(data_dir)
    ids = [w for w in wanted if w in cylinders and w in t_opt]
    if not ids:
        raise ConfigError(f"none of the worlds {worlds!r} are in the BARN data with an "
                          "optimal time")
    scenarios = {f"world_{w:03d}": barn_scenario(w, cylinders[w], robot, sensor_range)
                 for w in ids}
    return TuneTarget(f"barn-{robot}", scenarios,
                      {f"world_{w:03d}": float(t_opt[w]) for w in ids})


def objective_value(objective: str, summaries: Sequence[dict], t_opts: Sequence[float],
                    max_times: Sequence[float]) -> float:
    """The objective over one trial's runs (see the module docstring).

    Examples
    --------
    >>> runs = [{"outcome": "reached", "time": 30.0}, {"outcome": "timeout", "time": 100.0}]
    >>> round(objective_value("score", runs, [10.0, 10.0], [100.0, 100.0]), 4)  # (1/3 + 0) / 2
    0.1667
    >>> objective_value("time", runs, [10.0, 10.0], [100.0, 100.0])
    65.0
    """
    from groundnav.experiments.barn import barn_score

    if objective == "success":
        return sum(s.get("outcome") == "reached" for s in summaries) / len(summaries)
    if objective == "time":
        return sum(float(s["time"]) if s.get("outcome") == "reached" else float(m)
                   for s, m in zip(summaries, max_times, strict=True)) / len(summaries)
    return sum(barn_score(s.get("outcome") == "reached", float(s.get("time", math.nan)), t)
               for s, t in zip(summaries, t_opts, strict=True)) / len(summaries)


@dataclass
class TuneResult:
    """A finished (or interrupted) study: every trial, the best one, the files written."""

    study_name: str
    direction: str
    objective: str
    trials: list[dict[str, Any]]
    best_value: float | None
    best_params: dict[str, Any]
    new_trials: int
    completed: bool = True
    files: dict[str, str] = field(default_factory=dict)

    def set_line(self) -> str:
        """The best parameters as ``--set KEY=VALUE`` options."""
        return " ".join(f"--set {k}={_fmt(v)}" for k, v in self.best_params.items())


def _fmt(v: Any) -> str:
    return f"{v:.6g}" if isinstance(v, float) else str(v)


def _storage(path: str | FsPath) -> Any:
    """An Optuna storage for ``path``: SQLite for ``.db``/``.sqlite``, else a journal file."""
    import optuna

    p = FsPath(path)
    if p.suffix.lower() in (".db", ".sqlite", ".sqlite3"):
        return optuna.storages.RDBStorage(f"sqlite:///{p.resolve()}")
    from optuna.storages.journal import JournalFileBackend

    return optuna.storages.JournalStorage(JournalFileBackend(str(p)))


def check_tune_args(params: Sequence[ParamRange], trials: int, objective: str,
                    target: TuneTarget) -> None:
    """Refuse bad arguments before any run: objective, trial count, keys and both range ends."""
    if objective not in OBJECTIVES:
        raise ConfigError(f"--objective must be one of {list(OBJECTIVES)}, got {objective!r}")
    if not (isinstance(trials, int) and 1 <= trials <= MAX_TRIALS):
        raise ConfigError(f"--trials must be an integer 1 .. {MAX_TRIALS}, got {trials!r}")
    if not params:
        raise ConfigError("give at least one --param KEY:LOW:HIGH")
    keys = [p.key for p in params]
    if len(set(keys)) != len(keys):
        raise ConfigError(f"--param keys must differ, got {keys}")
    sc = next(iter(target.scenarios.values()))
    for p in params:
        for v in (p.low, p.high):
            value = int(v) if p.integer else v
            try:
                sc.with_overrides({p.key: value})
            except ConfigError as exc:
                raise ConfigError(f"--param {p.key}: {exc}") from None


def tune(
    target: TuneTarget,
    params: Sequence[ParamRange],
    trials: int,
    objective: str = "score",
    storage: str | FsPath | None = None,
    study_name: str | None = None,
    workers: int | None = None,
    executor: str = "local",
    scheduler: str | None = None,
    seed: int = 0,
    progress: Callable[[int, int, dict], None] | None = None,
    run_fn: str | None = None,
) -> TuneResult:
    """Run the study to ``trials`` finished trials (resuming what ``storage`` holds)."""
    import optuna

    from groundnav.experiments.execution import Task, drive, execute
    from groundnav.experiments.executors import capacity, check_executor, make_executor

    check_tune_args(params, trials, objective, target)
    check_executor(workers, executor, scheduler)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    name = study_name or f"groundnav-{target.name}-{objective}"
    study = optuna.create_study(
        storage=_storage(storage) if storage is not None else None, study_name=name,
        direction=OBJECTIVES[objective], load_if_exists=True,
        sampler=optuna.samplers.TPESampler(seed=seed),
    )
    if study.direction.name.lower() != OBJECTIVES[objective]:
        raise ConfigError(f"study {name!r} in {storage} was made to {study.direction.name.lower()};"
                          f" objective {objective!r} needs {OBJECTIVES[objective]}")
    states = optuna.trial.TrialState
    for t in study.get_trials(deepcopy=False, states=(states.RUNNING,)):  # left by an interruption
        study.tell(t.number, state=states.FAIL)
    dists = {p.key: p.distribution() for p in params}
    run_fn = run_fn or execution.DEFAULT_RUN_FN
    keys = list(target.scenarios)
    max_times = [float(target.scenarios[k].navigation.max_time) for k in keys]
    done = len(study.get_trials(deepcopy=False, states=(states.COMPLETE,)))
    todo = max(0, trials - done)
    new, completed = 0, True
    if progress is not None:
        progress(0, todo, {})
    with make_executor(workers, executor, scheduler) as ex:
        batch_size = max(1, capacity(ex) // max(1, len(keys)))
        while new < todo:
            batch = [study.ask(dists) for _ in range(min(batch_size, todo - new))]
            tasks = [Task(f"{t.number:06d}/{k}", execute,
                          (run_fn, target.scenarios[k], k, dict(t.params)))
                     for t in batch for k in keys]
            got: dict[str, Any] = {}
            completed = drive(tasks, got.__setitem__, executor=ex)
            if not completed:
                for t in batch:
                    study.tell(t, state=states.FAIL)
                break
            for t in batch:
                runs = [got[f"{t.number:06d}/{k}"] for k in keys]
                if any(r.error for r in runs):
                    t.set_user_attr("error", next(r.error for r in runs if r.error))
                    study.tell(t, state=states.FAIL)
                else:
                    value = objective_value(objective, [r.summary for r in runs],
                                            [target.t_opt[k] for k in keys], max_times)
                    t.set_user_attr("reached", sum(r.summary["outcome"] == "reached"
                                                   for r in runs))
                    study.tell(t, value)
                new += 1
                if progress is not None:
                    progress(new, todo, {"key": str(t.number)})
    return _result(study, objective, new, completed)


def _result(study: Any, objective: str, new: int, completed: bool) -> TuneResult:
    rows = []
    for t in study.get_trials(deepcopy=False):
        rows.append({"number": t.number, "state": t.state.name.lower(),
                     "value": t.value, **t.params,
                     "reached": t.user_attrs.get("reached"),
                     "error": t.user_attrs.get("error", "")})
    try:
        best = study.best_trial
        best_value, best_params = best.value, dict(best.params)
    except ValueError:  # no finished trial
        best_value, best_params = None, {}
    return TuneResult(study.study_name, study.direction.name.lower(), objective, rows,
                      best_value, best_params, new, completed)


def importances(study_name: str, storage: str | FsPath) -> dict[str, float]:
    """Parameter importances (Optuna's PED-ANOVA evaluator, no extra dependency); empty with
    fewer than two finished trials or a single parameter."""
    import optuna

    study = optuna.load_study(study_name=study_name, storage=_storage(storage))
    done = study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
    if len(done) < 2 or len(done[0].params) < 2:
        return {k: 1.0 for k in (done[0].params if done else {})}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the evaluator is marked experimental
        evaluator = optuna.importance.PedAnovaImportanceEvaluator()
        return dict(optuna.importance.get_param_importances(study, evaluator=evaluator))


def write_outputs(result: TuneResult, out: FsPath, target: TuneTarget,
                  importance: dict[str, float]) -> dict[str, str]:
    """``trials.csv``, ``trials.md``, ``best.txt`` (the ``--set`` line), ``best.yaml`` (the
    scenario with the best values, for a scenario target) and the history/importance figures."""
    from groundnav.experiments.tables import markdown_table, write_csv

    out.mkdir(parents=True, exist_ok=True)
    pcols = sorted({k for r in result.trials for k in r} - {"number", "state", "value",
                                                             "reached", "error"})
    cols = ["number", "state", "value", *pcols, "reached", "error"]
    cells = [{c: ("" if r.get(c) is None else _fmt(r[c])) for c in cols} for r in result.trials]
    files = {"trials.csv": str(write_csv(out / "trials.csv", cols, cells))}
    head = (f"# Tuning {result.study_name}\n\nobjective {result.objective} "
            f"({result.direction}); best value {result.best_value}\n\nbest: "
            f"`{result.set_line()}`\n\n")
    (out / "trials.md").write_text(head + markdown_table(cols, cells), encoding="utf-8")
    files["trials.md"] = str(out / "trials.md")
    (out / "best.txt").write_text(result.set_line() + "\n", encoding="utf-8")
    files["best.txt"] = str(out / "best.txt")
    if target.base_yaml is not None and result.best_params:
        import yaml

        sc = target.base_yaml.with_overrides(dict(result.best_params))
        data = sc.model_dump(mode="json", exclude_defaults=False)
        text = yaml.safe_dump(data, sort_keys=False, default_flow_style=None)
        (out / "best.yaml").write_text(text, encoding="utf-8")
        files["best.yaml"] = str(out / "best.yaml")
    if any(r["state"] == "complete" for r in result.trials):
        from groundnav.viz.plot import save_figure
        from groundnav.viz.tuning import plot_history, plot_importance

        files["history.png"] = str(save_figure(plot_history(result), out / "history.png"))
        if importance:
            files["importance.png"] = str(save_figure(plot_importance(importance),
                                                      out / "importance.png"))
    return files
