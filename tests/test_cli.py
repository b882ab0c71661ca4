"""The typer app in-process: outputs, files, and clean exit-code-2 errors for bad input."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from groundnav.cli import app

runner = CliRunner()


def invoke(*args: str):
    return runner.invoke(app, list(args))


def test_plan_json_shape_and_endpoints() -> None:
    r = invoke("plan", "two-walls", "--json")
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert set(d) == {"planner", "weight", "cost", "length", "expanded", "points"}
    pts = np.asarray(d["points"])
    np.testing.assert_allclose(pts[0], [-5, -5])
    np.testing.assert_allclose(pts[-1], [50, 50])
    steps = np.hypot(*np.diff(pts[1:-1], axis=0).T)
    assert np.all((np.isclose(steps, 2.0)) | np.isclose(steps, 2.0 * math.sqrt(2)))


def test_plan_json_length_is_the_polyline_of_the_printed_points() -> None:
    # two-walls' start (-5, -5) lies 1.414 m from its cell centre (-4, -4) on the 2 m grid, so
    # the search cost (between cell centres) and the length of the printed points differ.
    d = json.loads(invoke("plan", "two-walls", "--json").stdout)
    pts = np.asarray(d["points"])
    assert d["length"] == pytest.approx(float(np.hypot(*np.diff(pts, axis=0).T).sum()), abs=1e-5)
    assert d["length"] - d["cost"] == pytest.approx(math.sqrt(2), abs=1e-5)
    text = invoke("plan", "two-walls").stdout
    assert f"cost {d['cost']:.4f} m" in text and f"length {d['length']:.4f} m" in text


def test_compare_reports_the_shared_preparation_apart(tmp_path: Path) -> None:
    r = invoke("plan", "two-walls", "--compare", "dijkstra", "astar:1", "--json")
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert set(d) == {"prep_ms", "planners"} and d["prep_ms"] >= 0
    assert [p["planner"] for p in d["planners"]] == ["dijkstra", "astar w=1"]
    assert d["planners"][0]["cost"] == pytest.approx(d["planners"][1]["cost"])
    assert "shared preparation" in invoke("plan", "two-walls", "--compare", "astar:1").stdout


def test_plan_weights_order_costs() -> None:
    costs = {}
    for spec in (["--planner", "dijkstra"], ["--planner", "astar", "--weight", "1"],
                 ["--planner", "astar", "--weight", "3"]):
        r = invoke("plan", "two-walls", "--json", *spec)
        assert r.exit_code == 0, r.output
        d = json.loads(r.stdout)
        costs[(d["planner"], d["weight"])] = (d["cost"], d["expanded"])
    dij, a1, a3 = costs[("dijkstra", 0.0)], costs[("astar", 1.0)], costs[("astar", 3.0)]
    assert a1[0] == pytest.approx(dij[0])
    assert a1[1] <= dij[1]
    assert dij[0] <= a3[0] <= 3 * dij[0]


def test_print_path_matches_json() -> None:
    r1 = invoke("plan", "two-walls", "--print-path", "--start", "0", "0", "--goal", "10", "50")
    r2 = invoke("plan", "two-walls", "--json", "--start", "0", "0", "--goal", "10", "50")
    assert r1.exit_code == 0 and r2.exit_code == 0, r1.output + r2.output
    printed = np.loadtxt(r1.stdout.splitlines())
    np.testing.assert_allclose(printed, json.loads(r2.stdout)["points"], atol=1e-5)


def test_plan_extra_obstacle_changes_path() -> None:
    base = json.loads(invoke("plan", "two-walls", "--json").stdout)
    mid = base["points"][len(base["points"]) // 2]
    r = invoke("plan", "two-walls", "--json", "--obstacle", str(mid[0]), str(mid[1]))
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert d["cost"] >= base["cost"]
    assert mid not in d["points"]


def test_obstacle_option_forms_agree() -> None:
    a = invoke("plan", "two-walls", "--json", "--obstacle", "-3", "-1", "--obstacle", "0,1")
    b = invoke("plan", "two-walls", "--json", "--obstacle", "-3,-1", "--obstacle", "0", "1")
    assert a.exit_code == 0 and b.exit_code == 0, a.output + b.output
    assert json.loads(a.stdout) == json.loads(b.stdout)


def test_compare_table_and_plot(tmp_path: Path) -> None:
    out = tmp_path / "cmp.png"
    r = invoke("plan", "two-walls", "--compare", "dijkstra", "astar:1", "astar:3",
               "--plot", str(out))
    assert r.exit_code == 0, r.output
    assert "dijkstra" in r.stdout and "astar w=3" in r.stdout
    assert out.stat().st_size > 0


def test_plan_plot_and_animation(tmp_path: Path) -> None:
    png, gif = tmp_path / "p.png", tmp_path / "s.gif"
    r = invoke("plan", "two-walls", "--plot", str(png), "--animate", str(gif))
    assert r.exit_code == 0, r.output
    assert png.stat().st_size > 0 and gif.stat().st_size > 0


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--start", "-50", "0"], "outside the map"),
        (["--goal", "20", "10"], "inside an obstacle"),
        (["--resolution", "-1"], "--resolution"),
        (["--resolution", "nan"], "--resolution"),
        (["--robot-radius", "-1"], "--robot-radius"),
        (["--weight", "-2"], "--weight"),
        (["--planner", "bfs"], "--planner"),
        (["--map", "/no/such/map.yaml", "--start", "0", "0", "--goal", "1", "1"], "no/such"),
        (["--compare", "astar:x"], "astar:x"),
        (["--obstacle", "1,2,3"], "--obstacle"),
    ],
)
def test_plan_bad_input_exits_2_with_one_clear_line(args: list[str], needle: str) -> None:
    r = invoke("plan", "two-walls", *args)
    assert r.exit_code == 2, r.output
    assert needle in r.stderr
    assert "Traceback" not in r.output
    assert r.stdout == ""


def test_plan_map_obstacle_far_outside_is_refused_in_metres(tmp_path: Path) -> None:
    m = tmp_path / "open.map"
    m.write_text("type octile\nheight 3\nwidth 4\nmap\n....\n....\n....\n")
    for x, y in (("1e308", "1e308"), ("4", "1"), ("-0.01", "1")):
        r = invoke("plan", "--map", str(m), "--start", "0.5", "0.5", "--goal", "3.5", "2.5",
                   "--obstacle", x, y)
        assert r.exit_code == 2, r.output
        assert "is outside the map x [0, 4], y [0, 3]" in one_error_line(r)


def test_plan_unreachable_goal(tmp_path: Path) -> None:
    m = tmp_path / "box.map"
    m.write_text("type octile\nheight 5\nwidth 5\nmap\n.....\n.@@@.\n.@.@.\n.@@@.\n.....\n")
    r = invoke("plan", "--map", str(m), "--start", "0.5", "0.5", "--goal", "2.5", "2.5")
    assert r.exit_code == 2
    assert "no path" in r.stderr


def test_plan_on_movingai_map(tmp_path: Path) -> None:
    m = tmp_path / "s.map"
    m.write_text("type octile\nheight 3\nwidth 4\nmap\n....\n.@@.\n....\n")
    r = invoke("plan", "--map", str(m), "--start", "0.5", "1.5", "--goal", "3.5", "1.5", "--json")
    assert r.exit_code == 0, r.output
    # around the 2-cell block: every diagonal past it would cut a corner of the block, so the
    # path is down, three steps along the bottom row, and up: 5 straight steps
    d = json.loads(r.stdout)
    assert d["cost"] == pytest.approx(5.0)
    r = invoke("plan", "--map", str(m), "--start", "0.5", "1.5", "--goal", "3.5", "1.5", "--json",
               "--corner-cutting")
    assert json.loads(r.stdout)["cost"] == pytest.approx(2 * math.sqrt(2) + 1.0)


def test_scenarios_lists_builtins() -> None:
    r = invoke("scenarios")
    assert r.exit_code == 0
    for n in ("two-walls", "dwa-field", "subgoal-12x12"):
        assert n in r.stdout


def test_scenarios_listing_agrees_with_the_validated_scenarios() -> None:
    from groundnav.scenarios import builtin_names, get_scenario

    expected = [f"{n}: {' '.join(get_scenario(n).description.split())}" for n in builtin_names()]
    assert invoke("scenarios").stdout.splitlines() == expected


def test_run_json_summary() -> None:
    r = invoke("run", "subgoal-12x12", "--json")
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    for k in ("outcome", "time", "steps", "path_length", "min_clearance", "collisions",
              "mean_step_ms", "replans", "recoveries", "subgoals_reached", "sensed_unknown",
              "max_path_deviation"):
        assert k in d
    assert d["outcome"] == "reached"


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--set", "local_planner.max_speed=-1"], "max_speed"),
        (["--set", "local_planner.nope=1"], "local_planner.nope"),
        (["--set", "novalue"], "KEY=VALUE"),
        (["--goal", "1", "1"], "equals the start"),
        (["--set", "local_planner.v_resolution=nan"], "v_resolution"),
        (["--set", "local_planner.max_yaw_rate=abc"], "'local_planner.max_yaw_rate=abc'"),
        (["--set", "local_planner.max_yaw_rate=[1, 2]"], "not a valid value"),
    ],
)
def test_run_bad_input_exits_2(args: list[str], needle: str) -> None:
    r = invoke("run", "subgoal-12x12", *args)
    assert r.exit_code == 2, r.output
    assert needle in one_error_line(r)


def test_run_plot_and_animation(tmp_path: Path) -> None:
    png, gif = tmp_path / "run.png", tmp_path / "run.gif"
    r = invoke("run", "subgoal-12x12", "--set", "navigation.max_time=5", "--plot", str(png),
               "--animate", str(gif))
    assert r.exit_code == 0, r.output
    assert png.stat().st_size > 0 and gif.stat().st_size > 0


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["run", "dwa-field", "--plot", "x.xyz"], "--plot"),
        (["run", "dwa-field", "--animate", "x.avi"], "--animate"),
        (["run", "dwa-field", "--save-trace", "x.txt"], "--save-trace"),
        (["plan", "two-walls", "--plot", "x.doc"], "--plot"),
    ],
)
def test_bad_output_suffix_is_refused_before_running(args: list[str], needle: str) -> None:
    r = invoke(*args)
    assert r.exit_code == 2
    assert needle in r.stderr
    assert r.stdout == ""


def test_start_inside_obstacle_run_reports_collision() -> None:
    r = invoke("run", "subgoal-12x12", "--start", "5.2", "5.2", "0", "--json")
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert d["outcome"] == "collision" and d["steps"] == 0


def test_json_stays_strict_without_obstacles(tmp_path: Path) -> None:
    f = tmp_path / "open.yaml"
    f.write_text("start: [1, 1, 0]\ngoal: [5, 5]\n")
    r = invoke("run", str(f), "--json")
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout, parse_constant=lambda c: pytest.fail(f"non-JSON constant {c}"))
    assert d["outcome"] == "reached" and d["min_clearance"] is None


def test_inflation_note_goes_to_stderr_with_json() -> None:
    r = invoke("plan", "two-walls", "--robot-radius", "3", "--start", "18", "2", "--json")
    assert r.exit_code == 0, r.output
    json.loads(r.stdout)
    assert "inside the inflation radius" in r.stderr


def test_plan_map_dijkstra_needs_no_weight(tmp_path: Path) -> None:
    m = tmp_path / "s.map"
    m.write_text("type octile\nheight 3\nwidth 4\nmap\n....\n.@@.\n....\n")
    r = invoke("plan", "--map", str(m), "--start", "0.5", "1.5", "--goal", "3.5", "1.5", "--json",
               "--planner", "dijkstra")
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert (d["planner"], d["weight"]) == ("dijkstra", 0.0)
    assert d["cost"] == pytest.approx(5.0)  # the same detour as in test_plan_on_movingai_map


def test_version() -> None:
    import groundnav

    r = invoke("--version")
    assert r.exit_code == 0
    assert r.stdout == f"groundnav {groundnav.__version__}\n"


def test_python_m_groundnav(tmp_path: Path) -> None:
    import os
    import subprocess
    import sys

    import groundnav

    # run from another folder, with this groundnav first on the path (however it is installed)
    here = str(Path(groundnav.__file__).resolve().parents[1])
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([here, os.environ.get("PYTHONPATH", "")])}
    for module in ("groundnav", "groundnav.cli"):
        out = subprocess.run([sys.executable, "-m", module, "--help"], capture_output=True,
                             text=True, cwd=tmp_path, env=env, check=True)
        for command in ("plan", "run", "sweep", "bench", "demo", "scenarios"):
            assert command in out.stdout
    out = subprocess.run([sys.executable, "-m", "groundnav", "plan", "two-walls", "--json"],
                         capture_output=True, text=True, cwd=tmp_path, env=env, check=True)
    assert json.loads(out.stdout) == json.loads(invoke("plan", "two-walls", "--json").stdout)


def test_import_and_quick_commands_load_no_compiled_or_plotting_modules() -> None:
    """``import groundnav``, ``import groundnav.cli``, ``--help``, ``--version`` and ``scenarios``
    leave numba, scipy and matplotlib unloaded (what makes the command line start at once)."""
    import subprocess
    import sys

    code = (
        "import sys\n"
        "heavy = ('numba', 'scipy', 'matplotlib')\n"
        "def loaded(): return sorted({m.split('.')[0] for m in sys.modules} & set(heavy))\n"
        "import groundnav\n"
        "print('groundnav', loaded())\n"
        "import groundnav.cli\n"
        "print('groundnav.cli', loaded())\n"
        "for args in (['--help'], ['--version'], ['scenarios'], ['bench', '--help']):\n"
        "    try:\n"
        "        groundnav.cli.app(args)\n"
        "    except SystemExit as exc:\n"
        "        assert exc.code in (0, None), exc.code\n"
        "    print(' '.join(args), loaded())\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    lines = [ln for ln in out.stdout.splitlines() if ln.endswith("]")]
    assert [ln.rpartition(" ")[0] for ln in lines] == [
        "groundnav", "groundnav.cli", "--help", "--version", "scenarios", "bench --help"]
    assert all(ln.endswith(" []") for ln in lines), lines
    assert "two-walls: " in out.stdout and "groundnav 0" in out.stdout


# --------------------------------------------------------------------------- output paths
def one_error_line(r) -> str:
    """The result's stderr, asserted to be exactly one ``error:`` line without a traceback."""
    assert "Traceback" not in r.output
    lines = r.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), r.stderr
    return lines[0]


