"""The fallback objective: a DWA run whose objective lost its way goes on with the ros critics."""

from __future__ import annotations

import math

import numpy as np
import pytest

import groundnav as gn
from groundnav.control.mppi import MPPIPlanner
from groundnav.errors import ConfigError
from groundnav.navigation.navigator import DETOUR_DRIVE, Navigator
from groundnav.navigation.recovery import DetourMeter
from groundnav.scenarios.scenario import get_scenario, validate_dict

CLASSIC = ("two-walls", "dwa-field", "subgoal-12x12")


def test_detour_meter_counts_metres_driven_without_gaining_along_the_path() -> None:
    meter, path = DetourMeter(distance=0.5, limit=3.0), object()
    assert not meter.update(10.0, 1.0, path)  # the first reading is the reference
    # 0.4 m of gain is less than 0.5: the metres add up (1, 2, 3), and past 3 it is a detour
    assert [meter.update(9.6, 1.0, path) for _ in range(4)] == [False, False, False, True]
    assert not meter.update(9.5, 1.0, path)  # 0.5 m nearer along the path: counted afresh
    assert not meter.update(11.0, 2.5, path)
    assert meter.update(11.0, 1.0, path)  # 3.5 m since the last gain
    # a replan (a new path object) restarts the count even where the path is longer
    assert not meter.update(14.0, 1.0, object())
    meter.reset()
    assert not meter.update(20.0, 5.0, path)


def test_fallback_objective_is_validated_and_defaults_to_ros() -> None:
    sc = get_scenario("crossing")
    assert sc.local_planner.fallback_objective == "ros"
    assert sc.with_overrides({"local_planner.fallback_objective": None}
                             ).local_planner.fallback_objective is None
    one_line = r"local_planner.fallback_objective: must be one of .*'fox1997'.*got 'fox97'$"
    with pytest.raises(ConfigError, match=one_line):
        sc.with_overrides({"local_planner.fallback_objective": "fox97"})


@pytest.mark.parametrize("name", CLASSIC)
def test_classic_scenarios_keep_the_classic_objective(name: str) -> None:
    assert get_scenario(name).local_planner.fallback_objective is None


def _run(objective: str = "pythonrobotics", fallback: str | None = "ros",
         local_planner=None):
    data = get_scenario("subgoal-12x12").model_dump(mode="json")
    data["local_planner"].update(objective=objective, fallback_objective=fallback)
    return Navigator(validate_dict(data, source="t"), local_planner=local_planner).stepper()._run


def test_fall_back_swaps_a_dwa_objective_once_and_records_it() -> None:
    run = _run()
    config = run.controller.config
    run._fall_back(1.0, "crept")
    assert run.controller.config.objective == "ros"
    # everything else of the window and the robot is kept
    assert run.controller.config.window == config.window
    assert run.controller.config.robot_model == config.robot_model
    assert [c.name for c in run.controller.critics][:3] == ["occdist", "oscillation",
                                                             "path_distance"]
    events = [e for e in run.rec.trace.events if e.message.startswith("fallback_objective")]
    assert [e.message for e in events] == [
        "fallback_objective ros (the pythonrobotics objective crept)"]
    again = run.controller
    run._fall_back(2.0, "crept")
    assert run.controller is again and run.rec.recoveries == 1


def test_fall_back_plans_again_from_where_the_robot_stops_braking() -> None:
    # subgoal-12x12 under way: after the switch the path starts at the robot, goes straight
    # ahead to where braking at max_accel stops it (v^2 / 2a along the heading), and ends at
    # the goal
    stepper = Navigator(get_scenario("subgoal-12x12").with_overrides(
        {"local_planner.fallback_objective": "ros"})).stepper()
    assert stepper.begin() is None
    for _ in range(30):
        assert stepper.advance() is None
    run = stepper._run
    old, (x, y), yaw, v = run.path, run.xy, run.pose.yaw, run.twist.v
    assert v > 0.1
    run._fall_back(run.t + run.dt, "crept")
    assert run.path is not old
    stop = v * v / (2.0 * run.robot.limits.max_accel)
    np.testing.assert_allclose(run.path.points[0], (x, y))
    np.testing.assert_allclose(run.path.points[1],
                               (x + stop * math.cos(yaw), y + stop * math.sin(yaw)))
    assert math.dist(run.path.points[-1], run.sc.goal) <= run.grid.resolution
    assert [e.message.split(":")[0] for e in run.rec.trace.events if e.kind == "replan"
            ][-1] == "fallback"


