"""DWAConfig: robot model + window settings + per-objective gains, and the flat keywords."""

from __future__ import annotations

import ast
import copy
import dataclasses
import inspect
import math
import pickle
import textwrap

import pytest

from groundnav.control.config import (
    FLAT_NAMES,
    DWAConfig,
    FoxGains,
    PythonRoboticsGains,
    RosGains,
    WindowSettings,
)
from groundnav.control.dwa import DWAPlanner, dwa_config
from groundnav.errors import ConfigError
from groundnav.robot import KinematicLimits, RobotModel
from groundnav.scenarios.scenario import validate_dict

#: The classic defaults (PythonRobotics' dynamic_window_approach.py Config, Fox's and ROS's).
CLASSIC = {
    "max_speed": 1.0, "min_speed": -0.5, "max_yaw_rate": math.radians(40.0), "max_accel": 0.2,
    "max_delta_yaw_rate": math.radians(40.0), "robot_type": "circle", "robot_radius": 1.0,
    "robot_length": 1.2, "robot_width": 0.5, "v_resolution": 0.01,
    "yaw_rate_resolution": math.radians(0.1), "dt": 0.1, "predict_time": 3.0,
    "obstacle_range": 5.0, "safety_margin": 0.0, "goal_radius": 0.0, "brake_check": False,
    "stop_check": False, "to_goal_cost_gain": 0.15,
    "speed_cost_gain": 1.0, "obstacle_cost_gain": 1.0, "stuck_speed": 0.001,
    "heading_gain": 0.15, "distance_gain": 0.2, "velocity_gain": 1.0, "distance_cap": 3.0,
    "brake_decel": None, "brake_yaw_decel": None, "path_distance_bias": 32.0,
    "goal_distance_bias": 24.0, "occdist_scale": 0.01, "forward_point_distance": 0.325,
    "oscillation_reset_dist": 0.05, "oscillation_reset_angle": 0.2, "cost_scaling_factor": 10.0,
    "inflation_clearance": 0.55, "min_vel_x": None, "objective": "pythonrobotics",
    "prediction": True, "prediction_horizon": 3.0, "prediction_inflation_rate": 0.1,
}


def test_defaults_are_the_classic_values_and_every_flat_name_reads_back():
    cfg = DWAConfig()
    assert cfg.flat() == CLASSIC and set(FLAT_NAMES) == set(CLASSIC)
    for name, value in CLASSIC.items():
        assert getattr(cfg, name) == value, name


def test_flat_keywords_and_parts_build_the_same_config():
    flat = DWAConfig(max_speed=0.8, robot_type="rectangle", robot_length=0.6, dt=0.2,
                     predict_time=2.0, objective="ros", occdist_scale=0.05, heading_gain=0.3)
    parts = DWAConfig(
        robot_model=RobotModel(KinematicLimits(max_speed=0.8), "rectangle", length=0.6),
        window=WindowSettings(dt=0.2, predict_time=2.0),
        objective="ros",
        ros=RosGains(occdist_scale=0.05),
        fox1997=FoxGains(heading_gain=0.3),
    )
    assert flat == parts and hash(flat) == hash(parts)
    assert flat.pythonrobotics == PythonRoboticsGains()
    assert DWAConfig(**flat.flat()) == flat
    assert flat.robot() is flat.robot_model and flat.limits() is flat.robot_model.limits


def test_flat_keywords_override_fields_of_a_given_part():
    cfg = DWAConfig(window=WindowSettings(dt=0.2, predict_time=2.0, safety_margin=0.1), dt=0.25,
                    robot_model=RobotModel(radius=0.3), max_accel=0.5)
    assert cfg.window == WindowSettings(dt=0.25, predict_time=2.0, safety_margin=0.1)
    assert cfg.robot_model == RobotModel(KinematicLimits(max_accel=0.5), radius=0.3)
    assert cfg.replace(robot_radius=0.4).robot_model.radius == 0.4
    assert cfg.replace(window=WindowSettings()).window.dt == 0.1


def test_config_pickles_and_copies():
    cfg = DWAConfig(objective="ros", robot_radius=0.3, safety_margin=0.02)
    assert pickle.loads(pickle.dumps(cfg)) == cfg and copy.deepcopy(cfg) == cfg


def test_config_is_read_only():
    cfg = DWAConfig()
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.max_speed = 2.0
    with pytest.raises(AttributeError, match="no attribute 'bogus'"):
        _ = cfg.bogus