LONG = "n" * 300  # one name over the 255-byte limit of common file systems


@pytest.mark.parametrize(
    "args",
    [
        ["plan", "two-walls", "--plot", "/proc/x.png"],
        ["plan", "two-walls", "--animate", "/proc/x.gif"],
        ["run", "dwa-field", "--animate", "/proc/x.gif"],
        ["run", "dwa-field", "--save-trace", "/proc/nodir/x.npz"],
        ["run", "dwa-field", "--plot", "/sys/x.png"],
        ["sweep", "dwa-field", "--param", "robot.max_speed", "--values", "1", "--out",
         "/proc/nodir"],
        ["bench", "barn", "--out", "/proc/x"],
        ["bench", "movingai", "/no/such.map", "--out", "/proc/x"],
        ["demo", "--out", "/proc/x"],
    ],
)
def test_unwritable_output_is_refused_before_any_work(args: list[str]) -> None:
    r = invoke(*args)
    assert r.exit_code == 2, r.output
    line = one_error_line(r)
    assert "/proc/" in line or "/sys/" in line
    assert "cannot write" in line
    assert r.stdout == ""


def test_output_that_is_a_file_or_folder_is_refused(tmp_path: Path) -> None:
    f = tmp_path / "taken"
    f.write_text("")
    for args in (["sweep", "dwa-field", "--param", "robot.max_speed", "--values", "1", "--out",
                  str(f)],
                 ["demo", "--out", str(f)],
                 ["bench", "barn", "--out", str(f / "sub")],
                 ["run", "dwa-field", "--plot", str(f / "x.png")]):
        r = invoke(*args)
        assert r.exit_code == 2, r.output
        assert f"{str(f)!r} is a file, not a folder" in one_error_line(r)
    r = invoke("run", "dwa-field", "--save-trace", str(tmp_path / "dir.npz"), "--plot",
               str(tmp_path))
    assert r.exit_code == 2 and "suffix" in one_error_line(r)
    (tmp_path / "dir.npz").mkdir()
    r = invoke("run", "dwa-field", "--save-trace", str(tmp_path / "dir.npz"))
    assert r.exit_code == 2 and "is a folder" in one_error_line(r)
    assert f.read_text() == ""


