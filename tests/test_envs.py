"""Gymnasium environments: the API checker, seeding, outcomes, and that they step the same
navigator and world as ``groundnav run``."""

from __future__ import annotations

import math

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

import groundnav as gn  # noqa: E402
import groundnav.envs  # noqa: E402, F401 - registers the environments
from groundnav.envs import DWATuningEnv, NavigationEnv  # noqa: E402
from groundnav.errors import ConfigError  # noqa: E402
from groundnav.navigation.navigator import Navigator  # noqa: E402
from groundnav.sim.scan import ScanGeometry, cast_scan  # noqa: E402
from groundnav.sim.trace import Outcome  # noqa: E402

OUTCOMES = {o.value for o in Outcome}


def _short(name: str = "subgoal-12x12", max_time: float = 15.0):
    return gn.get_scenario(name).with_overrides({"navigation.max_time": max_time})


@pytest.mark.parametrize("env_id", ["groundnav/Navigation-v0", "groundnav/DWATuning-v0"])
def test_check_env(env_id: str) -> None:
    from gymnasium.utils.env_checker import check_env

    env = gym.make(env_id)
    check_env(env.unwrapped)
    env.close()


def test_make_imports_the_package_by_module_prefix() -> None:
    env = gym.make("groundnav.envs:groundnav/Navigation-v0", scan_beams=36)
    obs, _ = env.reset(seed=1)
    assert obs["scan"].shape == (36,)


def test_observation_is_the_robot_frame_view() -> None:
    env = NavigationEnv("subgoal-12x12", scan_beams=60)
    obs, info = env.reset(seed=0)
    # start (1, 1) facing +x, goal (8, 8): 7 m ahead and 7 m to the left
    np.testing.assert_allclose(obs["goal"], [7.0, 7.0])
    np.testing.assert_array_equal(obs["velocity"], [0.0, 0.0])
    w = env.stepper.parts.world
    want = cast_scan(ScanGeometry.full_circle(60, 3.0), (1.0, 1.0, 0.0), w.points,
                     w.obstacle_radius, w.grid, w.segments)
    np.testing.assert_allclose(obs["scan"], np.where(np.isinf(want), 3.0, want), rtol=1e-6)
    assert (obs["scan"] < 3.0).any() and info["outcome"] is None
    # facing +y (yaw pi/2, counter-clockwise), the goal is 7 m ahead and 7 m to the right
    turned = gn.get_scenario("subgoal-12x12").with_overrides({"start": [1.0, 1.0, math.pi / 2]})
    obs, _ = NavigationEnv(turned).reset(seed=0)
    np.testing.assert_allclose(obs["goal"], [7.0, -7.0], atol=1e-6)


def test_replaying_a_runs_commands_reproduces_the_run() -> None:
    sc = _short(max_time=12.0)
    trace = Navigator(sc).run()
    env = NavigationEnv(sc)
    env.reset(seed=0)
    lim = env._limits
    for k in range(1, len(trace.twists)):
        v, w = trace.twists[k]
        action = [2.0 * (v - lim.min_speed) / (lim.max_speed - lim.min_speed) - 1.0,
                  w / lim.max_yaw_rate]
        _, _, term, trunc, info = env.step(np.array(action))
    np.testing.assert_allclose(env.trace.poses, trace.poses, atol=1e-9)
    assert trunc and not term and info["outcome"] == trace.outcome.value == "timeout"


def test_actions_are_clipped_to_the_dynamic_window() -> None:
    env = NavigationEnv("subgoal-12x12")
    env.reset(seed=0)
    lim = env._limits
    env.step(np.array([1.0, 1.0]))  # full speed asked from rest: one step of acceleration
    tw = env.stepper.twist
    assert tw.v == pytest.approx(lim.max_accel * env.stepper.dt)
    assert tw.omega == pytest.approx(lim.max_delta_yaw_rate * env.stepper.dt)


def test_a_random_episode_ends_with_an_outcome() -> None:
    env = NavigationEnv(_short(max_time=20.0))
    env.action_space.seed(3)
    obs, info = env.reset(seed=3)
    total, steps = 0.0, 0
    while True:
        obs, reward, term, trunc, info = env.step(env.action_space.sample())
        assert env.observation_space.contains(obs)
        total += reward
        steps += 1
        if term or trunc:
            break
    assert info["outcome"] in OUTCOMES and env.trace.outcome.value == info["outcome"]
    assert steps == env.trace.steps or info["outcome"] == "reached"
    assert term == (info["outcome"] != "timeout") and trunc == (info["outcome"] == "timeout")


