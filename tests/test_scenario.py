"""Scenario schema: built-ins, overrides, aliases, and errors that name the key and line."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from groundnav import yamlsafe
from groundnav.errors import ConfigError, MapError
from groundnav.navigation.build import known_map
from groundnav.scenarios import builtin_names, get_scenario, load_scenario, parse_assignment
from groundnav.scenarios.scenario import segment_points


def test_builtins_load() -> None:
    names = builtin_names()
    assert {"two-walls", "dwa-field", "subgoal-12x12"} <= set(names)
    for n in names:
        assert get_scenario(n).name == n


def test_dwa_field_matches_the_classic_exercise() -> None:
    s = get_scenario("dwa-field")
    assert s.start[:2] == (0.0, 0.0) and math.isclose(s.start[2], math.pi / 8)
    assert s.goal == (10.0, 10.0)
    assert len(s.map.obstacles) == 15
    assert (s.robot.max_speed, s.robot.min_speed, s.robot.radius) == (1.0, -0.5, 1.0)
    assert (s.robot.max_yaw_rate_deg, s.robot.max_delta_yaw_rate_deg) == (40.0, 40.0)
    lp = s.local_planner
    assert (lp.v_resolution, lp.yaw_rate_resolution_deg, lp.dt, lp.predict_time) == (
        0.01, 0.1, 0.1, 3.0)
    assert (lp.to_goal_cost_gain, lp.speed_cost_gain, lp.obstacle_cost_gain) == (0.15, 1.0, 1.0)


def test_two_walls_geometry() -> None:
    s = get_scenario("two-walls")
    pts = s.known_points()
    assert pts[:, 0].min() == -10 and pts[:, 0].max() == 60
    on_x20 = pts[np.isclose(pts[:, 0], 20.0)]
    assert on_x20[:, 1].min() == -10 and on_x20[:, 1].max() == 60  # border corners included
    inner = pts[np.isclose(pts[:, 0], 20.0) & (pts[:, 1] > -10) & (pts[:, 1] < 60)]
    assert inner[:, 1].max() == pytest.approx(40.0)


def test_segment_points_spacing() -> None:
    p = segment_points((0, 0, 3, 4), 1.0)
    assert np.allclose(p[0], (0, 0)) and np.allclose(p[-1], (3, 4))
    assert np.hypot(*np.diff(p, axis=0).T).max() <= 1.0 + 1e-12


def test_overrides_and_aliases() -> None:
    s = get_scenario("dwa-field")
    k, v = parse_assignment("local_planner.max_speed=5.0")
    s2 = s.with_overrides({k: v})
    assert s2.robot.max_speed == 5.0
    k, v = parse_assignment(f"local_planner.max_yaw_rate={math.pi / 2}")
    assert k == "robot.max_yaw_rate_deg" and v == pytest.approx(90.0)


def test_unknown_key_names_it() -> None:
    s = get_scenario("dwa-field")
    with pytest.raises(ConfigError, match="local_planner.max_sped"):
        s.with_overrides({"local_planner.max_sped": 1.0})


def test_invalid_values_are_refused() -> None:
    s = get_scenario("dwa-field")
    with pytest.raises(ConfigError, match="max_speed"):
        s.with_overrides({"robot.max_speed": -1.0})
    with pytest.raises(ConfigError, match="min_speed"):
        s.with_overrides({"robot.min_speed": 2.0})
    with pytest.raises(ConfigError, match="dt"):
        s.with_overrides({"local_planner.dt": float("nan")})
    with pytest.raises(ConfigError, match="equals the start"):
        s.with_overrides({"goal": [0.0, 0.0]})


def test_yaml_errors_name_key_and_line(tmp_path: Path) -> None:
    f = tmp_path / "bad.yaml"
    f.write_text("start: [0, 0]\ngoal: [1, 1]\nrobot:\n  radius: -2\n")
    with pytest.raises(ConfigError, match=r"robot.radius \(line 4\)"):
        load_scenario(f)
    f.write_text("start: [0, 0]\ngoal: [1, 1]\nrobott: {}\n")
    with pytest.raises(ConfigError, match=r"robott \(line 3\)"):
        load_scenario(f)
    f.write_text("start: [0, 0\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_scenario(f)


def test_unknown_scenario_lists_builtins() -> None:
    with pytest.raises(ConfigError, match="dwa-field"):
        get_scenario("no-such-scenario")


# ----------------------------------------------------------------- hostile values and files
def one_line(info: pytest.ExceptionInfo[BaseException], limit: int = 300) -> str:
    msg = str(info.value)
    assert "\n" not in msg and len(msg) <= limit, msg
    return msg


@pytest.mark.parametrize(
    ("text", "shown"),
    [
        ("local_planner.max_yaw_rate=abc", "got 'abc'"),
        ("local_planner.max_yaw_rate=[1, 2]", r"got \[1, 2\]"),
        ("robot.max_delta_yaw_rate={a: 1}", r"got \{'a': 1\}"),
        ("local_planner.yaw_rate_resolution=true", "got True"),
    ],
)
def test_radian_override_of_wrong_type_names_key_value_and_type(text: str, shown: str) -> None:
    key = text.split("=")[0]
    with pytest.raises(ConfigError, match=rf"^{key} must be a number in radian units .*{shown}"
                       ) as info:
        parse_assignment(text)
    one_line(info)


def test_radian_override_whose_degrees_overflow() -> None:
    with pytest.raises(ConfigError, match=r"max_yaw_rate .*finite.*got 1e\+308") as info:
        parse_assignment("local_planner.max_yaw_rate=1e308")
    one_line(info)


def test_numbers_without_a_dot_are_numbers() -> None:
    # YAML 1.1 reads 1e308 and 5e-2 as strings; on the command line they are numbers
    assert parse_assignment("robot.max_accel=5e-2") == ("robot.max_accel", 0.05)
    assert parse_assignment("robot.max_accel=1e308") == ("robot.max_accel", 1e308)
    assert parse_assignment("name=abc") == ("name", "abc")
    assert parse_assignment("seed=7") == ("seed", 7)


@pytest.mark.parametrize(
    ("key", "value", "bound"),
    [
        ("robot.max_accel", 1e308, r"less than or equal to 1000 \[m/s\^2, up to 1000\]"),
        ("robot.max_speed", 1e300, r"less than or equal to 100 \[m/s, up to 100\]"),
        ("robot.min_speed", -1e300, "greater than or equal to -100"),
        ("robot.radius", 1e9, "radius must be <= 100 m"),
        ("global_planner.weight", 1e300, "weight must be <= 100"),
        ("local_planner.v_resolution", 1e-320, "v_resolution must be >= 1e-06 m/s"),
        ("local_planner.dt", 1e-300, "greater than or equal to 0.0001"),
        ("local_planner.predict_time", 1e9, "less than or equal to 60"),
        ("map.resolution", 1e-320, "greater than or equal to 0.0001"),
        ("navigation.max_time", 1e300, "less than or equal to 86400"),
        ("sensor.range", 1e300, "less than or equal to 1000"),
        ("goal", [1e300, 0.0], "less than or equal to 1000000"),
        ("seed", -1, "greater than or equal to 0"),
    ],
)
def test_absurd_magnitudes_are_refused_naming_field_value_and_bound(
    key: str, value: object, bound: str
) -> None:
    s = get_scenario("subgoal-12x12")
    with pytest.raises(ConfigError, match=rf"{key}.*{bound}") as info:
        s.with_overrides({key: value})
    one_line(info)


def test_fine_resolution_is_refused_by_the_cell_budget_before_allocation() -> None:
    s = get_scenario("subgoal-12x12")
    with pytest.raises(ConfigError, match=r"1.44e\+08 cells; at most 67,108,864 \(grid.MAX_CELLS\)"
                       ) as info:
        s.with_overrides({"map.resolution": 0.001})
    one_line(info)
    assert s.with_overrides({"map.resolution": 0.01}).map.resolution == 0.01


def test_obstacles_outside_the_bounds_are_named() -> None:
    s = get_scenario("subgoal-12x12")
    with pytest.raises(ConfigError, match=r"obstacles\[1\] \[20.0, 1.0\] lies outside bounds"):
        s.with_overrides({"map.obstacles": [[5.0, 5.0], [20.0, 1.0]]})
    with pytest.raises(ConfigError, match=r"segments\[0\] .* lies outside bounds"):
        s.with_overrides({"map.segments": [[1.0, 1.0, 1.0, 13.0]]})


def test_several_errors_are_one_line_with_a_count() -> None:
    s = get_scenario("dwa-field")
    with pytest.raises(ConfigError, match=r"\(and 2 more\)$") as info:
        s.with_overrides({"robot.radius": -1.0, "robot.max_speed": -1.0, "sensor.range": 0.0})
    assert "robot.radius" in one_line(info)


def test_yaml_errors_with_many_problems_name_the_first_and_its_line(tmp_path: Path) -> None:
    f = tmp_path / "bad.yaml"
    f.write_text("start: [0, 0]\ngoal: [1, 1]\nrobot:\n  radius: -2\n  max_speed: -1\n")
    with pytest.raises(ConfigError, match=r"robot.radius \(line 4\).*\(and 1 more\)") as info:
        load_scenario(f)
    one_line(info)


def test_non_utf8_scenario_file(tmp_path: Path) -> None:
    f = tmp_path / "latin1.yaml"
    f.write_bytes("start: [0, 0]\ngoal: [1, 1]\nname: caf\u00e9\n".encode("latin-1"))
    with pytest.raises(ConfigError, match=r"latin1.yaml.*byte 36 is not valid UTF-8") as info:
        load_scenario(f)
    one_line(info)


def test_deeply_nested_scenario_is_refused(tmp_path: Path) -> None:
    f = tmp_path / "deep.yaml"
    f.write_text("start: [0, 0]\ngoal: [1, 1]\nname: " + "[" * 5000 + "]" * 5000 + "\n")
    with pytest.raises(ConfigError, match="deep.yaml") as info:
        load_scenario(f)
    assert "nest" in one_line(info)
    f.write_text("start: [0, 0]\ngoal: [1, 1]\nname: " + "[" * 70 + "]" * 70 + "\n")
    with pytest.raises(ConfigError, match="nested deeper than 64 levels"):
        load_scenario(f)


def test_alias_bomb_is_refused_quickly_with_a_short_message(tmp_path: Path) -> None:
    # 9 levels of 9 references: 9**9 ~ 387 million values once expanded; the old loader spent
    # minutes and gigabytes printing them in the error message
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x]"]
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 9)}]" for i in range(1, 9)]
    f = tmp_path / "bomb.yaml"
    f.write_text("start: [0, 0]\ngoal: [1, 1]\nmap:\n  bomb: " + "\n".join(lines)
                 .replace("a0: ", "{a0: ").replace("\n", ", ") + ", last: *a8}\n")
    with pytest.raises(ConfigError, match="more than 500,000 values once aliases are expanded"
                       ) as info:
        load_scenario(f)
    one_line(info)
    f.write_text("start: [0, 0]\ngoal: [1, 1]\nrobot: &r {radius: 0.5, nested: *r}\n")
    with pytest.raises(ConfigError, match=r"alias \*r refers to itself"):
        load_scenario(f)


def test_long_values_are_cut_in_messages() -> None:
    s = get_scenario("dwa-field")
    with pytest.raises(ConfigError, match=r"name.*\.\.\.") as info:
        s.with_overrides({"name": "n" * 5000})
    one_line(info)
    with pytest.raises(ConfigError) as info:
        s.with_overrides({"goal": [[1.0] * 10_000] * 10_000})
    one_line(info)


def test_path_component_over_255_bytes(tmp_path: Path) -> None:
    long = "x" * 300
    for name in (long, long + ".yaml"):
        with pytest.raises(ConfigError, match="cannot read scenario file.*File name too long"
                           ) as info:
            get_scenario(str(tmp_path / name))
        one_line(info)
    s = get_scenario("subgoal-12x12").with_overrides({"map.file": long + ".yaml"})
    with pytest.raises(MapError, match="map file '.*xxx.yaml' cannot be opened: File name too long"
                       ) as info:
        known_map(s)
    one_line(info)


# ----------------------------------------------------------------- the bounded YAML loader
def test_yamlsafe_counts_nodes_with_aliases_expanded() -> None:
    # by hand: mapping 1 + key a 1 + sequence 3 (itself and 1, 2) + key b 1 + *x 3 = 9
    text = "a: &x [1, 2]\nb: *x\n"
    assert yamlsafe.load(text, "t", max_nodes=9).data == {"a": [1, 2], "b": [1, 2]}
    with pytest.raises(ConfigError, match="more than 8 values once aliases are expanded"):
        yamlsafe.load(text, "t", max_nodes=8)


def test_yamlsafe_depth_counts_through_aliases() -> None:
    assert yamlsafe.load("a: [[1]]", "t", max_depth=3).data == {"a": [[1]]}
    with pytest.raises(ConfigError, match="nested deeper than 2 levels"):
        yamlsafe.load("a: [[1]]", "t", max_depth=2)
    # the alias brings its own two levels under the mapping's one
    with pytest.raises(ConfigError, match="nested deeper than 2 levels"):
        yamlsafe.load("- &x [[1]]\n", "t", max_depth=2)
    with pytest.raises(ConfigError, match="nested deeper than 3 levels"):
        yamlsafe.load("a: &x [[1]]\nb: {c: *x}\n", "t", max_depth=3)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("a\n---\nb\n", "several YAML documents"),
        ("a: *nope\n", r"alias \*nope is undefined"),
        ("when: 2001-02-30\n", "day is out of range for month"),
        ("n: " + "9" * 5000 + "\n", "cannot be read: Exceeds the limit"),
        ("!!int", "cannot be read: string index out of range"),  # PyYAML indexes ""
        ("a: [1\n", "not valid YAML at line 2"),
        ("a: 1\x00\n", "not valid YAML"),
    ],
)
def test_yamlsafe_errors_are_one_line(text: str, match: str) -> None:
    with pytest.raises(ConfigError, match=match) as info:
        yamlsafe.load(text, "t.yaml")
    assert one_line(info).startswith("t.yaml: ")


def test_yamlsafe_size_limit_and_error_class() -> None:
    with pytest.raises(MapError, match="YAML file is 11 bytes; at most 10 are read"):
        yamlsafe.load(b"a: 12345678", "t", error=MapError, max_bytes=10)
    assert yamlsafe.load(b"a: 1234567", "t", max_bytes=10).data == {"a": 1234567}
    assert yamlsafe.load("", "t").data is None


def test_dwa_params_are_bounded_before_dwaconfig_sees_them() -> None:
    # found by the override fuzzer: params.max_accel=1e305 reached DWAConfig, whose sample count
    # overflowed in int() (control/dwa.py); the schema now keeps params numbers within +-1e6
    s = get_scenario("dwa-field")
    for value in ("1e305", "-1e305", "1e-320"):
        expected = f"params.max_accel must be 0 or of magnitude 1e-09 .. 1e+06, got {float(value)}"
        with pytest.raises(ConfigError, match=re.escape(expected)) as info:
            s.with_overrides(dict([parse_assignment(f"local_planner.params.max_accel={value}")]))
        one_line(info)
    ok = s.with_overrides({"local_planner.params.max_accel": 0.5})
    assert ok.local_planner.params == {"max_accel": 0.5}


@pytest.mark.parametrize("name", ["two-walls", "dwa-field", "subgoal-12x12"])
def test_the_classic_scenarios_run_the_classic_dwa_without_the_stop_check(name):
    # PythonRobotics and Fox et al. check the horizon only; every other scenario stops safely
    from groundnav.control.dwa import dwa_config

    assert dwa_config(get_scenario(name)).window.stop_check is False
    assert dwa_config(get_scenario("crossing")).window.stop_check is True
