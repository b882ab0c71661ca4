"""The part registries: built-ins by reference, user parts by object, entry points on lookup."""

from __future__ import annotations

import sys
import textwrap
from pathlib import Path

import pytest

from groundnav.errors import ConfigError
from groundnav.registry import CONTROLLERS, OBJECTIVES, PLANNERS, RECOVERIES, Registry


def test_builtin_names() -> None:
    from groundnav.planning import ANY_ANGLE_PLANNERS, GRID_PLANNERS

    names = ["astar", "dijkstra", "dstar-lite", "jps", "lazy-theta*", "theta*"]
    assert PLANNERS.names() == names == list(PLANNERS.builtins)
    # plan(planner=...) knows them all
    assert sorted(GRID_PLANNERS | ANY_ANGLE_PLANNERS) == list(PLANNERS.builtins)
    assert CONTROLLERS.names() == ["dwa", "mppi", "rpp"]
    assert OBJECTIVES.names() == ["fox1997", "pythonrobotics", "ros"]
    assert set(RECOVERIES.names()) >= {"replan", "rotate", "back_up", "skip_subgoal", "wait",
                                       "clear"}


def test_register_get_make_and_unregister() -> None:
    reg = Registry("part")
    reg.register("twice", lambda x: 2 * x)
    assert reg.make("twice", 4) == 8 and "twice" in reg and list(reg) == ["twice"]
    with pytest.raises(ConfigError, match="already registered"):
        reg.register("twice", lambda x: x)
    reg.register("twice", lambda x: 3 * x, replace=True)
    assert reg.make("twice", 4) == 12
    reg.unregister("twice")
    assert "twice" not in reg
    with pytest.raises(ConfigError, match=r"^part must be one of \[\], got 'twice'$"):
        reg.get("twice")


@pytest.mark.parametrize("bad", ["", "  ", 3, None])
def test_bad_names_are_refused(bad: object) -> None:
    with pytest.raises(ConfigError, match="name must be a non-empty string"):
        Registry("part").register(bad, print)  # type: ignore[arg-type]


def test_factory_must_be_callable() -> None:
    with pytest.raises(ConfigError, match="factory must be callable, got int"):
        Registry("part").register("x", 3)  # type: ignore[arg-type]


def test_builtins_are_imported_only_on_lookup() -> None:
    reg = Registry("part", None, {"path": "pathlib:PurePosixPath", "join": "os.path:join"})
    assert reg.names() == ["join", "path"]
    assert str(reg.make("path", "a", "b")) == "a/b"
    assert reg.make("join", "a", "b").endswith("b")


def _fake_distribution(site: Path, group: str, line: str, name: str, source: str) -> None:
    """An installed distribution as importlib.metadata sees one: a module and a dist-info."""
    (site / f"{name}.py").write_text(textwrap.dedent(source))
    dist = site / f"{name}-0.1.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text(f"[{group}]\n{line}\n")


def test_entry_points_are_found_and_loaded_by_name(tmp_path: Path, monkeypatch) -> None:
    _fake_distribution(tmp_path, "groundnav.test_parts", "seven = gn_fake_seven:seven",
                       "gn_fake_seven", "def seven():\n    return 7\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    reg = Registry("part", "groundnav.test_parts")
    assert "seven" in reg and reg.names() == ["seven"]
    assert "gn_fake_seven" not in sys.modules  # listed, not loaded
    assert reg.make("seven") == 7
    assert "gn_fake_seven" in sys.modules


def test_a_broken_entry_point_is_one_clear_error(tmp_path: Path, monkeypatch) -> None:
    _fake_distribution(tmp_path, "groundnav.test_broken", "bad = gn_fake_broken:missing",
                       "gn_fake_broken", "x = 1\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    reg = Registry("part", "groundnav.test_broken")
    with pytest.raises(ConfigError, match=r"part 'bad': entry point 'gn_fake_broken:missing' "
                                          r"failed to load: AttributeError"):
        reg.get("bad")
