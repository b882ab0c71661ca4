"""The seeded soak (benchmarks/soak.py): independent re-check, determinism, no silent collision."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

import groundnav as gn
from groundnav.scenarios.scenario import validate_dict


def test_checker_finds_a_penetration_between_recorded_poses(soak):
    from soak_check import Footprint, step_clearances

    poses = np.array([[0.0, 0.0, 0.0], [0.03, 0.0, 0.0]])
    obstacle = np.array([[0.015, 0.1495]])  # 0.5 mm inside a 0.15 m circle mid-step
    got = step_clearances(poses, obstacle, 0.0, Footprint("circle", radius=0.15))
    assert got[0] == pytest.approx(-0.0005, abs=1e-12)
    # a rectangle turning in place sweeps its corner (0.65 m out) 0.01 m short of the point
    corner = math.atan2(0.25, 0.6)
    q = 0.66 * np.array([[math.cos(corner + 0.05), math.sin(corner + 0.05)]])
    turn = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.1]])
    rect = Footprint("rectangle", length=1.2, width=0.5)
    coarse = step_clearances(turn, q, 0.0, rect)[0]  # sampled every 1 mm: never below the truth
    assert 0.01 - 1e-12 <= coarse <= 0.01 + 5e-4
    assert step_clearances(turn, q, 0.0105, rect)[0] < 0


def test_path_existence_oracle(soak):
    from soak_check import path_exists

    wall = np.column_stack([np.full(41, 5.0), np.linspace(0.0, 8.0, 41)])
    top = np.column_stack([np.linspace(0.0, 10.0, 51), np.full(51, 10.0)])
    wall = np.vstack([wall, top])  # a 2 m gap between the wall's end (5, 8) and the top
    assert path_exists((0, 10, 0, 10), wall, 0.5, (2.0, 2.0), (8.0, 2.0))
    assert not path_exists((0, 10, 0, 10), wall, 1.1, (2.0, 2.0), (8.0, 2.0))


def test_soak_is_deterministic(soak):
    first = [soak.run_episode(7, i)[0]["pose_hash"] for i in (0, 1)]
    again = [soak.run_episode(7, i)[0]["pose_hash"] for i in (0, 1)]
    assert first == again
    assert first[0] != first[1]


#: Episodes of the seeded soak in the suite (issue 9 asks for 300); GROUNDNAV_SOAK_EPISODES
#: changes it for a longer or shorter run.
SOAK_EPISODES = int(os.environ.get("GROUNDNAV_SOAK_EPISODES", "300"))


@pytest.mark.slow
def test_soak_has_no_silent_collision(soak):
    records = [soak.run_episode(1, i)[0] for i in range(SOAK_EPISODES)]
    silent = [(r["episode"], r["deepest_silent_m"]) for r in records if r["silent_collisions"]]
    assert silent == []
    assert all(r["obstacles_match"] and r["euler_mismatch_m"] < 1e-9 for r in records)
    assert not any(r["unconfirmed_collision"] for r in records)
    summary = soak.summarise(records)
    print(summary)  # stuck/timeout-with-path counts are reported, not asserted (yet)



@pytest.mark.slow
def test_the_robot_brakes_for_the_final_goal_beyond_the_last_sub_goal(soak):
    # seed 0, episode 141 (circle, fox1997, Dijkstra): before the navigator told DWA how far
    # beyond an intermediate sub-goal the final goal lies (stop_ahead), the robot met the goal
    # at full speed, could not turn into it and timed out, though a path with 0.2 m spare
    # clearance exists
    record = soak.run_episode(0, 141)[0]
    assert record["path_exists"]
    assert record["outcome"] == "reached", record["reason"]
    assert record["silent_collisions"] == 0


@pytest.mark.slow
@pytest.mark.parametrize("episode", [418, 635, 338])
def test_running_out_of_admissible_motions_ends_without_a_collision(soak, episode):
    # seed 0: a pythonrobotics rectangle (418, 635) and a fox1997 circle (338) that found
    # nothing admissible and commanded the strongest deceleration into the obstacle. The
    # fallback now takes the strongest deceleration whose stop (next step, then braking) keeps
    # clear; the independent re-check finds no step with negative clearance
    record = soak.run_episode(0, episode)[0]
    assert record["outcome"] != "collision", record["reason"]
    assert record["min_clearance_checked"] > 0.0


@pytest.mark.slow
def test_soak_workers_give_the_records_of_one_process(soak, capsys):
    import json

    def hashes(*extra):
        assert soak.main(["--episodes", "2", "--seed", "3", "--json", *extra]) == 0
        return [r["pose_hash"] for r in json.loads(capsys.readouterr().out)["records"]]

    assert hashes("--workers", "2") == hashes()


@pytest.mark.slow
def test_an_override_that_cannot_brake_straight_hands_over_to_the_controller(soak):
    # seed 0, episode 86 (0.89 x 0.55 m rectangle, fox1997): a turn-to-face override stopped
    # for safety at 0.5 m/s, 0.41 m from a cylinder; braking straight needs 0.7 m, and the
    # brake override drove into it. Since the rectangle's exact swept bound (sweep.py) that
    # turn is found clear and the run goes elsewhere; episode 701 (0.54 x 0.52 m rectangle,
    # fox1997, along a wall at speed) hands over several times. Neither may collide
    for episode in (86, 701):
        record = soak.run_episode(0, episode)[0]
        assert record["outcome"] != "collision", record["reason"]
        assert record["min_clearance_checked"] > 0.0 and record["silent_collisions"] == 0
    data = soak.make_episode(0, 701)[0]
    trace = gn.run(validate_dict(data, source=data["name"]))
    assert any(e.message.endswith("; the controller takes over") for e in trace.events)