@pytest.mark.parametrize(
    ("args", "option"),
    [
        (["plan", "two-walls", "--plot", f"/tmp/{LONG}/x.png"], "--plot"),
        (["run", "dwa-field", "--save-trace", f"/tmp/{LONG}.npz"], "--save-trace"),
        (["plan", "--map", f"/tmp/{LONG}.yaml", "--start", "0", "0", "--goal", "1", "1"],
         "--map"),
        (["run", f"/tmp/{LONG}.yaml"], "SCENARIO"),
        (["sweep", "dwa-field", "--param", "robot.max_speed", "--values", "1", "--out",
          f"/tmp/{LONG}"], "--out"),
        (["bench", "movingai", f"/tmp/{LONG}.map"], "PATHS"),
        (["bench", "barn", "--data", f"/tmp/{LONG}"], "--data"),
    ],
)
def test_a_name_over_255_bytes_is_refused_naming_the_path(args: list[str], option: str) -> None:
    r = invoke(*args)
    assert r.exit_code == 2, r.output
    line = one_error_line(r)
    assert line.startswith(f"error: {option} '/tmp/nnn") and "bytes long; the limit is 255" in line


def test_save_trace_creates_its_folder(tmp_path: Path) -> None:
    out = tmp_path / "nodir" / "deeper" / "x.npz"
    r = invoke("run", "dwa-field", "--set", "navigation.max_time=0.5", "--save-trace", str(out))
    assert r.exit_code == 0, r.output
    from groundnav.sim.trace import Trace

    assert Trace.load(out).metrics.time == pytest.approx(0.5)


