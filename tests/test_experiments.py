"""Sweeps, executors, benchmarks and their CLI commands."""

from __future__ import annotations

import csv
import json
import math
import time
import warnings
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from groundnav.errors import ConfigError
from groundnav.experiments import barn as barn_mod
from groundnav.experiments import execution
from groundnav.experiments import sweep as sweep_mod
from groundnav.experiments.barn import (
    BARN_GOAL,
    BARN_START,
    barn_dir,
    barn_scenario,
    barn_score,
    bench_barn,
    load_barn,
)
from groundnav.experiments.data import ENV_VAR, shared_data_dir
from groundnav.experiments.execution import execute
from groundnav.experiments.executors import InlineExecutor, make_executor, wait_ready
from groundnav.experiments.movingai import bench_movingai
from groundnav.experiments.sweep import plan_sweep, run_sweep
from groundnav.experiments.values import int_list, parse_values, parse_worlds
from groundnav.grid import OccupancyGrid
from groundnav.maps.movingai import scen_map, scenario_pairs
from groundnav.scenarios import get_scenario
from groundnav.sim.trace import Trace

FAKE = "_fake_runs:straight_run"
SPEED = "local_planner.max_speed"


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh))


# --------------------------------------------------------------------------- values and grid
def test_parse_values_list_and_range() -> None:
    assert parse_values("0.5,1,2,5") == [0.5, 1, 2, 5]
    assert parse_values("true, false") == [True, False]
    assert parse_values("0:1:5") == [0.0, 0.25, 0.5, 0.75, 1.0]
    assert parse_values("2:2:1") == [2.0]
    assert parse_values("0.1:0.3:3") == [0.1, 0.2, 0.3]


@pytest.mark.parametrize("text", ["", "1,,2", "1:2", "0:1:0", "0:1:2.5", "a:1:3", "0:1:2:3"])
def test_parse_values_rejects(text: str) -> None:
    with pytest.raises(ConfigError, match="values|COUNT|number"):
        parse_values(text)


def test_plan_sweep_full_grid() -> None:
    sc = get_scenario("dwa-field")
    specs = plan_sweep(sc, [SPEED, "local_planner.dt"], [[1, 2, 3], [0.1, 0.2]])
    assert [s.key for s in specs] == [f"{i:04d}" for i in range(6)]
    got = [(s.overrides["local_planner.dt"], s.overrides[SPEED]) for s in specs]
    assert got == [(0.1, 1), (0.2, 1), (0.1, 2), (0.2, 2), (0.1, 3), (0.2, 3)]
    assert all(list(s.overrides) == sorted(s.overrides) for s in specs)


def test_plan_sweep_errors() -> None:
    sc = get_scenario("dwa-field")
    with pytest.raises(ConfigError, match="unknown key"):
        plan_sweep(sc, ["local_planner.nope"], [[1]])
    with pytest.raises(ConfigError, match="one --values per --param"):
        plan_sweep(sc, [SPEED], [[1], [2]])
    with pytest.raises(ConfigError, match="empty"):
        plan_sweep(sc, [SPEED], [[]])


def test_make_executor_rejects_bad_options() -> None:
    with pytest.raises(ConfigError, match="executor must be one of"):
        with make_executor(1, "spark"):
            pass
    with pytest.raises(ConfigError, match="workers"):
        with make_executor(0):
            pass


# --------------------------------------------------------------------------- sweeps (fake runs)
def test_sweep_rows_error_row_and_files(tmp_path: Path) -> None:
    res = run_sweep("dwa-field", [SPEED], [[0.5, -1, 5]], tmp_path, workers=1, run_fn=FAKE)
    rows = _rows(tmp_path / "results.csv")
    assert [r["key"] for r in rows] == ["0000", "0001", "0002"]
    assert [r["outcome"] for r in rows] == ["reached", "error", "collision"]
    assert "max_speed" in rows[1]["error"] and "greater than 0" in rows[1]["error"]
    # straight line of 10*sqrt(2) m at 0.5 m/s in 0.1 s steps
    assert float(rows[0]["path_length"]) == pytest.approx(math.hypot(10, 10), abs=1e-4)
    assert int(rows[0]["steps"]) == math.ceil(math.hypot(10, 10) / 0.05)
    assert "plan_cost" not in rows[0]  # dwa-field has no global planner
    for name in ("results.csv", "results.md", "timings.csv", "grid.png", "overlay.png"):
        assert (tmp_path / name).is_file(), name
    assert [r["key"] for r in _rows(tmp_path / "timings.csv")] == ["0000", "0001", "0002"]
    assert res.completed and len(res.records()) == 3


