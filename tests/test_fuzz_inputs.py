"""Fuzzing every input groundnav reads: map files, scenario files, overrides and API values.

Each case must end in either a groundnav error (a :class:`GroundnavError` whose message is one
line of at most :data:`MAX_MESSAGE` characters) or a valid result (checked for its invariants);
any other exception, a traceback from deep inside, fails the test.

Time: every target runs about ``GROUNDNAV_FUZZ_SECONDS`` seconds (default 0.5 in CI; e.g.
``GROUNDNAV_FUZZ_SECONDS=60 pytest tests/test_fuzz_inputs.py`` for a longer hunt). Hypothesis
has no wall-clock budget, so ``max_examples`` is derived from each target's measured rate.
"""

from __future__ import annotations

import io
import math
import os
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from PIL import Image

import groundnav as gn
from groundnav import grid as grid_module
from groundnav import maps, yamlsafe
from groundnav.control.dwa import dwa_config
from groundnav.errors import GroundnavError
from groundnav.grid import OccupancyGrid
from groundnav.maps import image, movingai, ros
from groundnav.navigation.build import known_map
from groundnav.scenarios import builtin_names, get_scenario, load_scenario, parse_assignment
from groundnav.scenarios.scenario import Scenario

MAX_MESSAGE = 300
FUZZ_SECONDS = float(os.environ.get("GROUNDNAV_FUZZ_SECONDS") or 0.5)

T = TypeVar("T")


def fuzz(per_second: float) -> settings:
    """Hypothesis settings for a target that runs about ``per_second`` cases per second."""
    return settings(
        max_examples=max(10, int(FUZZ_SECONDS * per_second)),
        deadline=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    )


def outcome(call: Callable[[], T], max_message: int | None = MAX_MESSAGE) -> T | None:
    """``call()``'s result, or None after a groundnav error whose message is one short line."""
    try:
        return call()
    except GroundnavError as exc:
        msg = str(exc)
        assert msg and "\n" not in msg and "\r" not in msg, repr(msg)
        if max_message is not None:
            assert len(msg) <= max_message, f"{len(msg)} characters: {msg}"
        return None


@contextmanager
def folder() -> Iterator[Path]:
    """A fresh short-named folder per example (tmp_path is shared by all of a test's examples)."""
    with tempfile.TemporaryDirectory(prefix="gnfz") as name:
        yield Path(name)


def check_grid(grid: OccupancyGrid | None) -> None:
    if grid is None:
        return
    assert isinstance(grid, OccupancyGrid)
    assert 0 < grid.rows * grid.cols <= grid_module.MAX_CELLS
    assert all(math.isfinite(v) for v in grid.extent)
    assert grid.resolution > 0
    if grid.unknown is not None:
        assert grid.unknown.shape == grid.shape


# ----------------------------------------------------------------- value strategies
SPECIAL_FLOATS = [0.0, -0.0, 1.0, -1.0, 0.5, 1e-320, 5e-324, 1e-9, 1e9, 1e19, 1e300, 1e308,
                  -1e308, 1.7976931348623157e308, math.inf, -math.inf, math.nan]

floats = st.one_of(st.floats(), st.sampled_from(SPECIAL_FLOATS),
                   st.integers(-(10**20), 10**20))
scalars = st.one_of(st.none(), st.booleans(), floats, st.text(max_size=12),
                    st.sampled_from(["", "abc", "1e308", "nan", ".inf", "-.inf", "1_0", "0x10",
                                     "~", "null", "yes", "[1, 2]"]))
values = st.recursive(scalars, lambda inner: st.one_of(
    st.lists(inner, max_size=4), st.dictionaries(st.text(max_size=8), inner, max_size=4)),
    max_leaves=12)


@st.composite
def mutated_bytes(draw: st.DrawFn, data: bytes) -> bytes:
    """``data`` with a few random byte edits: flips, insertions, deletions, truncation."""
    out = bytearray(data)
    for _ in range(draw(st.integers(0, 6))):
        op = draw(st.sampled_from(["flip", "insert", "delete", "truncate", "duplicate"]))
        i = draw(st.integers(0, max(len(out) - 1, 0)))
        if op == "flip" and out:
            out[i] = draw(st.integers(0, 255))
        elif op == "insert":
            out[i:i] = draw(st.binary(min_size=1, max_size=8))
        elif op == "delete" and out:
            del out[i:i + draw(st.integers(1, 8))]
        elif op == "truncate":
            del out[i:]
        elif op == "duplicate" and out:
            out[i:i] = out[i:i + draw(st.integers(1, 64))]
    return bytes(out)


