"""The scripts in examples/ run and write their figures."""

from __future__ import annotations

import runpy
from pathlib import Path

import pytest

from groundnav.registry import CONTROLLERS

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@pytest.mark.parametrize(
    ("script", "output"),
    [("plan_two_walls.py", "two-walls.png"), ("dwa_field.py", "dwa-field.png"),
     ("navigate_unknown.py", "nav.gif")],
)
def test_example_runs(script: str, output: str, tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    runpy.run_path(str(EXAMPLES / script), run_name="__main__")
    assert (tmp_path / output).stat().st_size > 0


def test_custom_controller_example_reaches_the_goal(capsys) -> None:
    try:
        runpy.run_path(str(EXAMPLES / "custom_controller.py"), run_name="__main__")
    finally:
        CONTROLLERS.unregister("pursuit")
    lines = capsys.readouterr().out.splitlines()
    assert [line.split(":")[0] for line in lines] == ["direct", "registered"]
    assert all(": reached in" in line for line in lines)