def test_sweep_plan_columns_when_global_planner(tmp_path: Path) -> None:
    run_sweep("two-walls", [SPEED], [[1.0]], tmp_path, workers=1, run_fn=FAKE, figures=False)
    row = _rows(tmp_path / "results.csv")[0]
    assert float(row["plan_cost"]) == pytest.approx(float(row["path_length"]))


def test_resume_skips_done_keys(tmp_path: Path) -> None:
    run_sweep("dwa-field", [SPEED], [[0.5, 1]], tmp_path, workers=1, run_fn=FAKE, figures=False)
    res = run_sweep("dwa-field", [SPEED], [[0.5, 1, 2]], tmp_path, workers=1, resume=True,
                    run_fn="_fake_runs:failing_run", figures=False)
    assert res.skipped == 2
    assert [r["outcome"] for r in _rows(tmp_path / "results.csv")] == ["reached", "reached",
                                                                        "error"]


def test_keyboard_interrupt_keeps_finished_rows(tmp_path: Path) -> None:
    res = run_sweep("dwa-field", [SPEED], [[1, 2, 3]], tmp_path, workers=1,
                    run_fn="_fake_runs:interrupting_run", figures=False)
    assert not res.completed
    assert [r["key"] for r in _rows(tmp_path / "results.csv")] == ["0000"]


def _dask_cluster():
    distributed = pytest.importorskip("distributed")
    import logging

    return distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                    host="127.0.0.1", dashboard_address=None,
                                    silence_logs=logging.ERROR)


@pytest.mark.parametrize("run_fn", [FAKE, None], ids=["fake", "navigator"])
def test_results_identical_on_every_executor(tmp_path: Path, run_fn: str | None) -> None:
    if run_fn is None:
        pytest.importorskip("groundnav.navigation.navigator")
    params = [SPEED, "navigation.max_time"]
    values = [[0.5, 1.0, 2.0], [8.0]]
    common = dict(run_fn=run_fn, figures=False)
    scenario = get_scenario("dwa-field").with_overrides(
        {"local_planner.yaw_rate_resolution_deg": 2.0})
    run_sweep(scenario, params, values, tmp_path / "w1", workers=1, **common)
    run_sweep(scenario, params, values, tmp_path / "w2", workers=2, **common)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        cluster = _dask_cluster()
    try:
        run_sweep(scenario, params, values, tmp_path / "dask", executor="dask",
                  scheduler=cluster.scheduler_address, **common)
    finally:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            cluster.close()
    ref = (tmp_path / "w1" / "results.csv").read_bytes()
    assert (tmp_path / "w2" / "results.csv").read_bytes() == ref
    assert (tmp_path / "dask" / "results.csv").read_bytes() == ref
    assert len(_rows(tmp_path / "w1" / "results.csv")) == 3


def test_open_pool_is_reused_and_left_open(tmp_path: Path) -> None:
    params, values = [SPEED], [[0.5, 1.0, 2.0, 5.0]]
    run_sweep("dwa-field", params, values, tmp_path / "w1", workers=1, run_fn=FAKE, figures=False)
    ref = (tmp_path / "w1" / "results.csv").read_bytes()
    t0 = time.time()
    with make_executor(2) as pool:
        assert t0 <= wait_ready(pool) <= time.time()
        for name in ("a", "b"):
            run_sweep("dwa-field", params, values, tmp_path / name, executor=pool, run_fn=FAKE,
                      figures=False)
            assert (tmp_path / name / "results.csv").read_bytes() == ref
        assert pool.submit(abs, -3).result() == 3  # run_sweep did not shut the pool down
        with pytest.raises(ConfigError, match="needs --executor dask"):
            with make_executor(executor=pool, scheduler="tcp://127.0.0.1:1"):
                pass
    inline = InlineExecutor()
    with make_executor(executor=inline) as ex:
        assert ex is inline