@pytest.mark.parametrize(
    "kwargs, field",
    [({"bogus": 1}, "bogus"), ({"robot_type": "hexagon"}, "robot_type"),
     ({"window": {"dt": 0.1}}, "window"), ({"robot_model": "disc"}, "robot_model"),
     ({"ros": FoxGains()}, "ros"), ({"goal_radius": -1.0}, "goal_radius"),
     ({"distance_cap": 0.0}, "distance_cap"), ({"stuck_speed": float("inf")}, "stuck_speed"),
     ({"inflation_clearance": -0.1}, "inflation_clearance"),
     ({"max_accel": 0.01}, "v_resolution"), ({"objective": "nope"}, "objective")],
)
def test_bad_values_raise_one_line_naming_the_field(kwargs, field):
    with pytest.raises(ConfigError, match=field) as err:
        DWAConfig(**kwargs)
    assert "\n" not in str(err.value)


def test_scenario_params_keep_their_flat_names():
    data = {"start": [0, 0, 0], "goal": [5, 0], "robot": {"radius": 0.3, "max_speed": 0.7},
            "local_planner": {"objective": "fox1997", "dt": 0.2, "predict_time": 2.0,
                              "params": {"safety_margin": 0.05, "heading_gain": 0.4,
                                         "brake_decel": 0.1, "oscillation_reset_dist": 0.2}},
            "navigation": {"goal_tolerance": 0.4, "subgoal_tolerance": 0.6}}
    cfg = dwa_config(validate_dict(data, source="test"))
    assert cfg.objective == "fox1997" and cfg.robot_model.radius == 0.3
    assert cfg.robot_model.limits.max_speed == 0.7
    assert cfg.window == WindowSettings(v_resolution=0.01, yaw_rate_resolution=math.radians(0.1),
                                        dt=0.2, predict_time=2.0, safety_margin=0.05,
                                        goal_radius=0.4, stop_check=True)
    assert cfg.fox1997 == FoxGains(heading_gain=0.4, brake_decel=0.1)
    assert cfg.ros.oscillation_reset_dist == 0.2
    classic = {**data, "local_planner": {**data["local_planner"], "stop_check": False}}
    assert not dwa_config(validate_dict(classic, source="test")).window.stop_check
    bad = {**data, "local_planner": {"params": {"nonsense": 1.0}}}
    with pytest.raises(ConfigError, match="local_planner.params.*nonsense"):
        dwa_config(validate_dict(bad, source="test"))


def test_the_planner_never_reads_the_objective_name():
    tree = ast.parse(textwrap.dedent(inspect.getsource(DWAPlanner)))
    for node in ast.walk(tree):  # drop the docstrings, keep the code
        body = getattr(node, "body", None)
        if isinstance(body, list) and body and isinstance(body[0], ast.Expr) and isinstance(
                getattr(body[0], "value", None), ast.Constant):
            node.body = body[1:] or [ast.Pass()]
    code = ast.unparse(tree)
    assert "make_preset(self.config)" in code and "objective" not in code


@pytest.mark.parametrize(
    "kwargs, message",
    [({"max_accel": 1e308}, r"max_accel must be <= 1000 m/s\^2, got 1e\+308"),
     ({"max_delta_yaw_rate": 1e308}, r"max_delta_yaw_rate must be <= 628.319 rad/s\^2"),
     ({"max_speed": 1e300}, "max_speed must be <= 100 m/s"),
     ({"min_speed": -1e300}, "min_speed must be >= -100 m/s"),
     ({"predict_time": 1e308}, "predict_time must be <= 60 s"),
     ({"distance_cap": 1e308}, "distance_cap must be <= 1000 m"),
     ({"heading_gain": 1e308}, r"heading_gain must be <= 1e\+06"),
     ({"v_resolution": 1e-300}, r"give ~3.28e\+300 samples; at most 1,000,000"),
     ({"v_resolution": 5e-324}, "give ~inf samples"),
     ({"predict_time": 60.0, "dt": 0.05, "yaw_rate_resolution": 1e-5}, "poses per control step")],
)
def test_huge_values_are_one_line_errors_not_overflow(kwargs, message):
    # DWAConfig(max_accel=1e308) used to raise OverflowError from int(k) inside the message
    with pytest.raises(ConfigError, match=message) as err:
        DWAConfig(**kwargs)
    assert "\n" not in str(err.value)


def test_the_sample_guard_counts_the_window_the_limits_allow():
    # a fast-accelerating robot's window is clipped by its speed limits: 1.5 m/s / 0.01 + 2
    # speeds and 2*40 deg/s / 0.1 deg/s + 2 yaw rates, ~121k samples, not 2*1000*0.1/0.01
    cfg = DWAConfig(max_accel=1000.0, max_delta_yaw_rate=10.0, predict_time=0.5)
    assert cfg.max_accel == 1000.0


def test_scenario_override_of_a_huge_acceleration_is_one_line(tmp_path):
    data = {"start": [0, 0, 0], "goal": [5, 0], "local_planner": {"params": {"max_accel": 1e308}}}
    with pytest.raises(ConfigError, match=r"params.max_accel must be .*1e\+308") as err:
        dwa_config(validate_dict(data, source="test"))
    assert "\n" not in str(err.value)