def test_collision_terminates_with_the_penalty() -> None:
    backwards = gn.get_scenario("subgoal-12x12").with_overrides({"start": [1.0, 1.0, math.pi]})
    env = NavigationEnv(backwards, failure_penalty=5.0, time_penalty=0.0)
    env.reset(seed=0)  # facing the wall at x = 0, 0.5 m from the footprint: full speed ahead
    rewards, term = [], False
    for _ in range(200):
        _, r, term, trunc, info = env.step(np.array([1.0, 0.0]))
        rewards.append(r)
        if term or trunc:
            break
    assert term and info["outcome"] == "collision"
    assert rewards[-1] < -4.0  # the penalty outweighs the last step's progress


def test_seeds_choose_tasks_reproducibly() -> None:
    other = gn.get_scenario("subgoal-12x12").with_overrides({"name": "other", "goal": [9, 3]})
    env = NavigationEnv(["subgoal-12x12", other])
    names = [env.reset(seed=s)[1]["scenario"] for s in range(12)]
    again = [env.reset(seed=s)[1]["scenario"] for s in range(12)]
    assert names == again and set(names) == {"subgoal-12x12", "other"}
    obs, info = env.reset(seed=0, options={"scenario": other})
    assert info["scenario"] == "other" and obs["goal"].tolist() == [8.0, 2.0]
    with pytest.raises(ConfigError, match="reset options"):
        env.reset(options={"map": 1})
    with pytest.raises(ConfigError, match="one environment takes one robot"):
        NavigationEnv(["subgoal-12x12", "two-walls"])


def test_barn_world_option(shared_data) -> None:
    env = NavigationEnv(barn_worlds=[0, 2], barn_data=shared_data / "barn")
    obs, info = env.reset(seed=0)
    assert info["scenario"] in ("barn-0", "barn-2")
    assert obs["scan"].shape == (90,) and (obs["scan"] < 5.0).any()  # cylinders in view
    obs, info = env.reset(seed=0, options={"barn_world": 2})
    assert info["scenario"] == "barn-2"


def test_tuning_parameters_map_both_ways() -> None:
    env = DWATuningEnv("subgoal-12x12")
    lo = env.values(-np.ones(len(env.param_names)))
    hi = env.values(np.ones(len(env.param_names)))
    assert lo["max_speed"] == pytest.approx(0.2) and hi["max_speed"] == pytest.approx(1.0)
    assert lo["to_goal_cost_gain"] == pytest.approx(0.01)
    mid = env.values(np.zeros(len(env.param_names)))
    assert mid["to_goal_cost_gain"] == pytest.approx(0.1)  # log scale: geometric mean
    a = np.array([0.3, -0.2, 0.5, -0.9, 0.1, 0.7])
    np.testing.assert_allclose(env._normalised(env.values(a)), a, atol=1e-6)
    with pytest.raises(ConfigError, match="not a DWAConfig field"):
        DWATuningEnv("subgoal-12x12", params={"speed": (0.1, 1.0, False)})
    with pytest.raises(ConfigError, match="fraction"):
        DWATuningEnv("subgoal-12x12", params={"max_speed": (0.1, 2.0, False)})


def test_tuning_with_the_scenarios_own_parameters_drives_like_a_run() -> None:
    sc = _short(max_time=10.0)
    trace = Navigator(sc).run()
    env = DWATuningEnv(sc, params={"to_goal_cost_gain": (0.05, 0.45, False)}, interval=0.5)
    obs, _ = env.reset(seed=0)
    own = np.array([0.0])  # 0.25 is the middle of the range; subgoal-12x12 uses 0.15
    own[0] = 2.0 * (0.15 - 0.05) / 0.4 - 1.0
    np.testing.assert_allclose(obs["params"], own, atol=1e-7)
    steps = 0
    while True:
        obs, _, term, trunc, info = env.step(own)
        steps += 1
        if term or trunc:
            break
    assert steps == 20 and info["outcome"] == "timeout"
    np.testing.assert_allclose(env.trace.poses, trace.poses, atol=1e-6)


def test_tuning_keeps_the_agents_objective_for_the_whole_run() -> None:
    # a scenario that would fall back to the ros critics mid-run does not in the tuning env:
    # the agent chooses the DWA
    sc = _short(max_time=30.0).with_overrides({"local_planner.fallback_objective": "ros"})
    env = DWATuningEnv(sc)
    assert env.scenario.local_planner.fallback_objective is None
    assert sc.local_planner.fallback_objective == "ros"


def test_tuning_random_episode_ends_with_an_outcome() -> None:
    env = DWATuningEnv(_short(max_time=30.0))
    env.action_space.seed(0)
    env.reset(seed=0)
    for _ in range(40):
        _, _, term, trunc, info = env.step(env.action_space.sample())
        if term or trunc:
            break
    assert (term or trunc) and info["outcome"] in OUTCOMES