def test_slim_keeps_what_save_writes(tmp_path: Path) -> None:
    res = execute(FAKE, get_scenario("two-walls"), "0000", {SPEED: 1.0})
    assert res.error == "" and res.summary["outcome"] == "reached"
    tr = res.trace
    tr.predicted, tr.subgoal_queue = [np.zeros((30, 3))] * 3, [np.zeros((2, 2))] * 3
    tr.samples, tr.step_ms = [None] * 3, np.ones(3)
    tr.grid = OccupancyGrid(np.zeros((3, 3), dtype=bool))
    tr.save(tmp_path / "full.npz")
    execution.slim(tr)
    assert tr.predicted == [] and tr.samples == [] and tr.subgoal_queue == []
    assert tr.grid is None and tr.step_ms.size == 0
    tr.save(tmp_path / "slim.npz")
    full, slimmed = Trace.load(tmp_path / "full.npz"), Trace.load(tmp_path / "slim.npz")
    assert np.array_equal(full.poses, slimmed.poses) and full.summary() == slimmed.summary()


def test_all_dwa_sweep_subset(tmp_path: Path) -> None:
    index, results = sweep_mod.all_dwa_sweep("dwa-field", tmp_path, workers=1, run_fn=FAKE,
                                             figures=False, only=["max_speed", "dt"])
    assert set(results) == {"max_speed", "dt"}
    text = index.read_text()
    assert "[max_speed](max_speed/results.md)" in text and "[dt](dt/results.md)" in text
    speeds = [r["robot.max_speed"] for r in _rows(tmp_path / "max_speed" / "results.csv")]
    assert speeds == ["0.5", "1", "2"]  # 0.5x, 1x, 2x the scenario's 1 m/s
    with pytest.raises(ConfigError, match="unknown DWA parameter"):
        sweep_mod.all_dwa_sweep("dwa-field", tmp_path, only=["wobble"])