# ----------------------------------------------------------------- map files
def pgm(pixels: np.ndarray) -> bytes:
    rows, cols = pixels.shape
    return f"P5\n{cols} {rows}\n255\n".encode("ascii") + pixels.astype(np.uint8).tobytes()


def encoded(pixels: np.ndarray, fmt: str) -> bytes:
    buf = io.BytesIO()
    Image.fromarray(pixels.astype(np.uint8)).save(buf, format=fmt)
    return buf.getvalue()


@st.composite
def image_bytes(draw: st.DrawFn) -> tuple[str, bytes]:
    """(suffix, content): a valid small image, a mutated one, or random bytes."""
    rows, cols = draw(st.integers(1, 6)), draw(st.integers(1, 6))
    seed = draw(st.integers(0, 2**16))
    px = np.random.default_rng(seed).integers(0, 256, (rows, cols))
    if draw(st.booleans()):
        px = np.stack([px, px[::-1], np.full_like(px, draw(st.integers(0, 255)))], axis=-1)
    suffix, fmt = draw(st.sampled_from([(".pgm", "PPM"), (".png", "PNG"), (".bmp", "BMP"),
                                        (".gif", "GIF"), (".tiff", "TIFF")]))
    if suffix == ".pgm" and px.ndim == 2:
        data = pgm(px)
    else:
        data = encoded(px, fmt)
    kind = draw(st.sampled_from(["valid", "mutated", "random"]))
    if kind == "mutated":
        data = draw(mutated_bytes(data))
    elif kind == "random":
        data = draw(st.binary(max_size=200))
    return suffix, data


GOOD_ROS = {"image": "m.pgm", "resolution": 0.05, "origin": [-1.0, 2.0, 0.0], "negate": 0,
            "occupied_thresh": 0.65, "free_thresh": 0.196, "mode": "trinary"}


@st.composite
def ros_yaml(draw: st.DrawFn, image_name: str) -> bytes:
    """A map_server YAML: the good one with keys dropped/replaced/added, then maybe byte edits."""
    doc: dict[Any, Any] = {**GOOD_ROS, "image": image_name}
    for key in list(doc):
        choice = draw(st.sampled_from(["keep"] * 4 + ["drop", "replace"]))
        if choice == "drop":
            del doc[key]
        elif choice == "replace":
            doc[key] = draw(values)
    if draw(st.integers(0, 9)) == 0:
        doc[draw(st.text(min_size=1, max_size=8))] = draw(values)
    text = yaml.safe_dump(doc, allow_unicode=True).encode("utf-8")
    return draw(mutated_bytes(text)) if draw(st.integers(0, 3)) == 0 else text


@fuzz(per_second=50)
@given(data=st.data())
def test_fuzz_ros_maps(data: st.DataObject) -> None:
    suffix, img = data.draw(image_bytes())
    with folder() as d:
        (d / f"m{suffix}").write_bytes(img)
        (d / "m.yaml").write_bytes(data.draw(ros_yaml(f"m{suffix}")))
        unknown_free = data.draw(st.booleans())
        check_grid(outcome(lambda: ros.load(d / "m.yaml", unknown_free)))
        check_grid(outcome(lambda: maps.load(d / "m.yaml", unknown_free=unknown_free)))
        info = outcome(lambda: ros.load_metadata(d / "m.yaml"))
        if info is not None:
            assert info.resolution > 0 and 0 <= info.free_thresh < info.occupied_thresh <= 1


@fuzz(per_second=120)
@given(data=st.data(), resolution=floats, origin=st.tuples(floats, floats))
def test_fuzz_image_maps(data: st.DataObject, resolution: float, origin: tuple) -> None:
    suffix, img = data.draw(image_bytes())
    threshold = data.draw(st.one_of(st.floats(0, 1), floats))
    with folder() as d:
        (d / f"m{suffix}").write_bytes(img)
        check_grid(outcome(lambda: image.load(d / f"m{suffix}", resolution, origin, threshold)))
        check_grid(outcome(lambda: maps.load(d / f"m{suffix}", resolution, origin=origin)))


