"""``groundnav tune``: ranges, objectives, a resumable study, outputs reproducing the best run."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

import groundnav as gn
from groundnav.cli import app
from groundnav.errors import ConfigError

optuna = pytest.importorskip("optuna", reason="the optional extra 'tune' (optuna) is missing")

from groundnav.experiments.tune import (  # noqa: E402
    barn_target,
    objective_value,
    parse_param,
    scenario_target,
    tune,
)

PARAMS = ["local_planner.to_goal_cost_gain:0.05:0.5", "local_planner.predict_time:1:4"]


@pytest.mark.parametrize(("spec", "fragment"), [
    ("local_planner.max_speed", "KEY:LOW:HIGH"),
    ("max_speed:1:2", "scenario key"),
    ("robot.max_speed:2:1", "LOW < HIGH"),
    ("robot.max_speed:0:2:log", "LOW > 0"),
    ("robot.max_speed:1:2:cube", "unknown flag"),
    ("robot.max_speed:a:2", "numbers"),
    ("navigation.waypoint_stride:1:2.5:int", "integer"),
])
def test_bad_ranges_are_refused(spec: str, fragment: str) -> None:
    with pytest.raises(ConfigError, match=fragment):
        parse_param(spec)


def test_objectives_by_hand() -> None:
    runs = [{"outcome": "reached", "time": 12.0}, {"outcome": "reached", "time": 50.0},
            {"outcome": "stuck", "time": 20.0}]
    t_opt, max_t = [10.0, 5.0, 10.0], [100.0, 100.0, 60.0]
    # scores: 10/clip(12, 20, 80) = 0.5, 5/clip(50, 10, 40) = 0.125, 0 for the failure
    assert objective_value("score", runs, t_opt, max_t) == pytest.approx((0.5 + 0.125) / 3)
    assert objective_value("time", runs, t_opt, max_t) == pytest.approx((12 + 50 + 60) / 3)
    assert objective_value("success", runs, t_opt, max_t) == pytest.approx(2 / 3)


@pytest.mark.parametrize("suffix", [".log", ".db"])
def test_study_resumes_and_its_best_reproduces(tmp_path: Path, suffix: str) -> None:
    sc = gn.get_scenario("dwa-field")
    target = scenario_target(sc)
    ranges = [parse_param(p) for p in PARAMS]
    store = tmp_path / f"study{suffix}"
    first = tune(target, ranges, 3, "time", store, workers=1)
    assert first.new_trials == 3 and len(first.trials) == 3
    again = tune(target, ranges, 5, "time", store, workers=1)
    assert again.new_trials == 2 and len(again.trials) == 5
    values = [r["value"] for r in again.trials if r["state"] == "complete"]
    assert again.best_value == min(values)
    for r in ranges:
        assert r.low <= again.best_params[r.key] <= r.high
    # the best value is the simulated time of the scenario run with the best parameters
    best = gn.run(sc.with_overrides(again.best_params))
    want = best.summary()["time"] if best.outcome == "reached" else sc.navigation.max_time
    assert again.best_value == pytest.approx(want)


def test_cli_writes_outputs_and_refuses_bad_input_first(tmp_path: Path) -> None:
    out = tmp_path / "t"
    args = ["tune", "dwa-field", "--trials", "2", "--objective", "success", "--out", str(out),
            "--workers", "1"]
    for p in PARAMS:
        args += ["--param", p]
    res = CliRunner().invoke(app, args)
    assert res.exit_code == 0, res.output
    for f in ("trials.csv", "trials.md", "best.txt", "best.yaml", "history.png",
              "study.log"):
        assert (out / f).is_file(), f
    best = gn.load_scenario(out / "best.yaml")
    line = (out / "best.txt").read_text().split()
    assert line[0] == "--set" and line[1].startswith("local_planner.")
    key, value = line[1].split("=")
    assert float(getattr(best.local_planner, key.split(".")[1])) == pytest.approx(
        float(value), rel=1e-5)
    for bad, fragment in [(["--param", "local_planner.nope:1:2"], "unknown key"),
                          (["--param", "local_planner.predict_time:1:400"], "predict_time"),
                          (["--param", PARAMS[0], "--trials", "0"], "--trials"),
                          (["--param", PARAMS[0], "--objective", "fast"], "--objective")]:
        res = CliRunner().invoke(app, ["tune", "dwa-field", "--out", str(tmp_path / "b"), *bad])
        assert res.exit_code == 2, res.output
        assert fragment in res.output and "Traceback" not in res.output
        assert not (tmp_path / "b" / "trials.csv").exists()


def test_barn_target_runs_worlds(shared_data: Path, tmp_path: Path) -> None:
    target = barn_target("0:4:2", shared_data / "barn")
    assert sorted(target.scenarios) == ["world_000", "world_002"]
    res = tune(target, [parse_param("local_planner.predict_time:1:2")], 2, "score",
               tmp_path / "s.log", workers=2)
    assert len(res.trials) == 2 and 0.0 <= res.best_value <= 0.5