# --------------------------------------------------------------------------- CLI
def test_cli_sweep(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from groundnav.cli import app

    monkeypatch.setattr(execution, "DEFAULT_RUN_FN", FAKE)
    out = tmp_path / "sw"
    r = CliRunner().invoke(app, ["sweep", "dwa-field", "--param", SPEED, "--values", "0.5:1:2",
                                 "--workers", "1", "--out", str(out), "--json"])
    assert r.exit_code == 0, r.output
    data = json.loads(r.stdout)
    assert [row[SPEED] for row in data["rows"]] == [0.5, 1]
    assert (out / "results.csv").is_file() and (out / "grid.png").is_file()

    r = CliRunner().invoke(app, ["sweep", "dwa-field", "--param", SPEED, "--values", "1:2",
                                 "--out", str(out)])
    assert r.exit_code == 2
    assert "START:STOP:COUNT" in r.stderr and "Traceback" not in r.output

    r = CliRunner().invoke(app, ["sweep", "dwa-field", "--param", SPEED, "--values", "1",
                                 "--executor", "spark", "--out", str(out)])
    assert r.exit_code == 2 and "local, dask" in r.stderr


def test_cli_sweep_navigator(tmp_path: Path) -> None:
    pytest.importorskip("groundnav.navigation.navigator")
    from groundnav.cli import app

    out = tmp_path / "nav"
    r = CliRunner().invoke(app, ["sweep", "dwa-field", "--param", "local_planner.predict_time",
                                 "--values", "1.5,3", "--param",
                                 "local_planner.yaw_rate_resolution_deg", "--values", "2",
                                 "--workers", "1", "--out", str(out)])
    assert r.exit_code == 0, r.output
    rows = _rows(out / "results.csv")
    assert [r["outcome"] for r in rows] == ["reached", "reached"]
    # the goal is reached within its tolerance, so the robot drove at least that far
    assert all(float(r["path_length"]) >= math.hypot(10, 10) - 1.0 for r in rows)
    assert (out / "overlay.png").is_file()


# --------------------------------------------------------------------------- MovingAI
def test_bench_movingai_matches_optimal(shared_data: Path, tmp_path: Path) -> None:
    m = shared_data / "movingai" / "random" / "random-100-33.map"
    if not m.exists():
        pytest.skip(f"{m} not found")
    res = bench_movingai([m], [("astar", 1.0)], sample=25, out=tmp_path)
    assert len(res["rows"]) == 25
    for row in res["rows"]:
        assert row["error"] == ""
        assert row["ratio"] == pytest.approx(1.0, abs=1e-2)
    assert res["total"][0]["queries"] == 25
    for name in ("movingai.csv", "movingai_summary.csv", "movingai.md", "movingai.png"):
        assert (tmp_path / name).is_file(), name


def test_bench_movingai_mapf_scen(shared_data: Path, tmp_path: Path) -> None:
    folder = shared_data / "movingai" / "mapf"
    scen = folder / "random-32-32-20-random-1.scen"
    if not scen.exists() or not (folder / "random-32-32-20.map").exists():
        pytest.skip(f"{scen} or its map not found")
    pairs = [(folder / "random-32-32-20.map", scen)]
    assert scenario_pairs([scen]) == pairs
    assert scenario_pairs([folder]) == pairs
    assert scenario_pairs([folder / "random-32-32-20.map"]) == pairs
    calls: list[tuple[int, int]] = []
    res = bench_movingai([scen], [("astar", 1.0)], sample=20,
                         progress=lambda done, total, row: calls.append((done, total)))
    assert calls[0] == (0, 20) and calls[-1] == (20, 20) and len(calls) == 21
    assert len(res["rows"]) == 20 and res["rows"][0]["map"] == "random-32-32-20-random-1"
    for row in res["rows"]:
        assert row["error"] == ""
        assert row["ratio"] == pytest.approx(1.0, abs=1e-2)


def test_movingai_scen_resolution(tmp_path: Path) -> None:
    (tmp_path / "m").mkdir()
    grid = "type octile\nheight 2\nwidth 3\nmap\n...\n.@.\n"
    (tmp_path / "m" / "tiny.map").write_text(grid)
    row = "0\t{}\t3\t2\t0\t0\t2\t0\t2.00000000\n"
    (tmp_path / "m" / "tiny-even-1.scen").write_text("version 1\n" + row.format("tiny.map"))
    (tmp_path / "m" / "other.scen").write_text("version 1\n" + row.format("maps/tiny.map"))
    (tmp_path / "lost.scen").write_text("version 1\n" + row.format("nowhere.map"))
    assert scen_map(tmp_path / "m" / "tiny-even-1.scen") == tmp_path / "m" / "tiny.map"
    assert scen_map(tmp_path / "m" / "other.scen") == tmp_path / "m" / "tiny.map"
    assert [s.name for _, s in scenario_pairs([tmp_path])] == ["other.scen", "tiny-even-1.scen"]
    with pytest.raises(ConfigError, match="nowhere.map"):
        scenario_pairs([tmp_path / "lost.scen"])
    res = bench_movingai([tmp_path / "m"], [("astar", 1.0)])
    assert [r["ratio"] for r in res["rows"]] == pytest.approx([1.0, 1.0])


def test_bench_movingai_bad_path(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="MovingAI"):
        bench_movingai([tmp_path / "nothing.txt"])


def test_cli_bench_movingai(shared_data: Path, tmp_path: Path) -> None:
    from groundnav.cli import app

    m = shared_data / "movingai" / "random" / "random-100-33.map"
    if not m.exists():
        pytest.skip(f"{m} not found")
    r = CliRunner().invoke(app, ["bench", "movingai", str(m), "--planner", "astar:2",
                                 "--sample", "5", "--out", str(tmp_path), "--json"])
    assert r.exit_code == 0, r.output
    total = json.loads(r.stdout)["total"][0]
    assert total["planner"] == "astar:2" and 1.0 - 1e-2 <= total["max_ratio"] <= 2.0
    r = CliRunner().invoke(app, ["bench", "movingai", str(m), "--planner", "bfs"])
    assert r.exit_code == 2 and "planner spec" in r.stderr


# --------------------------------------------------------------------------- BARN
def test_parse_worlds() -> None:
    assert list(parse_worlds("0:10:2")) == [0, 2, 4, 6, 8]
    assert list(parse_worlds("4")) == [4]
    with pytest.raises(ConfigError, match="START:STOP"):
        parse_worlds("a:b")


def test_barn_score() -> None:
    assert barn_score(True, 1.0, 5.0) == pytest.approx(0.5)  # clipped to 2 t_opt
    assert barn_score(True, 100.0, 5.0) == pytest.approx(1 / 8)  # clipped to 8 t_opt
    assert barn_score(True, 20.0, 5.0) == pytest.approx(0.25)
    assert barn_score(False, 20.0, 5.0) == 0.0


def test_barn_scenario_matches_data(shared_data: Path) -> None:
    barn = shared_data / "barn"
    if not list(barn.glob("barn_cylinders*.npz")):
        pytest.skip("BARN data not found")
    with np.load(barn / "barn_cylinders_even.npz") as z:
        truth = np.asarray(z["world_0"], dtype=float)
    cylinders, t_opt = load_barn(barn)
    sc = barn_scenario(0, cylinders[0])
    assert sc.start == pytest.approx((-2.25, 3.0, math.pi / 2)) and sc.start == BARN_START
    assert sc.goal == pytest.approx(BARN_GOAL) and sc.goal == (-2.25, 13.0)
    assert len(sc.unknown_obstacles) == len(truth)
    assert np.allclose(np.asarray(sc.unknown_obstacles), truth)
    assert sc.map.obstacles == [] and sc.map.obstacle_radius == 0.075
    xmin, xmax, ymin, ymax = sc.map.bounds
    assert xmin < truth[:, 0].min() and xmax > truth[:, 0].max()
    assert ymin < truth[:, 1].min() and ymax > 13.0
    assert t_opt[0] == pytest.approx(6.7961)
    rect = barn_scenario(0, cylinders[0], robot="rectangle")
    assert (rect.robot.length, rect.robot.width) == (0.51, 0.43)


def _box_clearance(poses: np.ndarray, length: float, width: float, centres: np.ndarray,
                   radius: float) -> float:
    """Brute force: min over poses and cylinders of the rectangle-to-cylinder gap (m)."""
    rel = centres[None, :, :] - poses[:, None, :2]
    c, s = np.cos(poses[:, 2])[:, None], np.sin(poses[:, 2])[:, None]
    lx, ly = c * rel[..., 0] + s * rel[..., 1], -s * rel[..., 0] + c * rel[..., 1]
    dx = np.maximum(np.abs(lx) - length / 2, 0.0)
    dy = np.maximum(np.abs(ly) - width / 2, 0.0)
    return float((np.hypot(dx, dy) - radius).min())


@pytest.mark.slow
@pytest.mark.parametrize("world", [58, 176, 286])
def test_barn_rectangle_passes_the_worlds_where_it_could_not_turn(shared_data: Path,
                                                                    world: int) -> None:
    # with shortest-path plans the rectangle was led into gaps it could not turn in: stuck in
    # 58 and 286, timed out in 176 (issue 10); the BARN defaults plan with graded costs
    import groundnav as gn

    barn = shared_data / "barn"
    if not list(barn.glob("barn_cylinders*.npz")):
        pytest.skip("BARN data not found")
    cylinders, _ = load_barn(barn)
    trace = gn.run(barn_scenario(world, cylinders[world], robot="rectangle"))
    assert trace.outcome.value == "reached", trace.reason
    assert np.hypot(*(trace.poses[-1, :2] - np.asarray(BARN_GOAL))) <= 1.0
    assert _box_clearance(trace.poses, 0.51, 0.43, np.asarray(cylinders[world]), 0.075) > 0


def test_bench_barn_totals_with_fake_runs(shared_data: Path, tmp_path: Path) -> None:
    barn = shared_data / "barn"
    if not list(barn.glob("barn_cylinders*.npz")):
        pytest.skip("BARN data not found")
    res = bench_barn("0:4:2", barn, workers=1, out=tmp_path, run_fn=FAKE)
    assert res.worlds == 2 and res.successes == 2 and res.collisions == 0
    # the fake drives 10 m straight at 2 m/s: 5 s < 2 t_opt, so each score is exactly 0.5
    assert [w.score for w in res.per_world] == pytest.approx([0.5, 0.5])
    assert res.mean_score == pytest.approx(0.5)
    for name in ("barn.csv", "barn.md", "barn.png"):
        assert (tmp_path / name).is_file(), name


def test_int_list() -> None:
    assert int_list([1, 3]) == "1, 3"
    assert int_list(range(0, 300, 2)) == "0, 2, ..., 298"
    assert int_list([0, 1, 2, 4, 8, 16, 32, 64]) == "0, 1, 2, 4, 8, ..., 64"


def test_cli_bench_barn_errors_and_note(shared_data: Path, tmp_path: Path,
                                         monkeypatch: pytest.MonkeyPatch) -> None:
    from groundnav.cli import app

    barn = shared_data / "barn"
    if not list(barn.glob("barn_cylinders*.npz")):
        pytest.skip("BARN data not found")
    out = ["--out", str(tmp_path / "o")]
    for args in (["--worlds", "abc", "--data", str(barn)],
                 ["--sensor-range", "-1", "--data", str(barn)], ["--data", str(tmp_path)]):
        r = CliRunner().invoke(app, ["bench", "barn", *args, *out])
        assert r.exit_code == 2, r.output
        assert r.stderr.count("\n") == 1 and r.stderr.startswith("error:"), r.stderr
    real = barn_mod.bench_barn
    monkeypatch.setattr(barn_mod, "bench_barn",
                        lambda *a, **k: real(*a, **{**k, "run_fn": FAKE}))
    r = CliRunner().invoke(app, ["bench", "barn", "--worlds", "1:4", "--data", str(barn),
                                 "--workers", "1", *out, "--json"])
    assert r.exit_code == 0, r.output
    assert "note: worlds 1, 3 are not in the data" in r.stderr
    data = json.loads(r.stdout)
    assert data["worlds"] == 1
    assert list(data) == ["worlds", "successes", "collisions", "timeouts", "success_rate",
                          "mean_score", "mean_step_ms", "robot", "objective", "completed",
                          "per_world", "files"]
    assert list(data["per_world"][0]) == ["world", "outcome", "success", "collision", "timeout",
                                          "time", "t_opt", "score", "reason"]
    assert data["per_world"][0]["world"] == 2 and data["per_world"][0]["success"] is True


def test_cli_bench_barn_without_data_says_how_to_point_at_it(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from groundnav.cli import app

    monkeypatch.setattr(barn_mod, "shared_data_dir", lambda arg=None: None)
    monkeypatch.delenv(ENV_VAR, raising=False)
    r = CliRunner().invoke(app, ["bench", "barn", "--out", str(tmp_path / "o")])
    assert r.exit_code == 2, r.output
    assert r.stderr.count("\n") == 1 and r.stderr.startswith("error: no BARN data found")
    assert "--data DIR" in r.stderr and f"set {ENV_VAR}" in r.stderr
    monkeypatch.undo()
    monkeypatch.setenv(ENV_VAR, str(tmp_path / "empty"))
    r = CliRunner().invoke(app, ["bench", "barn", "--out", str(tmp_path / "o")])
    assert r.exit_code == 2, r.output
    assert r.stderr.count("\n") == 1 and str(tmp_path / "empty") in r.stderr
    assert f"from {ENV_VAR}" in r.stderr and "--data DIR" in r.stderr
    assert not (tmp_path / "o").exists()


def test_barn_dir_takes_the_barn_folder_or_the_shared_folder(shared_data: Path,
                                                              tmp_path: Path) -> None:
    barn = shared_data / "barn"
    if not list(barn.glob("barn_cylinders*.npz")):
        pytest.skip("BARN data not found")
    assert barn_dir(barn) == barn
    assert barn_dir(shared_data) == barn
    with pytest.raises(ConfigError, match="--data"):
        barn_dir(tmp_path)


def test_shared_data_dir_lookup_order(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    checkout = tmp_path / "work" / "groundnav"
    (checkout / "src" / "groundnav").mkdir(parents=True)
    (checkout / "pyproject.toml").write_text('[project]\nname = "groundnav"\n')
    (checkout / "docs").mkdir()
    data = tmp_path / "work" / "shared" / "data"
    data.mkdir(parents=True)
    monkeypatch.setenv(ENV_VAR, str(tmp_path / "from-env"))
    monkeypatch.chdir(checkout / "docs")
    assert shared_data_dir(tmp_path / "given") == tmp_path / "given"  # 1. the argument
    assert shared_data_dir() == tmp_path / "from-env"  # 2. the environment variable
    monkeypatch.setenv(ENV_VAR, "")
    assert shared_data_dir() == data.resolve()  # 3. beside the checkout holding the cwd
    data.rmdir()
    here = shared_data_dir()  # then beside the checkout groundnav was imported from, if any
    assert here is None or (here != data.resolve() and here.is_dir())
    (checkout / "pyproject.toml").write_text('[project]\nname = "other"\n')
    data.mkdir()
    assert shared_data_dir() != data.resolve()  # not a groundnav checkout


def test_default_out_dir_keeps_param_as_written() -> None:
    assert str(sweep_mod.default_out_dir("dwa-field", [SPEED])) == (
        "sweep-dwa-field-local_planner.max_speed")
    assert str(sweep_mod.default_out_dir("dir/my.yaml", [SPEED, "robot.radius"])) == (
        "sweep-my-local_planner.max_speed+robot.radius")


def test_cli_tables_are_not_truncated(monkeypatch: pytest.MonkeyPatch,
                                      capsys: pytest.CaptureFixture[str]) -> None:
    from groundnav.cli.common import print_table

    monkeypatch.setenv("COLUMNS", "40")
    cols = [f"column_{i}" for i in range(8)]
    print_table(cols, [{c: f"{1234.56789 * (i + 1):.4f}" for i, c in enumerate(cols)}])
    out = capsys.readouterr().out
    assert "…" not in out
    assert all(c in out for c in cols) and "9876.5431" in out


# --------------------------------------------------------------------------- reliability
def test_ctrl_c_stops_a_pooled_sweep_at_once_and_resume_finishes_it(tmp_path: Path) -> None:
    """SIGINT to the whole process group (as a terminal's Ctrl-C) after the first result: the
    sweep stops within 5 s with exit code 130 and one line, keeping the finished rows."""
    import os
    import signal
    import subprocess
    import sys

    src = Path(__file__).resolve().parents[1] / "src"
    env = {**os.environ, "PYTHONPATH": str(src)}
    out = tmp_path / "sw"
    cmd = [sys.executable, "-m", "groundnav", "sweep", "dwa-field", "--param",
           "robot.max_speed", "--values", "0.6:1.4:6", "--workers", "2", "--out", str(out),
           "--json"]
    # a shell's background job (nohup ... &) ignores SIGINT, and an ignored signal stays
    # ignored across exec, so the sweep would never see the Ctrl-C: start it with the default
    # disposition (a Python handler is reset to the default on exec)
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env,
                                start_new_session=True, text=True)
    finally:
        signal.signal(signal.SIGINT, previous)
    try:
        results = out / "results.csv"
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and proc.poll() is None:
            if results.exists() and len(results.read_text().splitlines()) >= 2:
                break
            time.sleep(0.02)
        assert proc.poll() is None, proc.communicate()
        os.killpg(proc.pid, signal.SIGINT)
        signalled = time.monotonic()
        stdout, stderr = proc.communicate(timeout=30)
        stopped_after = time.monotonic() - signalled
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
    assert proc.returncode == 130, stderr
    assert stopped_after < 5.0, stopped_after
    lines = stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("interrupted: "), stderr
    assert "of 6 runs kept" in lines[0]
    kept = _rows(out / "results.csv")
    assert 1 <= len(kept) < 6 and all(r["outcome"] != "error" for r in kept)
    res = run_sweep("dwa-field", ["robot.max_speed"], [parse_values("0.6:1.4:6")], out,
                    workers=1, resume=True, run_fn=FAKE, figures=False)
    assert res.completed and res.skipped == len(kept) and len(res.rows) == 6


def test_drive_stops_a_pool_without_waiting_for_running_tasks() -> None:
    """A KeyboardInterrupt while tasks sleep 30 s: drive returns False at once."""
    calls = []

    def on_result(key: str, value: object) -> None:
        calls.append(key)
        raise KeyboardInterrupt  # as if Ctrl-C arrived right after the first result

    tasks = [execution.Task("0000", time.sleep, (0.0,))] + [
        execution.Task(f"{i:04d}", time.sleep, (30.0,)) for i in range(1, 4)]
    t0 = time.monotonic()
    assert execution.drive(tasks, on_result, workers=2) is False
    assert time.monotonic() - t0 < 20.0  # the sleeping workers were terminated, not awaited
    assert calls == ["0000"]


def test_executor_options_are_checked_before_progress(tmp_path: Path) -> None:
    calls: list = []
    for kw, needle in (({"workers": 0}, "workers"), ({"executor": "mpi"}, "executor"),
                       ({"scheduler": "tcp://h:1"}, "--scheduler")):
        with pytest.raises(ConfigError, match=needle):
            run_sweep("dwa-field", [SPEED], [[1.0]], tmp_path / "o", run_fn=FAKE,
                      progress=lambda *a: calls.append(a), **kw)
    assert calls == [] and not (tmp_path / "o").exists()


def test_movingai_files_are_checked_before_progress(tmp_path: Path) -> None:
    (tmp_path / "a.map").write_text("type octile\nheight 2\nwidth 3\nmap\n...\n...\n")
    (tmp_path / "a.map.scen").write_text("version 1\n0\ta.map\t3\t2\t0\t0\t2\t0\t2.0\n")
    (tmp_path / "b.map").write_text("type octile\nheight 2\nwidth 2\nmap\n..\n..\n")
    (tmp_path / "b.map.scen").write_text("version 1\n0\tb.map\t3\t2\t0\t0\t2\t0\t2.0\n")
    calls: list = []
    with pytest.raises(ConfigError, match="3 x 2 map"):
        bench_movingai([tmp_path / "a.map", tmp_path / "b.map"],
                       progress=lambda *a: calls.append(a))
    assert calls == []


def test_bench_barn_overrides_are_checked_before_progress(shared_data: Path) -> None:
    barn = shared_data / "barn"
    if not list(barn.glob("barn_cylinders*.npz")):
        pytest.skip("BARN data not found")
    calls: list = []
    for over, kw in (({"robot.max_speed": -1.0}, {}), ({"robot.nope": 1}, {}),
                     ({}, {"workers": 0})):
        with pytest.raises(ConfigError):
            bench_barn("0:4:2", barn, overrides=over, run_fn=FAKE,
                       progress=lambda *a: calls.append(a), **kw)
    assert calls == []


def test_compare_planners_times_the_shared_preparation_apart() -> None:
    from groundnav.experiments.planning import compare_planners, scenario_problem

    problem = scenario_problem(get_scenario("two-walls"))
    res = compare_planners(problem, [("astar", 1.0), ("dijkstra", 0.0)])
    assert res.prep_ms > 0
    # the inflated grid the planners searched is the grid's memoised one, built in preparation
    assert res.inflated is problem.grid.inflated(problem.robot_radius)
    rows = res.rows()
    assert rows[0]["cost"] == pytest.approx(rows[1]["cost"])
    pts = res.paths[0].points
    assert rows[0]["length"] == pytest.approx(float(np.hypot(*np.diff(pts, axis=0).T).sum()),
                                              abs=1e-5)


@pytest.mark.slow
def test_demo_reports_each_step_of_each_part(tmp_path: Path) -> None:
    from groundnav.cli import app
    from groundnav.experiments.demo import PARTS, run_demo

    calls: list[tuple] = []
    index = run_demo(tmp_path / "lib", parts=[1], progress=lambda *a: calls.append(a))
    assert {c[:3] for c in calls} == {(1, len(PARTS), PARTS[0])}
    doing = [c[3] for c in calls]
    assert doing[0].startswith("planning") and doing[-1] == "" and "" not in doing[:-1]
    assert any("two-walls-astar-search.gif" in d for d in doing)
    assert "## 1. Grid planning" in index.read_text()
    assert (tmp_path / "lib" / "two-walls-astar-search.gif").stat().st_size > 0
    with pytest.raises(ConfigError, match="parts"):
        run_demo(tmp_path / "x", parts=[5])
    r = CliRunner().invoke(app, ["demo", "--part", "1", "--out", str(tmp_path / "cli")])
    assert r.exit_code == 0, r.output
    lines = r.stdout.splitlines()
    assert lines[0] == f"[1/4] {PARTS[0]}: planning with 4 planners"
    assert lines[-2].startswith(f"[1/4] {PARTS[0]}: done in ")
    assert lines[-1].startswith(f"wrote {tmp_path / 'cli' / 'index.md'}")