@st.composite
def movingai_map(draw: st.DrawFn) -> bytes:
    height, width = draw(st.integers(1, 6)), draw(st.integers(1, 6))
    rows = ["".join(draw(st.lists(st.sampled_from(".GS@OTW"), min_size=width, max_size=width)))
            for _ in range(height)]
    header = [
        "type octile",
        draw(st.sampled_from([f"height {height}", f"height {height + 1}", "height 0",
                              "height -1", "height 1_0", "height " + "9" * 30])),
        f"width {width}",
        "map",
    ]
    text = "\n".join(header + rows) + draw(st.sampled_from(["", "\n", "\r\n"]))
    raw = text.encode("ascii")
    return draw(mutated_bytes(raw)) if draw(st.booleans()) else raw


scen_fields = st.one_of(st.integers(0, 20).map(str), st.sampled_from(
    ["-1", "1_0", "+1", " 1", "", "1.5", "nan", "inf", "1e3", "9" * 25, "x", "0x1"]))


@st.composite
def movingai_scen(draw: st.DrawFn) -> bytes:
    lines = [draw(st.sampled_from(["version 1", "version 1.0", "version 2", ""]))]
    for _ in range(draw(st.integers(0, 4))):
        fields = [draw(scen_fields), "m.map", draw(scen_fields), draw(scen_fields)]
        fields += [draw(scen_fields) for _ in range(4)]
        fields.append(draw(st.one_of(st.floats().map(repr), scen_fields)))
        if draw(st.integers(0, 5)) == 0:
            fields = fields[: draw(st.integers(0, 8))]
        lines.append("\t".join(fields))
    raw = "\n".join(lines).encode("ascii")
    return draw(mutated_bytes(raw)) if draw(st.integers(0, 3)) == 0 else raw


@fuzz(per_second=60)
@given(map_text=movingai_map(), scen_text=movingai_scen())
def test_fuzz_movingai_files(map_text: bytes, scen_text: bytes) -> None:
    with folder() as d:
        (d / "m.map").write_bytes(map_text)
        (d / "m.map.scen").write_bytes(scen_text)
        grid = outcome(lambda: movingai.load_map(d / "m.map"))
        check_grid(grid)
        check_grid(outcome(lambda: maps.load(d / "m.map")))
        problems = outcome(lambda: movingai.load_scenarios(d / "m.map.scen"))
        for p in problems or []:
            assert 0 <= p.start_xy[0] < p.width and 0 <= p.start_xy[1] < p.height
            assert 0 <= p.goal_xy[0] < p.width and 0 <= p.goal_xy[1] < p.height
            assert math.isfinite(p.optimal_length) and p.optimal_length >= 0


@fuzz(per_second=200)
@given(name=st.one_of(st.text(max_size=20), st.sampled_from(["x" * 300, "a/" + "b" * 256,
                                                              "\0.yaml", "~nouser/m.map"])),
       suffix=st.sampled_from(["", ".yaml", ".map", ".png", ".PGM", ".txt"]))
def test_fuzz_map_paths(name: str, suffix: str) -> None:
    with folder() as d:
        check_grid(outcome(lambda: maps.load(d / (name + suffix), resolution=1.0)))


# ----------------------------------------------------------------- scenario files
BUILTIN_DICTS = {n: yaml.safe_load(get_scenario(n).model_dump_json()) for n in builtin_names()}