def test_an_existing_output_file_is_kept_when_the_command_fails(tmp_path: Path) -> None:
    png = tmp_path / "keep.png"
    png.write_bytes(b"old")
    r = invoke("plan", "two-walls", "--goal", "20", "10", "--plot", str(png))
    assert r.exit_code == 2 and "inside an obstacle" in one_error_line(r)
    assert png.read_bytes() == b"old"
    r = invoke("plan", "two-walls", "--goal", "20", "10", "--plot", str(tmp_path / "new.png"))
    assert r.exit_code == 2 and not (tmp_path / "new.png").exists()


# --------------------------------------------------------------------------- exit codes
WALLED = "map.segments=[[6, 6, 10, 6], [10, 6, 10, 10], [10, 10, 6, 10], [6, 10, 6, 6]]"


def test_run_no_path_exits_2_with_the_summary_on_stdout() -> None:
    r = invoke("run", "subgoal-12x12", "--set", WALLED, "--json")
    assert r.exit_code == 2, r.output
    assert json.loads(r.stdout)["outcome"] == "no_path"
    assert one_error_line(r).startswith("error: no path from start")
    r = invoke("run", "subgoal-12x12", "--set", WALLED)
    assert r.exit_code == 2 and "no_path" in r.stdout


def test_sweep_with_a_failed_run_exits_1_after_writing_everything(tmp_path: Path) -> None:
    r = invoke("sweep", "dwa-field", "--param", "robot.max_speed", "--values", "1,-1",
               "--workers", "1", "--out", str(tmp_path), "--json")
    assert r.exit_code == 1, r.output
    rows = json.loads(r.stdout)["rows"]
    assert [row["outcome"] for row in rows][1] == "error"
    line = one_error_line(r)
    assert "1 of 2 runs failed" in line and str(tmp_path) in line
    assert (tmp_path / "results.csv").read_text().count("\n") == 3


