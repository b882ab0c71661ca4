"""Plug-in parts: controllers, planners and recovery behaviours defined outside groundnav run
through the navigator injected, registered by name, and installed as entry points."""

from __future__ import annotations

import json
import os
import runpy
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import groundnav as gn
from groundnav.control import make_controller, register_controller
from groundnav.errors import ConfigError
from groundnav.planning import AStar, make_planner, register_planner
from groundnav.registry import CONTROLLERS, PLANNERS, RECOVERIES

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "custom_controller.py"


@pytest.fixture(scope="module")
def example() -> dict:
    return runpy.run_path(str(EXAMPLE))


class Counting:
    """Wraps a controller and counts its calls (and what it was given)."""

    def __init__(self, inner) -> None:
        self.inner, self.calls, self.resets, self.paths = inner, 0, 0, 0

    def reset(self) -> None:
        self.resets += 1

    def command(self, pose, twist, goal, obstacles, path=None):
        self.calls += 1
        self.paths += path is not None and len(path) > 0
        return self.inner.command(pose, twist, goal, obstacles, path)


def test_injected_controller_drives_the_run(example: dict) -> None:
    sc = gn.get_scenario("subgoal-12x12")
    ctl = Counting(example["pursuit"](sc))
    trace = gn.Navigator(sc, local_planner=ctl).run()
    assert trace.outcome is gn.Outcome.REACHED and trace.metrics.collisions == 0
    assert ctl.calls == trace.metrics.steps  # one command per step (no recovery ran)
    assert ctl.paths == ctl.calls  # it was handed the rest of the global path every step
    assert trace.metrics.min_clearance > 0


def test_registered_controller_is_chosen_by_the_scenario(example: dict) -> None:
    register_controller("pursuit-test", example["pursuit"])
    try:
        sc = gn.get_scenario("subgoal-12x12").with_overrides(
            {"local_planner.type": "pursuit-test", "local_planner.params.heading_gain": 1.5})
        ctl = make_controller("pursuit-test", sc)
        assert type(ctl).__name__ == "PursuitController" and ctl.heading_gain == 1.5
        trace = gn.run(sc)
        assert trace.outcome is gn.Outcome.REACHED
        with pytest.raises(ConfigError, match="already registered"):
            register_controller("pursuit-test", example["pursuit"])
    finally:
        CONTROLLERS.unregister("pursuit-test")
    with pytest.raises(ConfigError, match=r"local_planner.type.*one of \['dwa', 'mppi', 'rpp'\]"):
        gn.get_scenario("subgoal-12x12").with_overrides({"local_planner.type": "pursuit-test"})


def test_registered_planner_is_used_for_every_plan() -> None:
    made: list[AStar] = []

    def four_connected(scenario):
        planner = AStar(connectivity=4, robot_radius=scenario.robot.inscribed_radius)
        made.append(planner)
        return planner

    register_planner("astar-4", four_connected)
    try:
        sc = gn.get_scenario("subgoal-12x12").with_overrides({"global_planner.type": "astar-4"})
        assert make_planner("astar-4", sc).connectivity == 4
        trace = gn.run(sc)
    finally:
        PLANNERS.unregister("astar-4")
    steps = np.abs(np.diff(trace.initial_path, axis=0))
    # a 4-connected grid path moves along one axis at a time (after the start point)
    assert np.all(np.minimum(steps[1:, 0], steps[1:, 1]) < 1e-9)
    assert trace.outcome is gn.Outcome.REACHED


def test_injected_planner_replaces_type_none() -> None:
    sc = gn.get_scenario("subgoal-12x12").with_overrides({"global_planner.type": "none"})
    trace = gn.Navigator(sc, global_planner=AStar(robot_radius=0.5)).run()
    assert trace.initial_path is not None and trace.metrics.plan_cost is not None


def test_recovery_ladder_from_the_scenario() -> None:
    sc = gn.get_scenario("subgoal-12x12").with_overrides(
        {"navigation.recovery_behaviours": ["wait", "clear", "rotate"]})
    from groundnav.navigation.build import build

    assert [b.name for b in build(sc).behaviours] == ["wait", "clear", "rotate"]
    with pytest.raises(ConfigError, match="recovery_behaviours"):
        gn.get_scenario("subgoal-12x12").with_overrides(
            {"navigation.recovery_behaviours": ["spin"]})
    assert "wait" in RECOVERIES and "spin" not in RECOVERIES


def _install_plugin(site: Path) -> None:
    """A fake installed distribution: a module and a dist-info with entry points."""
    (site / "gn_pursuit_plugin.py").write_text(textwrap.dedent(f"""
        import runpy
        pursuit = runpy.run_path({str(EXAMPLE)!r})["pursuit"]
    """))
    dist = site / "gn_pursuit_plugin-0.1.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: gn-pursuit-plugin\n"
                                   "Version: 0.1\n")
    (dist / "entry_points.txt").write_text(
        "[groundnav.controllers]\npursuit = gn_pursuit_plugin:pursuit\n")


@pytest.mark.slow
def test_entry_point_controller_runs_from_the_cli(tmp_path: Path) -> None:
    _install_plugin(tmp_path)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(tmp_path), *filter(None, [os.environ.get("PYTHONPATH")])])}
    code = "from groundnav.cli import app; app()"
    out = subprocess.run(
        [sys.executable, "-c", code, "run", "subgoal-12x12", "--set",
         "local_planner.type=pursuit", "--json"],
        capture_output=True, text=True, env=env, cwd=tmp_path, timeout=300,
    )
    assert out.returncode == 0, out.stderr
    summary = json.loads(out.stdout)
    assert summary["outcome"] == "reached" and summary["collisions"] == 0
    bad = subprocess.run(
        [sys.executable, "-c", code, "run", "subgoal-12x12", "--set",
         "local_planner.type=pursuitt"],
        capture_output=True, text=True, env=env, cwd=tmp_path, timeout=300,
    )
    assert bad.returncode == 2
    assert "'pursuit'" in bad.stderr and "'dwa'" in bad.stderr and "Traceback" not in bad.stderr