def leaves(node: Any, path: tuple = ()) -> list[tuple]:
    """Paths (tuples of keys/indices) to every node of a nested dict/list document."""
    out = [path]
    if isinstance(node, dict):
        for k, v in node.items():
            out += leaves(v, (*path, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            out += leaves(v, (*path, i))
    return out


@st.composite
def mutated_scenario(draw: st.DrawFn) -> Any:
    """A built-in scenario with a few nodes replaced by random values, deleted or added."""
    name = draw(st.sampled_from(sorted(BUILTIN_DICTS)))
    doc = yaml.safe_load(yaml.safe_dump(BUILTIN_DICTS[name]))
    for _ in range(draw(st.integers(1, 3))):
        path = draw(st.sampled_from(leaves(doc)))
        if not path:
            continue
        parent = doc
        for part in path[:-1]:
            parent = parent[part]
        op = draw(st.sampled_from(["replace", "replace", "delete", "add"]))
        if op == "replace":
            parent[path[-1]] = draw(values)
        elif op == "delete":
            del parent[path[-1]]
        elif isinstance(parent, dict):
            parent[draw(st.text(max_size=8))] = draw(values)
        else:
            parent.append(draw(values))
    return doc


@st.composite
def scenario_bytes(draw: st.DrawFn) -> bytes:
    kind = draw(st.sampled_from(["mutated", "random", "bytes"]))
    if kind == "random":
        doc = draw(st.one_of(values, st.dictionaries(
            st.sampled_from(["start", "goal", "map", "robot", "name", "seed", "navigation"]),
            values)))
        return yaml.safe_dump(doc, allow_unicode=True).encode("utf-8")
    text = yaml.safe_dump(draw(mutated_scenario()), allow_unicode=True).encode("utf-8")
    return draw(mutated_bytes(text)) if kind == "bytes" else text


def check_scenario(sc: Scenario | None) -> None:
    """A valid scenario must also give a known map and a DWA configuration (or a clean error)."""
    if sc is None:
        return
    assert isinstance(sc, Scenario)
    if sc.map.file is None:
        result = outcome(lambda: known_map(sc))
        if result is not None:
            check_grid(result[0])
    # DWAConfig.from_dict lists all ~35 valid fields for an unknown `params` key (~700
    # characters; control/ is outside this module's scope, reported): one line, any length
    outcome(lambda: dwa_config(sc), max_message=None)


@fuzz(per_second=12)
@given(raw=scenario_bytes())
def test_fuzz_scenario_files(raw: bytes) -> None:
    with folder() as d:
        (d / "s.yaml").write_bytes(raw)
        check_scenario(outcome(lambda: load_scenario(d / "s.yaml")))


YAML_TOKENS = ["&a", "&b", "*a", "*b", "!!str", "!!int", "!!float", "!!binary", "!!timestamp",
               "!!set", "!!omap", "!!python/object", "!custom", "<<: *a", "[", "]", "{", "}",
               ": ", ":", "- ", "? ", "|", ">", "\n", "  ", "'", '"', "%YAML 1.1\n", "%TAG ! x\n",
               "---\n", "...\n", "#", ",", "1", "-1", "1e308", ".5", "0x1F", "0o7", "2001-02-30",
               "1:20:30", "~", "null", "yes", "start", "goal", "map", "\t", "\\", "\ufeff", "\x85"]


@fuzz(per_second=150)
@given(tokens=st.lists(st.one_of(st.sampled_from(YAML_TOKENS), st.text(max_size=3)),
                       max_size=40))
def test_fuzz_yaml_syntax(tokens: list[str]) -> None:
    text = "".join(tokens)
    doc = outcome(lambda: yamlsafe.load(text, "fuzz.yaml"))
    if doc is not None:
        assert doc.node is None or isinstance(doc.node, yaml.Node)
    with folder() as d:
        (d / "s.yaml").write_text(text, encoding="utf-8", errors="surrogatepass")
        check_scenario(outcome(lambda: load_scenario(d / "s.yaml")))
        (d / "m.yaml").write_text(text, encoding="utf-8", errors="surrogatepass")
        check_grid(outcome(lambda: ros.load(d / "m.yaml")))


# ----------------------------------------------------------------- overrides
def dotted_keys(node: Any, prefix: str = "") -> list[str]:
    if not isinstance(node, dict):
        return [prefix[:-1]]
    return [k for key, v in node.items() for k in dotted_keys(v, f"{prefix}{key}.")]


KEYS = sorted(set(dotted_keys(BUILTIN_DICTS["subgoal-12x12"])) | {
    "local_planner.max_yaw_rate", "local_planner.max_speed", "robot.max_delta_yaw_rate",
    "local_planner.yaw_rate_resolution", "local_planner.params.max_accel", "robot.robot_radius"})

value_texts = st.one_of(
    floats.map(repr), floats.map(str), st.text(max_size=16),
    values.map(lambda v: yaml.safe_dump(v, default_flow_style=True).strip()),
    st.sampled_from(["abc", "[1, 2]", "1e308", "-1e308", "1e-320", ".nan", ".inf", "", "~",
                     "{a: 1}", "&a [*a]", "[" * 80, "true", "0x10", "1_0"]),
)


@fuzz(per_second=120)
@given(key=st.one_of(st.sampled_from(KEYS), st.text(max_size=20)), value=value_texts,
       name=st.sampled_from(sorted(BUILTIN_DICTS)))
def test_fuzz_overrides(key: str, value: str, name: str) -> None:
    base = get_scenario(name)
    parsed = outcome(lambda: parse_assignment(f"{key}={value}"))
    if parsed is not None:
        k, v = parsed
        check_scenario(outcome(lambda: base.with_overrides({k: v})))


# ----------------------------------------------------------------- API values
@fuzz(per_second=100)
@given(shape=st.tuples(st.integers(0, 5), st.integers(0, 5)), resolution=floats,
       origin=st.one_of(st.tuples(floats, floats), values), seed=st.integers(0, 2**16),
       points=st.lists(st.tuples(floats, floats), max_size=5),
       bounds=st.one_of(st.none(), st.tuples(floats, floats, floats, floats), values))
def test_fuzz_grid_constructors(shape: tuple[int, int], resolution: Any, origin: Any, seed: int,
                                points: list, bounds: Any) -> None:
    occ = np.random.default_rng(seed).random(shape) < 0.3
    check_grid(outcome(lambda: OccupancyGrid(occ, resolution, origin)))
    check_grid(outcome(lambda: OccupancyGrid.from_array(occ, resolution, origin,
                                                        top_row_first=True)))
    xs, ys = [p[0] for p in points], [p[1] for p in points]
    grid = outcome(lambda: OccupancyGrid.from_points(xs, ys, resolution, bounds=bounds))
    check_grid(grid)
    if grid is not None and points:
        # every given point lies in an occupied cell (the nearest lattice node's cell)
        assert grid.occupied.any()


ascii_maps = st.lists(st.text(alphabet="#.@SGOTWX x\t", max_size=6), max_size=5).map("\n".join)


@fuzz(per_second=100)
@given(text=ascii_maps, resolution=floats, start=st.tuples(floats, floats),
       goal=st.tuples(floats, floats), radius=floats, weight=floats,
       planner=st.sampled_from(["astar", "dijkstra", "bfs"]),
       connectivity=st.sampled_from([4, 8, 6, 8.0]))
def test_fuzz_plan(text: str, resolution: Any, start: tuple, goal: tuple, radius: Any,
                   weight: Any, planner: str, connectivity: Any) -> None:
    grid = outcome(lambda: OccupancyGrid.from_ascii(text, resolution))
    if grid is None:
        return
    check_grid(grid)
    for x, y in (start, goal):
        cell = outcome(lambda x=x, y=y: grid.world_to_cell(x, y))
        if cell is not None:
            assert all(abs(v) <= grid_module.MAX_INDEX for v in cell)
    kwargs = {"robot_radius": radius, "connectivity": connectivity}
    if planner != "dijkstra":
        kwargs["weight"] = weight
    path = outcome(lambda: gn.plan(grid, start, goal, planner, **kwargs))
    if path is not None:
        assert np.isfinite(path.points).all() and math.isfinite(path.cost) and path.cost >= 0
        assert tuple(path.points[0]) == (float(start[0]), float(start[1]))
        assert tuple(path.points[-1]) == (float(goal[0]), float(goal[1]))
    outcome(lambda: grid.inflated(radius))


@pytest.mark.parametrize("name", sorted(BUILTIN_DICTS))
def test_mutation_base_is_faithful(name: str) -> None:
    # the built-in scenarios the fuzzer mutates validate back to themselves when unmutated
    with folder() as d:
        (d / "s.yaml").write_text(yaml.safe_dump(BUILTIN_DICTS[name]))
        assert load_scenario(d / "s.yaml").model_dump() == get_scenario(name).model_dump()