# --------------------------------------------------------------------------- checks first
@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["sweep", "dwa-field", "--param", "robot.max_speed", "--values", "1", "--workers",
          "0"], "workers"),
        (["sweep", "dwa-field", "--param", "robot.max_speed", "--values", "1", "--executor",
          "mpi"], "executor"),
        (["sweep", "dwa-field", "--param", "robot.max_speed", "--values", "1", "--scheduler",
          "tcp://h:1"], "--scheduler"),
        (["sweep", "dwa-field", "--param", "robot.nope", "--values", "1"], "nope"),
        (["sweep", "dwa-field", "--param", "robot.max_speed", "--values", "1:2"], "COUNT"),
        (["sweep", "no-such-scenario", "--param", "robot.max_speed", "--values", "1"],
         "no-such-scenario"),
        (["sweep", "dwa-field", "--all-dwa", "--workers", "0"], "workers"),
    ],
)
def test_sweep_arguments_are_checked_before_the_progress_bar(tmp_path: Path, args: list[str],
                                                             needle: str) -> None:
    r = invoke(*args, "--out", str(tmp_path / "o"))
    assert r.exit_code == 2, r.output
    assert needle in one_error_line(r)  # one line: no bar was drawn on stderr
    assert not (tmp_path / "o").exists()


def test_ignore_yaw_loads_a_rotated_ros_map(shared_data) -> None:
    # map_server's own test map has origin yaw 1 rad: refused by default, loaded on request
    yaml_path = shared_data / "rosmaps" / "map_server_testmap" / "testmap.yaml"
    args = ["plan", "--map", str(yaml_path), "--start", "2.15", "3.05", "--goal", "2.95", "3.95"]
    refused = runner.invoke(app, args)
    assert refused.exit_code == 2 and "--ignore-yaw" in refused.stderr
    loaded = runner.invoke(app, [*args, "--ignore-yaw", "--json"])
    assert loaded.exit_code == 0, loaded.stderr
    # 10 x 10 cells of 0.1 m from (2, 3): along the free bottom row, then up the free column
    assert json.loads(loaded.stdout)["points"][-1] == [2.95, 3.95]


