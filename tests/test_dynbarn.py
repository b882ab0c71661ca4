"""Dynamic BARN: the mover rules, the per-world seeding and the benchmark command."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from groundnav.errors import ConfigError
from groundnav.experiments.barn import BARN_START, barn_scenario, load_barn
from groundnav.experiments.dynbarn import (
    FIELD_X,
    FIELD_Y,
    START_CLEARANCE,
    dynbarn_movers,
    dynbarn_scenario,
)
from groundnav.sim.movers import Movers


def _barn(shared_data: Path) -> Path:
    barn = shared_data / "barn"
    if not list(barn.glob("barn_cylinders*.npz")):
        pytest.skip("BARN data not found")
    return barn


def test_movers_follow_the_dynabarn_rules():
    directions = set()
    for world in range(0, 300, 2):
        movers = dynbarn_movers(world, seed=0)
        assert 2 <= len(movers) <= 5
        for m in movers:
            assert m["radius"] == 0.075 and 0.1 <= m["speed"] <= 1.0
            (ax, ay), (bx, by) = m["waypoints"]
            if ay == by:  # crosses in x, edge to edge, at a height inside the field
                assert sorted([ax, bx]) == [FIELD_X[0] - 0.5, FIELD_X[1] + 0.5]
                assert FIELD_Y[0] <= ay <= FIELD_Y[1]
                directions.add("west" if ax < bx else "east")
            else:
                assert ax == bx and sorted([ay, by]) == [FIELD_Y[0] - 0.5, FIELD_Y[1] + 0.5]
                assert FIELD_X[0] <= ax <= FIELD_X[1]
                directions.add("south" if ay < by else "north")
    assert directions == {"west", "east", "south", "north"}


def test_movers_are_seeded_per_world_and_never_start_on_the_robot():
    assert dynbarn_movers(4, 0) == dynbarn_movers(4, 0)
    assert dynbarn_movers(4, 0) != dynbarn_movers(4, 1)
    assert dynbarn_movers(4, 0) != dynbarn_movers(6, 0)
    for world in range(0, 300, 2):
        sc = dynbarn_scenario(barn_scenario(world, np.zeros((0, 2))), seed=3)
        pos = Movers.from_scenario(sc).positions(0.0)[0]
        assert np.hypot(*(pos - BARN_START[:2]).T).min() >= START_CLEARANCE
    with pytest.raises(ConfigError, match="--seed"):
        dynbarn_movers(0, -1)


def test_dynbarn_scenario_keeps_the_barn_world(shared_data: Path):
    data = load_barn(_barn(shared_data))
    base = barn_scenario(2, data.cylinders[2])
    sc = dynbarn_scenario(base, seed=0)
    assert sc.name == "dynbarn-2" and sc.unknown_obstacles == base.unknown_obstacles
    assert len(sc.moving_obstacles) == len(dynbarn_movers(2, 0))


@pytest.mark.slow
def test_cli_bench_dynbarn_json(shared_data: Path, tmp_path: Path):
    from groundnav.cli import app

    barn = _barn(shared_data)
    r = CliRunner().invoke(app, ["bench", "dynbarn", "--worlds", "0:4:2", "--data", str(barn),
                                 "--workers", "1", "--out", str(tmp_path / "o"), "--json",
                                 "--set", "navigation.max_time=60"])
    assert r.exit_code == 0, r.output
    data = json.loads(r.stdout)
    for key in ("worlds", "successes", "collisions", "timeouts", "success_rate",
                "mean_score", "robot", "objective", "completed", "per_world",
                "moving_collisions", "stopped_collisions", "mean_time"):
        assert key in data, key
    assert data["worlds"] == 2
    assert data["moving_collisions"] + data["stopped_collisions"] == data["collisions"]
    assert {w["collision_kind"] for w in data["per_world"]} <= {"", "robot_moving",
                                                               "robot_stopped"}
    bad = CliRunner().invoke(app, ["bench", "dynbarn", "--seed", "-2", "--data", str(barn),
                                   "--out", str(tmp_path / "o")])
    assert bad.exit_code == 2 and bad.stderr.startswith("error:") and "--seed" in bad.stderr


def test_dynbarn_takes_a_controller(shared_data, tmp_path) -> None:
    from typer.testing import CliRunner

    from groundnav.cli import app

    bad = CliRunner().invoke(app, ["bench", "dynbarn", "--controller", "nope", "--out",
                                   str(tmp_path / "x")])
    assert bad.exit_code == 2 and "--controller must be one of" in bad.output
    res = CliRunner().invoke(app, ["bench", "dynbarn", "--controller", "rpp", "--worlds", "0:1",
                                   "--workers", "1", "--data", str(shared_data / "barn"),
                                   "--out", str(tmp_path / "d")])
    assert res.exit_code == 0, res.output
    assert "dynamic BARN (circle, rpp, seed 0): 1/1 reached" in res.output