def test_fall_back_without_a_global_path_plans_nothing() -> None:
    data = get_scenario("subgoal-12x12").model_dump(mode="json")
    data["local_planner"]["fallback_objective"] = "ros"
    data["global_planner"]["type"] = "none"
    run = Navigator(validate_dict(data, source="t")).stepper()._run
    run._fall_back(1.0, "crept")
    assert run.controller.config.objective == "ros"
    assert run.path is None and not [e for e in run.rec.trace.events if e.kind == "replan"]


@pytest.mark.parametrize("objective, fallback", [("ros", "ros"), ("fox1997", None)])
def test_fall_back_keeps_the_objective_when_there_is_nothing_to_switch_to(
        objective: str, fallback: str | None) -> None:
    run = _run(objective, fallback)
    before = run.controller
    run._fall_back(1.0, "crept")
    assert run.controller is before and run.rec.recoveries == 0


def test_fall_back_leaves_other_controllers_alone() -> None:
    mppi = MPPIPlanner()
    run = _run(local_planner=mppi)
    run._fall_back(1.0, "crept")
    assert run.controller is mppi


def test_classic_subgoal_run_never_falls_back() -> None:
    # without the fallback, the classic run drives far enough off its path to trip the meter
    trace = gn.run(get_scenario("subgoal-12x12"))
    assert trace.outcome.value == "reached"
    assert not [e for e in trace.events if e.message.startswith("fallback_objective")]


def test_a_detour_along_the_path_triggers_the_fallback() -> None:
    # subgoal-12x12's pythonrobotics DWA loops round near its start (a detour of more than
    # DETOUR_DRIVE m without nearing the goal along the path); with the default it switches
    data = get_scenario("subgoal-12x12").model_dump(mode="json")
    data["local_planner"]["fallback_objective"] = "ros"
    trace = gn.run(validate_dict(data, source="t"))
    assert trace.outcome.value == "reached"
    msgs = [e.message for e in trace.events
            if e.kind == "recovery" and e.message.startswith("fallback_objective")]
    assert msgs == [f"fallback_objective ros (the pythonrobotics objective drove "
                    f"{DETOUR_DRIVE:g} m without coming 0.5 m nearer the goal along its path)"]
    k = next(e.time for e in trace.events if e.message.startswith("fallback_objective"))
    poses = trace.poses[: int(round(k / trace.dt)) + 1, :2]
    driven = float(math.fsum(math.hypot(*d) for d in (poses[1:] - poses[:-1])))
    assert driven > DETOUR_DRIVE


def test_no_fallback_with_recovery_off() -> None:
    # the same detour as above, but navigation.recovery false: the run keeps its objective
    data = get_scenario("subgoal-12x12").model_dump(mode="json")
    data["local_planner"]["fallback_objective"] = "ros"
    data["navigation"]["recovery"] = False
    trace = gn.run(validate_dict(data, source="t"))
    assert trace.outcome.value == "reached" and trace.metrics.path_length > 2 * DETOUR_DRIVE
    assert not [e for e in trace.events if e.message.startswith("fallback_objective")]


@pytest.mark.slow
@pytest.mark.parametrize("episode", [837, 3507, 4631, 7769, 5530, 9393])
def test_soak_episodes_that_flew_off_or_crept_reach_the_goal_with_the_fallback(
        soak, episode: int) -> None:
    # 837: rectangle, astar, fox1997 (crept at a gap); 3507: pythonrobotics, astar (orbited
    # the goal); 4631: fox1997, no global planner; 7769: pythonrobotics, astar (flew off
    # 25-50 m on a 5-10 m task). Each timed out before the fallback although the soak's
    # independent check finds a path with 0.2 m spare clearance. 5530 and 9393 (Dijkstra,
    # circles, pythonrobotics) orbited metres off their paths before the fallback; steered
    # back to the old path, which then started behind them, across what they had flown round
    # (5530: a wall it had not seen), each timed out until the switch planned again.
    record, _ = soak.run_episode(0, episode)
    assert record["path_exists"]
    assert record["outcome"] == "reached", record["reason"]
    assert record["silent_collisions"] == 0 and record["goal_left_m"] <= 0.5