def test_sweep_all_controllers_runs_each_controller_and_objective(tmp_path) -> None:
    from typer.testing import CliRunner as _Runner

    from groundnav.cli import app as _app
    from groundnav.registry import CONTROLLERS, OBJECTIVES

    out = tmp_path / "c"
    res = _Runner().invoke(_app, ["sweep", "dwa-field", "--all-controllers", "--out", str(out),
                                  "--json", "--workers", "1"])
    assert res.exit_code == 0, res.output
    import json as _json

    rows = _json.loads(res.output)["rows"]
    pairs = {(r["local_planner.type"], r["local_planner.objective"]) for r in rows}
    assert {("dwa", o) for o in OBJECTIVES.names()} <= pairs
    assert {t for t, _ in pairs} == set(CONTROLLERS.names())
    assert all(r["outcome"] == "reached" for r in rows), rows
    bad = _Runner().invoke(_app, ["sweep", "dwa-field", "--all-controllers", "--param", "x.y",
                                  "--values", "1"])
    assert bad.exit_code == 2 and "--all-controllers" in bad.output
def test_bench_barn_controller_option(shared_data, tmp_path: Path) -> None:
    r = invoke("bench", "barn", "--controller", "nope", "--out", str(tmp_path / "x"))
    assert r.exit_code == 2
    from groundnav.registry import CONTROLLERS

    want = f"--controller must be one of {CONTROLLERS.names()}, got 'nope'"
    assert want in one_error_line(r)
    out = tmp_path / "barn"
    r = invoke("bench", "barn", "--controller", "mppi", "--worlds", "0:1", "--workers", "1",
               "--data", str(shared_data / "barn"), "--out", str(out))
    assert r.exit_code == 0, r.output
    assert "BARN (circle, mppi): 1/1 reached (100.0 %), 0 collisions" in r.stdout
