"""Fuzzing the command line: random argument lists built from the real option names.

Each command gets argument lists drawn from its own options, the built-in scenario names and a
pool of junk values (NaN, inf, -1, 1e308, '', very long strings, unicode, unusable paths under
the test's folder). Whatever the arguments, the command must end with exit code 0 or 2 (1 only
where some runs of a sweep or benchmark failed), never with an exception, and a groundnav
error must be exactly one ``error:`` line. Runs stay cheap without mocking anything:
navigation runs are capped with ``--set navigation.max_time=0.5`` given last (so it wins), and
plans use the built-in scenarios' coarse grids or a tiny map.

The budget is ``GROUNDNAV_FUZZ_SECONDS`` seconds per command (default 2, a few seconds for the
whole module); each test derives its ``max_examples`` from it and its command's typical cost.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from groundnav.cli import app
from groundnav.experiments.data import shared_data_dir

FUZZ_SECONDS = float(os.environ.get("GROUNDNAV_FUZZ_SECONDS", "2"))
CAP = ["--set", "navigation.max_time=0.5"]
SCENARIOS = ["two-walls", "dwa-field", "subgoal-12x12"]
ROOT = Path(tempfile.gettempdir()) / f"groundnav-fuzz-cli-{os.getpid()}"

runner = CliRunner()


def fuzz_settings(examples_per_second: float) -> settings:
    """Hypothesis settings whose example count fits :data:`FUZZ_SECONDS` for this command."""
    return settings(
        max_examples=max(3, int(FUZZ_SECONDS * examples_per_second)),
        deadline=None,
        database=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    )


def _folder() -> Path:
    """Files the fuzzed arguments point at: a tiny MovingAI map and scenario, a plain file, an
    empty folder (made once per test process)."""
    ROOT.mkdir(parents=True, exist_ok=True)
    (ROOT / "tiny.map").write_text("type octile\nheight 3\nwidth 4\nmap\n....\n.@@.\n....\n")
    (ROOT / "tiny.map.scen").write_text(
        "version 1\n0\ttiny.map\t4\t3\t0\t0\t3\t2\t3.82842712\n")
    (ROOT / "file.txt").write_text("not a folder")
    (ROOT / "empty").mkdir(exist_ok=True)
    return ROOT


TMP = _folder()
LONG = "L" * 300
JUNK_NUMBERS = ["nan", "inf", "-inf", "-1", "0", "1e308", "-1e308", "1e-320", "", "abc",
                "é漢🙂", "1,2", LONG]
NUMBERS = st.one_of(st.sampled_from(["0.5", "1", "2", "3", "5", "-5", "10", "12"]),
                    st.sampled_from(JUNK_NUMBERS))
TEXT = st.one_of(st.sampled_from(["", "x", LONG, "é漢🙂", "\x00", "-", "--json", "a=b", "[1, 2]",
                                  "{x: 1}", "*a", "&a [*a]"]),
                 st.text(max_size=12))


def paths(*suffixes: str) -> st.SearchStrategy[str]:
    """Output or input paths: fresh files under the test folder with the given suffixes, and
    unusable ones (no folder there, a file as folder, too long, unwritable, wrong suffix)."""
    good = [str(TMP / "out" / f"p{s}") for s in suffixes]
    bad = ["/proc/x.png", "/proc/nodir/x.gif", "/sys/x.npz", str(TMP / "file.txt" / "x.png"),
           str(TMP / f"{LONG}.png"), str(TMP / "x.doc"), "", str(TMP / "empty"),
           str(TMP / "é漢🙂.npz")]
    return st.sampled_from(good + bad)


#: Crashes this fuzzer found outside cli/ and experiments/ (the CLI's owners may not edit
#: there), reported to the lead with issue 9: (exception type, file it was raised in). Each is
#: accepted only from that file; remove an entry when its fix is merged.
def check(args: list[str], allow_failed_runs: bool = False) -> None:
    """Run ``groundnav ARGS`` in-process and assert a clean ending."""
    r = runner.invoke(app, args)
    note = f"args={args!r}\nstdout={r.stdout[-2000:]!r}\nstderr={r.stderr[-2000:]!r}"
    assert r.exception is None or isinstance(r.exception, SystemExit), (
        f"{type(r.exception).__name__}: {r.exception}\n{note}")
    allowed = {0, 2} | ({1} if allow_failed_runs else set())
    assert r.exit_code in allowed, note
    assert "Traceback" not in r.output, note
    lines = [ln for ln in r.stderr.splitlines() if not ln.startswith("note: ")]
    if r.exit_code == 2 and "Usage:" not in r.output:
        errors = [ln for ln in lines if ln.startswith("error: ")]
        assert len(errors) == 1, note
    if r.exit_code == 1:
        assert lines and lines[-1].startswith("error: ") and "failed" in lines[-1], note


@st.composite
def options(draw: st.DrawFn, table: dict[str, st.SearchStrategy | None],
            max_options: int = 4) -> list[str]:
    """A random list of options from ``table`` (name -> value strategy, None for a flag; a
    strategy of lists gives several values)."""
    names = draw(st.lists(st.sampled_from(sorted(table)), max_size=max_options))
    out: list[str] = []
    for name in names:
        strat = table[name]
        out.append(name)
        if strat is not None:
            value = draw(strat)
            out += value if isinstance(value, list) else [value]
    return out


XY = st.lists(NUMBERS, min_size=2, max_size=2)
SPECS = st.sampled_from(["dijkstra", "astar", "astar:1", "astar:3", "astar:0", "astar:-1",
                         "astar:nan", "astar:1e308", "dijkstra:2", "bfs", "astar:", "astar:x"])

PLAN = {
    "--map": st.sampled_from([str(TMP / "tiny.map"), str(TMP / "file.txt"), str(TMP / "no.map"),
                              str(TMP / f"{LONG}.map"), str(TMP / "empty"), ""]),
    "--start": XY, "--goal": XY, "--resolution": NUMBERS, "--robot-radius": NUMBERS,
    "--obstacle": st.one_of(XY, XY, TEXT), "--planner": st.one_of(SPECS, SPECS, TEXT),
    "--weight": NUMBERS, "--connectivity": st.sampled_from(["4", "8", "6", "0", "-8", "x"]),
    "--corner-cutting": None, "--unknown-free": None, "--compare": None, "--print-path": None,
    "--json": None, "--plot": paths(".png", ".svg"), "--animate": paths(".gif"),
}


@given(positional=st.lists(st.one_of(st.sampled_from(SCENARIOS), SPECS, TEXT), max_size=2),
       opts=options(PLAN))
@fuzz_settings(6)
def test_fuzz_plan(positional: list[str], opts: list[str]) -> None:
    check(["plan", *positional, *opts])


SET_KEYS = ["robot.max_speed", "robot.max_accel", "robot.radius", "robot.min_speed",
            "local_planner.max_yaw_rate", "local_planner.predict_time", "local_planner.objective",
            "local_planner.v_resolution", "navigation.goal_tolerance", "sensor.range",
            "global_planner.weight", "global_planner.type", "start", "goal", "map.obstacles",
            "nope", "robot", ""]
SETS = st.builds(lambda k, v: f"{k}={v}", st.sampled_from(SET_KEYS), st.one_of(NUMBERS, TEXT))

RUN = {
    "--set": st.one_of(SETS, SETS, TEXT), "--start": st.lists(NUMBERS, min_size=3, max_size=3),
    "--goal": XY, "--obstacle": XY, "--unknown-obstacle": XY,
    "--follow-global": None, "--no-follow-global": None, "--waypoint-stride": NUMBERS,
    "--subgoal-mode": st.sampled_from(["stride", "lookahead", "x", ""]), "--lookahead": NUMBERS,
    "--plot": paths(".png"), "--animate": paths(".gif"), "--save-trace": paths(".npz"),
    "--show-samples": None, "--json": None,
}


@given(scenario=st.one_of(st.sampled_from(SCENARIOS), st.sampled_from(SCENARIOS), TEXT),
       opts=options(RUN))
@fuzz_settings(2)
def test_fuzz_run(scenario: str, opts: list[str]) -> None:
    check(["run", scenario, *opts, *CAP])


SWEEP_KEYS = ["robot.max_speed", "local_planner.predict_time", "robot.radius", "nope", "",
              "local_planner.objective"]
VALUES = st.sampled_from(["1", "0.5,1", "nan", "-1,1", "1e308", "0:1:2", "0:1:0", "1:2",
                          "a:b:c", "", ",", "true,false", LONG, "é漢🙂", "[1, 2]"])
SWEEP = {
    "--param": st.builds(lambda k, v: [k, "--values", v], st.sampled_from(SWEEP_KEYS), VALUES),
    "--values": VALUES,
    "--workers": st.sampled_from(["0", "-1", "x", "1", "2", "1e308"]),
    "--executor": st.sampled_from(["local", "local", "mpi", ""]), "--scheduler": TEXT,
    "--out": st.sampled_from([str(TMP / "sweep"), str(TMP / "file.txt"), "/proc/x",
                              str(TMP / LONG), ""]),
    "--resume": None, "--json": None,
}


@given(scenario=st.sampled_from(["dwa-field", "dwa-field", "two-walls", "nope", LONG]),
       opts=options(SWEEP, 4),
       all_dwa=st.booleans())
@fuzz_settings(0.7)
def test_fuzz_sweep(scenario: str, opts: list[str], all_dwa: bool) -> None:
    # --all-dwa only with a --param (refused): a full all-DWA sweep is far from cheap
    extra = ["--all-dwa", "--param", "robot.radius", "--values", "1"] if all_dwa else []
    check(["sweep", scenario, *opts, *extra, "--param", "navigation.max_time", "--values",
           "0.5"], allow_failed_runs=True)


MOVINGAI = {
    "--planner": st.one_of(SPECS, TEXT), "--sample": NUMBERS,
    "--out": st.sampled_from([str(TMP / "mai"), str(TMP / "file.txt"), "/proc/x", ""]),
    "--json": None,
}


@given(positional=st.lists(st.sampled_from([str(TMP / "tiny.map"), str(TMP / "tiny.map.scen"),
                                            str(TMP / "empty"), str(TMP / "file.txt"),
                                            str(TMP / f"{LONG}.map"), "", "/proc"]),
                           min_size=1, max_size=2),
       opts=options(MOVINGAI))
@fuzz_settings(4)
def test_fuzz_bench_movingai(positional: list[str], opts: list[str]) -> None:
    check(["bench", "movingai", *positional, *opts])


_SHARED = shared_data_dir()
BARN_DATA = [str(TMP / "empty"), str(TMP / "file.txt"), str(TMP / LONG), ""]
if _SHARED is not None and (_SHARED / "barn").is_dir():
    BARN_DATA += [str(_SHARED / "barn")] * 3
BARN = {
    "--worlds": st.sampled_from(["0:2", "0:4:2", "2", "abc", "-1:2", "0:300:0", "5:1", "",
                                 "1e308", "0:1e308"]),
    "--data": st.sampled_from(BARN_DATA),
    "--robot": st.sampled_from(["circle", "rectangle", "square", ""]),
    "--sensor-range": NUMBERS,
    "--objective": st.sampled_from(["ros", "pythonrobotics", "fox1997", "x"]),
    "--set": st.one_of(SETS, TEXT),
    "--out": st.sampled_from([str(TMP / "barn"), str(TMP / "file.txt"), "/proc/x", ""]),
    "--json": None,
}


@given(opts=options(BARN))
@fuzz_settings(1)
def test_fuzz_bench_barn(opts: list[str]) -> None:
    worlds = ["--worlds", "0:1"] if "--worlds" not in opts else []
    check(["bench", "barn", *worlds, *opts, *CAP, "--workers", "1"], allow_failed_runs=True)


DEMO_BAD = st.one_of(
    st.builds(lambda p: ["--part", p], st.sampled_from(["0", "5", "-1", "x", "", "1e308"])),
    st.builds(lambda p: ["--out", p], st.sampled_from(["/proc/x", str(TMP / "file.txt"),
                                                       str(TMP / LONG), "/sys/x"])),
)


@given(bad=DEMO_BAD, opts=options({"--out": st.sampled_from([str(TMP / "demo"), ""]),
                                   "--mp4": None, "--gif": None}, 3))
@fuzz_settings(10)
def test_fuzz_demo_refuses_bad_arguments(bad: list[str], opts: list[str]) -> None:
    # always one bad argument (given last, so it wins): the full demo takes a minute
    check(["demo", *opts, *bad])


@given(opts=st.lists(st.one_of(TEXT, st.sampled_from(["--help", "--version", "plan", "run",
                                                      "bench", "sweep"])), max_size=2))
@fuzz_settings(10)
def test_fuzz_top_level_and_scenarios(opts: list[str]) -> None:
    check(["scenarios"])
    check(opts)


@pytest.fixture(scope="module", autouse=True)
def _in_fuzz_folder() -> Iterator[None]:
    """Run in the fuzz folder (default output folders such as ``sweep-.../`` and ``--out ''``
    land there, not in the checkout) and remove it afterwards."""
    import shutil

    here = Path.cwd()
    os.chdir(TMP)
    try:
        yield
    finally:
        os.chdir(here)
        shutil.rmtree(ROOT, ignore_errors=True)
